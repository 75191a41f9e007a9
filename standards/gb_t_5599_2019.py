"""GB/T 5599-2019 (China): derailment coefficient, wheel unloading rate, wheelset lateral force.

Values are data in ``gb_t_5599_2019.toml`` with clause and confidence; they come from secondary sources
(**[S2]**). The processing of clause 10 was not available: the EN 14363 chain (20 Hz low-pass, 2 m sliding
mean every 0.5 m, 99.85 % per section) is used and marked **[K]**. The wheel unloading rate is taken as
(Q̄0 − Q)/Q̄0 with Q̄0 the mean static wheel force of the wheelset [K].

References
----------
GB/T 5599-2019, Specification for dynamic performance assessment and testing verification of rolling stock,
clause 9 (assessment indices) and clause 10 (data processing).
"""

from __future__ import annotations

import tomllib
from importlib import resources

KEYS = ("gbt5599-2019",)
CATEGORIES = ("coach", "wagon", "loco")


def load() -> dict:
    """The data of ``gb_t_5599_2019.toml``."""
    text = resources.files("ridequal.standards").joinpath("gb_t_5599_2019.toml").read_text(encoding="utf-8")
    return tomllib.loads(text)


def criteria(category: str) -> list[dict]:
    """Criteria specifications (keys as in :func:`ridequal.standards.en_14363_2016.criteria`)."""
    if category not in CATEGORIES:
        raise ValueError(f"unknown vehicle category {category!r}; expected one of {', '.join(CATEGORIES)}")
    L = load()["limits"]
    proc = load()["processing"]["method"]

    def c(key):
        return {"clause": L[key]["clause"] + "; " + proc["clause"], "confidence": L[key]["confidence"] + "/K"}

    return [
        dict(name="Y/Q", quantity="yq_2m", where="wheel", statistic="p_high", bound="upper",
             limit={"kind": "constant", "value": L["derailment"]["value"]}, zones=None, group="safety",
             unit="-", informative=False, **c("derailment")),
        dict(name="unloading", quantity="gb_unloading", where="wheel", statistic="p_high", bound="upper",
             limit={"kind": "speed_band", "bands": [[u / 3.6, v] for u, v in L["unloading"]["value"]]},
             zones=None, group="safety", unit="-", informative=False, **c("unloading")),
        dict(name="H", quantity="sum_y_2m", where="wheelset", statistic="p_abs", bound="upper",
             limit={"kind": "axle_lateral", "alpha": 1.0, "base": L["lateral_base"]["value"] * 1e3,
                    "factor": L["lateral_factor"]["value"], "ratio": 1.0},
             zones=None, group="safety", unit="N", informative=False, **c("lateral_base")),
    ]


def processing() -> dict:
    """Processing parameters (the EN 14363:2016 chain, [K])."""
    from ridequal.standards import en_14363_2016

    return en_14363_2016.processing("2016")
