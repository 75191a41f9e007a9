"""Benchmark of the vehicle model: load + assemble the bundled coach, its modes, and the CLI.

Baselines measured in the same run: ``numpy.linalg.eig`` of a random matrix of the coach's state size,
and a bare ``python -c "import numpy"`` start-up (the floor under any CLI call).
Targets (issue 4): assembling well under 1 s; ``ridequal vehicle modes`` under 2 s.

Run: .venv/bin/python benchmarks/bench_vehicle.py
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np


def best_of(fn, n=5):
    best = float("inf")
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def wall(cmd, n=3):
    best = float("inf")
    for _ in range(n):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> int:
    from ridequal.vehicle import default_vehicle_path, load_vehicle
    from ridequal.vehicle.analysis import frequency_response, modes, state_matrix

    path = default_vehicle_path()
    t_load_asm = best_of(lambda: load_vehicle(path).assemble())
    veh = load_vehicle(path)
    asm = veh.assemble()
    t_modes = best_of(lambda: modes(asm))
    t_modes_v = best_of(lambda: modes(asm, speed=100 / 3.6, conicity=0.2))
    A, _names, _lm = state_matrix(asm)
    rng = np.random.default_rng(0)
    R = rng.normal(size=A.shape)
    t_eig = best_of(lambda: np.linalg.eig(R))
    freqs = np.geomspace(0.1, 30, 600)
    t_fr = best_of(lambda: frequency_response(asm, "P1", freqs, speed=100 / 3.6), n=3)
    exe = Path(sys.executable).with_name("ridequal")
    cli = [str(exe)] if exe.exists() else [sys.executable, "-m", "ridequal"]
    t_cli = wall(cli + ["vehicle", "modes", "--json"])
    t_cli_v = wall(cli + ["vehicle", "modes", "--speed", "100", "--json"])
    t_py = wall([sys.executable, "-c", "import numpy"])
    print(f"machine: {os.cpu_count()} CPU cores; python {sys.version.split()[0]}; numpy {np.__version__}")
    print(f"coach: {asm.ndof} DOF, state matrix {A.shape[0]}x{A.shape[1]}")
    print(f"load + assemble coach          {t_load_asm * 1e3:8.2f} ms   (target << 1000 ms)")
    print(f"modes (no creep)               {t_modes * 1e3:8.2f} ms   = {t_modes / t_eig:5.2f} x numpy eig "
          f"of a random {A.shape[0]}x{A.shape[0]} ({t_eig * 1e3:.2f} ms)")
    print(f"modes (100 km/h, creep)        {t_modes_v * 1e3:8.2f} ms   = {t_modes_v / t_eig:5.2f} x numpy eig")
    print(f"frequency response, 600 freqs  {t_fr * 1e3:8.2f} ms")
    print(f"CLI 'ridequal vehicle modes'   {t_cli * 1e3:8.1f} ms   (target < 2000 ms; bare 'python -c import "
          f"numpy' {t_py * 1e3:.1f} ms, ratio {t_cli / t_py:.2f})")
    print(f"CLI ... modes --speed 100      {t_cli_v * 1e3:8.1f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
