"""Equivalent conicity per amplitude from the rolling-radius difference Δr(y).

Methods (all evaluate the Δr function, EN 15302:2008+A1:2010):

* ``"wavelength"`` (default) — EN 15302 Annex B, integration of the nonlinear differential equation
  of the kinematic wheelset, ``y'' + Δr(y)/(2 e₀ r₀) = 0`` (x the distance travelled), from
  ``y = ŷ, y' = 0``; the wavelength L of the periodic motion gives ``λ_e = e₀ r₀ (2π/L)²`` (Klingel's
  formula inverted).  This is the conicity a free wheelset's kinematic oscillation of amplitude ŷ shows.
* ``"harmonic"`` — harmonic linearisation (describing function): the first Fourier coefficient of
  Δr for ``y = ŷ sin θ``, ``Δr₁ = (1/π)∫₀^{2π} Δr(ŷ sin θ) sin θ dθ``, gives ``λ_e = Δr₁/(2ŷ)``.
* ``"regression"`` — EN 15302 Annex C (UIC 519): half the slope of the least-squares line through
  Δr(y) over ``−ŷ ≤ y ≤ ŷ``.

For a linear Δr = 2λy all give λ exactly; for S1002/UIC60 they differ by a few per cent where Δr is
curved.
"""

from __future__ import annotations

import numpy as np

__all__ = ["equivalent_conicity", "EN15302_AMPLITUDES"]

EN15302_AMPLITUDES = (0.001, 0.002, 0.003, 0.004, 0.005, 0.006)
"""Amplitudes [m] at which ridequal reports the equivalent conicity (1 … 6 mm)."""


def equivalent_conicity(y, dr, amplitude, *, method: str = "wavelength", e0: float = 0.75,
                        r0: float = 0.46, n: int = 2048):
    """Equivalent conicity λ_e at each amplitude ŷ.

    Parameters
    ----------
    y : array_like
        Wheelset lateral displacement grid [m], increasing.
    dr : array_like
        Rolling-radius difference r_L − r_R at ``y`` [m].
    amplitude : float or array_like
        Amplitudes ŷ [m], > 0 and within the grid.
    method : {"wavelength", "harmonic", "regression"}
        See the module docstring.
    e0 : float
        Half the lateral distance between the contact points at y = 0 [m] (``"wavelength"`` only).
    r0 : float
        Nominal rolling radius [m] (``"wavelength"`` only).
    n : int
        Quadrature points per period.

    Returns
    -------
    numpy.ndarray
        λ_e [-], one per amplitude.

    References
    ----------
    EN 15302:2008+A1:2010, Railway applications — Method for determining the equivalent conicity,
    Annex B (integration of the nonlinear differential equation) and Annex C (linear regression of
    the Δr function); Klingel (1883) for the kinematic wavelength L = 2π √(e₀ r₀ / λ).
    """
    y = np.asarray(y, float)
    dr = np.asarray(dr, float)
    amps = np.atleast_1d(np.asarray(amplitude, float))
    if np.any(amps <= 0) or np.any(amps > max(-y[0], y[-1]) + 1e-12):
        raise ValueError(f"amplitudes must be in (0, {max(-y[0], y[-1])}] m")
    if method == "harmonic":
        th = (np.arange(n) + 0.5) * (2 * np.pi / n)
        s = np.sin(th)
        out = np.empty(amps.size)
        for k, a in enumerate(amps):
            f = np.interp(a * s, y, dr)
            b1 = 2.0 / n * np.sum(f * s)  # (1/π) ∫ f sin θ dθ
            out[k] = b1 / (2.0 * a)
        return out
    if method == "wavelength":
        return np.array([_wavelength_conicity(y, dr, a, e0, r0) for a in amps])
    if method == "regression":
        out = np.empty(amps.size)
        for k, a in enumerate(amps):
            yy = np.linspace(-a, a, n)
            out[k] = 0.5 * np.polyfit(yy, np.interp(yy, y, dr), 1)[0]
        return out
    raise ValueError(f"unknown method {method!r}; valid: 'wavelength', 'harmonic', 'regression'")


def _wavelength_conicity(y, dr, a, e0, r0):
    """Period of y'' = −Δr(y)/(2 e0 r0) by the energy integral on both half-swings.

    Δr is the piecewise-linear interpolant of the table; its potential is integrated exactly.
    """
    k = 1.0 / (2.0 * e0 * r0)
    h = np.diff(y)
    slope = np.diff(dr) / h
    Vn = np.concatenate([[0.0], np.cumsum(dr[:-1] * h + 0.5 * slope * h * h)])

    def V(x):
        x = np.asarray(x, float)
        i = np.clip(np.searchsorted(y, x, side="right") - 1, 0, y.size - 2)
        t = x - y[i]
        return k * (Vn[i] + dr[i] * t + 0.5 * slope[i] * t * t)

    V0 = V(0.0)
    Va = V(a) - V0
    if not Va > 0:
        raise ValueError("Δr does not restore the wheelset at this amplitude (no oscillation)")
    # the other turning point ym < 0 with V(ym) = V(a), by bisection on [y0, 0]
    lo, hi = y[0], 0.0
    if V(lo) - V0 < Va:
        raise ValueError("amplitude too large for the tabulated range on the negative side")
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if V(mid) - V0 >= Va:
            lo = mid
        else:
            hi = mid
    ym = 0.5 * (lo + hi)
    c, hh = 0.5 * (a + ym), 0.5 * (a - ym)
    m = 8192
    th = -0.5 * np.pi + (np.arange(m) + 0.5) * np.pi / m
    dV = Va - (V(c + hh * np.sin(th)) - V0)
    w = hh * np.cos(th) / np.sqrt(np.maximum(2.0 * dV, 1e-300))
    half = np.sum(w) * np.pi / m
    period = 2.0 * half
    return e0 * r0 * (2.0 * np.pi / period) ** 2
