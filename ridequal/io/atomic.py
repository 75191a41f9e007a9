"""Atomic output: files and whole output folders appear complete or not at all.

A file is written to a temporary name in the same folder and renamed over the target only when the
writer finished without error (``os.replace`` is atomic on POSIX within one file system). An output
folder is staged the same way: every file goes into a hidden sibling staging folder, and is moved into
place when the command succeeded; on any error (or Ctrl-C) the staging folder is removed.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike):
    """Yield a temporary path beside ``target``; rename it onto ``target`` on success.

    The temporary name starts with ``.`` and ends with ``.part`` so that it never looks complete.
    On any exception the temporary file is deleted and the exception propagates.
    """
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


@contextlib.contextmanager
def atomic_open(target: str | os.PathLike, mode: str = "w", **kwargs):
    """Open a temporary file beside ``target`` for writing; rename it onto ``target`` on success."""
    with atomic_path(target) as tmp:
        with open(tmp, mode, **kwargs) as fh:
            yield fh


class StagedDir:
    """Stage the outputs of a command in a hidden sibling folder; publish them all on success.

    Use as a context manager::

        with StagedDir(out) as stage:
            write_csv(stage.path / "comfort.csv")
        # here every file is in ``out``; on error nothing new is in ``out``

    Files are moved into ``out`` one by one with ``os.replace``; the run file (if any) should be the
    last one published, so callers can pass ``last=("run.h5",)``.
    """

    def __init__(self, target: str | os.PathLike, last: tuple[str, ...] = ()):
        self.target = Path(target)
        self.last = tuple(last)
        self.path: Path | None = None

    def __enter__(self) -> "StagedDir":
        parent = self.target.parent if str(self.target.parent) else Path(".")
        parent.mkdir(parents=True, exist_ok=True)
        self.path = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.", suffix=".staging", dir=parent))
        return self

    def __exit__(self, exc_type, exc, tb):
        assert self.path is not None
        try:
            if exc_type is None:
                self._publish()
        finally:
            shutil.rmtree(self.path, ignore_errors=True)
        return False

    def _publish(self) -> None:
        assert self.path is not None
        self.target.mkdir(parents=True, exist_ok=True)
        files = sorted(p for p in self.path.rglob("*") if p.is_file())
        files.sort(key=lambda p: p.name in self.last)
        for src in files:
            dst = self.target / src.relative_to(self.path)
            dst.parent.mkdir(parents=True, exist_ok=True)
            os.replace(src, dst)
