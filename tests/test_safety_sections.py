"""Test zones and sections (docs/safety.md "Sections and statistics"; EN 14363 section lengths [K])."""

import math

import numpy as np
import pytest

from ridequal.safety import sections_from_zones, zones_from_curvature
from ridequal.safety.sections import zone_of_radius


def test_zone_of_radius_bands():
    # zones: 1 straight / >= 10000 m, 2 >= 600, 3 400-600, 4 250-400, 5 < 250 (sign ignored)
    assert [zone_of_radius(r) for r in (math.inf, 20000, 600, -599.9, 400, 399, 250, -249)] == \
        ["1", "1", "2", "3", "3", "4", "4", "5"]


def test_section_lengths():
    zones = [
        {"s_start": 0.0, "s_end": 1000.0, "zone": "1", "radius": math.inf},     # 4 x 250 m
        {"s_start": 1000.0, "s_end": 1060.0, "zone": "4", "radius": 300.0, "transition": True},  # 1
        {"s_start": 1060.0, "s_end": 1240.0, "zone": "4", "radius": 300.0},     # round(1.8) = 2 x 90 m
        {"s_start": 1240.0, "s_end": 1370.0, "zone": "3", "radius": -500.0},    # round(1.3) = 1 x 130 m
        {"s_start": 1370.0, "s_end": 1430.0, "zone": "4", "radius": 350.0},     # 60 m < 70 m: short
        {"s_start": 1430.0, "s_end": 1720.0, "zone": "2", "radius": 900.0},     # round(290/250) = 1
    ]
    secs = sections_from_zones(zones)
    lengths = [round(s.length, 6) for s in secs]
    assert lengths == [250.0] * 4 + [60.0, 90.0, 90.0, 130.0, 60.0, 290.0]
    assert [s.zone for s in secs] == ["1"] * 4 + ["4", "4", "4", "3", "4", "2"]
    assert secs[4].transition and not secs[4].circular
    assert secs[5].circular and secs[7].radius == -500.0
    assert secs[8].short and not secs[8].circular
    assert [s.index for s in secs] == list(range(len(secs)))
    # 140 m of R 300 m: round(1.4) = 1 -> one section (n is reduced so sections keep >= 70 m)
    one = sections_from_zones([{"s_start": 0.0, "s_end": 140.0, "zone": "4", "radius": 300.0}])
    assert len(one) == 1
    clipped = sections_from_zones(zones, s_min=100.0, s_max=1100.0)
    assert clipped[0].s_start == 100.0 and clipped[-1].s_end == 1100.0


def test_zones_from_curvature_fallback():
    # straight 0-500, clothoid 500-600 to R = 300 m, circular 600-900, clothoid 900-1000, straight
    s = np.arange(0.0, 1500.5, 0.5)
    k = np.interp(s, [0, 500, 600, 900, 1000, 1500], [0, 0, 1 / 300, 1 / 300, 0, 0])
    zones = zones_from_curvature(s, k)
    kinds = [(z["zone"], z["transition"]) for z in zones]
    assert kinds == [("1", False), ("4", True), ("4", False), ("4", True), ("1", False)]
    circ = zones[2]
    assert circ["radius"] == pytest.approx(300.0)
    assert circ["s_start"] == pytest.approx(600.0, abs=1.0) and circ["s_end"] == pytest.approx(900.0, abs=1.0)
