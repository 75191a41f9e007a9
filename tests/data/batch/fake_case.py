"""A cheap, deterministic stand-in for the per-run pipeline, to test the batch engine on its own.

Importable by worker processes (the tests put this folder on ``sys.path`` and ``PYTHONPATH``).
Results are simple analytic functions of the case, so every executor must give the same numbers:
max Y/Q = 0.2 + 0.004·V·μ (V in km/h), N_MV = 1 + V/200, both against invented limits 0.8 and 4.0,
and an informative criterion (no pass/fail) that exceeds its limit but must never fail a run.
Options read from the campaign's ``[simulation]`` table: ``fake_sleep`` [s] per run; a run whose
friction is ``fake_fail_friction`` raises.
"""

import hashlib
import json
import os
import time


def fake_case(case: dict, out_dir: str) -> dict:
    opts = case["simulation"]
    time.sleep(float(opts.get("fake_sleep", 0.0)))
    if case["friction"] == opts.get("fake_fail_friction"):
        raise RuntimeError("fake failure for this friction\n(second line of the message)")
    v = case["speed_kmh"]
    mu = case["friction"]
    mass = 1.0
    if case.get("load"):
        mass = case["load"]["scale"].get("bodies.carbody.mass", 1.0)
    max_yq = round(0.2 + 0.004 * v * mu * mass, 9)
    n_mv = round(1.0 + v / 200.0, 9)
    with open(case["track_path"], "rb") as fh:  # the track file as this worker sees it
        track_sha = hashlib.sha256(fh.read()).hexdigest()
    with open(os.path.join(out_dir, "run.json"), "w") as fh:
        json.dump({"id": case["id"], "max_yq": max_yq, "n_mv": n_mv, "track_path": case["track_path"],
                   "track_sha256": track_sha}, fh)
    crit = [
        {"name": "(Y/Q)2m", "value": max_yq, "limit": 0.8, "pass": max_yq <= 0.8, "where": f"v={v:g}"},
        {"name": "N_MV", "value": n_mv, "limit": 4.0, "pass": n_mv <= 4.0, "where": "P1"},
        {"name": "dQ/Q0", "value": 0.9, "limit": 0.6, "pass": None, "where": "1L"},  # informative
    ]
    return {"passed": all(c["pass"] is not False for c in crit), "criteria": crit,
            "figures": {"max_yq": max_yq, "n_mv": n_mv}}
