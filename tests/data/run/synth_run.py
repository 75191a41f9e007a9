"""Synthetic run data for the run/report tests (tests/test_run_process.py; no simulator needed): built in
memory, deterministic.

The car body carries 15 floor points (5 stations × 3 across); floor accelerations are white-noise
"bounce/roll" plus a pitch/yaw-like part proportional to the point's x, so the ends of the car are
less comfortable than its centre by construction. Wheel forces: static load Q0 = 54.55 kN (the
reference coach, docs/vehicle.md) with noise; an optional lateral pulse on wheel 1R makes (Y/Q)2m
exceed 0.8 over several metres.
"""

from __future__ import annotations

import numpy as np

from ridequal.runfile import RunData

Q0 = 54.55e3  # [N]
WHEEL_X = [10.78, 10.78, 8.22, 8.22, -8.22, -8.22, -10.78, -10.78]


def synthetic_run(duration: float = 40.0, fs: float = 200.0, speed: float = 20.0, s0: float = 100.0,
                  pulse: bool = False, seed: int = 7) -> RunData:
    rng = np.random.default_rng(seed)
    n = int(duration * fs) + 1
    t = np.arange(n) / fs
    s = s0 + speed * t
    labels = [f"{k}{side}" for k in range(1, 5) for side in "LR"]
    Q = Q0 + 3e3 * rng.standard_normal((8, n))
    Y = 2e3 * rng.standard_normal((8, n))
    if pulse:
        # wheel 1R pressed to the right (its rail outward): Y = -0.9·Q over 0.5 s (10 m)
        m = (t > 20.0) & (t < 20.5)
        Y[1, m] = -0.9 * Q[1, m]
    xs = [-11.0, -8.0, 0.0, 8.0, 11.0]
    pos = np.array([[x, y, 1.2] for x in xs for y in (1.0, 0.0, -1.0)])
    base = rng.standard_normal((3, n)) * np.array([[0.05], [0.12], [0.15]])
    rot = rng.standard_normal((3, n)) * np.array([[0.0], [0.012], [0.015]])
    acc = base[None, :, :] + pos[:, 0][:, None, None] * rot[None, :, :]
    run = RunData(time=t, fs=fs, s=s, speed=speed, wheel_labels=labels, wheel_x_offset=np.array(WHEEL_X),
                  Q=Q, Y=Y, wheelset_y=1e-3 * rng.standard_normal((4, n)),
                  floor_labels=[f"P{i + 1}" for i in range(15)], floor_positions=pos, floor_acc=acc,
                  vehicle_toml='[vehicle]\nname = "synthetic"\n',
                  attrs={"track_file": "synthetic.csv", "track_sha256": "0" * 64, "vehicle_name": "synthetic",
                         "vehicle_sha256": "1" * 64, "settings": {"speed": speed, "source": "tests/data/run/synth_run.py"}},
                  extra={"/wheels/Q0": np.full(8, Q0)})
    return run
