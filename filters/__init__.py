"""Frequency weightings as data (per standard and edition) and their design to digital filters.

Light to import: numpy only; scipy is imported inside the design functions.

- :func:`get_weighting` / :func:`weighting_sets`: the definitions in ``weightings.toml``;
- :func:`analog_response`: complex W(j 2 pi f);
- :func:`design`: second-order sections for ``scipy.signal.sosfilt`` at a sampling rate >= 100 Hz;
- :func:`response`: magnitude/phase tables (used by ``ridequal filters show``).
"""

from ridequal.filters.design import (
    DigitalWeighting,
    Weighting,
    analog_response,
    analog_stages,
    canonical_set,
    design,
    digital_response,
    get_weighting,
    settling_time,
    weighting_sets,
)
from ridequal.filters.response import response

__all__ = ["Weighting", "DigitalWeighting", "analog_response", "analog_stages", "canonical_set", "design",
           "digital_response", "get_weighting", "settling_time", "weighting_sets", "response"]
