"""Track: measured-track files, design geometry (routes), validation, synthetic irregularities.

Public API (docs/track.md, docs/dev/interfaces.md "Track"):

- :func:`read_track` (CSV → :class:`Track`), :func:`write_track`, :func:`sample_line_path`;
- :class:`Track` (``interp``, ``cant_angle``, ``cant_deficiency``, ``uncompensated_acceleration``,
  ``curves``, ``test_zones``, ``slice``, ``from_arrays``), :class:`Curve`, :class:`Zone`;
- :func:`ideal_track` (no irregularities), :func:`read_route` / :func:`build_track` (route TOML);
- :mod:`ridequal.track.synth` (synthetic irregularities), :mod:`ridequal.track.zones`.

Only numpy is imported here; pandas, scipy and matplotlib are imported by the functions that need them.
"""

from __future__ import annotations

from pathlib import Path

from ridequal.track.core import Track
from ridequal.track.curves import Curve
from ridequal.track.zones import Zone


def read_track(path, **options) -> Track:
    """Read and validate a track CSV file; see :func:`ridequal.track.csvio.read_track`.

    A path ending in ``.toml`` is taken as a route file and expanded with its ``[irregularities]``
    (:func:`build_track`; ``options`` go to it).
    """
    if str(path).lower().endswith(".toml"):
        return build_track(path, **options)
    from ridequal.track.csvio import read_track as _read

    return _read(path, **options)


def write_track(track: Track, path, comments=()) -> Path:
    """Write a track CSV atomically; see :func:`ridequal.track.csvio.write_track`."""
    from ridequal.track.csvio import write_track as _write

    return _write(track, path, comments)


def sample_line_path() -> Path:
    """Path of the bundled 5 850 m sample line ``sample_runs/sample_line/track.csv``."""
    from importlib.resources import files

    return Path(str(files("ridequal.sample_runs").joinpath("sample_line", "track.csv")))


def ideal_track(length: float, step: float = 0.5, radius: float | None = None, cant: float = 0.0,
                transition: float = 0.0, lead_in: float = 0.0, speed: float | None = None,
                contact_base: float = 1.5) -> Track:
    """An ideal track (no irregularities): straight, or a steady curve reached through a clothoid.

    Parameters
    ----------
    length : float
        Total length [m] (a whole number of steps).
    step : float
        Grid step [m].
    radius : float, optional
        Signed radius of the curve [m] (+ = left); None = straight throughout.
    cant : float
        Cant of the curve [m] (+ = right rail higher), ramped linearly along the transition.
    transition : float
        Clothoid length [m] after ``lead_in``; 0 with ``lead_in`` 0 gives a steady curve from s = 0.
    lead_in : float
        Straight before the transition [m].
    speed : float, optional
        Line speed [m/s].
    contact_base : float
        2·b0 [m].
    """
    from ridequal.track.route import Element, expand_elements

    if radius is None:
        els = [Element("straight", length)]
    else:
        els = []
        if lead_in > 0:
            els.append(Element("straight", lead_in))
        if transition > 0:
            els.append(Element("clothoid", transition))
        rest = length - lead_in - transition
        els.append(Element("curve", rest, radius=radius, cant=cant))
    g = expand_elements(els, step=step, speed=speed)
    return Track.from_arrays(g["s"], g["curvature"], g["cant"], line_speed=g["line_speed"],
                             contact_base=contact_base, name="ideal")


def read_route(path):
    """Read a route TOML file; see :func:`ridequal.track.route.read_route`."""
    from ridequal.track.route import read_route as _rr

    return _rr(path)


def build_track(route, **kwargs) -> Track:
    """Expand a route and add irregularities; see :func:`ridequal.track.route.build_track`."""
    from ridequal.track.route import build_track as _bt

    return _bt(route, **kwargs)


__all__ = ["Track", "Curve", "Zone", "read_track", "write_track", "sample_line_path", "ideal_track",
           "read_route", "build_track"]
