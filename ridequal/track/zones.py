"""Segmentation of a track into the EN 14363 test zones by curve radius.

Zones (EN 14363:2016 on-track tests, radius bands; zone 5 from CEN/TS 17843:2022):

====  ==========================================================
"1"   straight track and very large radius (|R| ≥ ``straight_radius``, default 10 000 m [M])
"2"   large-radius curves, 600 m ≤ |R| < ``straight_radius``
"3"   400 m ≤ |R| < 600 m
"4"   250 m ≤ |R| < 400 m
"5"   |R| < 250 m: outside EN 14363 acceptance (CEN/TS 17843:2022)
====  ==========================================================

Transitions are their own sections with the zone of the adjoining curve and ``transition=True``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ridequal.track.curves import detect_curves

#: lower radius limit of each zone [m] (EN 14363:2016 test zones; CEN/TS 17843:2022 for zone 5) [K]
ZONE_LIMITS = (("2", 600.0), ("3", 400.0), ("4", 250.0), ("5", 0.0))

#: relative tolerance on a radius at a zone limit (a CSV-rounded 1/600 must still be 600 m) [-]
RADIUS_RTOL = 1e-6


@dataclass(frozen=True)
class Zone:
    """A section of track in one test zone.

    Attributes
    ----------
    s_start, s_end : float
        Limits [m].
    zone : str
        ``"1"`` … ``"5"`` (see the module docstring).
    radius : float
        Signed radius of the (adjoining) circular curve [m]; ``inf`` on straight track.
    transition : bool
        True for a transition (clothoid) section.
    """

    s_start: float
    s_end: float
    zone: str
    radius: float
    transition: bool = False

    @property
    def length(self) -> float:
        return self.s_end - self.s_start

    def to_dict(self) -> dict:
        d = asdict(self)
        d["radius"] = None if not np.isfinite(self.radius) else self.radius
        return d


def zone_of_radius(radius: float, straight_radius: float = 10000.0) -> str:
    """Test zone (``"1"``…``"5"``) of a curve radius [m] (sign ignored; ``inf`` = straight).

    References
    ----------
    EN 14363:2016, on-track tests, test zones 1–4; CEN/TS 17843:2022, zone 5 (R < 250 m).
    """
    r = abs(float(radius)) * (1 + RADIUS_RTOL)
    if not np.isfinite(r) or r >= straight_radius:
        return "1"
    for zone, lower in ZONE_LIMITS:
        if r >= lower:
            return zone
    return "5"


def test_zones(s, curvature, cant=None, straight_radius: float = 10000.0,
               plateau_tol: float = 1e-3) -> list[Zone]:
    """Split a track into test-zone sections.

    Parameters
    ----------
    s : array (n,)
        Distance [m].
    curvature : array (n,)
        Curvature [1/m] (+ = left).
    cant : array (n,), optional
        Cant [m] (not used for the zones; accepted for symmetry with :func:`detect_curves`).
    straight_radius : float
        Radii at or above this count as zone 1 [m].
    plateau_tol : float
        See :func:`ridequal.track.curves.detect_curves`.

    Returns
    -------
    list of Zone
        Contiguous, covering [s[0], s[-1]] without gaps or overlaps.

    References
    ----------
    EN 14363:2016 (on-track test zones); CEN/TS 17843:2022 (zone 5).
    """
    s = np.asarray(s, dtype=float)
    curves = detect_curves(s, curvature, cant, plateau_tol=plateau_tol)
    zones: list[Zone] = []
    pos = float(s[0])
    inf = float("inf")

    def add(a, b, zone, radius, transition):
        if b > a:
            zones.append(Zone(float(a), float(b), zone, float(radius), bool(transition)))

    for c in curves:
        z = zone_of_radius(c.radius, straight_radius)
        add(pos, c.s_start, "1", inf, False)
        add(c.s_start, c.s_circ_start, z, c.radius, True)
        add(c.s_circ_start, c.s_circ_end, z, c.radius, False)
        add(c.s_circ_end, c.s_end, z, c.radius, True)
        pos = max(pos, c.s_end)
    add(pos, float(s[-1]), "1", inf, False)
    return zones

test_zones.__test__ = False  # not a pytest test, despite the name
