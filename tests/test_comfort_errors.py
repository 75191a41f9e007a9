"""Every bad-input case of ``ridequal comfort`` (issue 2 acceptance): a one-line error naming the file and
the column or line, exit code 2, no traceback, nothing on stdout, no partial output folder."""

from __future__ import annotations

import numpy as np
import pytest

from ridequal.cli.main import main

FS = 100.0


def _write_csv(path, header, rows):
    with open(path, "w") as fh:
        fh.write(",".join(header) + "\n")
        for r in rows:
            fh.write(",".join(r) + "\n")
    return path


def _good_rows(n=1200, fs=FS):
    t = np.arange(n) / fs
    return [[f"{ti:.2f}", f"{0.1 * np.sin(ti):.4f}", "0.0100", f"{0.2 * np.sin(3 * ti):.4f}"] for ti in t]


HDR = ["time", "P1.x", "P1.y", "P1.z"]


def _run(capsys, tmp_path, args, *, out=True):
    outdir = tmp_path / "out"
    argv = ["comfort", *map(str, args)] + (["--out", str(outdir)] if out else [])
    code = main(argv)
    cap = capsys.readouterr()
    assert code == 2, cap.err
    assert cap.out == ""
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), cap.err
    assert "Traceback" not in cap.err
    assert not outdir.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out.")]  # no staging leftovers
    return lines[0]


def test_good_file_passes(tmp_path, capsys):
    """Control case: the same kind of file without the defect succeeds (so the tests below test the defect)."""
    p = _write_csv(tmp_path / "ok.csv", HDR, _good_rows())
    assert main(["comfort", str(p), "--json", "--out", str(tmp_path / "o")]) == 0
    assert (tmp_path / "o" / "comfort_points.csv").exists() and (tmp_path / "o" / "comfort_cc.png").exists()
    capsys.readouterr()


def test_missing_column(tmp_path, capsys):
    rows = [[r[0], r[1], r[3]] for r in _good_rows()]
    p = _write_csv(tmp_path / "r.csv", ["time", "P1.x", "P1.z"], rows)
    e = _run(capsys, tmp_path, [p])
    assert "r.csv:1:" in e and "column 'P1.y'" in e and "missing" in e


def test_duplicate_column(tmp_path, capsys):
    rows = [r + [r[1]] for r in _good_rows()]
    p = _write_csv(tmp_path / "r.csv", HDR + ["P1.x"], rows)
    e = _run(capsys, tmp_path, [p])
    assert "r.csv:1:" in e and "column 'P1.x'" in e and "duplicate" in e


def test_duplicate_through_mapping(tmp_path, capsys):
    rows = [r + [r[1]] for r in _good_rows()]
    p = _write_csv(tmp_path / "r.csv", HDR + ["AccX"], rows)
    e = _run(capsys, tmp_path, [p, "--map", "AccX=P1.x"])
    assert "duplicate" in e and "AccX" in e


def test_mapped_column_absent(tmp_path, capsys):
    p = _write_csv(tmp_path / "r.csv", HDR, _good_rows())
    e = _run(capsys, tmp_path, [p, "--map", "Nope=P2.x"])
    assert "column 'Nope'" in e and "r.csv:1:" in e


def test_non_uniform_time(tmp_path, capsys):
    rows = _good_rows()
    del rows[500]  # a dropped sample: one step of 0.02 s
    p = _write_csv(tmp_path / "r.csv", HDR, rows)
    e = _run(capsys, tmp_path, [p])
    assert "r.csv:502:" in e  # data row 500 (t = 5.01 s after 4.99 s) is on line 502 and "column 'time'" in e and "not uniform" in e


def test_non_monotonic_time(tmp_path, capsys):
    rows = _good_rows()
    rows[300], rows[301] = rows[301], rows[300]
    p = _write_csv(tmp_path / "r.csv", HDR, rows)
    e = _run(capsys, tmp_path, [p])
    assert "r.csv:303:" in e  # line 303 holds 3.00 s after 3.01 s and "column 'time'" in e and "not strictly increasing" in e


@pytest.mark.parametrize("bad", ["nan", "inf", "-inf", "", "abc"])
def test_nan_inf_text(tmp_path, capsys, bad):
    rows = _good_rows()
    rows[700][3] = bad
    p = _write_csv(tmp_path / "r.csv", HDR, rows)
    e = _run(capsys, tmp_path, [p])
    assert "r.csv:702:" in e and "column 'P1.z'" in e and "not a finite number" in e


