"""EN 13848 (track geometry quality): wavelength bands of the geometry parameters.

Values [M]: from memory of EN 13848-1/-5/-6 as summarised in the project reference (track.md §1),
not verified against the standard text:

- D1: 3 m < λ ≤ 25 m (longitudinal level and alignment)
- D2: 25 m < λ ≤ 70 m
- D3: 70 m < λ ≤ 150 m (longitudinal level), 70 m < λ ≤ 200 m (alignment)

Quality is judged on the standard deviation over 200 m windows (EN 13848-6) [M].
"""

from __future__ import annotations

import numpy as np

CONFIDENCE = "M"  # memory, unverified (project reference track.md §1)

#: wavelength bands [m]: name -> {"vertical": (λmin, λmax), "lateral": (λmin, λmax)}
BANDS: dict[str, dict[str, tuple[float, float]]] = {
    "D1": {"vertical": (3.0, 25.0), "lateral": (3.0, 25.0)},
    "D2": {"vertical": (25.0, 70.0), "lateral": (25.0, 70.0)},
    "D3": {"vertical": (70.0, 150.0), "lateral": (70.0, 200.0)},
}

#: length of the window of the standard-deviation quality index [m] [M]
STD_WINDOW = 200.0


def band_mask(n: int, step: float, band: tuple[float, float]) -> np.ndarray:
    """Mask of the rFFT bins (n samples, spacing ``step`` [m]) with λmin ≤ λ ≤ λmax [m]."""
    lam_min, lam_max = float(band[0]), float(band[1])
    k = np.arange(n // 2 + 1)
    with np.errstate(divide="ignore"):
        lam = np.where(k > 0, n * step / np.maximum(k, 1), np.inf)
    return (lam >= lam_min * (1 - 1e-12)) & (lam <= lam_max * (1 + 1e-12))


def band_std(x, step: float, band: tuple[float, float]) -> float:
    """Standard deviation of ``x`` within a wavelength band [same unit as x].

    Ideal band-pass in the discrete Fourier domain of the whole record (Parseval): the record is taken as
    one period, which is exact for signals synthesised on that period (ridequal.track.synth) and a good
    estimate for long measured records. The mean (λ = ∞) is excluded.

    Parameters
    ----------
    x : array (n,)
        Signal on a uniform grid.
    step : float
        Grid step [m].
    band : (float, float)
        Wavelengths λmin, λmax [m].

    References
    ----------
    EN 13848-1 (wavelength ranges D1–D3) [M].
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    X = np.fft.rfft(x)
    m = band_mask(n, step, band)
    m[0] = False
    w = np.full(X.size, 2.0)
    if n % 2 == 0:
        w[-1] = 1.0
    p = np.sum(w[m] * np.abs(X[m]) ** 2) / n ** 2
    return float(np.sqrt(p))


def sliding_std(x, step: float, window: float = STD_WINDOW) -> np.ndarray:
    """Standard deviation over consecutive (non-overlapping) windows of ``window`` metres."""
    x = np.asarray(x, dtype=float)
    m = max(int(round(window / step)), 2)
    k = x.size // m
    if k == 0:
        return np.array([np.std(x)])
    return np.std(x[: k * m].reshape(k, m), axis=1)
