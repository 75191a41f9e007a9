"""EN 13848 channel set ↔ per-rail irregularities.

Conversion (project reference track.md §1; signs of docs/conventions.md):

- vertical: ``vert_left = level − crosslevel/2``, ``vert_right = level + crosslevel/2`` where
  ``crosslevel`` is the cross-level irregularity h_R − h_L (design cant removed; + = right rail higher,
  the sign of cant), or per-rail levels ``level_left``/``level_right`` taken as they are;
- lateral: ``lat_left = alignment + gauge/2``, ``lat_right = alignment − gauge/2`` where ``gauge`` is the
  gauge deviation from nominal (+ = wider: the left rail moves left, the right rail right), ``alignment``
  the alignment of the track centre line (+ left), or per-rail alignments ``alignment_left``/``_right``.

Inverse: ``level = (vl + vr)/2``, ``crosslevel = vr − vl``, ``alignment = (ll + lr)/2``,
``gauge = ll − lr``.
"""

from __future__ import annotations

import numpy as np


def to_per_rail(level=None, crosslevel=None, alignment=None, gauge=None):
    """EN 13848 channels → (vert_left, vert_right, lat_left, lat_right), same unit as the inputs.

    Pass ``level`` and ``crosslevel`` together (or neither), and ``alignment`` and ``gauge`` together (or
    neither); the missing direction is returned as None.

    References
    ----------
    EN 13848-1 (definitions of longitudinal level, alignment, gauge, cross level) [M].
    """
    vl = vr = ll = lr = None
    if level is not None:
        level = np.asarray(level, dtype=float)
        crosslevel = np.asarray(crosslevel, dtype=float)
        vl = level - 0.5 * crosslevel
        vr = level + 0.5 * crosslevel
    if alignment is not None:
        alignment = np.asarray(alignment, dtype=float)
        gauge = np.asarray(gauge, dtype=float)
        ll = alignment + 0.5 * gauge
        lr = alignment - 0.5 * gauge
    return vl, vr, ll, lr


def from_per_rail(vert_left, vert_right, lat_left, lat_right):
    """Per-rail irregularities → dict(level, crosslevel, alignment, gauge), same unit as the inputs."""
    vl, vr = np.asarray(vert_left, float), np.asarray(vert_right, float)
    ll, lr = np.asarray(lat_left, float), np.asarray(lat_right, float)
    return {"level": 0.5 * (vl + vr), "crosslevel": vr - vl, "alignment": 0.5 * (ll + lr), "gauge": ll - lr}


def shift_channel(x: np.ndarray, shift: float, step: float, fill: float | None = 0.0) -> np.ndarray:
    """Move a channel forward along s by ``shift`` metres: out(s) = x(s − shift).

    ``shift`` must be a whole number of steps. Vacated samples take ``fill`` (None: the end value).
    """
    m = shift / step
    k = int(round(m))
    if abs(m - k) > 1e-6:
        raise ValueError(f"shift {shift} m is not a whole number of steps ({step} m)")
    out = np.empty_like(x)
    n = x.size
    if k == 0:
        return x.copy()
    if abs(k) >= n:
        out[:] = x[0] if fill is None and k > 0 else (x[-1] if fill is None else fill)
        return out
    if k > 0:
        out[k:] = x[:-k]
        out[:k] = x[0] if fill is None else fill
    else:
        out[:k] = x[-k:]
        out[k:] = x[-1] if fill is None else fill
    return out
