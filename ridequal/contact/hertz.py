"""Hertz elliptical contact: semi-axes, approach and the normal-force constant.

Two bodies of the same elastic material (default steel, E = 2.1e11 Pa, ν = 0.28) touch with relative
principal curvatures ``A`` (rolling direction x) and ``B`` (lateral direction y), A, B > 0:
the gap near the contact is ``A·x² + B·y²``.  Hertz's solution (Johnson, *Contact Mechanics*, 1985,
§4.2, eqs. 4.36–4.40; closed form as in Harris & Kotzalas, *Rolling Bearing Analysis*, with
``E' = E/(1−ν²)``) gives, for a normal force N:

* the ellipticity ``k = a_long/b_short ≥ 1`` from
  ``B_large/A_small = (k²·E(e) − K(e)) / (K(e) − E(e))``, ``e² = 1 − 1/k²`` (K, E complete elliptic
  integrals of the first and second kind, parameter m = e²);
* ``a_long = (6 k² E(e) N R /(π E'))^(1/3)``, ``b_short = (6 E(e) N R /(π k E'))^(1/3)``,
  ``1/R = 2(A + B)``;
* approach ``δ = K(e) · (9/(2 E(e) R) · (N/(π k E'))²)^(1/3)``, hence ``N = C·δ^1.5``.

This module uses scipy (table generation only); the simulator uses the tabulated ``a1, b1, C``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["E_STEEL", "NU_STEEL", "shear_modulus", "hertz_constants", "hertz_normal",
           "hertz_semi_axes"]

E_STEEL = 2.1e11
"""Young's modulus of wheel and rail steel [Pa]."""
NU_STEEL = 0.28
"""Poisson's ratio of wheel and rail steel [-]."""


def shear_modulus(E: float = E_STEEL, nu: float = NU_STEEL) -> float:
    """G = E / (2 (1 + ν)) [Pa] (8.20e10 Pa for the defaults)."""
    return E / (2.0 * (1.0 + nu))


_K_GRID = np.geomspace(1.0 + 1e-9, 400.0, 4000)


def _ratio_table():
    from scipy.special import ellipe, ellipk

    k = _K_GRID
    m = 1.0 - 1.0 / k**2
    K = ellipk(m)
    E = ellipe(m)
    ratio = (k**2 * E - K) / (K - E)
    ratio[0] = 1.0
    return k, ratio, K, E


def hertz_constants(A, B, E: float = E_STEEL, nu: float = NU_STEEL):
    """Hertz constants per patch from relative curvatures.

    Parameters
    ----------
    A : array_like
        Relative curvature term in the rolling direction x [1/m] (gap = A x² + B y²), > 0.
    B : array_like
        Relative curvature term in the lateral direction y [1/m], > 0.
    E, nu : float
        Young's modulus [Pa] and Poisson's ratio [-] (both bodies).

    Returns
    -------
    a1, b1 : numpy.ndarray
        Semi-axes along x and y per unit load: ``a = a1·N^(1/3)`` [m/N^(1/3)].
    C : numpy.ndarray
        Normal-force constant: ``N = C·δ^1.5`` [N/m^1.5], δ the normal approach.

    References
    ----------
    H. Hertz (1882); K.L. Johnson, Contact Mechanics, CUP 1985, §4.2 (eqs. 4.36–4.40).
    """
    from scipy.special import ellipe, ellipk

    A = np.atleast_1d(np.asarray(A, dtype=float))
    B = np.atleast_1d(np.asarray(B, dtype=float))
    if np.any(A <= 0) or np.any(B <= 0):
        raise ValueError("Hertz: relative curvatures A and B must be > 0")
    kg, rg, _, _ = _ratio_table()
    big = np.maximum(A, B)
    small = np.minimum(A, B)
    r = big / small
    r = np.minimum(r, rg[-1])
    k = np.exp(np.interp(np.log(r), np.log(rg), np.log(kg)))
    m = 1.0 - 1.0 / k**2
    Kk = ellipk(m)
    Ek = ellipe(m)
    Rinv = 2.0 * (A + B)
    R = 1.0 / Rinv
    Ep = E / (1.0 - nu**2)
    along = (6.0 * k**2 * Ek * R / (np.pi * Ep)) ** (1.0 / 3.0)
    bshort = (6.0 * Ek * R / (np.pi * k * Ep)) ** (1.0 / 3.0)
    D = Kk * (9.0 / (2.0 * Ek * R) / (np.pi * k * Ep) ** 2) ** (1.0 / 3.0)  # δ = D N^(2/3)
    C = D ** (-1.5)
    # the long axis lies along the direction of the smaller curvature
    a1 = np.where(A <= B, along, bshort)
    b1 = np.where(A <= B, bshort, along)
    return a1, b1, C


def hertz_semi_axes(A, B, N, E: float = E_STEEL, nu: float = NU_STEEL):
    """Semi-axes ``a`` (x), ``b`` (y) [m] and approach δ [m] for normal force N [N]."""
    a1, b1, C = hertz_constants(A, B, E, nu)
    N = np.asarray(N, dtype=float)
    n3 = np.cbrt(np.maximum(N, 0.0))
    delta = (np.maximum(N, 0.0) / C) ** (2.0 / 3.0)
    return a1 * n3, b1 * n3, delta


def hertz_normal(delta, C):
    """Hertz normal force ``N = C·δ^1.5`` for δ > 0, else 0 [N].

    Parameters
    ----------
    delta : array_like
        Normal approach (penetration) [m].
    C : array_like
        Hertz constant [N/m^1.5].

    References
    ----------
    K.L. Johnson, Contact Mechanics, CUP 1985, eq. (4.23)/(4.40).
    """
    d = np.maximum(np.asarray(delta, dtype=float), 0.0)
    return np.asarray(C, dtype=float) * d * np.sqrt(d)
