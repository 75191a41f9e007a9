"""Wheel/rail profile generation (EN 13715 S1002, EN 13674-1 60E1) and profile readers."""

import numpy as np
import pytest

from ridequal.contact import profiles
from ridequal.errors import InputError


def test_s1002_sections_join_and_key_dimensions():
    # EN 13715 Annex, S1002: sections A..H join continuously; F(0) = 0 at the taping line; the
    # flange tip (arc G, centre S = -55, F = 16, R = 12) is 28 mm above the taping line.
    b = np.array(profiles._S1002_BOUNDS[1:-1])
    eps = 1e-7
    left = profiles.s1002_F(b - eps)
    right = profiles.s1002_F(b + eps)
    assert np.max(np.abs(left - right)) < 2e-4  # mm
    assert profiles.s1002_F(np.array([0.0]))[0] == pytest.approx(0.0, abs=1e-12)
    assert profiles.s1002_F(np.array([-55.0]))[0] == pytest.approx(28.0, abs=1e-9)
    p = profiles.s1002()
    assert p.flange_back == -0.070 and p.y[0] == pytest.approx(-0.070) and p.y[-1] == pytest.approx(0.060)
    # tread slope at the taping line: -dF/dS = BB = 0.0336 (≈ 1:30)
    i = np.argmin(abs(p.y))
    assert (p.z[i + 1] - p.z[i - 1]) / (p.y[i + 1] - p.y[i - 1]) == pytest.approx(0.0335854, rel=1e-3)
    # flange thickness 32.5 mm measured 10 mm above the taping line, from the flange back (EN 13715)
    zf = -0.010
    m = (p.y < -0.03)
    j = np.nonzero(np.diff(np.sign(p.z[m] - zf)))[0]
    y_face = np.interp(zf, p.z[m][j[-1]:j[-1] + 2][::-1], p.y[m][j[-1]:j[-1] + 2][::-1])
    assert y_face - p.flange_back == pytest.approx(0.0325, abs=2e-4)


def test_uic60_head_geometry():
    # EN 13674-1 60E1: crown R300, head width 72 mm at the flank tangent (14.3 mm below the crown),
    # symmetric, flanks 1:20
    r = profiles.uic60()
    assert np.allclose(r.z, r.z[::-1]) and np.allclose(r.y, -r.y[::-1])
    assert r.z.max() == pytest.approx(0.0)
    z, dz, d2 = r.sample(np.array([0.0, 0.005]))
    assert -d2[0] == pytest.approx(1 / 0.3, rel=1e-3)
    zt = np.interp(0.036, r.y, r.z)
    assert zt == pytest.approx(-0.0143, abs=5e-5)
    z, dz, _ = r.sample(np.array([0.0365]))
    assert dz[0] == pytest.approx(-20.0, rel=1e-3)


def test_point_list_reader(tmp_path):
    f = tmp_path / "w.csv"
    f.write_text("# my wheel\ny;z\n-70;10\n-50;20\n0;0\n30,-1\n60 -2.6\n")
    p = profiles.read_profile(f, "wheel")
    assert p.kind == "wheel" and p.y[0] == pytest.approx(-0.070) and p.z[-1] == pytest.approx(-0.0026)
    assert p.flange_back == pytest.approx(-0.070)
    q = profiles.read_profile(f, "wheel", z_down=True, units="mm")
    assert q.z[-1] == pytest.approx(0.0026)


def test_point_list_errors_name_file_and_line(tmp_path):
    f = tmp_path / "bad.txt"
    f.write_text("y z\n1 2\n3 4\n5 x\n6 7\n")
    with pytest.raises(InputError) as e:
        profiles.read_profile(f, "rail")
    assert e.value.file == str(f) and e.value.line == 4
    assert "bad.txt:4" in str(e.value)
    g = tmp_path / "few.txt"
    g.write_text("1 2\n3 4\n")
    with pytest.raises(InputError, match="at least 4"):
        profiles.read_profile(g, "rail")
    with pytest.raises(InputError, match="kind"):
        profiles.read_profile(g)
    with pytest.raises(InputError, match="cannot read"):
        profiles.read_profile(tmp_path / "missing.txt", "rail")


def _write_simpack(path, kind, pts, mirror_y=0):
    typ = 1 if kind == "wheel" else 0
    lines = ["! test file", "  header.begin", "    version = 1", f"    type = {typ}  ! kind",
             "  header.end", "  spline.begin", "    type = 0   ! original data file type",
             f"    mirror.y = {mirror_y}", "    mirror.z = 0", "    units.len.f = +1.0e+03",
             "    point.begin"]
    lines += [f"{y:.6f}\t{z:.6f}" for y, z in pts]
    lines += ["    point.end", "  spline.end"]
    path.write_text("\n".join(lines) + "\n")


def test_simpack_reader_converts_frame(tmp_path):
    # SIMPACK: z down, wheel y mirrored by mirror.y = 1; the header's type decides wheel/rail
    y = np.linspace(-60, 70, 40)
    f = tmp_path / "w.prw"
    _write_simpack(f, "wheel", [(yy, 0.05 * yy) for yy in y], mirror_y=1)
    p = profiles.read_profile(f)
    assert p.kind == "wheel"
    assert p.y[0] == pytest.approx(-0.070) and p.y[-1] == pytest.approx(0.060)
    # mirrored y and z up: z = -(0.05 * y_file) / 1000 with y_file = -y
    assert np.allclose(p.z, 0.05 * p.y)
    g = tmp_path / "r.prr"
    _write_simpack(g, "rail", [(yy, yy**2 / 600) for yy in np.linspace(-30, 30, 41)])
    r = profiles.read_profile(g)
    assert r.kind == "rail" and r.z.max() == pytest.approx(0.0)
    with pytest.raises(InputError, match="wheel profile was expected"):
        profiles.read_profile(g, "wheel")


def test_simpack_reader_errors(tmp_path):
    f = tmp_path / "bad.prr"
    f.write_text("header.begin\n type = 0\nheader.end\npoint.begin\n1 2\n3 four\npoint.end\n")
    with pytest.raises(InputError) as e:
        profiles.read_profile(f)
    assert e.value.line == 6 and "bad.prr:6" in str(e.value)
    g = tmp_path / "open.prr"
    g.write_text("point.begin\n1 2\n3 4\n5 6\n7 8\n")
    with pytest.raises(InputError, match="point.end"):
        profiles.read_profile(g)


def test_get_profile_names():
    assert profiles.get_profile("S1002", "wheel").name == "S1002"
    assert profiles.get_profile("60E1", "rail").name == "UIC60"
    with pytest.raises(InputError, match="unknown wheel profile"):
        profiles.get_profile("P8", "wheel")


def test_simpack_unsupported_processing_is_rejected(tmp_path):
    f = tmp_path / "rot.prr"
    f.write_text("header.begin\n type = 0\nheader.end\nspline.begin\n rotate = 0.1\n"
                 "point.begin\n1 2\n3 4\n5 6\n7 8\npoint.end\nspline.end\n")
    with pytest.raises(InputError, match="rotate"):
        profiles.read_profile(f)
