"""Route TOML: expansion onto the grid (clothoids, cant ramps, speeds) and its errors."""

import textwrap

import numpy as np
import pytest

from ridequal.errors import DefinitionError
from ridequal.track import build_track, read_route

ROUTE = """
[route]
name = "test"
step = 0.5
speed = 100.0

[[element]]
type = "straight"
length = 100.0

[[element]]
type = "clothoid"
length = 50.0

[[element]]
type = "curve"
length = 100.0
radius = 500.0
cant = 100.0

[[element]]
type = "clothoid"
length = 50.0

[[element]]
type = "curve"
length = 80.0
radius = -800.0
cant = -60.0
speed = 80.0

[[element]]
type = "clothoid"
length = 40.0

[[element]]
type = "straight"
length = 60.0
"""


def write(tmp_path, text, name="route.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


@pytest.fixture
def track(tmp_path):
    return build_track(write(tmp_path, ROUTE), ideal=True)


def test_clothoid_curvature_and_cant_are_linear(track):
    s, k, h = track.s, track.curvature, track.cant
    m = (s >= 100) & (s <= 150)
    # κ(s) = (s − 100)/50 · (1/500) exactly on the first clothoid; cant ramps 0 → 100 mm with it
    assert np.allclose(k[m], (s[m] - 100) / 50 / 500, rtol=0, atol=1e-15)
    assert np.allclose(h[m], (s[m] - 100) / 50 * 0.1, rtol=0, atol=1e-15)
    fit = np.polyfit(s[m], k[m], 1, full=True)
    assert fit[0][0] == pytest.approx(1 / 500 / 50, rel=1e-10)
    # reverse transition 250..300: from +1/500 to −1/800 linearly, through zero at the proportional point
    m2 = (s >= 250) & (s <= 300)
    assert np.allclose(k[m2], 1 / 500 + (s[m2] - 250) / 50 * (-1 / 800 - 1 / 500), atol=1e-15)


def test_heading_change_equals_integral_of_element_curvatures(track):
    # heading change ψ = ∫κ ds: clothoids contribute L·(κ0 + κ1)/2, curves L/R
    expected = (50 * (0 + 1 / 500) / 2 + 100 / 500 + 50 * (1 / 500 - 1 / 800) / 2 + 80 * (-1 / 800)
                + 40 * (-1 / 800 + 0) / 2)
    assert np.trapezoid(track.curvature, track.s) == pytest.approx(expected, rel=1e-12)


def test_curves_have_the_element_lengths(track):
    c1, c2 = track.curves()
    assert (c1.s_start, c1.s_circ_start, c1.s_circ_end) == (100.0, 150.0, 250.0)
    assert c1.radius == pytest.approx(500.0) and c1.cant == pytest.approx(0.1)
    assert c1.transition_in == 50.0
    # the reverse transition is split where the curvature changes sign (κ = 0 at 250 + 50·(8/13) m)
    assert c2.s_circ_start == 300.0 and c2.s_circ_end == 380.0 and c2.s_end == 420.0
    assert c2.radius == pytest.approx(-800.0) and c2.cant == pytest.approx(-0.06)
    assert track.length == 480.0


def test_speed_changes_from_the_element_on(track):
    assert track.line_speed[track.s < 300].max() == pytest.approx(100 / 3.6)
    assert np.all(track.line_speed[track.s >= 300] == pytest.approx(80 / 3.6))


def test_route_with_psd_is_seeded(tmp_path):
    p = write(tmp_path, ROUTE + '\n[irregularities]\npsd = "erri_b176_low"\nseed = 5\n')
    a, b = build_track(p), build_track(p)
    assert np.array_equal(a.vert_left, b.vert_left) and np.std(a.lat_right) > 1e-4
    c = build_track(p, seed=6)
    assert not np.array_equal(a.vert_left, c.vert_left)


def _err(tmp_path, text):
    with pytest.raises(DefinitionError) as ei:
        read_route(write(tmp_path, text))
    return ei.value


def test_zero_length_element(tmp_path):
    e = _err(tmp_path, ROUTE.replace("length = 50.0", "length = 0.0", 1))
    assert e.column == "element[2].length" and e.line == 13 and "length > 0" in e.message
    assert "route.toml:13" in str(e)


def test_overlapping_and_gapped_elements(tmp_path):
    e = _err(tmp_path, ROUTE.replace('type = "clothoid"\nlength = 50.0',
                                     'type = "clothoid"\nlength = 50.0\nstart = 90.0', 1))
    assert e.column == "element[2].start" and "overlapping" in e.message and e.line == 14
    e = _err(tmp_path, ROUTE.replace('type = "clothoid"\nlength = 50.0',
                                     'type = "clothoid"\nlength = 50.0\nstart = 110.0', 1))
    assert "gap" in e.message
    ok = read_route(write(tmp_path, ROUTE.replace('type = "clothoid"\nlength = 50.0',
                                                  'type = "clothoid"\nlength = 50.0\nstart = 100.0', 1)))
    assert ok.length == 480.0


@pytest.mark.parametrize("old, new, column, words", [
    ('type = "straight"', 'type = "line"', "element[1].type", "expected one of"),
    ("radius = 500.0", "radious = 500.0", "element[3].radious", "unknown key"),
    ("radius = 500.0\n", "", "element[3].radius", "non-zero signed radius"),
    ("cant = 100.0", "cant = 0.1", None, None),  # a small cant is legal (0.1 mm)
    ("cant = 100.0", "cant = 150000.0", "element[3].cant", "beyond 250 mm"),
    ('name = "test"', 'name = "test"\nlength = 400.0', "route.length", "add up to 480"),
    ('type = "curve"\nlength = 100.0\nradius = 500.0\ncant = 100.0', 'type = "clothoid"\nlength = 100.0',
     "element[3].type",
     "two clothoids"),
    ("step = 0.5", "step = 0.7", "route.step", "whole number of steps"),
])
def test_route_errors_name_key_and_line(tmp_path, old, new, column, words):
    text = ROUTE.replace(old, new, 1)
    if column is None:
        read_route(write(tmp_path, text))
        return
    e = _err(tmp_path, text)
    assert e.column == column and words in e.message and e.line is not None


def test_route_plus_irregularity_file(tmp_path, capsys):
    from ridequal.cli.main import main
    from ridequal.track import read_track

    s = np.arange(0, 500.5, 0.5)
    lines = ["s,level,crosslevel,alignment,gauge"] + [
        f"{x:g},{np.sin(x / 7):.2f},{0.5 * np.cos(x / 5):.2f},{np.sin(x / 11):.2f},0.4" for x in s]
    irr = tmp_path / "irr.csv"
    irr.write_text("\n".join(lines) + "\n")
    route = write(tmp_path, ROUTE)
    t = build_track(route, irregularity_file=irr)
    assert np.allclose(t.vert_left, (np.round(np.sin(s[:961] / 7), 2) - np.round(0.5 * np.cos(s[:961] / 5), 2) / 2)
                       * 1e-3)
    assert np.allclose(t.lat_left - t.lat_right, 0.4e-3)
    assert t.curves()[0].radius == pytest.approx(500.0)
    out = tmp_path / "track.csv"
    assert main(["track", "synth", str(route), "--irregularities", str(irr), "-o", str(out), "--quiet"]) == 0
    back = read_track(out)
    assert np.allclose(back.vert_left, t.vert_left, rtol=0, atol=5.01e-6)  # 0.01 mm rounding and back.length == 480.0
    # irregularities that do not cover the route are an error, and nothing is written
    short = tmp_path / "short.csv"
    short.write_text("\n".join(lines[:200]) + "\n")
    out2 = tmp_path / "t2.csv"
    assert main(["track", "synth", str(route), "--irregularities", str(short), "-o", str(out2)]) == 2
    assert not out2.exists() and "cover" in capsys.readouterr().err


def test_psd_override_keeps_route_seed_and_band(tmp_path):
    """`--psd` replaces only the route's spectrum: its seed and band stay (CLI help: 'default: the route's')."""
    from ridequal.track.synth import synthesize

    p = write(tmp_path, ROUTE + '\n[irregularities]\npsd = "erri_b176_low"\nseed = 5\nband = [3.0, 100.0]\n')
    t = build_track(p, psd="fra_5")
    ref = synthesize(t.n, t.step, "fra_5", seed=5, band=(3.0, 100.0))
    assert np.allclose(t.vert_left, ref["vert_left"]) and np.allclose(t.lat_right, ref["lat_right"])


def test_cli_synth_comment_names_the_irregularities_used(tmp_path, capsys):
    """The header comment of a synthesised file states the spectrum, seed and band actually used."""
    from ridequal.cli.main import main

    p = write(tmp_path, ROUTE + '\n[irregularities]\npsd = "erri_b176_low"\nseed = 5\nband = [3.0, 100.0]\n')
    out = tmp_path / "t.csv"
    assert main(["track", "synth", str(p), "--psd", "fra_4", "-o", str(out), "--quiet"]) == 0
    assert "# irregularities: fra_4 seed 5 band 3-100 m" in out.read_text().splitlines()[:5]
    flat = write(tmp_path, ROUTE, name="flat.toml")
    assert main(["track", "synth", str(flat), "-o", str(out), "--quiet"]) == 0
    head = out.read_text().splitlines()[:5]
    assert any(line.startswith("# irregularities: none") for line in head)
