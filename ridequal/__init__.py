"""ridequal: ride comfort and running safety of railway vehicles.

The top-level import is light: numpy only. Matplotlib, h5py and the compiled simulator are imported
by the functions that need them.
"""

from ridequal._version import __version__
from ridequal.errors import InputError, RidequalError

__all__ = ["__version__", "RidequalError", "InputError", "simulate"]


def simulate(*args, **kwargs):
    """Simulate a vehicle over a track; see :func:`ridequal.simulation.simulate`."""
    from ridequal.simulation import simulate as _simulate

    return _simulate(*args, **kwargs)
