"""The whole job as one library function: simulate, evaluate comfort and safety, tables, figures, report.

:func:`run_job` is what ``ridequal run`` and the batch engine call. It stages the whole output folder
(:class:`ridequal.io.atomic.StagedDir`) and publishes it only when every part succeeded, the run file
``run.h5`` last: a folder without ``run.h5`` is incomplete, a folder with it is complete. An interrupted
job (Ctrl-C, an exception, SIGTERM when the CLI converts it) leaves nothing new in the output folder; a
killed one (SIGKILL) leaves a hidden ``.<name>.<random>.staging`` sibling, which the next job for the
same target removes (see :func:`clean_stale_staging`).

Output folder layout::

    run.h5                 the run file (+ /comfort and /safety groups), published last
    report.html            self-contained report
    summary.json           JobResult.summary
    comfort.json           ComfortResult.to_dict()
    safety.json            SafetyResult.to_dict()
    tables/comfort_points.csv   per floor point: N_MV, N_MVx/y/z, class, position
    tables/safety_criteria.csv  per criterion and wheel/wheelset: value, limit, verdict
    tables/safety_events.csv    every exceedance event
    tables/wheels.csv           per wheel: max Q, max |Y|, max Y/Q (raw signals) and where
    (each table also as .parquet when pyarrow is importable)
    figures/*.png          every figure of the report
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import json
import math
import os
import re
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np

from ridequal._version import __version__
from ridequal.errors import InputError

RUN_FILE = "run.h5"
REPORT_FILE = "report.html"
STALE_NO_LOCK_AGE = 3600.0  # [s] a staging dir without lock file older than this is stale

FIGURES = ("track_overview", "comfort_map", "comfort_partial", "comfort_cc", "wheel_forces",
           "track_shifting", "wheelset_lateral")


@dataclasses.dataclass
class JobResult:
    """Outcome of :func:`run_job`.

    Attributes
    ----------
    out_dir : Path
        The published output folder.
    run_file : Path
        ``out_dir / "run.h5"``.
    report : Path or None
        ``out_dir / "report.html"`` (None when reports were switched off).
    summary : dict
        Plain JSON-able per-run summary (see :func:`summarise`): N_MV range and class, max Y/Q and
        where, verdicts per criterion, ``passed``.
    comfort : dict
        ``ComfortResult.to_dict()``.
    safety : dict
        ``SafetyResult.to_dict()``.
    files : list of Path
        Every file published (relative to ``out_dir``).
    timings : dict
        Wall time per stage [s]: ``simulation``, ``comfort``, ``safety``, ``figures``, ``report``,
        ``write``, ``total``.
    """

    out_dir: Path
    run_file: Path
    report: Path | None
    summary: dict
    comfort: dict
    safety: dict
    files: list[Path]
    timings: dict[str, float]

    @property
    def passed(self) -> bool:
        return bool(self.summary.get("passed"))

    @property
    def exit_code(self) -> int:
        """0 when every criterion passed, 3 otherwise (the CLI's convention)."""
        return 0 if self.passed else 3


# ------------------------------------------------------------------------------------------ inputs


def read_points(path: str | os.PathLike) -> tuple[list[str], np.ndarray]:
    """Read a CSV of floor measuring points: header ``label,x,y,z``, one point per line.

    Coordinates in the car-body frame [m], measured from the car-body centre (x forward, y left,
    z = floor height above the car-body centre of gravity), per the project conventions. Blank lines
    and lines starting with ``#`` are skipped. Extra columns are rejected by name.

    Returns
    -------
    labels : list of str
    positions : ndarray (n_points, 3) [m]

    Raises
    ------
    InputError
        Naming the file, line and column: missing file, missing/unknown column, empty or duplicate
        label, a coordinate that is not a finite number, no point at all.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("file not found; expected a CSV of floor points with columns label,x,y,z", file=path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise InputError("not a UTF-8 text file; expected a CSV of floor points (label,x,y,z)", file=path) from None
    rows = [(i + 1, r) for i, r in enumerate(csv.reader(text.splitlines()))]
    rows = [(ln, r) for ln, r in rows if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    if not rows:
        raise InputError("empty file; expected a header 'label,x,y,z' and one line per point", file=path)
    hline, header = rows[0]
    names = [h.strip().lower() for h in header]
    for need in ("label", "x", "y", "z"):
        if need not in names:
            raise InputError(f"missing column '{need}'; expected the header 'label,x,y,z'", file=path, line=hline)
    extra = [h for h in names if h not in ("label", "x", "y", "z")]
    if extra:
        raise InputError(f"unknown column(s) {extra}; expected exactly label,x,y,z", file=path, line=hline)
    col = {n: names.index(n) for n in ("label", "x", "y", "z")}
    labels: list[str] = []
    pos: list[list[float]] = []
    for ln, r in rows[1:]:
        if len(r) != len(names):
            raise InputError(f"{len(r)} fields; expected {len(names)} (label,x,y,z)", file=path, line=ln)
        lab = r[col["label"]].strip()
        if not lab:
            raise InputError("empty label; expected a point name such as P1", file=path, line=ln, column="label")
        if lab in labels:
            raise InputError(f"duplicate label '{lab}'", file=path, line=ln, column="label")
        xyz = []
        for c in ("x", "y", "z"):
            raw = r[col[c]].strip()
            try:
                v = float(raw)
            except ValueError:
                v = math.nan
            if not math.isfinite(v):
                raise InputError(f"'{raw}' is not a finite number; expected a coordinate in metres",
                                 file=path, line=ln, column=c)
            xyz.append(v)
        labels.append(lab)
        pos.append(xyz)
    if not labels:
        raise InputError("no point; expected one line 'label,x,y,z' per floor point", file=path)
    return labels, np.asarray(pos, dtype=float)


def default_out_dir(track_name: str, speed: float, s_from: float | None = None, s_to: float | None = None,
                    base: str | os.PathLike = "ridequal-out") -> Path:
    """``ridequal-out/<track-stem>-<speed>kmh[-s<from>-<to>]`` (speed in km/h, ``%g``)."""
    stem = re.sub(r"[^A-Za-z0-9_.-]+", "_", track_name) or "track"
    name = f"{stem}-{speed * 3.6:.4g}kmh"
    if s_from is not None or s_to is not None:
        a = "start" if s_from is None else f"{s_from:g}"
        b = "end" if s_to is None else f"{s_to:g}"
        name += f"-s{a}-{b}"
    return Path(base) / name


# ------------------------------------------------------------------------------------------ staging


_LOCK = ".ridequal-job.lock"


def clean_stale_staging(target: str | os.PathLike) -> list[Path]:
    """Remove staging folders of ``target`` left by killed jobs; returns those removed.

    A staging folder ``.<name>.<8 chars>.staging`` beside ``target`` is stale when its lock file
    (held with ``flock`` by the live job) can be locked, i.e. its owner is dead; or, when it has no lock
    file (another writer's), when it is older than :data:`STALE_NO_LOCK_AGE`.
    """
    target = Path(target)
    parent = target.parent if str(target.parent) else Path(".")
    if not parent.is_dir():
        return []
    pat = re.compile(r"^\." + re.escape(target.name) + r"\.[A-Za-z0-9_]{8}\.staging$")
    removed = []
    for d in parent.iterdir():
        if not (pat.match(d.name) and d.is_dir()):
            continue
        lock = d / _LOCK
        stale = False
        if lock.exists():
            stale = _lock_is_free(lock)
        else:
            with contextlib.suppress(FileNotFoundError):
                stale = time.time() - d.stat().st_mtime > STALE_NO_LOCK_AGE
        if stale:
            shutil.rmtree(d, ignore_errors=True)
            removed.append(d)
    return removed


def _lock_is_free(lock: Path) -> bool:
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: fall back to age
        return time.time() - lock.stat().st_mtime > STALE_NO_LOCK_AGE
    try:
        fd = os.open(lock, os.O_RDWR)
    except FileNotFoundError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return True
    except OSError:
        return False
    finally:
        os.close(fd)


class _JobLock:
    """Hold an ``flock`` on a file inside the staging folder while the job runs."""

    def __init__(self, folder: Path):
        self.path = folder / _LOCK
        self.fd = None

    def __enter__(self):
        self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        with contextlib.suppress(ImportError, OSError):
            import fcntl

            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return self

    def release(self):
        """Drop the lock and its file (before publishing: the lock file is not an output)."""
        if self.fd is not None:
            with contextlib.suppress(FileNotFoundError):
                self.path.unlink()
            os.close(self.fd)
            self.fd = None

    def __exit__(self, *exc):
        self.release()
        return False


# ------------------------------------------------------------------------------------------ tables


def write_table(path_csv: Path, columns: list[str], rows: list[list[Any]]) -> list[Path]:
    """Write a table as CSV (and Parquet when pyarrow is importable); returns the files written."""
    path_csv.parent.mkdir(parents=True, exist_ok=True)
    with open(path_csv, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(columns)
        for r in rows:
            w.writerow(["" if v is None or (isinstance(v, float) and not math.isfinite(v)) else
                        (repr(float(v)) if isinstance(v, (float, np.floating)) else v) for v in r])
    out = [path_csv]
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        return out
    import pandas as pd

    df = pd.DataFrame(rows, columns=columns)
    for c in df.columns:
        if df[c].dtype == object:
            df[c] = df[c].map(lambda v: None if v is None else str(v))
    pq = path_csv.with_suffix(".parquet")
    df.to_parquet(pq, index=False)
    out.append(pq)
    return out


def wheel_maxima(run) -> list[dict]:
    """Per wheel, the maxima of the raw (unfiltered, unaveraged) signals and where they occur.

    Returns one dict per wheel: ``wheel``, ``q_max`` [N], ``s_q_max`` [m], ``y_abs_max`` [N],
    ``s_y_abs_max`` [m], ``yq_max`` [-] (conventions' sign: + = flanging), ``s_yq_max`` [m]; ``s`` is the
    position of the wheel itself (car-body centre distance + the wheel's x offset).
    """
    out = []
    if run.Q is None or run.Y is None:
        return out
    s = run.s if run.s is not None else np.arange(run.n) / run.fs * (run.speed or 0.0)
    xo = run.wheel_x_offset if run.wheel_x_offset is not None else np.zeros(len(run.wheel_labels))
    for i, lab in enumerate(run.wheel_labels):
        q = run.Q[i]
        y = run.Y[i]
        sgn = 1.0 if lab.upper().endswith("L") else -1.0
        with np.errstate(divide="ignore", invalid="ignore"):
            yq = np.where(q > 0, sgn * y / q, np.nan)
        sw = s + xo[i]
        iq = int(np.nanargmax(q))
        iy = int(np.nanargmax(np.abs(y)))
        iyq = int(np.nanargmax(np.where(np.isfinite(yq), yq, -np.inf)))
        out.append({"wheel": lab, "q_max": float(q[iq]), "s_q_max": float(sw[iq]),
                    "y_abs_max": float(abs(y[iy])), "s_y_abs_max": float(sw[iy]),
                    "yq_max": float(yq[iyq]), "s_yq_max": float(sw[iyq])})
    return out


# ------------------------------------------------------------------------------------------ evaluation views
# The figures and the report read the evaluation results through these two "views" (plain dicts), so that
# they depend on the evaluation modules' JSON (to_dict) shapes in one place only.


def comfort_view(comfort: dict, cc: dict | None = None) -> dict:
    """Plain view of a comfort result for figures and tables.

    Parameters
    ----------
    comfort : dict
        ``ComfortResult.to_dict()`` (also stored as the ``summary`` attribute of ``/comfort``).
    cc : dict, optional
        ``{"time": (m,), label: (3, m)}``: Cc_x, Cc_y, Cc_z per floor point [m/s²] (``ComfortResult``'s
        ``cc_time`` and per-point ``cc_x/y/z``, or ``/comfort/cc_time`` and ``/comfort/cc``).

    Returns
    -------
    dict
        ``points`` (list of dicts: label, x, y, z, n_mv, n_mv_x, n_mv_y, n_mv_z, class), ``class_names``,
        ``thresholds``, ``scale``, ``scale_source``, ``weighting_set``, ``weightings``, ``standard``,
        ``cc_thresholds``, ``cc`` (``{"label", "time", "x", "y", "z"}`` of the floor point with the
        largest N_MV, or None), ``notes``.
    """
    from ridequal.standards import en_12299_2009 as en

    scale = en.get_scale(comfort.get("scale"), "N")
    try:
        cc_scale = en.get_scale(comfort.get("cc_scale"), "Cc")
    except InputError:
        cc_scale = en.get_scale(None, "Cc")
    positions = comfort.get("positions") or {}
    pts = []
    weightings = ""
    for lab, p in comfort["points"].items():
        xyz = positions.get(lab, [math.nan] * 3)
        pts.append({"label": lab, "x": float(xyz[0]), "y": float(xyz[1]), "z": float(xyz[2]),
                    "n_mv": _num(p.get("N_MV")), "n_mv_x": _num(p.get("N_MVx")), "n_mv_y": _num(p.get("N_MVy")),
                    "n_mv_z": _num(p.get("N_MVz")), "class": p.get("class") or "n/a"})
        if not weightings and p.get("weightings"):
            weightings = ", ".join(f"{a}: {w}" for a, w in p["weightings"].items() if w)
    cc_view = None
    if cc is not None and pts:
        worst = max(pts, key=lambda q: -math.inf if not math.isfinite(q["n_mv"]) else q["n_mv"])["label"]
        if worst in cc:
            arr = np.asarray(cc[worst])
            cc_view = {"label": worst, "time": np.asarray(cc["time"]), "x": arr[0], "y": arr[1], "z": arr[2]}
    notes = [f"Comfort scale '{scale['name']}' [{scale.get('confidence', '?')}]: {scale.get('source', '')}."]
    if comfort.get("settling"):
        st = comfort["settling"]
        notes.append(f"Comfort: the first {st.get('discarded_s')} s of the record are not evaluated (weighting "
                     f"filter settling {st.get('settling_time_s', float('nan')):.2f} s); percentile rule: "
                     f"{comfort.get('percentile_rule', '?')}.")
    if comfort.get("weighting_standard"):
        weightings = f"{weightings} ({comfort['weighting_standard']})" if weightings else comfort["weighting_standard"]
    return {"standard": comfort.get("standard", en.STANDARD), "weighting_set": comfort.get("weighting_set"),
            "weightings": weightings, "scale": scale["name"], "scale_source": scale.get("source", ""),
            "class_names": list(scale["labels"]), "thresholds": list(scale["bounds"]),
            "cc_thresholds": tuple(cc_scale["bounds"]), "points": pts, "cc": cc_view, "notes": notes}


def _num(v) -> float:
    return math.nan if v is None else float(v)


def safety_series(result) -> dict | None:
    """``{"grid_s", "yq_2m": {wheel: (m,)}, "sum_y_2m": {wheelset: (m,)}}`` of a SafetyResult."""
    if result is None:
        return None
    return {"grid_s": np.asarray(result.grid_s), "yq_2m": dict(result.yq_2m), "sum_y_2m": dict(result.sum_y_2m)}


def safety_series_from_h5(g) -> dict | None:
    """The same from a ``/safety`` group (see :mod:`ridequal.safety.h5`)."""
    if g is None or "grid_s" not in g:
        return None

    def labels(name):
        return [v.decode() if isinstance(v, bytes) else str(v) for v in g[name][...]] if name in g else []

    grid = np.asarray(g["grid_s"][...], dtype=float)
    yq = dict(zip(labels("wheel_labels"), np.asarray(g["yq_2m"][...]), strict=False)) if "yq_2m" in g else {}
    sy = dict(zip(labels("wheelset_labels"), np.asarray(g["sum_y_2m"][...]), strict=False)) if "sum_y_2m" in g else {}
    return {"grid_s": grid, "yq_2m": yq, "sum_y_2m": sy}


def _is(name: str, kind: str) -> bool:
    n = name.replace(" ", "").lower()
    return {"yq": n in ("y/q", "(y/q)2m"), "sumy": n in ("sumy", "σy", "(σy)2m"), "q": n == "qmax"}[kind]


def safety_view(safety: dict, series: dict | None = None) -> dict:
    """Plain view of a safety result for figures and tables.

    Parameters
    ----------
    safety : dict
        ``SafetyResult.to_dict()`` (also the ``result_json`` attribute of ``/safety``).
    series : dict, optional
        2 m sliding means (:func:`safety_series` or :func:`safety_series_from_h5`).

    Returns
    -------
    dict
        ``standard``, ``category``, ``passed``, ``criteria`` (list of dicts: criterion, item, value,
        limit, unit, passed (None when informative), s, statistic), ``events``, ``yq_limit``,
        ``q_limit`` [N], ``sum_y_limits`` [N], ``yq_2m`` ``{wheel: (s, v)}``, ``sum_y_2m``
        ``{wheelset number: (s, v)}``, ``max_yq`` ``{value, wheel, s, limit}``, ``max_sum_y``
        ``{value (= |(ΣY)2m| [N]), signed_value (+ = left), wheelset, s, limit}``, ``max_q`` ``{value, wheel, s, limit}``, ``notes``.
    """
    rows = []
    for c in safety.get("criteria", []):
        item = str(c.get("where", ""))
        if c.get("zone") not in (None, ""):
            item += f" zone {c['zone']}"
        rows.append({"criterion": c["name"], "item": item, "where": c.get("where"), "value": c.get("value"),
                     "limit": c.get("limit"), "unit": c.get("unit", ""),
                     "passed": None if c.get("informative") else c.get("pass"), "s": c.get("s"),
                     "statistic": c.get("method") or c.get("statistic", ""),
                     "confidence": c.get("confidence")})

    def lim(kind):
        v = [r["limit"] for r in rows if _is(r["criterion"], kind) and r["limit"] is not None]
        return float(min(v)) if v else None

    yq_limit, q_limit = lim("yq"), lim("q")
    sy_lims: dict[str, float] = {}
    for r in rows:
        if _is(r["criterion"], "sumy") and r["limit"] is not None:
            sy_lims[str(r["where"])] = min(sy_lims.get(str(r["where"]), math.inf), float(r["limit"]))
    sum_y_limits = [sy_lims[k] for k in sorted(sy_lims, key=lambda k: int(k) if str(k).isdigit() else 0)] or None
    yq_2m = sum_y_2m = None
    max_yq = max_sum_y = max_q = None
    if series is not None and len(series.get("grid_s", [])):
        g = series["grid_s"]
        yq_2m = {lab: (g, np.asarray(v)) for lab, v in series["yq_2m"].items()}
        sum_y_2m = {int(k) if str(k).isdigit() else k: (g, np.asarray(v)) for k, v in series["sum_y_2m"].items()}
        best = None
        for lab, (_, v) in yq_2m.items():
            if np.any(np.isfinite(v)):
                j = int(np.nanargmax(v))
                if best is None or v[j] > best[0]:
                    best = (float(v[j]), lab, float(g[j]))
        if best:
            max_yq = {"value": best[0], "wheel": best[1], "s": best[2], "limit": yq_limit,
                      "statistic": "maximum of (Y/Q)2m"}
        best = None
        for k, (_, v) in sum_y_2m.items():
            if np.any(np.isfinite(v)):
                j = int(np.nanargmax(np.abs(v)))
                if best is None or abs(v[j]) > abs(best[0]):
                    best = (float(v[j]), k, float(g[j]))
        if best:
            # value as the statistic says, |(ΣY)2m| (comparable with the limit); the sign (+ = left) apart
            max_sum_y = {"value": abs(best[0]), "signed_value": best[0], "wheelset": str(best[1]), "s": best[2],
                         "limit": sy_lims.get(str(best[1])), "statistic": "maximum of |(ΣY)2m|"}
    qrows = [r for r in rows if _is(r["criterion"], "q") and r["value"] is not None]
    if qrows:
        r = max(qrows, key=lambda r: r["value"])
        max_q = {"value": r["value"], "wheel": r["where"], "s": r["s"], "limit": r["limit"],
                 "statistic": r["statistic"]}
    if max_yq is None:
        yrows = [r for r in rows if _is(r["criterion"], "yq") and r["value"] is not None]
        if yrows:
            r = max(yrows, key=lambda r: r["value"])
            max_yq = {"value": r["value"], "wheel": r["where"], "s": r["s"], "limit": r["limit"],
                      "statistic": r["statistic"]}
    passed = safety.get("passed")
    return {"standard": safety.get("standard"), "edition": safety.get("edition"), "category": safety.get("category"),
            "passed": bool(passed) if passed is not None else all(r["passed"] is not False for r in rows),
            "criteria": rows, "events": list(safety.get("events", [])), "yq_limit": yq_limit, "q_limit": q_limit,
            "sum_y_limits": sum_y_limits, "yq_2m": yq_2m, "sum_y_2m": sum_y_2m, "max_yq": max_yq,
            "max_sum_y": max_sum_y, "max_q": max_q, "notes": list(safety.get("notes", []))}


# ------------------------------------------------------------------------------------------ the job


def apply_points(vehicle, labels: list[str], positions: np.ndarray, points_path=None):
    """Replace the vehicle's floor measuring points (``[floor.points]``) by the given ones.

    The changed definition is what the run file stores (``/vehicle``) and hashes (``vehicle_sha256``).
    """
    pts = {lab: [float(v) for v in p] for lab, p in zip(labels, positions, strict=False)}
    try:
        if "floor" in vehicle.to_dict():
            vehicle.set("floor.points", pts)
        else:
            data = vehicle.to_dict()
            data["floor"] = {"points": pts}
            vehicle = type(vehicle).from_dict(data, path=vehicle.path)
    except InputError as e:
        raise InputError(f"the floor points do not fit the vehicle: {e.message}", file=points_path) from None
    return vehicle


def track_arrays(track) -> dict:
    """Track geometry of a :class:`ridequal.track.Track` as the plain dict the figures take."""
    name = getattr(track, "name", None) or (Path(track.path).stem if getattr(track, "path", None) else "track")
    if name == "track" and getattr(track, "path", None):  # a generic file name: use its folder's
        name = Path(track.path).resolve().parent.name or name
    d = {"name": name, "s": np.asarray(track.s), "curvature": np.asarray(track.curvature),
         "cant": np.asarray(track.cant)}
    for k in ("vert_left", "vert_right", "lat_left", "lat_right", "line_speed"):
        v = getattr(track, k, None)
        d[k] = None if v is None else np.asarray(v)
    return d


def track_from_run(run, h5=None) -> dict | None:
    """Track geometry under the car-body centre as stored by the simulator (``/track/curvature``,
    ``/track/cant_angle``), for reports rebuilt without the track file. Cant from the angle with
    2·b0 = 1.5 m: cant = 1.5·sin(φ) [m]."""
    if h5 is None or "track" not in h5 or "curvature" not in h5["track"] or run.s is None:
        return None
    g = h5["track"]
    kappa = np.asarray(g["curvature"][...], dtype=float)
    if kappa.shape != run.s.shape:
        return None
    cant = 1.5 * np.sin(np.asarray(g["cant_angle"][...], dtype=float)) if "cant_angle" in g else None
    return {"name": _track_name(run.attrs.get("track_file")), "s": run.s, "curvature": kappa,
            "cant": cant}


def _verdict_rows(sview: dict) -> list[dict]:
    """One governing row per criterion: the failing row with the largest value/limit, else the largest."""
    by: dict[str, list[dict]] = {}
    for r in sview.get("criteria", []):
        by.setdefault(r["criterion"], []).append(r)
    out = []
    for name, rows in by.items():
        def ratio(r):
            v, lim = r.get("value"), r.get("limit")
            if v is None or lim is None or not lim:
                return -math.inf if v is None else abs(v)
            return abs(v) / abs(lim)
        fails = [r for r in rows if r.get("passed") is False]
        gov = max(fails or rows, key=ratio)
        where = ""
        if gov.get("s") is not None and math.isfinite(gov["s"]):
            where = f"s = {gov['s']:.1f} m"
        out.append({"criterion": name, "item": gov.get("item", ""), "value": gov.get("value"),
                    "limit": gov.get("limit"), "unit": gov.get("unit", ""), "passed": gov.get("passed"),
                    "where": where, "n_rows": len(rows), "n_failed": len(fails)})
    return out


def summarise(run, cview: dict | None, sview: dict | None, *, track_name: str = "", files: dict | None = None,
              timings: dict | None = None) -> dict:
    """The plain per-run summary (``JobResult.summary``, ``summary.json``, ``ridequal run --json``).

    Keys: ``ridequal_version``, ``track`` (name, file, sha256, s_from, s_to), ``vehicle`` (name,
    sha256), ``speed`` (m_s, km_h), ``comfort`` (standard, weighting_set, weightings, scale,
    scale_source, n_mv_min, n_mv_min_point, n_mv_max, n_mv_max_point, class_best, class_worst, points
    {label: {n_mv, class}}), ``safety`` (standard, category, max_yq / max_sum_y / max_q {value, item or
    wheel, s, limit}, n_events), ``verdicts`` (one per criterion: criterion, item, value, limit, unit,
    passed, where), ``passed`` (bool: every criterion passed), ``files``, ``timings``.
    """
    a = run.attrs
    speed = float(run.speed) if run.speed is not None else float("nan")
    s = run.s if run.s is not None else np.array([math.nan, math.nan])
    out: dict[str, Any] = {
        "ridequal_version": __version__,
        "track": {"name": track_name or _track_name(a.get("track_file")), "file": a.get("track_file"),
                  "sha256": a.get("track_sha256"), "s_from": float(s[0]), "s_to": float(s[-1])},
        "vehicle": {"name": a.get("vehicle_name"), "sha256": a.get("vehicle_sha256")},
        "speed": {"m_s": speed, "km_h": speed * 3.6},
    }
    passed = True
    verdicts: list[dict] = []
    if cview is not None:
        pts = [p for p in cview["points"] if math.isfinite(p["n_mv"])]
        order = {c: i for i, c in enumerate(cview["class_names"])}
        c = {"standard": cview["standard"], "weighting_set": cview["weighting_set"],
             "weightings": cview["weightings"], "scale": cview["scale"], "scale_source": cview["scale_source"],
             "points": {p["label"]: {"n_mv": p["n_mv"], "class": p["class"]} for p in cview["points"]}}
        if pts:
            lo = min(pts, key=lambda p: p["n_mv"])
            hi = max(pts, key=lambda p: p["n_mv"])
            c.update(n_mv_min=lo["n_mv"], n_mv_min_point=lo["label"], n_mv_max=hi["n_mv"],
                     n_mv_max_point=hi["label"],
                     class_best=min((p["class"] for p in pts), key=lambda k: order.get(k, 99)),
                     class_worst=max((p["class"] for p in pts), key=lambda k: order.get(k, -1)))
        out["comfort"] = c
    if sview is not None:
        sm = {"standard": sview["standard"], "edition": sview.get("edition"), "category": sview["category"],
              "n_events": len(sview.get("events", []))}
        for key in ("max_yq", "max_sum_y", "max_q"):
            if sview.get(key) is not None:
                sm[key] = sview[key]
        out["safety"] = sm
        verdicts = _verdict_rows(sview)
        passed = bool(sview["passed"]) and all(v["passed"] is not False for v in verdicts)
    out["verdicts"] = verdicts
    out["passed"] = passed
    out["files"] = dict(files or {})
    out["timings"] = dict(timings or {})
    return out


def _track_name(track_file) -> str:
    """Name of a track from its file path: the stem, or the folder's name for a generic ``track.csv``."""
    if not track_file:
        return "track"
    p = Path(str(track_file))
    return p.parent.name if p.stem == "track" and p.parent.name else p.stem


def _source_text(run, run_file_name: str = RUN_FILE) -> str:
    return f"ridequal {run.attrs.get('ridequal_version', __version__)} run {run_file_name}"


def write_outputs(folder: Path, run, comfort_result, safety_result, *, cview, sview, summary: dict,
                  track: dict | None, wheelset: int = 1, figures: bool = True, report: bool = True,
                  timings: dict | None = None) -> list[Path]:
    """Write JSON, tables, figures and the report of one run into ``folder`` (a staging folder)."""
    from ridequal.io.jsonout import dumps
    from ridequal.report.build import make_figures, report_document
    from ridequal.report.html import write_report

    timings = timings if timings is not None else {}
    written: list[Path] = []
    tables = folder / "tables"
    tables.mkdir(parents=True, exist_ok=True)
    comfort_dict = comfort_result.to_dict() if comfort_result is not None else None
    safety_dict = safety_result.to_dict() if safety_result is not None else None
    if comfort_result is not None:
        from ridequal.comfort import write_tables as write_comfort_tables

        written += write_comfort_tables(comfort_result, tables)
        moved = tables / "comfort.json"
        if moved.exists():
            moved.unlink()
            written.remove(moved)
        (folder / "comfort.json").write_text(dumps(comfort_dict, indent=1), encoding="utf-8")
        written.append(folder / "comfort.json")
    if safety_result is not None:
        (folder / "safety.json").write_text(dumps(safety_dict, indent=1), encoding="utf-8")
        written.append(folder / "safety.json")
        rows = [[r["criterion"], r.get("item"), r.get("statistic"), r.get("value"), r.get("limit"), r.get("unit"),
                 r.get("s"), r.get("passed")] for r in sview["criteria"]]
        written += write_table(tables / "safety_criteria.csv",
                               ["criterion", "item", "statistic", "value", "limit", "unit", "s_m", "passed"], rows)
        from ridequal.report.build import _events_table

        cols, ev_rows = _events_table(sview.get("events", []))
        written += write_table(tables / "safety_events.csv", cols or ["criterion"], ev_rows)
    wm = wheel_maxima(run)
    if wm:
        cols = list(wm[0])
        written += write_table(tables / "wheels.csv", cols, [[w[c] for c in cols] for w in wm])
    written += _csv_to_parquet(tables, exclude={p for p in written if p.suffix == ".parquet"})
    figs: list[dict] = []
    if figures or report:
        t = time.perf_counter()
        figs = make_figures(run, cview, sview, track, wheelset=wheelset, source=_source_text(run))
        timings["figures"] = time.perf_counter() - t
        if figures:
            fdir = folder / "figures"
            fdir.mkdir(exist_ok=True)
            for f in figs:
                p = fdir / f"{f['name']}.png"
                p.write_bytes(f["png"])
                written.append(p)
    if report:
        t = time.perf_counter()
        doc = report_document(run, cview, sview, summary, figs, wheel_max=wm)
        written.append(write_report(folder / REPORT_FILE, doc))
        timings["report"] = time.perf_counter() - t
    (folder / "summary.json").write_text(dumps(summary, indent=1), encoding="utf-8")
    written.append(folder / "summary.json")
    return written


def _csv_to_parquet(folder: Path, exclude=()) -> list[Path]:
    """A Parquet copy of every CSV table in ``folder`` that has none yet, when pyarrow is importable."""
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        return []
    import pandas as pd

    out = []
    for p in sorted(folder.glob("*.csv")):
        pq = p.with_suffix(".parquet")
        if pq.exists() or pq in exclude:
            continue
        try:
            df = pd.read_csv(p)
        except pd.errors.EmptyDataError:
            continue
        df.to_parquet(pq, index=False)
        out.append(pq)
    return out


def evaluate(run, *, standard: str = "en14363-2016", category: str = "coach", track=None,
             weighting_set: str = "en12299", scale: str | None = None, q0=None, timings: dict | None = None,
             comfort: bool = True, safety: bool = True):
    """Comfort of every floor point and safety of every wheel of a run; returns (comfort, safety) results.

    Either is None when the run lacks its data (no floor accelerations, no wheel forces) or when it was
    not asked for (``comfort=False``, ``safety=False``).
    """
    do_comfort, do_safety = comfort, safety
    timings = timings if timings is not None else {}
    comfort = safety = None
    if do_comfort and run.floor_acc is not None:
        from ridequal.comfort import evaluate_comfort, from_run

        t = time.perf_counter()
        try:
            comfort = evaluate_comfort(from_run(run), weighting_set=weighting_set, scale=scale)
        except InputError as e:
            if not e.message.startswith("the record is") or run.s is None or not len(run.s):
                raise
            # too short a simulated stretch: say which stretch, and what to do about it
            v = f" at {3.6 * run.speed:.1f} km/h" if run.speed else ""
            raise InputError(f"comfort of the simulated stretch s = {float(run.s[0]):.1f} .. {float(run.s[-1]):.1f} m"
                             f"{v}: {e.message}; simulate a longer stretch (--from/--to)", file=e.file) from None
        timings["comfort"] = time.perf_counter() - t
    if do_safety and run.Q is not None:
        from ridequal.safety import evaluate_safety
        from ridequal.safety import from_run as forces_from_run

        t = time.perf_counter()
        forces = forces_from_run(run)
        if q0 is None:
            q0 = run.extra.get("/wheels/Q0") if run.extra else None
        if q0 is not None and forces.Q0 is None:
            forces.Q0 = np.asarray(q0, dtype=float).reshape(-1)
        safety = evaluate_safety(forces, standard=standard, category=category, track=track, speed=run.speed)
        timings["safety"] = time.perf_counter() - t
    return comfort, safety


def cc_series(comfort_result) -> dict | None:
    """``{"time": cc_time, label: (3, m)}`` of a ComfortResult's floor points (for :func:`comfort_view`)."""
    if comfort_result is None:
        return None
    out = {"time": np.asarray(comfort_result.cc_time)}
    for lab, p in comfort_result.points.items():
        if p.place == "P":
            out[lab] = np.vstack([p.cc_x, p.cc_y, p.cc_z])
    return out


def run_job(track_path=None, vehicle_path=None, speed=None, points_path=None, standard="en14363-2016",
            category="coach", out_dir=None, progress=None, *, s_from=None, s_to=None, wheelset=1,
            weighting_set="en12299", scale=None, figures=True, report=True, log=None,
            **sim_options) -> JobResult:
    """Simulate, evaluate comfort and safety, write run file, tables, figures and report into one folder.

    Parameters
    ----------
    track_path : path-like, optional
        Track CSV; None: the bundled sample line (:func:`ridequal.track.sample_line_path`).
    vehicle_path : path-like, optional
        Vehicle definition (TOML); None: the bundled coach.
    speed : float, optional
        Running speed [m/s]; None: the track's line speed (lowest over the run), else 85 km/h
        (:func:`ridequal.simulation.run.default_speed`).
    points_path : path-like, optional
        CSV of floor points (``label,x,y,z`` [m], :func:`read_points`) replacing the vehicle's.
    standard, category : str
        Running-safety standard and edition, vehicle category (``ridequal.safety.evaluate_safety``).
    out_dir : path-like, optional
        Output folder; default :func:`default_out_dir` under ``./ridequal-out``.
    progress : callable, optional
        ``progress(done, total)`` of the simulation [simulated s].
    s_from, s_to : float, optional
        Stretch of the track for the car-body centre [m].
    wheelset : int
        Wheelset whose wheel forces are drawn (1 = leading).
    weighting_set, scale : str
        Comfort weighting set and N scale (``ridequal.comfort.evaluate_comfort``).
    figures, report : bool
        Write the figures / the HTML report.
    log : callable, optional
        ``log(message)`` for stage messages (the library never prints).
    **sim_options
        Passed to :func:`ridequal.simulation.simulate` (``friction``, ``fs_out``, ``dt``, ``settings``…).

    Returns
    -------
    JobResult

    Raises
    ------
    InputError
        Bad input (names the file); nothing is written.
    """
    from ridequal.simulation import simulate
    from ridequal.track import read_track, sample_line_path
    from ridequal.vehicle import default_vehicle_path, load_vehicle

    say = log or (lambda m: None)
    timings: dict[str, float] = {}
    t_start = time.perf_counter()
    if speed is not None:
        speed = float(speed)
        if not math.isfinite(speed) or speed <= 0:
            raise InputError(f"speed must be a positive number of m/s, got {speed}", column="speed")
    if wheelset < 1:
        raise InputError(f"wheelset must be ≥ 1, got {wheelset}", column="wheelset")
    from ridequal.safety import CATEGORIES, resolve_standard

    resolve_standard(standard)  # unknown names fail now, not after the simulation
    if category not in CATEGORIES:
        raise InputError(f"unknown vehicle category {category!r}; expected one of {', '.join(CATEGORIES)}",
                         column="category")
    if weighting_set is not None or scale is not None:
        from ridequal.filters.design import canonical_set
        from ridequal.standards import en_12299_2009 as en

        canonical_set(weighting_set)
        en.get_scale(scale, "N")
    bundled_track = track_path is None
    track_path = Path(track_path) if track_path is not None else sample_line_path()
    track = read_track(track_path)
    speed_source = "given"
    if speed is None:
        from ridequal.simulation.run import default_speed

        speed, speed_source = default_speed(track, s_from, s_to)
    vehicle_path = Path(vehicle_path) if vehicle_path is not None else default_vehicle_path()
    vehicle = load_vehicle(vehicle_path)
    points_info = None
    if points_path is not None:
        from ridequal.runfile import file_sha256

        labels, positions = read_points(points_path)
        vehicle = apply_points(vehicle, labels, positions, points_path)
        points_info = {"file": str(points_path), "sha256": file_sha256(points_path), "n_points": len(labels)}
    n_ws = len(getattr(vehicle, "wheelsets", {}) or {}) or None
    if n_ws is not None and wheelset > n_ws:
        raise InputError(f"wheelset {wheelset} does not exist; the vehicle has {n_ws}", column="wheelset")
    tr = track_arrays(track)
    out = Path(out_dir) if out_dir is not None else default_out_dir(tr["name"], speed, s_from, s_to)
    from ridequal.io.atomic import check_output_target

    check_output_target(out, folder=True)  # before the simulation, not after it
    job_settings = {"standard": standard, "category": category, "weighting_set": weighting_set,
                    "scale": scale, "points": points_info, "vehicle_file": str(vehicle_path),
                    "report_wheelset": wheelset}
    if bundled_track:  # said once every input is known to be good, so that an error stays one line
        say(f"No TRACK given: running the bundled sample line {track_path}.")
    say(f"simulating {vehicle.name} over {track_path} at {speed * 3.6:.1f} km/h ({speed:.3f} m/s)"
        + ("" if speed_source == "given" else f": {speed_source}"))
    t = time.perf_counter()
    run = simulate(track, vehicle, speed, s_from=s_from, s_to=s_to, progress=progress, **sim_options)
    timings["simulation"] = time.perf_counter() - t
    return process_run(run, out, track=track, standard=standard, category=category, weighting_set=weighting_set,
                       scale=scale, wheelset=wheelset, figures=figures, report=report, log=log,
                       job_settings=job_settings, timings=timings, t_start=t_start)


def process_run(run, out_dir, *, track=None, standard="en14363-2016", category="coach", weighting_set="en12299",
                scale=None, wheelset=1, figures=True, report=True, log=None, job_settings=None,
                timings=None, t_start=None) -> JobResult:
    """Evaluate a run and publish run file, tables, figures and report into ``out_dir`` (staged).

    The part of :func:`run_job` after the simulation; also usable for a measured or external
    :class:`~ridequal.runfile.RunData`. Parameters as in :func:`run_job`; ``track`` is a
    :class:`ridequal.track.Track` (or None: no track panels, safety without test zones);
    ``job_settings`` is stored under ``settings["job"]`` in the run file.
    """
    from ridequal.io.atomic import StagedDir
    from ridequal.io.jsonout import dumps
    from ridequal.runfile import write_run

    say = log or (lambda m: None)
    timings = timings if timings is not None else {}
    t_start = time.perf_counter() if t_start is None else t_start
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("the output folder exists as a file", file=out)
    removed = clean_stale_staging(out)
    if removed:
        say(f"removed {len(removed)} stale staging folder(s) of killed runs: {', '.join(p.name for p in removed)}")
    tr = track_arrays(track) if track is not None else None
    sim_wall = run.attrs.pop("wall_time", None)  # a measurement, not an input: kept out of the file
    settings = dict(run.attrs.get("settings") or {})
    settings["job"] = dict(job_settings or {"standard": standard, "category": category,
                                            "weighting_set": weighting_set, "scale": scale})
    run.attrs["settings"] = settings
    say("evaluating comfort and running safety")
    comfort, safety = evaluate(run, standard=standard, category=category, track=track,
                               weighting_set=weighting_set, scale=scale, timings=timings)
    cview = comfort_view(comfort.to_dict(), cc_series(comfort)) if comfort is not None else None
    sview = safety_view(safety.to_dict(), safety_series(safety)) if safety is not None else None
    with StagedDir(out, last=(RUN_FILE,)) as stage, _JobLock(stage.path) as lock:
        t = time.perf_counter()
        run_path = stage.path / RUN_FILE
        write_run(run_path, run, settings)
        _add_result_groups(run_path, comfort, safety)
        import h5py

        with h5py.File(run_path, "r") as f:  # identity as written (version, creation time)
            for k in ("ridequal_version", "created"):
                v = f.attrs[k]
                run.attrs[k] = v.decode() if isinstance(v, bytes) else str(v)
        timings["write"] = time.perf_counter() - t
        files = {"out_dir": str(out), "run_file": str(out / RUN_FILE),
                 "report": str(out / REPORT_FILE) if report else None}
        name = tr["name"] if tr else _track_name(run.attrs.get("track_file"))
        summary = summarise(run, cview, sview, track_name=name, files=files)
        say("writing tables, figures and the report")
        written = write_outputs(stage.path, run, comfort, safety, cview=cview, sview=sview, summary=summary,
                                track=tr, wheelset=wheelset, figures=figures, report=report, timings=timings)
        timings["total"] = time.perf_counter() - t_start
        if sim_wall is not None:
            timings["simulation_kernel"] = float(sim_wall)
        summary["timings"] = dict(timings)
        (stage.path / "summary.json").write_text(dumps(summary, indent=1), encoding="utf-8")
        rel = sorted({p.relative_to(stage.path) for p in written} | {Path(RUN_FILE)})
        lock.release()
        _normal_permissions(stage.path)
    timings["total"] = time.perf_counter() - t_start
    return JobResult(out_dir=out, run_file=out / RUN_FILE, report=(out / REPORT_FILE) if report else None,
                     summary=summary, comfort=comfort.to_dict() if comfort is not None else {},
                     safety=safety.to_dict() if safety is not None else {}, files=rel, timings=timings)


def _normal_permissions(folder: Path) -> None:
    """Give staged files the usual mode (0666 & ~umask): temporary files are created 0600."""
    mask = os.umask(0)
    os.umask(mask)
    for p in folder.rglob("*"):
        with contextlib.suppress(OSError):
            p.chmod((0o777 if p.is_dir() else 0o666) & ~mask)


def _add_result_groups(run_path: Path, comfort, safety) -> None:
    import h5py

    with h5py.File(run_path, "a") as f:
        if comfort is not None:
            from ridequal.comfort import write_comfort_group

            write_comfort_group(f, comfort)
        if safety is not None:
            from ridequal.safety import write_safety_group

            write_safety_group(f, safety)


# ------------------------------------------------------------------------------------------ from a run file


@dataclasses.dataclass
class LoadedRun:
    """A run file with its evaluation results, as the report and compare commands need them."""

    path: Path
    run: Any
    comfort: dict | None
    safety: dict | None
    cview: dict | None
    sview: dict | None
    track: dict | None
    evaluated: list[str]  # which evaluations were (re)computed rather than read from the file


def load_run_results(path, *, standard: str | None = None, category: str | None = None, track_path=None,
                     weighting_set: str | None = None, scale: str | None = None) -> LoadedRun:
    """Read a run file and its ``/comfort`` and ``/safety`` results; evaluate what is missing.

    A stored result is used when present and when the requested standard/category/weighting set/scale
    (None = as stored) match it; otherwise that evaluation is recomputed from the run's signals. The
    track geometry comes from ``track_path``, else from the run's ``track_file`` when it exists with the
    recorded sha256, else from the run file's ``/track/curvature`` (under the car-body centre).
    """
    from ridequal.runfile import file_sha256, open_run_h5, read_run

    path = Path(path)
    run = read_run(path, parts=("floor", "wheels", "wheelsets"))
    run.attrs["_path"] = str(path)
    job = (run.attrs.get("settings") or {}).get("job", {}) if isinstance(run.attrs.get("settings"), dict) else {}
    evaluated: list[str] = []
    comfort = safety = None
    cc = series = None
    track_geom = None
    track_obj = None
    if track_path is not None:
        from ridequal.track import read_track

        track_obj = read_track(track_path)
    else:
        tf = run.attrs.get("track_file")
        if tf and Path(tf).is_file() and file_sha256(tf) == run.attrs.get("track_sha256"):
            from ridequal.track import read_track

            with contextlib.suppress(InputError):
                track_obj = read_track(tf)
    with open_run_h5(path) as f:
        if "comfort" in f and "summary" in f["comfort"].attrs:
            d = json.loads(_attr_text(f["comfort"].attrs["summary"]))
            if (weighting_set in (None, d.get("weighting_set"))) and (scale in (None, d.get("scale"))):
                comfort = d
                g = f["comfort"]
                if "cc" in g and "cc_time" in g and "labels" in g:
                    labs = [_attr_text(v) for v in g["labels"][...]]
                    arr = np.asarray(g["cc"][...])
                    cc = {"time": np.asarray(g["cc_time"][...])}
                    cc.update({lab: arr[i] for i, lab in enumerate(labs)})
        if "safety" in f and "result_json" in f["safety"].attrs:
            d = json.loads(_attr_text(f["safety"].attrs["result_json"]))
            if standard in (None, d.get("standard")) and category in (None, d.get("category")):
                safety = d
                series = safety_series_from_h5(f["safety"])
        q0 = np.asarray(f["wheels/Q0"][...], dtype=float) if "wheels" in f and "Q0" in f["wheels"] else None
        if track_obj is None:
            track_geom = track_from_run(run, f)
    if comfort is None and run.floor_acc is not None:
        res, _ = evaluate(run, weighting_set=weighting_set or job.get("weighting_set") or "en12299",
                          scale=scale or job.get("scale"), safety=False)
        comfort, cc = res.to_dict(), cc_series(res)
        evaluated.append("comfort")
    if safety is None and run.Q is not None:
        run.extra = dict(run.extra or {})
        _, res = evaluate(run, standard=standard or job.get("standard") or "en14363-2016",
                          category=category or job.get("category") or "coach", track=track_obj, q0=q0,
                          comfort=False)
        safety, series = res.to_dict(), safety_series(res)
        evaluated.append("safety")
    cview = comfort_view(comfort, cc) if comfort is not None else None
    sview = safety_view(safety, series) if safety is not None else None
    geom = track_arrays(track_obj) if track_obj is not None else track_geom
    return LoadedRun(path=path, run=run, comfort=comfort, safety=safety, cview=cview, sview=sview, track=geom,
                     evaluated=evaluated)


def _attr_text(v) -> str:
    return v.decode("utf-8") if isinstance(v, bytes) else str(v)


def rebuild_report(run_path, out_path=None, *, standard=None, category=None, track_path=None, wheelset: int = 1,
                   weighting_set=None, scale=None) -> tuple[Path, dict, LoadedRun]:
    """Rebuild the HTML report of a run file; returns (report path, summary, loaded run).

    ``out_path`` defaults to ``report.html`` beside the run file. Written atomically.
    """
    from ridequal.report.build import make_figures, report_document
    from ridequal.report.html import write_report

    lr = load_run_results(run_path, standard=standard, category=category, track_path=track_path,
                          weighting_set=weighting_set, scale=scale)
    out = Path(out_path) if out_path is not None else Path(run_path).with_name(REPORT_FILE)
    from ridequal.io.atomic import check_output_target

    check_output_target(out)  # before the evaluation
    if out.exists() and out.is_dir():
        raise InputError("the report path is a folder; expected an .html file name", file=out)
    name = lr.track["name"] if lr.track and lr.track.get("name") != "track" else _track_name(
        lr.run.attrs.get("track_file"))
    summary = summarise(lr.run, lr.cview, lr.sview, track_name=name,
                        files={"run_file": str(run_path), "report": str(out)})
    summary["evaluated_now"] = lr.evaluated
    figs = make_figures(lr.run, lr.cview, lr.sview, lr.track, wheelset=wheelset,
                        source=_source_text(lr.run, Path(run_path).name))
    doc = report_document(lr.run, lr.cview, lr.sview, summary, figs, wheel_max=wheel_maxima(lr.run))
    if lr.evaluated:
        doc["notes"].append(f"Evaluated when the report was built (not stored in the run file): "
                            f"{', '.join(lr.evaluated)}.")
    write_report(out, doc)
    return out, summary, lr
