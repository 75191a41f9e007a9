"""FRA 49 CFR 238 Appendix C (and 49 CFR 213.57): wheel–rail force safety limits, sustained over 5 ft.

Constants with their clause and confidence tag (**[S]** sourced, **[K]** not checked against the text).
Every limit holds for a quantity *sustained over 5 ft (1.524 m) of travel*: the evaluation reports, per
section, the largest level that the quantity keeps over a whole 5 ft window (the maximum of the sliding
minimum over 5 ft; for a lower bound the minimum of the sliding maximum).

References
----------
49 CFR Part 238, Appendix C to Part 238 - Suspension system safety performance standards (wheel/rail force
limits, 5 ft window, 25 Hz low-pass, at least 250 samples/s).
49 CFR 213.57 and 213.333 - vehicle qualification, vertical wheel load.
"""

from __future__ import annotations

KEYS = ("fra-238",)
CATEGORIES = ("coach", "wagon", "loco")

WINDOW = {"value": 1.524, "unit": "m", "clause": "49 CFR 238 App. C: limits hold over 5 ft of travel", "confidence": "S"}
LOWPASS = {"value": 25.0, "unit": "Hz", "clause": "49 CFR 238 App. C: forces low-pass filtered at 25 Hz", "confidence": "S"}
MIN_SAMPLE_RATE = {"value": 250.0, "unit": "Hz", "clause": "49 CFR 238 App. C: at least 250 samples/s", "confidence": "S"}
WHEEL_FRICTION = {"value": 0.5, "unit": "-", "clause": "49 CFR 238 App. C: single wheel Y/Q <= Nadal limit with mu = 0.5", "confidence": "S"}
FLANGE_ANGLE = {"value": 75.0, "unit": "deg", "clause": "flange angle of the wheel profile (user input; 75 deg assumed by default, typical AAR-1B wheel)", "confidence": "K"}
TRUCK_SIDE_YQ = {"value": 0.6, "unit": "-", "clause": "49 CFR 238 App. C: truck-side Y/Q <= 0.6", "confidence": "S"}
NET_AXLE = {"value": 0.5, "unit": "-", "clause": "49 CFR 238 App. C: net axle lateral force <= 0.5 x axle load", "confidence": "S"}
MIN_VERTICAL = {"value": 0.10, "unit": "-", "clause": "49 CFR 238 App. C: vertical wheel load >= 10 % of static", "confidence": "S"}
UNLOADING_213_57 = {"value": 0.60, "unit": "-", "clause": "49 CFR 213.57: vertical wheel load not below 60 % of static (qualification for elevated cant deficiency)", "confidence": "S"}


def _c(entry):
    return {"clause": entry["clause"], "confidence": entry["confidence"]}


def criteria(category: str, flange_angle: float | None = None) -> list[dict]:
    """Criteria specifications (see :func:`ridequal.standards.en_14363_2016.criteria` for the keys).

    Parameters
    ----------
    category : {"coach", "wagon", "loco"}
        Not used to change the limits (49 CFR 238 concerns passenger equipment); accepted for symmetry.
    flange_angle : float, optional
        Flange angle of the wheel [deg]; default 75 [K].
    """
    if category not in CATEGORIES:
        raise ValueError(f"unknown vehicle category {category!r}; expected one of {', '.join(CATEGORIES)}")
    gamma = FLANGE_ANGLE["value"] if flange_angle is None else float(flange_angle)
    w = WINDOW["value"]
    return [
        dict(name="Y/Q", quantity="yq_sustained_distance", window=w, where="wheel", statistic="max",
             bound="upper", limit={"kind": "nadal", "flange_angle": gamma, "mu": WHEEL_FRICTION["value"]},
             zones=None, group="safety", unit="-", informative=False, **_c(WHEEL_FRICTION)),
        dict(name="truck_side_Y/Q", quantity="truck_side_yq_sustained", window=w, where="truck_side",
             statistic="max", bound="upper", limit={"kind": "constant", "value": TRUCK_SIDE_YQ["value"]},
             zones=None, group="safety", unit="-", informative=False, **_c(TRUCK_SIDE_YQ)),
        dict(name="net_axle_Y/P", quantity="net_axle_sustained", window=w, where="wheelset", statistic="max",
             bound="upper", limit={"kind": "constant", "value": NET_AXLE["value"]}, zones=None,
             group="safety", unit="-", informative=False, **_c(NET_AXLE)),
        dict(name="Q/Q0_min", quantity="q_ratio_sustained", window=w, where="wheel", statistic="min",
             bound="lower", limit={"kind": "constant", "value": MIN_VERTICAL["value"]}, zones=None,
             group="safety", unit="-", informative=False, **_c(MIN_VERTICAL)),
        dict(name="Q/Q0_213.57", quantity="q_ratio_sustained", window=w, where="wheel", statistic="min",
             bound="lower", limit={"kind": "constant", "value": UNLOADING_213_57["value"]}, zones=None,
             group="safety", unit="-", informative=True, **_c(UNLOADING_213_57)),
    ]


def processing() -> dict:
    """Processing parameters: 25 Hz low-pass; the EN 14363 sectioning is used for reporting."""
    from ridequal.standards import en_14363_2016

    p = en_14363_2016.processing("2016")
    p["lowpass_forces"] = LOWPASS["value"]
    p["min_sample_rate"] = MIN_SAMPLE_RATE["value"]
    return p
