"""Track object: interpolation, cant angle, cant deficiency, uncompensated acceleration, slices.

Hand-computed reference (vehicle.md §4, quasi-static curving), R = 300 m left-hand curve, cant h = 160 mm,
2·b0 = 1.500 m, V = 85 km/h = 23.6111 m/s, g = 9.80665 m/s²:
  V² = 557.4846 m²/s²;  2·b0·V²/(g·R) = 1.5 × 557.4846 / (9.80665 × 300) = 836.2269 / 2941.995 = 0.284238 m
  h_d = 0.284238 − 0.160 = 0.124238 m (124 mm)
  φ = asin(0.160 / 1.5) = asin(0.106667) = 0.106870 rad; cos φ = 0.994295, sin φ = 0.106667
  a_nc = (V²/R)·cos φ − g·sin φ = 1.858282 × 0.994295 − 9.80665 × 0.106667 = 1.847681 − 1.046043
       = 0.801638 m/s²
"""

import math

import numpy as np
import pytest

from ridequal.errors import InputError
from ridequal.track import Track, ideal_track
from ridequal.track import zones as zones_mod

V85 = 85 / 3.6


def steady_curve(radius, cant, length=200.0):
    return ideal_track(length, step=0.5, radius=radius, cant=cant)


def test_hand_computed_cant_deficiency_and_anc():
    t = steady_curve(300.0, 0.160)
    assert t.cant_deficiency(V85, 100.0) == pytest.approx(0.124238, abs=2e-6)
    assert t.uncompensated_acceleration(V85, 100.0) == pytest.approx(0.801638, abs=2e-6)
    assert t.cant_angle(100.0) == pytest.approx(0.106870, abs=2e-6)
    # small-angle textbook approximation a_nc ≈ g·h_d/(2·b0) = 0.8122 m/s², within cos φ effects (2 %)
    assert t.uncompensated_acceleration(V85, 100.0) == pytest.approx(9.80665 * 0.124238 / 1.5, rel=0.02)


def test_right_hand_curve_mirrors_left():
    left = steady_curve(300.0, 0.160)
    right = steady_curve(-300.0, -0.160)
    assert right.cant_deficiency(V85, 50.0) == pytest.approx(0.124238, abs=2e-6)  # + = deficiency
    assert right.uncompensated_acceleration(V85, 50.0) == pytest.approx(-0.801638, abs=2e-6)  # toward -y
    assert right.uncompensated_acceleration(V85, 50.0, signed=False) == pytest.approx(0.801638, abs=2e-6)
    assert left.cant_angle(10.0) == pytest.approx(-right.cant_angle(10.0))


def test_balance_speed_gives_zero_anc_and_excess_below_it():
    # a_nc = 0 where V²/R = g·tan φ (exact balance of the formula); below it, cant excess (h_d < 0)
    R, h = 600.0, 0.110
    t = steady_curve(R, h)
    phi = math.asin(h / 1.5)
    v_bal = math.sqrt(9.80665 * R * math.tan(phi))
    assert t.uncompensated_acceleration(v_bal, 20.0) == pytest.approx(0.0, abs=1e-12)
    # equilibrium cant speed of h_d = 0: V² = g·R·h/(2·b0)
    v_eq = math.sqrt(9.80665 * R * h / 1.5)
    assert t.cant_deficiency(v_eq, 20.0) == pytest.approx(0.0, abs=1e-12)
    assert t.cant_deficiency(0.5 * v_eq, 20.0) == pytest.approx(-0.75 * h, rel=1e-12)


def test_straight_with_cant_is_excess():
    t = Track.from_arrays(np.arange(11) * 0.5, curvature=0.0, cant=0.05)
    assert t.cant_deficiency(30.0, 2.0) == pytest.approx(-0.05)


def test_geometry_interp_is_piecewise_linear():
    s = np.arange(5) * 0.5
    t = Track.from_arrays(s, curvature=[0, 1e-3, 2e-3, 2e-3, 0], cant=[0, 0.01, 0.02, 0.02, 0.0])
    assert t.interp("curvature", 0.25) == pytest.approx(0.5e-3)
    assert t.interp("cant", [0.75, 1.9]).tolist() == pytest.approx([0.015, 0.02 * 0.2])  # 1.9 m: 80 % from 0.02 at 1.5 m to 0 at 2 m
    assert t.interp("curvature", 0.3, deriv=1) == pytest.approx(1e-3 / 0.5)
    assert t.interp("curvature", 2.0) == 0.0  # the last node itself


def test_irregularity_spline_nodes_and_derivatives():
    s = np.arange(0, 400.5, 0.5)
    lam = 20.0
    w = 2 * np.pi / lam
    z = 1e-3 * np.sin(w * s)
    t = Track.from_arrays(s, vert_left=z, vert_right=-z)
    assert np.array_equal(t.interp("vert_left", s), z) or np.allclose(t.interp("vert_left", s), z, atol=1e-15)
    x = np.linspace(100, 300, 777)
    assert np.allclose(t.interp("vert_left", x), 1e-3 * np.sin(w * x), atol=2e-8)
    assert np.allclose(t.interp("vert_left", x, deriv=1), 1e-3 * w * np.cos(w * x), atol=1e-3 * w * 1e-3)
    assert np.allclose(t.interp("vert_left", x, deriv=2), -1e-3 * w ** 2 * np.sin(w * x),
                       atol=1e-3 * w ** 2 * 1e-2)
    assert np.allclose(t.interp("vert_right", x), -t.interp("vert_left", x))