def test_record_shorter_than_one_block(tmp_path, capsys):
    p = _write_csv(tmp_path / "r.csv", HDR, _good_rows(n=700))  # 7 s < 3 s settling + 5 s
    e = _run(capsys, tmp_path, [p])
    assert "r.csv:" in e and "7.000 s long" in e and "8 s" in e


def test_unknown_weighting_set(tmp_path, capsys):
    p = _write_csv(tmp_path / "r.csv", HDR, _good_rows())
    e = _run(capsys, tmp_path, [p, "--set", "din"])
    assert "unknown weighting set 'din'" in e and "en12299, iso8041" in e


def test_unknown_scale(tmp_path, capsys):
    p = _write_csv(tmp_path / "r.csv", HDR, _good_rows())
    e = _run(capsys, tmp_path, [p, "--scale", "uic"])
    assert "unknown N scale 'uic'" in e and "en12299" in e and "seed001" in e


def test_fs_contradicts_time_column(tmp_path, capsys):
    p = _write_csv(tmp_path / "r.csv", HDR, _good_rows())
    e = _run(capsys, tmp_path, [p, "--fs", "200"])
    assert "r.csv:" in e and "column 'time'" in e and "contradicts" in e


def test_no_time_column_and_no_fs(tmp_path, capsys):
    p = _write_csv(tmp_path / "r.csv", HDR[1:], [r[1:] for r in _good_rows()])
    e = _run(capsys, tmp_path, [p])
    assert "r.csv:1:" in e and "--fs" in e
    # with --fs it works (sample index as time base)
    assert main(["comfort", str(p), "--fs", "100", "--json"]) == 0
    capsys.readouterr()


def test_empty_file(tmp_path, capsys):
    p = tmp_path / "r.csv"
    p.write_text("")
    e = _run(capsys, tmp_path, [p])
    assert "r.csv" in e and "empty" in e


def test_header_only_file(tmp_path, capsys):
    p = _write_csv(tmp_path / "r.csv", HDR, [])
    e = _run(capsys, tmp_path, [p])
    assert "r.csv:2:" in e and "no data rows" in e


def test_bad_zone(tmp_path, capsys):
    p = _write_csv(tmp_path / "r.csv", HDR, _good_rows())
    e = _run(capsys, tmp_path, [p, "--zone", "7"])
    assert "multiple of the 5 s block" in e


def test_missing_file(tmp_path, capsys):
    e = _run(capsys, tmp_path, [tmp_path / "nope.csv"])
    assert "nope.csv" in e and "not found" in e


def _run_file(tmp_path, acc=None):
    from ridequal.runfile import RunData, write_run

    n = 1500
    t = np.arange(n) / FS
    if acc is None:
        acc = 0.1 * np.sin(2 * np.pi * np.arange(n)[None, None, :] / 50.0) * np.ones((2, 3, 1))
    return write_run(tmp_path / "run.h5", RunData(time=t, fs=FS, floor_acc=acc, floor_labels=["P1", "P2"]))


def test_truncated_hdf5(tmp_path, capsys):
    p = _run_file(tmp_path)
    data = p.read_bytes()
    assert main(["comfort", str(p), "--json"]) == 0  # control: the complete file is fine
    capsys.readouterr()
    p.write_bytes(data[: len(data) // 2])
    e = _run(capsys, tmp_path, [p])
    assert "run.h5" in e and ("truncated" in e or "corrupt" in e)


def test_hdf5_with_nan(tmp_path, capsys):
    acc = np.zeros((2, 3, 1500))
    acc[1, 2, 1234] = np.nan
    p = _run_file(tmp_path, acc)
    e = _run(capsys, tmp_path, [p])
    assert "run.h5" in e and "column '/floor/acc'" in e and "P2 axis z, sample 1234" in e


def test_hdf5_missing_floor(tmp_path, capsys):
    import h5py

    p = tmp_path / "x.h5"
    with h5py.File(p, "w") as f:
        f.create_dataset("time", data=np.arange(1000) / FS)
    e = _run(capsys, tmp_path, [p])
    assert "x.h5" in e and "'/floor/acc'" in e
