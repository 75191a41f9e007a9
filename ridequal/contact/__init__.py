"""Wheel–rail contact: profiles, contact-geometry tables, Hertz normal contact and creep forces.

Light to import (numpy only at import time; scipy inside the table builder; numba only in
:mod:`ridequal.contact.kernels`).  See docs/contact.md for frames, signs, array names and units.
"""

from ridequal.contact.creep import (
    kalker_coefficients,
    kalker_linear,
    polach_friction,
    saturate_polach,
    saturate_shen_hedrick_elkins,
)
from ridequal.contact.geometry import GAP_NONE, ContactTable, contact_table
from ridequal.contact.hertz import E_STEEL, NU_STEEL, hertz_constants, hertz_normal, shear_modulus
from ridequal.contact.profiles import (
    Profile,
    conical_wheel,
    flat_rail,
    knife_edge_rail,
    read_profile,
    s1002,
    uic60,
)

__all__ = [
    "ContactTable",
    "contact_table",
    "GAP_NONE",
    "Profile",
    "s1002",
    "uic60",
    "conical_wheel",
    "flat_rail",
    "knife_edge_rail",
    "read_profile",
    "hertz_constants",
    "hertz_normal",
    "shear_modulus",
    "E_STEEL",
    "NU_STEEL",
    "kalker_coefficients",
    "kalker_linear",
    "saturate_shen_hedrick_elkins",
    "saturate_polach",
    "polach_friction",
]
