"""numba-compiled contact force laws and table look-ups for the simulator's inner loop.

Import this module only where numba is wanted (it compiles on first call, cached to disk by numba's
``cache=True``).  Every function takes and returns plain floats (or 1-D float arrays for the tables)
and mirrors a numpy reference in :mod:`ridequal.contact.hertz`, :mod:`ridequal.contact.creep` and
:class:`ridequal.contact.geometry.ContactTable`; the tests check both agree.

Conventions are those of :mod:`ridequal.contact.creep`: creepages of the wheel relative to the rail,
forces on the wheel in the contact-patch frame.
"""

from __future__ import annotations

import math

import numba

__all__ = [
    "hertz_normal",
    "kalker_linear",
    "saturate_she",
    "saturate_polach",
    "patch_forces",
    "patch_approach",
    "interp_uniform",
]

_JIT = dict(nopython=True, cache=True, fastmath=False)


@numba.njit(**_JIT)
def hertz_normal(delta, C):
    """N = C·δ^1.5 for δ > 0, else 0 [N]."""
    if delta <= 0.0 or not (C > 0.0):
        return 0.0
    return C * delta * math.sqrt(delta)


@numba.njit(**_JIT)
def kalker_linear(xi_x, xi_y, spin, a, b, c11, c22, c23, G):
    """Kalker linear forces (Fx, Fy) [N] and spin moment Mz [N·m] (coupling term only; c33 = 0)."""
    ab = a * b
    sab = math.sqrt(ab) if ab > 0.0 else 0.0
    Fx = -G * ab * c11 * xi_x
    Fy = -G * ab * (c22 * xi_y + sab * c23 * spin)
    Mz = G * ab * sab * c23 * xi_y
    return Fx, Fy, Mz


@numba.njit(**_JIT)
def saturate_she(Fx, Fy, mu, N):
    """Shen–Hedrick–Elkins saturation: returns (Fx, Fy, eps); zeros for N ≤ 0 or F = 0."""
    muN = mu * N
    F = math.sqrt(Fx * Fx + Fy * Fy)
    if muN <= 0.0 or F <= 0.0:
        return 0.0, 0.0, 0.0
    u = F / muN
    if u < 3.0:
        Fs = muN * (u - u * u / 3.0 + u * u * u / 27.0)
    else:
        Fs = muN
    eps = Fs / F
    return Fx * eps, Fy * eps, eps


@numba.njit(**_JIT)
def saturate_polach(Fx, Fy, mu, N, k_A, k_S):
    """Polach saturation (1999 with k_A = k_S = 1; 2005 reduction factors): (Fx, Fy, eps)."""
    muN = mu * N
    F = math.sqrt(Fx * Fx + Fy * Fy)
    if muN <= 0.0 or F <= 0.0:
        return 0.0, 0.0, 0.0
    e = 0.25 * math.pi * F / muN
    ka = k_A * e
    Fs = 2.0 * muN / math.pi * (ka / (1.0 + ka * ka) + math.atan(k_S * e))
    eps = Fs / F
    return Fx * eps, Fy * eps, eps


@numba.njit(**_JIT)
def patch_forces(delta, C, a1, b1, c11, c22, c23, xi_x, xi_y, spin, mu, G, law, k_A, k_S):
    """All forces of one patch from its normal approach and creepages.

    Parameters
    ----------
    delta : float
        Normal approach [m] (≤ 0: no contact, all outputs 0).
    C, a1, b1, c11, c22, c23 : float
        Table values of the patch (Hertz constant, semi-axes per N^(1/3), Kalker coefficients).
    xi_x, xi_y, spin : float
        Creepages [-], [-], [1/m].
    mu, G : float
        Friction coefficient [-], shear modulus [Pa].
    law : int
        0 Shen–Hedrick–Elkins, 1 Polach (k_A, k_S), 2 linear (no saturation).

    Returns
    -------
    N, Fx, Fy, Mz : float
        Normal force [N], creep forces [N], spin moment [N·m] on the wheel.
    """
    N = hertz_normal(delta, C)
    if N <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    n3 = N ** (1.0 / 3.0)
    a = a1 * n3
    b = b1 * n3
    Fx, Fy, Mz = kalker_linear(xi_x, xi_y, spin, a, b, c11, c22, c23, G)
    if law == 0:
        Fx, Fy, eps = saturate_she(Fx, Fy, mu, N)
        Mz *= eps
    elif law == 1:
        Fx, Fy, eps = saturate_polach(Fx, Fy, mu, N, k_A, k_S)
        Mz *= eps
    return N, Fx, Fy, Mz


@numba.njit(**_JIT)
def patch_approach(h, z_w, gap, gamma):
    """Normal approach of a patch [m]: ``max((h − z_w − gap)·cos γ, 0)`` (docs/contact.md §2).

    ``h``, ``gap``, ``gamma``: table values at the wheel's u; ``z_w``: the wheel centre's height above
    its rest position at u = 0 at that patch (local frame, roll included) [m].
    """
    d = (h - z_w - gap) * math.cos(gamma)
    return d if d > 0.0 else 0.0


@numba.njit(**_JIT)
def interp_uniform(x, x0, dx, values):
    """Linear interpolation of ``values`` tabulated at ``x0 + i·dx``; held constant outside."""
    n = values.shape[0]
    t = (x - x0) / dx
    if t <= 0.0:
        return values[0]
    if t >= n - 1:
        return values[n - 1]
    i = int(t)
    f = t - i
    return values[i] * (1.0 - f) + values[i + 1] * f
