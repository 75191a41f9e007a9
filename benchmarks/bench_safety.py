"""Benchmark: EN 14363 running-safety evaluation of a long measured record (8 wheels at 1 kHz).

The record is generated synthetically, chunk by chunk, into ``numpy.memmap`` files in a temporary
folder (forces as float32, as a data-acquisition system stores them), so neither the generation nor the
evaluation holds the whole record in memory. The track is a repeating pattern of straight track and
curves (zones 1-4 with transitions) given as plain zone dicts -> ``sections_from_zones``.

Printed: seconds per 100 km for ``evaluate_safety`` and for a bare baseline on the same data (read each
chunk as float64, one ``scipy.signal.sosfilt`` low-pass pass over the 16 force channels, the quotient and
one cumulative sum: the least work any such evaluation does), their ratio, and the peak anonymous
resident memory (``RssAnon`` of /proc/self/status, sampled after each chunk; file-backed pages of the
memmaps are page cache, not process memory).

Usage: ``python benchmarks/bench_safety.py [--km 100] [--speed 200] [--fs 1000]``
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

import numpy as np


def rss_anon_mb() -> float:
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("RssAnon:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float("nan")


def track_zones(length: float):
    """Repeating 5 km pattern: straight, R 800 m (zone 2), straight, R -500 (zone 3), R 300 (zone 4)."""
    pattern = [("1", np.inf, 1500.0, False), ("2", 800.0, 80.0, True), ("2", 800.0, 700.0, False),
               ("2", 800.0, 80.0, True), ("1", np.inf, 900.0, False), ("3", -500.0, 80.0, True),
               ("3", -500.0, 500.0, False), ("3", -500.0, 80.0, True), ("1", np.inf, 400.0, False),
               ("4", 300.0, 80.0, True), ("4", 300.0, 520.0, False), ("4", 300.0, 80.0, True)]
    zones, s = [], 0.0
    while s < length:
        for zone, r, ln, trans in pattern:
            zones.append({"s_start": s, "s_end": s + ln, "zone": zone, "radius": r, "transition": trans})
            s += ln
    return zones


def curvature_at(s, zones_arr):
    starts, radii = zones_arr
    k = np.clip(np.searchsorted(starts, s, side="right") - 1, 0, starts.size - 1)
    r = radii[k]
    return np.where(np.isfinite(r), 1.0 / r, 0.0)


def generate(folder, length, v, fs, zones, chunk=2_000_000, seed=1):
    n = int(length / v * fs)
    labels = [f"{k}{sd}" for k in (1, 2, 3, 4) for sd in "LR"]
    offs = np.repeat([9.5, 7.0, -7.0, -9.5], 2)
    mm = {name: np.lib.format.open_memmap(os.path.join(folder, f"{name}.npy"), mode="w+", dtype=dt, shape=sh)
          for name, dt, sh in (("time", np.float64, (n,)), ("s", np.float64, (n,)),
                               ("speed", np.float64, (n,)), ("Q", np.float32, (8, n)),
                               ("Y", np.float32, (8, n)))}
    rng = np.random.default_rng(seed)
    zarr = (np.array([z["s_start"] for z in zones]), np.array([z["radius"] for z in zones], dtype=float))
    Q0 = 80e3
    for i0 in range(0, n, chunk):
        i1 = min(n, i0 + chunk)
        t = np.arange(i0, i1) / fs
        s = 20.0 + v * t
        mm["time"][i0:i1] = t
        mm["s"][i0:i1] = s
        mm["speed"][i0:i1] = v
        for w, lab in enumerate(labels):
            kap = curvature_at(s + offs[w], zarr)
            outer = np.where(kap > 0, lab.endswith("R"), lab.endswith("L"))
            sg = np.where(outer, 1.0, -1.0)
            mm["Q"][w, i0:i1] = Q0 + sg * 4.5e6 * np.abs(kap) + 6e3 * rng.standard_normal(i1 - i0)
            yqs = np.where(outer, -np.sign(kap) * 1.05e7 * np.abs(kap), 0.3e7 * kap)
            mm["Y"][w, i0:i1] = yqs + 5e3 * rng.standard_normal(i1 - i0)
    for m in mm.values():
        m.flush()
    return {k: np.load(os.path.join(folder, f"{k}.npy"), mmap_mode="r") for k in mm}, labels, offs


def baseline(data, fs, chunk=2_000_000):
    from scipy.signal import butter, sosfilt

    sos = butter(4, 20.0, fs=fs, output="sos")
    n = data["time"].size
    acc = 0.0
    for i0 in range(0, n, chunk):
        i1 = min(n, i0 + chunk)
        Q = sosfilt(sos, np.asarray(data["Q"][:, i0:i1], dtype=float), axis=-1)
        Y = sosfilt(sos, np.asarray(data["Y"][:, i0:i1], dtype=float), axis=-1)
        acc += float(np.cumsum(Y / Q, axis=-1)[:, -1].sum())
    return acc


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--km", type=float, default=100.0, help="record length [km]")
    ap.add_argument("--speed", type=float, default=200.0, help="speed [km/h]")
    ap.add_argument("--fs", type=float, default=1000.0, help="sampling rate [Hz]")
    args = ap.parse_args()
    from ridequal.safety import ForceRecord, evaluate_safety, sections_from_zones

    length, v, fs = args.km * 1e3, args.speed / 3.6, args.fs
    zones = track_zones(length + 100.0)
    with tempfile.TemporaryDirectory(prefix="bench_safety_") as folder:
        t0 = time.perf_counter()
        data, labels, offs = generate(folder, length, v, fs, zones)
        t_gen = time.perf_counter() - t0
        n = data["time"].size
        print(f"record: {args.km:g} km at {args.speed:g} km/h, {fs:g} Hz, 8 wheels: {n} samples "
              f"({n * 16 * 4 / 1e9:.2f} GB of float32 forces on disk), generated in {t_gen:.1f} s")
        secs = sections_from_zones(zones)
        import scipy.ndimage  # noqa: F401 - imports and page cache warm before any timing
        import scipy.signal  # noqa: F401

        for name in ("Q", "Y", "s", "time", "speed"):
            float(np.asarray(data[name][..., ::4096]).sum())
        t0 = time.perf_counter()
        baseline(data, fs)
        t_base = time.perf_counter() - t0
        peak = [rss_anon_mb()]

        def progress(done, total):
            peak.append(rss_anon_mb())

        t0 = time.perf_counter()
        rec = ForceRecord(time=data["time"], s=data["s"], speed=data["speed"], labels=labels, Q=data["Q"],
                          Y=data["Y"], Q0=np.full(8, 80e3), x_offset=offs)
        res = evaluate_safety(rec, sections=secs, f0=4.0, keep_series=False, progress=progress)
        t_eval = time.perf_counter() - t0
        per100 = t_eval / (length / 1e5)
        base100 = t_base / (length / 1e5)
        print(f"sections: {len(res.sections)}, criteria verdicts: {len(res.criteria)}, events: {len(res.events)}, "
              f"passed: {res.passed}")
        print(f"evaluate_safety: {t_eval:.2f} s = {per100:.2f} s per 100 km")
        print(f"baseline (read + sosfilt + quotient + cumsum): {t_base:.2f} s = {base100:.2f} s per 100 km")
        print(f"ratio evaluate/baseline: {t_eval / t_base:.2f}")
        print(f"peak anonymous resident memory during the evaluation: {max(peak):.0f} MB "
              f"(whole record as float64 would be {n * 19 * 8 / 1e6:.0f} MB)")


if __name__ == "__main__":
    main()
