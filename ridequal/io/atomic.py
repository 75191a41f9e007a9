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

from ridequal.errors import InputError


class OutputPathError(InputError, OSError):
    """The output cannot be created where asked (a folder in the way, no permission, ...).

    An :class:`InputError` (the CLI prints one line naming the target, exit 2) that is also an
    :class:`OSError`, so that callers that tolerate unwritable locations (``except OSError``) still do.
    """


def _file_mode() -> int:
    """The mode a new file gets from ``open()`` under the current umask (0666 & ~umask)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _why(folder: Path, e: OSError) -> str:
    """Why ``folder`` cannot be created: a file in the way, or the system's reason."""
    for p in (folder, *folder.parents):
        if p.exists():
            return f"'{p}' is a file, not a folder" if not p.is_dir() else (e.strerror or str(e))
    return e.strerror or str(e)


def check_output_target(target: str | os.PathLike, folder: bool = False) -> Path:
    """Check, before any work is done, that ``target`` can be written; creates nothing.

    Parameters
    ----------
    target : path-like
        The file (``folder=False``) or output folder (``folder=True``) a command will write.
    folder : bool
        Whether ``target`` is an output folder.

    Raises
    ------
    OutputPathError
        Naming the target: a folder where a file is wanted (or the reverse), a file in the way of a
        parent folder, or a location that is not writable.
    """
    target = Path(target)
    if target.exists():
        if folder and not target.is_dir():
            raise OutputPathError("is a file; expected an output folder", file=target)
        if not folder and target.is_dir():
            raise OutputPathError("is a folder; expected the name of a file to write", file=target)
    parent = target if folder and target.exists() else target.parent
    for p in (parent, *parent.parents):
        if p.exists():
            if not p.is_dir():
                raise OutputPathError(f"cannot write here: '{p}' is a file, not a folder", file=target)
            if not os.access(p, os.W_OK | os.X_OK):
                raise OutputPathError(f"cannot write here: '{p}' is not writable", file=target)
            break
    return target


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike):
    """Yield a temporary path beside ``target``; rename it onto ``target`` on success.

    The temporary name starts with ``.`` and ends with ``.part`` so that it never looks complete.
    On any exception the temporary file is deleted and the exception propagates.
    """
    target = Path(target)
    if target.is_dir():
        raise OutputPathError("is a folder; expected the name of a file to write", file=target)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
    except OSError as e:
        raise OutputPathError(f"cannot write this file: {_why(target.parent, e)}", file=target) from None
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        if tmp_path.exists():
            os.chmod(tmp_path, _file_mode())  # mkstemp makes 0600; give the file the mode open() would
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
        if self.target.exists() and not self.target.is_dir():
            raise OutputPathError("exists and is not a folder; expected an output folder", file=self.target)
        try:
            parent.mkdir(parents=True, exist_ok=True)
            self.path = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.", suffix=".staging", dir=parent))
        except OSError as e:
            raise OutputPathError(f"cannot create this output folder: {_why(parent, e)}",
                                  file=self.target) from None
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
