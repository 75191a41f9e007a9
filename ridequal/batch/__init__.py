"""Certification campaigns: campaign files, runs identified by hash, local or Dask execution, summaries.

- :func:`load_campaign` (TOML, strict) → :class:`Campaign`; :meth:`Campaign.cases` expands it into runs;
  :func:`check_inputs` checks tracks and vehicles with their own readers;
- :func:`run_campaign` runs (or resumes) it on an executor (:func:`make_executor`: serial, local
  processes, Dask) and writes the summary, verdict table and report;
- :func:`ridequal.batch.case.execute_case`: the per-run work (the whole ``ridequal run`` job);
- :func:`comparable`: a summary without timings and paths.

Light to import: the standard library only; Dask, matplotlib and the simulator are imported when used.
See docs/batch.md.
"""

from ridequal.batch.campaign import Campaign, case_id, check_inputs, load_campaign, speed_for_cant_deficiency
from ridequal.batch.engine import run_campaign
from ridequal.batch.executors import DaskExecutor, ProcessExecutor, SerialExecutor, make_executor
from ridequal.batch.summary import build_summary, comparable

__all__ = ["Campaign", "load_campaign", "check_inputs", "case_id", "speed_for_cant_deficiency", "run_campaign",
           "make_executor", "SerialExecutor", "ProcessExecutor", "DaskExecutor", "build_summary", "comparable"]
