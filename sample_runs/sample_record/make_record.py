"""Make the bundled sample record ``record.csv``: car-body floor accelerations of a passenger coach.

Not white noise: a synthetic signal with the spectral content of a car-body floor at about 160 km/h, built
from independent random excitations (seeded, so the file is reproducible) passed through the resonances a
floor-mounted accelerometer sees:

- vertical (z): car-body bounce 1.1 Hz and pitch 1.4 Hz (the pitch adds with the sign of the point's x
  position), first vertical bending 9 Hz (largest at mid-car), bogie bounce/pitch content 6-8 Hz (largest
  above the bogie), and a small broadband floor;
- lateral (y): sway 0.8 Hz, upper-sway-roll 1.3 Hz and yaw 1.6 Hz (the yaw adds with x), hunting-like
  bogie content near 4 Hz, a quasi-static curve (0.45 m/s^2 uncompensated acceleration over 80 s with
  20 s transitions; mostly removed by the 0.4 Hz band-limiting high-pass), broadband floor;
- longitudinal (x): coupler/traction surge 0.6-3 Hz, small.

Two points: ``P1`` above the front bogie (x = +9.5 m) and ``P2`` at the car-body centre. fs = 100 Hz,
320 s, accelerations in m/s^2 with 3 decimals (< 2 MB).

Run: ``python make_record.py`` (writes ``record.csv`` beside this script).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.signal import butter, lfilter, sosfilt

FS = 100.0  # [Hz]
DURATION = 320.0  # [s]
SEED = 12299
POINTS = {"P1": 9.5, "P2": 0.0}  # label -> x position [m]
HALF_LENGTH = 12.0  # [m] car-body half length, for mode shapes


def resonance(rng, n, f0, zeta, rms):
    """Random response of a second-order resonance (f0 [Hz], damping ratio zeta) scaled to ``rms``."""
    w0 = 2 * np.pi * f0
    # digital resonator from the analog 1/(s^2 + 2 zeta w0 s + w0^2) by the matched-z pole mapping
    p = np.exp((-zeta * w0 + 1j * w0 * np.sqrt(1 - zeta ** 2)) / FS)
    a = [1.0, -2 * p.real, abs(p) ** 2]
    y = lfilter([1.0], a, rng.standard_normal(n + 2000))[2000:]
    return y * rms / np.std(y)


def band(rng, n, f_lo, f_hi, rms):
    sos = butter(4, [f_lo, f_hi], btype="band", fs=FS, output="sos")
    y = sosfilt(sos, rng.standard_normal(n + 2000))[2000:]
    return y * rms / np.std(y)


def curve(t, t0=120.0, trans=20.0, body=80.0, a_nc=0.45):
    """Trapezoidal quasi-static lateral acceleration of a curve [m/s^2]."""
    up = np.clip((t - t0) / trans, 0, 1)
    down = np.clip((t - (t0 + trans + body)) / trans, 0, 1)
    return a_nc * (up - down)


def make(path: Path) -> Path:
    rng = np.random.default_rng(SEED)
    n = int(DURATION * FS)
    t = np.arange(n) / FS
    bounce = resonance(rng, n, 1.1, 0.15, 0.16)
    pitch = resonance(rng, n, 1.4, 0.15, 0.10)  # at x = HALF_LENGTH
    bending = resonance(rng, n, 9.0, 0.04, 0.12)  # at mid-car
    bogie_z = band(rng, n, 6.0, 8.0, 0.10)
    sway = resonance(rng, n, 0.8, 0.20, 0.12)
    roll = resonance(rng, n, 1.3, 0.15, 0.09)
    yaw = resonance(rng, n, 1.6, 0.15, 0.08)
    hunt = band(rng, n, 3.5, 4.5, 0.05)
    surge = band(rng, n, 0.6, 3.0, 0.07)
    qs = curve(t)
    cols = {"time": t}
    for label, x in POINTS.items():
        xi = x / HALF_LENGTH
        bend_shape = np.cos(0.5 * np.pi * xi)  # 1 at the centre, 0 at the ends
        bogie_share = max(0.0, 1 - abs(x - 9.5) / 9.5)  # 1 above the bogie
        cols[f"{label}.x"] = surge + 0.02 * rng.standard_normal(n)
        cols[f"{label}.y"] = (sway + roll + xi * yaw + bogie_share * hunt + qs
                              + 0.03 * rng.standard_normal(n))
        cols[f"{label}.z"] = (bounce + xi * pitch + bend_shape * bending + (0.4 + 0.6 * bogie_share) * bogie_z
                              + 0.04 * rng.standard_normal(n))
    names = list(cols)
    with open(path, "w", newline="") as fh:
        fh.write(",".join(names) + "\n")
        data = np.column_stack([cols[k] for k in names])
        np.savetxt(fh, data, delimiter=",", fmt=["%.2f"] + ["%.3f"] * (len(names) - 1))
    return path


if __name__ == "__main__":
    out = make(Path(__file__).with_name("record.csv"))
    print(f"wrote {out} ({out.stat().st_size / 1e6:.2f} MB)")
