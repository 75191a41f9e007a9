"""Compiled inner loop of the comfort pipeline: weighting filter + square + 1 s bin sums in one pass.

Imported only when a record is evaluated (numba is never imported by ``import ridequal``). The filter is
the transposed direct form II of ``scipy.signal.sosfilt`` (same recursion per sample and section; fused
multiply-adds allowed, so results agree with scipy to rounding, ~1e-15 relative), run across all channels of
a group per sample so the independent channels keep the CPU busy; the state is carried across calls, so
chunked processing equals one-shot processing to rounding. IEEE semantics otherwise (NaN/inf propagate into
the state, which is how non-finite input is detected).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True, error_model="numpy", fastmath={"contract"})
def sos_square_bins(sos, x, z, starts, out):  # pragma: no cover - compiled
    """Filter ``x`` (n_ch, m) with ``sos`` (n_s, 6) and state ``z`` (n_s, 2, n_ch) (updated in place);
    add the squared output of samples starts[k] .. starts[k+1]-1 (last: .. m-1) into out[:, k].
    Samples before starts[0] are filtered but not summed; an empty ``starts`` sums nothing.
    """
    n_ch, m = x.shape
    n_s = sos.shape[0]
    n_seg = starts.shape[0]
    v = np.empty(n_ch)
    k = -1
    nxt = starts[0] if n_seg > 0 else m + 1
    for i in range(m):
        if i == nxt:
            k += 1
            nxt = starts[k + 1] if k + 1 < n_seg else m + 1
        for c in range(n_ch):
            v[c] = x[c, i]
        for s in range(n_s):
            b0 = sos[s, 0]
            b1 = sos[s, 1]
            b2 = sos[s, 2]
            a1 = sos[s, 4]
            a2 = sos[s, 5]
            z0 = z[s, 0]
            z1 = z[s, 1]
            for c in range(n_ch):  # independent channels: pipelined/vectorised by the compiler
                xc = v[c]
                y = b0 * xc + z0[c]
                z0[c] = b1 * xc - a1 * y + z1[c]
                z1[c] = b2 * xc - a2 * y
                v[c] = y
        if k >= 0:
            for c in range(n_ch):
                out[c, k] += v[c] * v[c]
