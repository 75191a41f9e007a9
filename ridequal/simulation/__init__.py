"""Time-domain simulation of a vehicle over a track (docs/simulation.md).

Public API: :func:`simulate`, :func:`run_to_file`, :func:`linear_critical_speed`,
:func:`nonlinear_critical_speed`. Importing this package is light; numba compiles the kernel on
first use (cached on disk).
"""

from __future__ import annotations

__all__ = ["simulate", "run_to_file", "linear_critical_speed", "nonlinear_critical_speed"]


def simulate(*args, **kwargs):
    from ridequal.simulation.run import simulate as _f

    return _f(*args, **kwargs)


def run_to_file(*args, **kwargs):
    from ridequal.simulation.run import run_to_file as _f

    return _f(*args, **kwargs)


def linear_critical_speed(*args, **kwargs):
    from ridequal.simulation.stability import linear_critical_speed as _f

    return _f(*args, **kwargs)


def nonlinear_critical_speed(*args, **kwargs):
    from ridequal.simulation.stability import nonlinear_critical_speed as _f

    return _f(*args, **kwargs)


simulate.__doc__ = "Simulate a vehicle over a track; see :func:`ridequal.simulation.run.simulate`."
run_to_file.__doc__ = "Simulate and write the run file atomically; see :func:`ridequal.simulation.run.run_to_file`."
