"""Benchmark of the comfort pipeline: 45 channels x 1 hour at 1 kHz (162 million samples) from HDF5.

Figures printed (record them in docs/comfort.md with the machine):

1. throughput of ``ridequal.comfort.evaluate_run_file`` (read in chunks from HDF5, weighting filters with
   state, 1 s squared sums, 5 s blocks, Cc, percentiles, zones) divided by the throughput of bare
   ``scipy.signal.sosfilt`` with the same sections on the same data in the same run (the baseline times
   only the ``sosfilt`` calls, on the same chunks read from the same file; reading is not timed there).
   Target >= 0.5.
2. peak resident memory of the process that evaluates the file (``resource.getrusage``, measured in a
   fresh subprocess). Target < 1 GB.

Usage::

    python benchmarks/bench_comfort.py            # full size (writes ~1.3 GB to /tmp, removed afterwards)
    python benchmarks/bench_comfort.py --quick    # 45 channels x 2 minutes
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time


def write_file(path, n_points, duration, fs, chunk=60.0):
    import h5py
    import numpy as np
    from scipy.signal import butter, sosfilt

    n = int(duration * fs)
    rng = np.random.default_rng(45)
    # coloured noise (0.3-20 Hz band) so the signal is not white; generated per chunk
    shape_sos = butter(2, [0.3, 20.0], btype="band", fs=fs, output="sos")
    zi = np.zeros((shape_sos.shape[0], n_points * 3, 2))
    with h5py.File(path, "w") as f:
        t = f.create_dataset("time", data=np.arange(n) / fs)
        t.attrs["fs"] = fs
        step = int(chunk * fs)
        ds = f.create_dataset("floor/acc", shape=(n_points, 3, n), dtype="f8",
                              chunks=(n_points, 3, min(n, 1 << 14)))
        f.create_dataset("floor/labels", data=np.array([f"P{i + 1}" for i in range(n_points)], dtype="S8"))
        for i0 in range(0, n, step):
            m = min(step, n - i0)
            x = rng.standard_normal((n_points * 3, m))
            y, zi = sosfilt(shape_sos, x, zi=zi)
            ds[:, :, i0:i0 + m] = (0.5 * y + 0.02 * x).reshape(n_points, 3, m)


def run_pipeline(path):
    import resource

    import h5py  # noqa: F401  (imports are not part of the timed work, as for the baseline)
    import numpy as np
    import scipy.optimize  # noqa: F401
    import scipy.signal  # noqa: F401

    from ridequal.comfort import evaluate_run_file
    from ridequal.comfort._kernel import sos_square_bins

    # one-time start-up, not part of the throughput (printed): numba loads the cached machine code and
    # initialises its target on the first call, like an import
    w0 = time.perf_counter()
    x = np.zeros((15, 3, 8))
    sos_square_bins(np.array([[1.0, 0, 0, 1.0, 0, 0]]), x[:, 0, :], np.zeros((1, 2, 15)),
                    np.zeros(1, dtype=np.int64), np.zeros((15, 1)))
    warm = time.perf_counter() - w0

    t0, c0 = time.perf_counter(), time.process_time()  # timed: open, validate, design, read, evaluate, summarise
    res = evaluate_run_file(path, chunk_seconds=60.0)
    dt, cpu = time.perf_counter() - t0, time.process_time() - c0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux: kB
    d = res.to_dict()
    print(json.dumps({"seconds": dt, "cpu": cpu, "warmup": warm, "peak_rss": peak, "n_blocks": d["evaluated"]["n_blocks"],
                      "N_MV_P1": d["points"]["P1"]["N_MV"]}))


def run_baseline(path):
    import resource

    import numpy as np
    from scipy.signal import sosfilt

    from ridequal.comfort.record import RunFileSource
    from ridequal.filters import design
    from ridequal.standards.en_12299_2009 import axis_weightings

    with RunFileSource(path, chunk_seconds=60.0) as src:
        wmap = axis_weightings("P")
        sos = {a: np.array(design(w, "en12299", src.fs).sos) for a, w in wmap.items()}
        total = 0.0
        cpu = 0.0
        for _i0, block in src.chunks():
            for j, a in enumerate("xyz"):
                data = np.ascontiguousarray(block[:, j, :])
                t0, c0 = time.perf_counter(), time.process_time()
                sosfilt(sos[a], data, axis=-1)
                total += time.perf_counter() - t0
                cpu += time.process_time() - c0
        sections = {a: int(s.shape[0]) for a, s in sos.items()}
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    print(json.dumps({"seconds": total, "cpu": cpu, "peak_rss": peak, "sections": sections}))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="45 channels x 120 s instead of 1 hour")
    ap.add_argument("--points", type=int, default=15, help="measuring points (3 channels each)")
    ap.add_argument("--fs", type=float, default=1000.0)
    ap.add_argument("--duration", type=float, default=None, help="[s] (default 3600, --quick 120)")
    ap.add_argument("--repeat", type=int, default=2, help="alternating repetitions; the best of each is kept")
    ap.add_argument("--_pipeline", help=argparse.SUPPRESS)
    ap.add_argument("--_baseline", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args._pipeline:
        return run_pipeline(args._pipeline)
    if args._baseline:
        return run_baseline(args._baseline)
    duration = args.duration or (120.0 if args.quick else 3600.0)
    tmp = tempfile.mkdtemp(prefix="ridequal_bench_", dir="/tmp")
    try:
        path = os.path.join(tmp, "run.h5")
        n_samples = int(duration * args.fs) * args.points * 3
        print(f"writing {args.points * 3} channels x {duration:g} s at {args.fs:g} Hz "
              f"({n_samples / 1e6:.0f} M samples) to {path} ...", file=sys.stderr)
        t0 = time.perf_counter()
        write_file(path, args.points, duration, args.fs)
        print(f"  written in {time.perf_counter() - t0:.1f} s ({os.path.getsize(path) / 1e9:.2f} GB)", file=sys.stderr)
        me = os.path.abspath(__file__)

        def sub(flag):
            out = subprocess.run([sys.executable, me, flag, path], check=True, capture_output=True, text=True)
            return json.loads(out.stdout.strip().splitlines()[-1])

        # the machine is shared: alternate the two measurements and keep the best of each
        bases, pipes = [], []
        for _ in range(args.repeat):
            bases.append(sub("--_baseline"))
            pipes.append(sub("--_pipeline"))
        base = min(bases, key=lambda r: r["seconds"])
        pipe = min(pipes, key=lambda r: r["seconds"])
        pipe["peak_rss"] = max(r["peak_rss"] for r in pipes)
        pair = [b["seconds"] / p["seconds"] for b, p in zip(bases, pipes, strict=True)]
        pair_cpu = [b["cpu"] / p["cpu"] for b, p in zip(bases, pipes, strict=True)]
        print("runs (bare, pipeline) wall [s]: " + ", ".join(f"({b['seconds']:.2f}, {p['seconds']:.2f})"
                                                           for b, p in zip(bases, pipes, strict=True))
              + "; ratio of each pair: " + ", ".join(f"{r:.2f}" for r in pair))
        print("runs (bare, pipeline) CPU  [s]: " + ", ".join(f"({b['cpu']:.2f}, {p['cpu']:.2f})"
                                                           for b, p in zip(bases, pipes, strict=True))
              + "; ratio of each pair: " + ", ".join(f"{r:.2f}" for r in pair_cpu))
        ratio = base["seconds"] / pipe["seconds"]
        cbase = min(r["cpu"] for r in bases)
        cpipe = min(r["cpu"] for r in pipes)
        print(f"samples: {n_samples / 1e6:.1f} M ({args.points * 3} channels x {duration:g} s x {args.fs:g} Hz)")
        print(f"bare sosfilt (sections {base['sections']}): {base['seconds']:.2f} s wall, {cbase:.2f} s CPU "
              f"= {n_samples / base['seconds'] / 1e6:.1f} M samples/s")
        print(f"ridequal evaluate_run_file from HDF5:  {pipe['seconds']:.2f} s wall, {cpipe:.2f} s CPU "
              f"= {n_samples / pipe['seconds'] / 1e6:.1f} M samples/s")
        print(f"throughput ratio (pipeline / bare sosfilt): {ratio:.2f} wall (best/best), {cbase / cpipe:.2f} CPU "
              "(best/best)   (target >= 0.50)")
        print(f"numba start-up before the timed pipeline (not in the ratio): {pipe['warmup']:.2f} s")
        print(f"peak RSS of the evaluating process: {pipe['peak_rss'] / 2**20:.0f} MiB   (target < 1 GB)")
        print(f"(check: {pipe['n_blocks']} blocks, N_MV of P1 = {pipe['N_MV_P1']:.3f})")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
