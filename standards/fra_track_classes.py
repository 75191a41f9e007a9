"""FRA (US Federal Railroad Administration) track classes 1–6: irregularity spectra.

One-sided PSDs over Ω [rad/m]; the source tabulates A in cm²·rad/m and S in cm²/(rad/m); this module
returns SI (m²/(rad/m)): 1 cm² = 1e-4 m². All values [M] (memory, unverified; project reference track.md
§2), with one cross-check [V]: an open train–track code uses A_v = 2.095e-5 m²·rad/m with Ωc = 0.8242
rad/m, i.e. class 5 in SI.

- ``vertical``: S_v = k·A_v·Ωc² / (Ω²(Ω² + Ωc²))
- ``lateral``: S_a = k·A_a·Ωc² / (Ω²(Ω² + Ωc²))
- ``crosslevel`` (height difference of the rails) and ``gauge``: 4·k·A_v·Ωc² / ((Ω² + Ωc²)(Ω² + Ωs²))
- k = 0.25, Ωc = 0.8245 rad/m.

References
----------
Hamid, A., Yang, T.-L. (1981), "Analytical description of track geometry variations", FRA; and the FRA
track-class spectra as summarised in the vehicle-dynamics literature [M].
"""

from __future__ import annotations

import numpy as np

CONFIDENCE = "M"

K = 0.25
OMEGA_C = 0.8245  # [rad/m]
CM2 = 1e-4  # [m²/cm²]

#: class -> (A_v [cm²·rad/m], A_a [cm²·rad/m], Ωs [rad/m]) [M]
CLASSES = {
    1: (1.2107, 3.3634, 0.6046),
    2: (1.0181, 1.2107, 0.9308),
    3: (0.6816, 0.4128, 0.8520),
    4: (0.5376, 0.3027, 1.1312),
    5: (0.2095, 0.0762, 0.8209),
    6: (0.0339, 0.0339, 0.4380),
}

CHANNELS = ("vertical", "lateral", "crosslevel", "gauge")


def psd(track_class: int, channel: str, omega) -> np.ndarray:
    """FRA class PSD [m²/(rad/m)] of ``channel`` at Ω [rad/m].

    References
    ----------
    FRA track classes 1–6 spectra [M]; see the module docstring.
    """
    if track_class not in CLASSES:
        raise ValueError(f"unknown FRA class {track_class!r}; expected 1..6")
    a_v, a_a, w_s = CLASSES[track_class]
    w2 = np.asarray(omega, dtype=float) ** 2
    if channel == "vertical":
        return CM2 * K * a_v * OMEGA_C ** 2 / (w2 * (w2 + OMEGA_C ** 2))
    if channel == "lateral":
        return CM2 * K * a_a * OMEGA_C ** 2 / (w2 * (w2 + OMEGA_C ** 2))
    if channel in ("crosslevel", "gauge"):
        return CM2 * 4.0 * K * a_v * OMEGA_C ** 2 / ((w2 + OMEGA_C ** 2) * (w2 + w_s ** 2))
    raise ValueError(f"unknown channel {channel!r}; expected one of {CHANNELS}")
