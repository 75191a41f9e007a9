"""The lead-in: a range that starts inside a curve is entered in the state the track before it gives.

Physical basis: the vehicle's response at s depends on the track before s only through its state;
starting the integration earlier, on straight level track where the static equilibrium q = 0 is
exact (docs/vehicle.md), the state at s_from is the one a run over the whole line has there. So a run
``--from`` inside the curve must reproduce the whole-line run over the common range.
"""

import numpy as np

from ridequal.errors import SimulationError
from ridequal.simulation import simulate
from ridequal.simulation.run import lead_in_start
from ridequal.track import ideal_track


def _curve():
    # 60 m straight, 60 m clothoid to R = 450 m with 130 mm cant, then the steady curve
    return ideal_track(400.0, radius=-450.0, cant=-0.130, transition=60.0, lead_in=60.0)


def test_range_inside_a_curve_matches_the_whole_run():
    tr = _curve()
    v = 93.5 / 3.6
    whole = simulate(tr, None, v)
    i0 = int(np.argmin(np.abs(whole.s - 250.0)))  # s_from on the whole run's output grid
    s_from = float(whole.s[i0])
    part = simulate(tr, None, v, s_from=s_from)
    assert part.attrs["settings"]["lead_in_from"] < s_from - 100.0 + 1e-6
    assert abs(part.s[0] - s_from) < 1e-9 and part.time[0] == 0.0
    n = part.n
    assert abs(whole.s[i0] - part.s[0]) < 1e-6
    # same state at s_from: forces agree over the common range to well under 1 % of Q0 (54.5 kN)
    assert np.max(np.abs(whole.Q[:, i0:i0 + n] - part.Q)) < 200.0
    assert np.max(np.abs(whole.Y[:, i0:i0 + n] - part.Y)) < 200.0
    assert part.attrs["lift_samples"] == 0 and np.min(part.Q) > 0.5 * 54.5e3


def test_without_lead_in_the_start_is_a_transient():
    # the straight-track equilibrium is not the curving one: started at s_from itself, the first
    # seconds differ from the whole-line run (this is what the lead-in removes)
    tr = _curve()
    v = 93.5 / 3.6
    whole = simulate(tr, None, v)
    i0 = int(np.argmin(np.abs(whole.s - 250.0)))
    try:
        cold = simulate(tr, None, v, s_from=float(whole.s[i0]), settings={"lead_in": 0})
    except SimulationError:
        return  # the transient climbed a flange (it does at 93.5 km/h here)
    assert np.max(np.abs(whole.Q[:, i0:i0 + 500] - cold.Q[:, :500])) > 2000.0


def test_lead_in_start_rules():
    tr = _curve()
    # auto: back to where the whole vehicle (x from -10.78 to +10.78 m) stands on straight track
    s0, k = lead_in_start(tr, 300.0, 11.0, -10.78, 10.78, 25.0, 500.0, "auto")
    assert s0 <= 60.0 - 10.78 + 0.5 and k == round((300.0 - s0) * 500.0 / 25.0)
    # a number of metres, put on the output grid (a whole number of samples before s_from)
    s0, k = lead_in_start(tr, 300.0, 11.0, -10.78, 10.78, 25.0, 500.0, 150.0)
    assert k == 3000 and abs(s0 - 150.0) < 1e-9
    # never before the first admissible position, and none when s_from is that position
    s0, k = lead_in_start(tr, 50.0, 11.0, -10.78, 10.78, 25.0, 500.0, 500.0)
    assert s0 >= 11.0 - 1e-9
    assert lead_in_start(tr, 11.0, 11.0, -10.78, 10.78, 25.0, 500.0, "auto") == (11.0, 0)


def test_a_wheelset_following_a_large_alignment_is_not_derailing():
    # found with a synthetic FRA class 4 line: the derailment check compared the wheelset's position
    # with the centreline instead of with its rails. Here both rails swing ±30 mm over 400 m (gauge
    # unchanged): the wheelset follows them, far beyond the ±20 mm contact table from the centreline,
    # and stays within a few mm of its rails (quasi-static following of a 400 m wavelength)
    from ridequal.track import Track

    s = np.arange(0.0, 600.0 + 0.25, 0.5)
    lat = 0.030 * np.sin(2 * np.pi * s / 400.0)
    tr = Track.from_arrays(s, lat_left=lat, lat_right=lat)
    run = simulate(tr, None, 85 / 3.6)
    x_ws = run.wheel_x_offset[::2]
    rail = np.array([np.interp(run.s + x, s, lat) for x in x_ws])
    assert np.max(np.abs(run.wheelset_y)) > 0.025
    settled = run.s > run.s[0] + 60.0  # after the 10 m irregularity fade-in and its transient
    assert np.max(np.abs(run.wheelset_y - rail)[:, settled]) < 0.005
    assert run.attrs["lift_samples"] == 0