def test_interp_outside_range_raises_or_clamps():
    t = ideal_track(100.0)
    with pytest.raises(InputError, match="outside the track"):
        t.interp("curvature", 100.6)
    with pytest.raises(InputError, match="outside the track"):
        t.interp("vert_left", [-1.0, 3.0])
    assert t.interp("cant", [-5.0, 200.0], outside="clamp").tolist() == [0.0, 0.0]
    with pytest.raises(InputError, match="unknown track channel"):
        t.interp("level", 1.0)


def test_slice_keeps_grid_and_values():
    t = steady_curve(500.0, 0.1, length=300.0)
    sl = t.slice(100.0, 150.0)
    assert sl.s[0] == 100.0 and sl.s[-1] == 150.0 and sl.step == 0.5
    assert sl.n == 101
    assert np.all(sl.curvature == pytest.approx(1 / 500.0))
    with pytest.raises(InputError):
        t.slice(400.0, 500.0)


def test_from_arrays_rejects_non_uniform_grid():
    with pytest.raises(InputError, match="uniform"):
        Track.from_arrays([0.0, 0.5, 1.2])


def test_ideal_track_with_transition_and_zones():
    t = ideal_track(500.0, radius=-350.0, cant=-0.12, transition=60.0, lead_in=100.0)
    (c,) = t.curves()
    assert c.s_start == 100.0 and c.s_circ_start == 160.0 and c.s_circ_end == 500.0
    assert c.radius == pytest.approx(-350.0) and c.cant == pytest.approx(-0.12)
    zs = t.test_zones()
    assert [(z.zone, z.transition) for z in zs] == [("1", False), ("4", True), ("4", False)]
    assert zs[1].s_start == 100.0 and zs[1].s_end == 160.0


@pytest.mark.parametrize("radius, zone", [(float("inf"), "1"), (20000.0, "1"), (9999.0, "2"), (600.0, "2"),
                                          (599.9, "3"), (400.0, "3"), (399.0, "4"), (250.0, "4"),
                                          (249.0, "5"), (-300.0, "4")])
def test_zone_of_radius_bands(radius, zone):
    # EN 14363:2016 zones: 2 R ≥ 600, 3 400–600, 4 250–400; CEN/TS 17843:2022 zone 5 R < 250 m
    assert zones_mod.zone_of_radius(radius) == zone


def test_zones_cover_track_without_gaps():
    s = np.arange(0, 1000.5, 0.5)
    k = np.where((s > 200) & (s < 400), 1 / 800, 0.0)
    k = np.where((s > 600) & (s < 800), -1 / 260, k)
    zs = zones_mod.test_zones(s, k)
    assert zs[0].s_start == 0.0 and zs[-1].s_end == 1000.0
    for a, b in zip(zs[:-1], zs[1:], strict=False):
        assert a.s_end == b.s_start
    # a curvature step between two samples is a 0.5 m ramp (what the linear interpolation does): a
    # transition section of one step
    assert [z.zone for z in zs if not z.transition] == ["1", "2", "1", "4", "1"]
    assert all(z.length == 0.5 for z in zs if z.transition)


def test_info_takes_each_curve_at_its_own_line_speed(tmp_path, capsys):
    # found in acceptance testing: without --speed, `track info` took every curve at the file's highest
    # line speed (a curve on an 80 km/h stretch showed 136 mm instead of its 51 mm). Hand check
    # (vehicle.md §4): h_d = 2b0·V²/(g·R) − h; R = 500 m, h = 100 mm: at 80 km/h 1.5·22.222²/(9.80665·500)
    # − 0.100 = 0.0511 m; at 100 km/h 1.5·27.778²/(9.80665·500) − 0.100 = 0.1361 m.
    import json

    from ridequal.cli.main import main
    from ridequal.track import Track, ideal_track, write_track

    base = ideal_track(1200.0, radius=500.0, cant=0.100, transition=60.0, lead_in=400.0)
    ls = np.where(base.s < 300.0, 100.0, 80.0) / 3.6
    tr = Track.from_arrays(base.s, curvature=base.curvature, cant=base.cant, line_speed=ls)
    path = tmp_path / "t.csv"
    write_track(tr, path)
    assert main(["track", "info", str(path), "--json"]) == 0
    (c,) = json.loads(capsys.readouterr().out)["curves"]
    assert abs(c["speed_kmh"] - 80.0) < 1e-9
    assert abs(c["cant_deficiency"] - 0.0511) < 2e-4
    assert main(["track", "info", str(path), "--speed", "100", "--json"]) == 0
    (c,) = json.loads(capsys.readouterr().out)["curves"]
    assert abs(c["cant_deficiency"] - 0.1361) < 2e-4
