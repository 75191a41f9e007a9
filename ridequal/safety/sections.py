"""Test zones and test sections for the statistical evaluation of running safety.

The track's curves give the test zones (``ridequal.track``: ``Track.test_zones()``); each zone is split
into test sections of about 250 m on straight track and in large-radius curves (zones 1 and 2) and about
100 m in small-radius curves (zones 3, 4, 5), with at least 70 m of constant radius per curve section.
A zone of length L is cut into n equal sections, n = max(1, round(L / L_target)), reduced so that curve
sections keep ≥ 70 m. Transitions are their own sections (zone of the adjoining curve, ``transition``).
Without a track the record is one section of zone ``"unknown"``.

References
----------
EN 14363:2016, test zones and test sections (section lengths about 250 m / 100 m, ≥ 70 m of constant
radius). [K]
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

ZONES = ("1", "2", "3", "4", "5", "unknown")


@dataclasses.dataclass(frozen=True)
class Section:
    """One test section: [s_start, s_end) [m] along the track, its zone and mean radius [m] (signed,
    positive for a left-hand curve; ``inf`` on straight track; ``nan`` when unknown)."""

    index: int
    s_start: float
    s_end: float
    zone: str
    radius: float
    transition: bool = False
    short: bool = False  # a curve section with less than the minimum constant-radius length

    @property
    def length(self) -> float:
        return self.s_end - self.s_start

    @property
    def circular(self) -> bool:
        """A section of constant radius in a curve (usable for the quasi-static values)."""
        return self.zone in ("2", "3", "4", "5") and not self.transition and not self.short

    def to_dict(self) -> dict:
        r = self.radius
        return {"index": self.index, "s_start": self.s_start, "s_end": self.s_end, "zone": self.zone,
                "radius": None if not math.isfinite(r) else r, "transition": self.transition,
                "short": self.short}


def zone_of_radius(radius: float, straight_radius: float = 10000.0, bounds=(600.0, 400.0, 250.0)) -> str:
    """Test zone of a curve radius [m]: 1 straight/very large, 2 R ≥ 600, 3 400–600, 4 250–400, 5 < 250.

    References
    ----------
    EN 14363:2016 test zones [K]; zone 5 (R < 250 m) after CEN/TS 17843:2022 [S].
    """
    r = abs(radius)
    if not math.isfinite(r) or r >= straight_radius:
        return "1"
    b2, b3, b4 = bounds
    if r >= b2:
        return "2"
    if r >= b3:
        return "3"
    if r >= b4:
        return "4"
    return "5"


def zones_from_curvature(s, curvature, straight_radius=10000.0, bounds=(600.0, 400.0, 250.0), rate_tol=1e-7):
    """Zones from sampled curvature [1/m]: runs of constant curvature (within ``tol`` [1/m]) are
    straights or circular curves (|dκ/ds| ≤ ``rate_tol`` [1/m²]); the samples between them are transitions
    (zone of the largest curvature they reach, i.e. of the adjoining curve).

    A fallback for plain arrays when no ``Track`` object is given; returns dicts with the keys of
    ``ridequal.track.Zone`` (s_start, s_end, zone, radius, transition).
    """
    s = np.asarray(s, dtype=float)
    k = np.asarray(curvature, dtype=float)
    if s.size < 2:
        return []
    const = np.abs(np.gradient(k, s)) <= rate_tol
    const |= np.abs(k) < 1.0 / (4.0 * straight_radius)
    out = []
    i = 0
    n = s.size
    while i < n - 1:
        j = i
        while j < n - 1 and const[j + 1] == const[i]:
            j += 1
        seg = slice(i, j + 1)
        kmean = float(np.mean(k[seg]))
        out.append({"s_start": float(s[i]), "s_end": float(s[j + 1] if j + 1 < n else s[j]),
                    "curv": kmean, "transition": not bool(const[i]),
                    "kmax": float(k[seg][np.argmax(np.abs(k[seg]))])})
        i = j + 1
    zones = []
    for z in out:
        if z["s_end"] <= z["s_start"]:
            continue
        if z["transition"]:
            r = 1.0 / z["kmax"] if z["kmax"] != 0 else math.inf
        else:
            r = 1.0 / z["curv"] if abs(z["curv"]) > 1.0 / (4.0 * straight_radius) else math.inf
        zones.append({"s_start": z["s_start"], "s_end": z["s_end"],
                      "zone": zone_of_radius(r, straight_radius, bounds), "radius": r,
                      "transition": z["transition"]})
    return zones


def _get(z, name, default=None):
    if isinstance(z, dict):
        return z.get(name, default)
    return getattr(z, name, default)


def sections_from_zones(zones, large=250.0, small=100.0, min_constant=70.0, s_min=None, s_max=None):
    """Split test zones into test sections.

    Parameters
    ----------
    zones : iterable
        Objects or dicts with ``s_start``, ``s_end`` [m], ``zone`` ("1".."5"), ``radius`` [m] (signed,
        inf/0/None on straight track) and optionally ``transition``.
    large, small : float
        Target section length on straight track / large curves (zones 1, 2) and in small curves
        (zones 3–5) [m].
    min_constant : float
        Minimum length of constant radius of a curve section [m]; shorter circular curves are kept as one
        section flagged ``short`` (not used for the quasi-static values).
    s_min, s_max : float, optional
        Clip the zones to the part of the track the record covers [m].

    References
    ----------
    EN 14363:2016, test sections (about 250 m / 100 m; ≥ 70 m of constant radius). [K]
    """
    out = []
    for z in sorted(zones, key=lambda z: _get(z, "s_start")):
        a, b = float(_get(z, "s_start")), float(_get(z, "s_end"))
        if s_min is not None:
            a = max(a, s_min)
        if s_max is not None:
            b = min(b, s_max)
        if b - a <= 1e-9:
            continue
        zone = str(_get(z, "zone"))
        r = _get(z, "radius")
        r = math.inf if r is None or r == 0 or not math.isfinite(float(r)) else float(r)
        trans = bool(_get(z, "transition", False))
        L = b - a
        if trans:
            n = 1
        else:
            target = large if zone in ("1", "2", "unknown") else small
            n = max(1, round(L / target))
            if zone not in ("1", "unknown") and L >= min_constant:
                n = min(n, max(1, int(L // min_constant)))
        short = zone not in ("1", "unknown") and not trans and L < min_constant
        edges = np.linspace(a, b, n + 1)
        for i in range(n):
            out.append(Section(len(out), float(edges[i]), float(edges[i + 1]), zone, r, trans, short))
    return out


def single_section(s_start, s_end):
    """The one section of unknown zone used when no track is given."""
    return [Section(0, float(s_start), float(s_end), "unknown", math.nan)]
