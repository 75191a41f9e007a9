"""Benchmark: a 16-run campaign serially and on 2 local worker processes, in the same session.

Prints the wall times and the speed-up (serial / parallel). Each run is the full ``ridequal run`` job
(simulation, comfort, safety, tables, figures, report) of the bundled coach over a section of the
bundled sample line: 20-(20 + L) m (the 1000 m curve) and 2000-(2000 + L) m (the 600 m curve), L = ``--length``
(default 1400 m), at 70-100 km/h and friction 0.3 and 0.4. The length sets how long a run takes, so
that process start-up and numba warm-up (compiled code cached on disk) do not dominate. A warm-up run
first fills numba's cache and is not timed. Serial and parallel are measured alternately ``--repeat``
times and the best of each counts; the load average and the machine's momentary parallel capacity (two
pure-Python CPU tasks on 2 processes vs one after the other) are printed beside each pair: the figure
means something only when the machine is otherwise quiet (capacity near 2).

Usage::

    .venv/bin/python benchmarks/bench_batch.py [--length 1400] [--workers 2] [--dask]

Target (issue 8): speed-up >= 1.7 on a 2-core machine.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

CAMPAIGN = """\
name = "bench"
standard = "en14363-2016"
category = "coach"
speeds = [70.0, 80.0, 90.0, 100.0]
friction = [0.3, 0.4]

[[vehicles]]
path = "{vehicle}"

[[tracks]]
name = "R1000"
path = "{track}"
s_from = 20.0
s_to = {end1}

[[tracks]]
name = "R600"
path = "{track}"
s_from = 2000.0
s_to = {end2}
"""


def _burn(n: int) -> float:
    t = time.perf_counter()
    x = 0
    for i in range(n):
        x += i * i
    return time.perf_counter() - t


def machine_capacity(n: int = 3_000_000) -> float:
    """How many times faster two equal pure-Python CPU tasks finish on 2 processes than one after the
    other, now: about 2 on a quiet 2-core machine, about 1 when another job holds a core."""
    from ridequal.batch.executors import mp_context

    t = time.perf_counter()
    _burn(n)
    _burn(n)
    t1 = time.perf_counter() - t
    with mp_context().Pool(2) as pool:
        pool.map(_burn, [10, 10])
        t = time.perf_counter()
        pool.map(_burn, [n, n])
        t2 = time.perf_counter() - t
    return t1 / t2


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--length", type=float, default=1400.0,
                    help="section length [m] (>= 300: comfort needs 8 s; <= 1400: the 300 m curve is avoided)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--dask", action="store_true", help="also time a Dask LocalCluster of --workers workers")
    ap.add_argument("--keep", action="store_true", help="keep the output folders")
    ap.add_argument("--repeat", type=int, default=2,
                    help="measure serial and parallel this many times, alternately; the best of each counts "
                         "(other load only ever adds time)")
    args = ap.parse_args()

    from ridequal.batch.campaign import load_campaign
    from ridequal.batch.case import execute_case
    from ridequal.batch.engine import run_campaign
    from ridequal.batch.executors import DaskExecutor, ProcessExecutor, SerialExecutor
    from ridequal.batch.summary import comparable
    from ridequal.track import sample_line_path
    from ridequal.vehicle import default_vehicle_path

    tmp = Path(tempfile.mkdtemp(prefix="ridequal-bench-batch-"))
    try:
        text = CAMPAIGN.format(vehicle=default_vehicle_path(), track=sample_line_path(),
                               end1=20.0 + args.length, end2=2000.0 + args.length)
        (tmp / "bench.toml").write_text(text)
        campaign = load_campaign(tmp / "bench.toml")
        cases = campaign.cases()
        assert len(cases) == 16, len(cases)
        print(f"campaign: {len(cases)} runs, sections of {args.length:g} m; {os.cpu_count()} CPUs; "
              f"load average before: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
        t = time.perf_counter()
        execute_case(dict(cases[0], id="warmup"), str(tmp / "warmup"))
        print(f"warm-up run (fills the numba cache, not timed): {time.perf_counter() - t:.1f} s")

        t_serials, t_pars = [], []
        for rep in range(args.repeat):
            cap0 = machine_capacity()
            t = time.perf_counter()
            s_serial = run_campaign(campaign, tmp / f"serial{rep}", executor=SerialExecutor(), case_fn=execute_case)
            t_serial = time.perf_counter() - t
            per_run = [r["elapsed"] for r in s_serial["execution"]["runs"].values()]
            t = time.perf_counter()
            s_par = run_campaign(campaign, tmp / f"processes{rep}", executor=ProcessExecutor(args.workers),
                                 case_fn=execute_case)
            t_par = time.perf_counter() - t
            cap1 = machine_capacity()
            par_runs = [r["elapsed"] for r in s_par["execution"]["runs"].values()]
            t_serials.append(t_serial)
            t_pars.append(t_par)
            print(f"[{rep + 1}] serial {t_serial:6.1f} s ({t_serial / len(cases):.2f} s per run, "
                  f"{min(per_run):.2f}-{max(per_run):.2f}); {args.workers} processes {t_par:6.1f} s; "
                  f"speed-up {t_serial / t_par:.2f}x")
            # the sum of the run times shows whether the runs themselves got slower (other load, CPU
            # contention) or the time went into process start-up and idle workers
            print(f"    sum of run times: serial {sum(per_run):.1f} s, parallel {sum(par_runs):.1f} s "
                  f"(x{sum(par_runs) / sum(per_run):.2f}); machine capacity before/after {cap0:.2f}x/{cap1:.2f}x; "
                  f"load {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
            same = comparable(s_serial) == comparable(s_par)
            print(f"    identical summaries: {same}; runs ok: serial {s_serial['n_ok']}, parallel {s_par['n_ok']}")
            if not same:
                for a, b in zip(s_serial["runs"], s_par["runs"], strict=True):
                    if a != b:
                        keys = [k for k in a if a[k] != b.get(k)]
                        print(f"    first difference: run {a['id']}: {keys}")
                        break
        t_serial, t_par = min(t_serials), min(t_pars)
        print(f"best of {args.repeat}: serial {t_serial:.1f} s, {args.workers} processes {t_par:.1f} s")
        if args.dask:
            t = time.perf_counter()
            s_dask = run_campaign(campaign, tmp / "dask", executor=DaskExecutor(workers=args.workers),
                                  case_fn=execute_case)
            t_dask = time.perf_counter() - t
            print(f"dask {args.workers} workers: {t_dask:7.1f} s  speed-up {t_serial / t_dask:.2f}x; "
                  f"identical summaries: {comparable(s_serial) == comparable(s_dask)}")
        print(f"load average after: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
        print(f"SPEED-UP {t_serial / t_par:.2f} (best serial / best parallel; target >= 1.7 on 2 cores)")
    finally:
        if args.keep:
            print(f"outputs kept in {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
