"""EN 12299 ride comfort of measured or simulated records.

Light to import (numpy only; scipy, pandas, h5py and matplotlib are imported inside the functions).

- :class:`AccelerationRecord`, :func:`read_acceleration_csv`, :func:`from_run`: the input;
- :func:`evaluate_comfort` (in-memory record), :func:`evaluate_run_file` (HDF5 run file, read in chunks)
  -> :class:`ComfortResult` (``.to_dict()`` = JSON of ``ridequal comfort``; per-point ``cc_x/y/z``,
  ``block_x/y/z``; ``cc_time``, ``block_time``);
- :func:`write_comfort_group`, :func:`plot_cc`, :func:`write_tables`: outputs;
- plain functions :func:`weighted`, :func:`block_rms`, :func:`n_mv`, :func:`n_va`, :func:`n_vd`,
  :func:`percentile` (EN 12299:2009; see :mod:`ridequal.standards.en_12299_2009`).
"""

from ridequal.comfort.evaluate import (
    ComfortAccumulator,
    ComfortResult,
    PointResult,
    block_rms,
    evaluate_comfort,
    evaluate_run_file,
    n_mv,
    n_va,
    n_vd,
    percentile,
    weighted,
)
from ridequal.comfort.output import format_table, plot_cc, write_comfort_group, write_tables
from ridequal.comfort.record import AccelerationRecord, from_run, parse_mapping, read_acceleration_csv

__all__ = ["AccelerationRecord", "ComfortAccumulator", "ComfortResult", "PointResult", "block_rms",
           "evaluate_comfort", "evaluate_run_file", "format_table", "from_run", "n_mv", "n_va", "n_vd",
           "parse_mapping", "percentile", "plot_cc", "read_acceleration_csv", "weighted",
           "write_comfort_group", "write_tables"]
