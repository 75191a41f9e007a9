"""ERRI (ORE) B176 track irregularity spectra, low and high level.

One-sided power spectral densities over the spatial angular frequency Ω [rad/m], normalised so that
∫ S(Ω) dΩ over Ω > 0 is the variance. Source: project reference track.md §2 — the form is [M]
(memory, unverified); the normalisation is [V] (a published tool's tabulated high-level spectrum equals
2π·S(Ω) per cycle/m within 0.02 %).

Channels and units (SI):

- ``vertical``: longitudinal level [m²/(rad/m)], S_v = A_v·Ωc² / ((Ω² + Ωr²)(Ω² + Ωc²))
- ``lateral``: alignment [m²/(rad/m)], S_a = A_a·Ωc² / ((Ω² + Ωr²)(Ω² + Ωc²))
- ``crosslevel``: height difference of the rails h_R − h_L [m²/(rad/m)]. The source gives the spectrum of
  the cross-level *angle*, S_c = (A_v/b²)·Ωc²·Ω² / ((Ω² + Ωr²)(Ω² + Ωc²)(Ω² + Ωs²)) [rad²/(rad/m)], with
  b = 0.75 m; the height difference over 2b is 2b·angle, so S = 4·b²·S_c.
- ``gauge``: gauge deviation [m²/(rad/m)], S_g = A_g·Ωc²·Ω² / ((Ω² + Ωr²)(Ω² + Ωc²)(Ω² + Ωs²)).

References
----------
ORE B176, RP1 (1989), "Bogies with steered or steering wheelsets", track irregularity spectra [M];
as used by ERRI B176 and the European high-speed vehicle dynamics literature.
"""

from __future__ import annotations

import numpy as np

CONFIDENCE = {"form": "M", "normalisation": "V"}

#: cut-off and shape frequencies [rad/m] [M]
OMEGA_C = 0.8246
OMEGA_R = 0.0206
OMEGA_S = 0.4380
#: half of the reference distance between rails in the cross-level spectrum [m] [M]
B = 0.75

#: amplitude coefficients [m·rad] per level [M]
LEVELS = {
    "low": {"A_a": 2.119e-7, "A_v": 4.032e-7, "A_g": 0.532e-7},
    "high": {"A_a": 6.125e-7, "A_v": 10.80e-7, "A_g": 1.032e-7},
}

CHANNELS = ("vertical", "lateral", "crosslevel", "gauge")


def psd(level: str, channel: str, omega) -> np.ndarray:
    """ERRI B176 one-sided PSD [m²/(rad/m)] of ``channel`` at Ω [rad/m].

    Parameters
    ----------
    level : {"low", "high"}
    channel : {"vertical", "lateral", "crosslevel", "gauge"}
    omega : array
        Spatial angular frequency Ω = 2π/λ [rad/m].

    References
    ----------
    ORE B176 RP1 (1989) [M]; see the module docstring.
    """
    if level not in LEVELS:
        raise ValueError(f"unknown ERRI B176 level {level!r}; expected one of {sorted(LEVELS)}")
    c = LEVELS[level]
    w2 = np.asarray(omega, dtype=float) ** 2
    base = OMEGA_C ** 2 / ((w2 + OMEGA_R ** 2) * (w2 + OMEGA_C ** 2))
    if channel == "vertical":
        return c["A_v"] * base
    if channel == "lateral":
        return c["A_a"] * base
    if channel == "crosslevel":
        return 4.0 * B ** 2 * (c["A_v"] / B ** 2) * base * w2 / (w2 + OMEGA_S ** 2)
    if channel == "gauge":
        return c["A_g"] * base * w2 / (w2 + OMEGA_S ** 2)
    raise ValueError(f"unknown channel {channel!r}; expected one of {CHANNELS}")
