"""JNR (Japanese National Railways) derailment-quotient criterion with the short-duration relaxation.

Y/Q <= 0.8 for exceedances lasting at least 0.05 s; for an exceedance of duration t < 0.05 s the limit is
proportional to 1/t, usually 0.04/t (continuous with 0.8 at t = 0.05 s).

Constants with clause and confidence (**[S]** sourced, **[K]** not checked against the text).

References
----------
JNR derailment coefficient criterion (Y/Q <= 0.8; short events t < 0.05 s: 0.04/t), as used in Japanese
running-safety practice (Railway Technical Research Institute).
"""

from __future__ import annotations

KEYS = ("jnr",)
CATEGORIES = ("coach", "wagon", "loco")

YQ = {"value": 0.8, "unit": "-", "clause": "JNR: derailment coefficient Y/Q <= 0.8", "confidence": "S"}
T_SHORT = {"value": 0.05, "unit": "s", "clause": "JNR: events shorter than 0.05 s get a limit proportional to 1/t", "confidence": "S"}
C_SHORT = {"value": 0.04, "unit": "s", "clause": "JNR: short-event limit 0.04/t", "confidence": "K"}
LOWPASS = {"value": 20.0, "unit": "Hz", "clause": "force low-pass (not given in the reference notes; EN 14363 value used)", "confidence": "K"}


def limit_for_duration(duration: float) -> float:
    """JNR limit of Y/Q for an exceedance lasting ``duration`` [s]: 0.8, or 0.04/t below 0.05 s.

    References
    ----------
    JNR derailment coefficient criterion. [S for 0.8 and 0.05 s; K for 0.04]
    """
    if duration >= T_SHORT["value"]:
        return YQ["value"]
    return C_SHORT["value"] / max(duration, 1e-12)


def criteria(category: str) -> list[dict]:
    """Criteria specifications (keys as in :func:`ridequal.standards.en_14363_2016.criteria`)."""
    if category not in CATEGORIES:
        raise ValueError(f"unknown vehicle category {category!r}; expected one of {', '.join(CATEGORIES)}")
    return [dict(name="Y/Q", quantity="yq_jnr", where="wheel", statistic="max", bound="upper",
                 limit={"kind": "jnr", "value": YQ["value"], "t_short": T_SHORT["value"], "c": C_SHORT["value"]},
                 zones=None, group="safety", unit="-", informative=False,
                 clause=YQ["clause"] + "; " + C_SHORT["clause"], confidence="S/K")]


def processing() -> dict:
    """Processing parameters (EN 14363 sectioning for reporting, 20 Hz low-pass [K])."""
    from ridequal.standards import en_14363_2016

    p = en_14363_2016.processing("2016")
    p["lowpass_forces"] = LOWPASS["value"]
    return p
