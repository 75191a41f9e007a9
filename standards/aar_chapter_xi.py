"""AAR Manual of Standards and Recommended Practices, Section C, M-1001 Chapter XI: wheel L/V limits.

Constants with clause and confidence (**[S]** sourced, **[K]** not checked against the text). The wheel
L/V (Y/Q) limit holds for a quotient sustained over a **time** window of 50 ms: the evaluation reports the
largest level kept over a whole 50 ms window (maximum of the sliding minimum over 50 ms).

References
----------
AAR MSRP Section C, M-1001, Chapter XI - Service-worthiness tests and analyses for new freight cars,
Table 11.1 (wheel L/V 1.0; 0.82 for the high-rail wheel climb criterion).
"""

from __future__ import annotations

KEYS = ("aar-xi",)
CATEGORIES = ("coach", "wagon", "loco")

WHEEL_YQ = {"value": 1.0, "unit": "-", "clause": "AAR M-1001 Ch. XI Table 11.1: wheel L/V <= 1.0", "confidence": "S"}
WHEEL_YQ_HIGH_RAIL = {"value": 0.82, "unit": "-", "clause": "AAR M-1001 Ch. XI: high-rail wheel climb L/V <= 0.82 (applies to the high-rail wheel in the curving tests; shown for every wheel as information)", "confidence": "S"}
WINDOW = {"value": 0.050, "unit": "s", "clause": "AAR M-1001 Ch. XI: L/V sustained for 50 ms", "confidence": "K"}
LOWPASS = {"value": 20.0, "unit": "Hz", "clause": "force low-pass (not given in the reference notes; EN 14363 value used)", "confidence": "K"}


def _c(entry):
    return {"clause": entry["clause"], "confidence": entry["confidence"]}


def criteria(category: str) -> list[dict]:
    """Criteria specifications (keys as in :func:`ridequal.standards.en_14363_2016.criteria`)."""
    if category not in CATEGORIES:
        raise ValueError(f"unknown vehicle category {category!r}; expected one of {', '.join(CATEGORIES)}")
    w = WINDOW["value"]
    return [
        dict(name="Y/Q", quantity="yq_sustained_time", window=w, where="wheel", statistic="max", bound="upper",
             limit={"kind": "constant", "value": WHEEL_YQ["value"]}, zones=None, group="safety", unit="-",
             informative=False, **_c(WHEEL_YQ)),
        dict(name="Y/Q_high_rail", quantity="yq_sustained_time", window=w, where="wheel", statistic="max",
             bound="upper", limit={"kind": "constant", "value": WHEEL_YQ_HIGH_RAIL["value"]}, zones=None,
             group="safety", unit="-", informative=True, **_c(WHEEL_YQ_HIGH_RAIL)),
    ]


def processing() -> dict:
    """Processing parameters (EN 14363 sectioning for reporting, 20 Hz low-pass [K])."""
    from ridequal.standards import en_14363_2016

    p = en_14363_2016.processing("2016")
    p["lowpass_forces"] = LOWPASS["value"]
    return p
