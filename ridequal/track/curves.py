"""Detection of curves (transitions + circular part) in a sampled curvature signal.

Plain numpy functions; :meth:`ridequal.track.Track.curves` and :func:`ridequal.track.zones.test_zones`
call :func:`detect_curves`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

#: curvature below which track counts as straight [1/m] (R > 10^7 m)
STRAIGHT_CURVATURE = 1e-7


@dataclass(frozen=True)
class Curve:
    """One curve: entry transition, circular part, exit transition.

    Attributes
    ----------
    s_start, s_end : float
        Start of the entry transition and end of the exit transition [m] (where curvature leaves / returns
        to zero, or a change of curve direction).
    s_circ_start, s_circ_end : float
        Start and end of the circular (constant-radius) part [m].
    radius : float
        Radius of the circular part, signed like the curvature (+ = left-hand curve) [m].
    cant : float
        Cant on the circular part (+ = right rail higher) [m].
    transition_in, transition_out : float
        Lengths of the entry and exit transitions [m].
    """

    s_start: float
    s_end: float
    s_circ_start: float
    s_circ_end: float
    radius: float
    cant: float
    transition_in: float
    transition_out: float

    @property
    def length(self) -> float:
        """Whole length including transitions [m]."""
        return self.s_end - self.s_start

    @property
    def circ_length(self) -> float:
        """Length of the circular part [m]."""
        return self.s_circ_end - self.s_circ_start

    @property
    def direction(self) -> str:
        """``"left"`` or ``"right"``."""
        return "left" if self.radius > 0 else "right"

    def to_dict(self) -> dict:
        d = asdict(self)
        d["length"] = self.length
        d["direction"] = self.direction
        return d


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Inclusive (first, last) index pairs of the True runs of ``mask``."""
    m = np.concatenate(([False], mask, [False])).astype(np.int8)
    d = np.diff(m)
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    return list(zip(starts.tolist(), ends.tolist(), strict=False))


def detect_curves(s: np.ndarray, curvature: np.ndarray, cant: np.ndarray | None = None,
                  plateau_tol: float = 1e-3, min_circ_points: int = 2) -> list[Curve]:
    """Find the curves of a sampled design curvature.

    A curve is a run of samples with |κ| > :data:`STRAIGHT_CURVATURE` and one sign. Its circular part is
    the first to the last sample whose curvature lies within ``plateau_tol`` (relative) of the curve's
    plateau curvature, the median of the samples with |κ| ≥ 0.9·max|κ|. Transitions are what lies between.
    The curve starts at the last straight sample before the run (where a clothoid starts from κ = 0) and
    ends at the first straight sample after it.

    Parameters
    ----------
    s : ndarray (n,)
        Distance [m], increasing.
    curvature : ndarray (n,)
        Curvature, + = left-hand curve [1/m].
    cant : ndarray (n,), optional
        Cant [m]; the curve's cant is the median over its circular part (0 when not given).
    plateau_tol : float
        Relative tolerance of the plateau [-]. Design curvature from a route (or a CSV written by
        ridequal, curvature rounded to 1e-12 1/m) is exact to far better than the default 1e-3; measured
        curvature needs a wider tolerance (e.g. 0.05).
    min_circ_points : int
        Runs whose plateau has fewer samples are still reported (a curve made of transitions only has
        s_circ_start == s_circ_end).

    Returns
    -------
    list of Curve
    """
    s = np.asarray(s, dtype=float)
    k = np.asarray(curvature, dtype=float)
    n = k.size
    if n == 0:
        return []
    sign = np.where(k > STRAIGHT_CURVATURE, 1, np.where(k < -STRAIGHT_CURVATURE, -1, 0))
    curves: list[Curve] = []
    # runs of constant non-zero sign
    change = np.flatnonzero(np.diff(sign) != 0) + 1
    bounds = np.concatenate(([0], change, [n]))
    for a, b in zip(bounds[:-1], bounds[1:], strict=False):
        sg = sign[a]
        if sg == 0:
            continue
        i0, i1 = int(a), int(b - 1)
        seg = k[i0:i1 + 1]
        amax = np.max(np.abs(seg))
        kc = float(np.median(seg[np.abs(seg) >= 0.9 * amax]))
        on = np.flatnonzero(np.abs(seg - kc) <= plateau_tol * abs(kc))
        c0, c1 = i0 + int(on[0]), i0 + int(on[-1])
        # curve limits: the straight sample before / after (or the sign change itself)
        j0 = i0 - 1 if i0 > 0 and sign[i0 - 1] == 0 else i0
        j1 = i1 + 1 if i1 + 1 < n and sign[i1 + 1] == 0 else i1
        h = 0.0 if cant is None else float(np.median(np.asarray(cant)[c0:c1 + 1]))
        curves.append(Curve(s_start=float(s[j0]), s_end=float(s[j1]), s_circ_start=float(s[c0]),
                            s_circ_end=float(s[c1]), radius=1.0 / kc, cant=h,
                            transition_in=float(s[c0] - s[j0]), transition_out=float(s[j1] - s[c1])))
    return curves
