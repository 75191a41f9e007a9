"""Foundation: error lines and exit codes, atomic output, run-file round trip, light import.

Sources: the project's conventions (docs/conventions.md): exit codes 0/1/2/3, one-line errors
``Error: <file>[:<line>]: ...``, atomic writes, the HDF5 run-file layout.
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ridequal.cli.main import main
from ridequal.errors import DefinitionError, InputError, RidequalError
from ridequal.io.atomic import StagedDir, atomic_open, atomic_path
from ridequal.runfile import RunData, read_run, write_run


def test_error_hierarchy_and_message():
    e = InputError("expected numbers", file="track.csv", line=12, column="cant")
    assert isinstance(e, ValueError) and isinstance(e, RidequalError)
    assert str(e) == "track.csv:12: column 'cant': expected numbers"
    d = DefinitionError("missing", file="v.toml", column="bodies.carbody.mass")
    assert isinstance(d, InputError)
    assert str(InputError("x").with_file("a.csv")) == "a.csv: x"


def test_version_and_help_exit_zero(capsys):
    assert main(["--version"]) == 0
    assert "ridequal" in capsys.readouterr().out
    assert main(["-h"]) == 0


def test_unknown_command_is_usage_error(capsys):
    assert main(["no-such-command"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("Error: ")


def test_atomic_path_leaves_nothing_on_error(tmp_path):
    target = tmp_path / "out.txt"
    with pytest.raises(RuntimeError):
        with atomic_open(target) as fh:
            fh.write("half")
            raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []
    with atomic_path(target) as tmp:
        Path(tmp).write_text("whole")
        assert not target.exists()
    assert target.read_text() == "whole"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_staged_dir_publishes_only_on_success(tmp_path):
    out = tmp_path / "out"
    with pytest.raises(KeyboardInterrupt):
        with StagedDir(out) as st:
            (st.path / "a.csv").write_text("1")
            raise KeyboardInterrupt
    assert not out.exists() and list(tmp_path.iterdir()) == []
    with StagedDir(out, last=("run.h5",)) as st:
        (st.path / "run.h5").write_text("r")
        (st.path / "figs").mkdir()
        (st.path / "figs" / "a.png").write_text("p")
    assert (out / "run.h5").read_text() == "r" and (out / "figs" / "a.png").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def _sample_run(n=50):
    t = np.arange(n) / 100.0
    return RunData(
        time=t, fs=100.0, s=23.6 * t, speed=23.6,
        wheel_labels=["1L", "1R"], wheel_x_offset=np.array([10.78, 10.78]),
        Q=np.full((2, n), 54.55e3), Y=np.zeros((2, n)), wheelset_y=np.zeros((1, n)),
        floor_labels=["P1"], floor_positions=np.array([[0.0, 0.0, 0.0]]),
        floor_acc=np.random.default_rng(1).normal(size=(1, 3, n)),
        vehicle_toml="name = 'x'\n",
        attrs={"track_file": "t.csv", "track_sha256": "0" * 64, "vehicle_name": "x", "vehicle_sha256": "1" * 64},
    )


def test_runfile_round_trip(tmp_path):
    run = _sample_run()
    p = write_run(tmp_path / "run.h5", run, settings={"friction": 0.4})
    back = read_run(p)
    np.testing.assert_array_equal(back.floor_acc, run.floor_acc)
    np.testing.assert_array_equal(back.Q, run.Q)
    assert back.wheel_labels == ["1L", "1R"] and back.floor_labels == ["P1"]
    assert back.fs == 100.0 and back.speed == 23.6
    assert back.attrs["settings"] == {"friction": 0.4}
    assert back.attrs["ridequal_version"] and back.attrs["created"]
    assert back.vehicle_toml == "name = 'x'\n"
    assert [x.name for x in tmp_path.iterdir()] == ["run.h5"]


def test_truncated_and_empty_runfile_are_input_errors(tmp_path):
    p = write_run(tmp_path / "run.h5", _sample_run())
    data = p.read_bytes()
    bad = tmp_path / "bad.h5"
    bad.write_bytes(data[: len(data) // 3])
    with pytest.raises(InputError, match="bad.h5"):
        read_run(bad)
    empty = tmp_path / "empty.h5"
    empty.write_bytes(b"")
    with pytest.raises(InputError, match="empty"):
        read_run(empty)


def test_import_is_light():
    code = ("import sys, ridequal; bad = [m for m in ('matplotlib', 'h5py', 'numba', 'pandas', 'scipy.signal') "
            "if m in sys.modules]; print(','.join(bad))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONPATH": ""})
    assert out.stdout.strip() == ""


def test_atomic_file_gets_the_umask_mode_not_0600(tmp_path):
    # mkstemp creates 0600; a published result must be readable like any file open() creates
    old = os.umask(0o022)
    try:
        with atomic_open(tmp_path / "r.txt") as fh:
            fh.write("x")
    finally:
        os.umask(old)
    assert (tmp_path / "r.txt").stat().st_mode & 0o777 == 0o644


def test_cli_works_in_a_bare_interpreter():
    # found by CI on the installed wheel: ``import importlib`` alone does not provide importlib.util
    # when nothing else imported it first. -S skips site (and so the editable install's import hook,
    # which imports importlib.util itself); the checkout and site-packages go on sys.path by hand.
    import sysconfig

    repo = str(Path(__file__).resolve().parents[1])
    purelib = sysconfig.get_paths()["purelib"]
    code = (f"import sys; sys.path[:0] = [{repo!r}, {purelib!r}]; "
            "from ridequal.cli.main import main; sys.exit(main(['--help']))")
    out = subprocess.run([sys.executable, "-S", "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "Commands" in out.stdout and "comfort" in out.stdout
