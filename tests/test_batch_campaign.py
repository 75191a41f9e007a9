"""Campaign files: strict validation (one-line errors naming the key, exit 2, before any run), expansion,
run hashes, cant deficiency → speed, load cases.

Sources: issue 8 (acceptance: unknown keys, an empty grid, a negative speed, a missing track file give
one-line errors naming the key, exit 2, before any run starts); the cant deficiency definition of
EN 13803 h_d = 2·b0·V²/(g·R) − h, checked against ridequal.track's own Track.cant_deficiency.
"""

import math
import shutil
import tomllib
from pathlib import Path

import pytest

from ridequal.batch.campaign import (
    case_id,
    dumps_toml,
    load_campaign,
    speed_for_cant_deficiency,
    vehicle_toml_for,
)
from ridequal.cli.main import main
from ridequal.errors import DefinitionError

DATA = Path(__file__).parent / "data" / "batch"

BASE = """\
name = "t"
standard = "en14363-2016"
category = "coach"
speeds = [60, 80]
friction = [0.4]

[[vehicles]]
path = "vehicle.toml"

[[tracks]]
path = "track.csv"
"""


@pytest.fixture
def folder(tmp_path):
    for name in ("vehicle.toml", "track.csv", "curve_r500.csv"):
        shutil.copy(DATA / name, tmp_path / name)
    return tmp_path


def write(folder, text, name="c.toml"):
    p = folder / name
    p.write_text(text)
    return p


def test_base_campaign_expands_with_relative_paths(folder):
    c = load_campaign(write(folder, BASE))
    assert c.vehicles[0]["path"] == (folder / "vehicle.toml").resolve()
    cases = c.cases()
    assert [x["speed_kmh"] for x in cases] == [60, 80]
    assert cases[0]["speed"] == pytest.approx(60 / 3.6, abs=1e-6)  # SI inside
    assert len({x["id"] for x in cases}) == 2


def test_grid_includes_end_and_product_order(folder):
    text = BASE.replace("speeds = [60, 80]", "speeds = {from = 40, to = 100, step = 20}").replace(
        "friction = [0.4]", "friction = [0.3, 0.4]")
    text += '\n[[loads]]\nname = "tare"\n\n[[loads]]\nname = "laden"\nscale = {"bodies.carbody.mass" = 1.25}\n'
    cases = load_campaign(write(folder, text)).cases()
    assert len(cases) == 2 * 2 * 4
    assert [x["speed_kmh"] for x in cases[:4]] == [40, 60, 80, 100]
    assert [(x["load"]["name"], x["friction"]) for x in cases[::4]] == [
        ("tare", 0.3), ("tare", 0.4), ("laden", 0.3), ("laden", 0.4)]


@pytest.mark.parametrize("edit, key, words", [
    (lambda t: t.replace('category = "coach"', 'category = "coach"\nspeed_limit = 3'), "speed_limit", "unknown key"),
    (lambda t: t.replace("speeds = [60, 80]", "speeds = []"), "speeds", "empty grid"),
    (lambda t: t.replace("speeds = [60, 80]", "speeds = {from = 100, to = 60, step = 10}"), "speeds", "empty grid"),
    (lambda t: t.replace("speeds = [60, 80]", "speeds = [60, -80]"), "speeds", "negative"),
    (lambda t: t.replace("speeds = [60, 80]", "speeds = [60, 0]"), "speeds", "zero"),
    (lambda t: t.replace("speeds = [60, 80]", 'speeds = [60, "fast"]'), "speeds", "expected numbers"),
    (lambda t: t.replace('path = "track.csv"', 'path = "missing.csv"'), "tracks[0].path", "not found"),
    (lambda t: t.replace('path = "vehicle.toml"', 'path = "nope.toml"'), "vehicles[0].path", "not found"),
    (lambda t: t.replace('path = "track.csv"', 'path = "track.csv"\ns_start = 3'), "tracks[0].s_start", "unknown key"),
    (lambda t: t.replace('path = "track.csv"', 'path = "track.csv"\ns_from = 50\ns_to = 20'), "tracks[0].s_to", "greater"),
    (lambda t: t.replace("friction = [0.4]", "friction = []"), "friction", "empty"),
    (lambda t: t.replace("friction = [0.4]", "friction = [-0.1]"), "friction", "friction coefficient"),
    (lambda t: t + '\n[[loads]]\nname = "x"\nscale = {"bodies.carbody.masse" = 1.2}\n', "loads[0].scale.bodies.carbody.masse", "no key"),
    (lambda t: t + '\n[[loads]]\nname = "x"\nscale = {"bodies.carbody.mass" = -1}\n', "loads[0].scale.bodies.carbody.mass", "> 0"),
    (lambda t: t + '\n[simulation]\nspeed = 3\n', "simulation.speed", "campaign itself"),
])
def test_bad_campaign_is_one_line_naming_the_key(folder, edit, key, words, capsys):
    p = write(folder, edit(BASE))
    with pytest.raises(DefinitionError) as ei:
        load_campaign(p)
    assert ei.value.column == key
    assert words in ei.value.message
    # the CLI: exit 2, one line naming the file and the key, nothing written
    out = folder / "out"
    assert main(["batch", str(p), "--out", str(out), "--serial"]) == 2
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"Error: {p}") and f"column '{key}'" in lines[0]
    assert cap.out == "" and not out.exists()


def test_error_names_the_line(folder):
    text = BASE.replace("speeds = [60, 80]", "speeds = [60, -80]")
    with pytest.raises(DefinitionError) as ei:
        load_campaign(write(folder, text))
    assert ei.value.line == 4  # speeds is on line 4 of BASE
    text = BASE + '\n[[tracks]]\npath = "track.csv"\ns_from = -5\n'
    with pytest.raises(DefinitionError) as ei:
        load_campaign(write(folder, text))
    assert ei.value.column == "tracks[1].s_from" and ei.value.line == text.splitlines().index("s_from = -5") + 1


def test_missing_keys_and_bad_toml(folder):
    with pytest.raises(DefinitionError, match="missing key 'friction'"):
        load_campaign(write(folder, BASE.replace("friction = [0.4]\n", "")))
    with pytest.raises(DefinitionError, match="'speeds'"):
        load_campaign(write(folder, BASE.replace("speeds = [60, 80]\n", "")))
    from ridequal.errors import InputError

    with pytest.raises(InputError) as ei:
        load_campaign(write(folder, BASE + "\nthis is not toml\n"))
    assert ei.value.line == len(BASE.splitlines()) + 2


def test_hash_follows_contents_not_paths(folder, tmp_path_factory):
    c1 = load_campaign(write(folder, BASE)).cases()
    other = tmp_path_factory.mktemp("moved")
    for p in folder.iterdir():
        if p.is_file():
            shutil.copy(p, other / p.name)
    c2 = load_campaign(other / "c.toml").cases()
    assert [x["id"] for x in c1] == [x["id"] for x in c2]  # moving the folder keeps the ids
    (other / "track.csv").write_text((other / "track.csv").read_text() + "200,0,0\n")
    c3 = load_campaign(other / "c.toml").cases()
    assert not {x["id"] for x in c3} & {x["id"] for x in c1}  # a changed track changes every id
    # each input of the hash changes the id
    base = dict(c1[0])
    for key, value in [("friction", 0.41), ("speed", base["speed"] + 1e-3), ("standard", "en14363-2005"),
                       ("category", "freight"), ("s_from", 10.0), ("points_sha256", "0" * 64),
                       ("ridequal_version", "9.9"), ("simulation", {"fs_out": 200.0})]:
        changed = dict(base, **{key: value})
        assert case_id(changed) != base["id"], key
    assert case_id(dict(base, label="another label", track_path="/elsewhere")) == base["id"]


def test_cant_deficiency_to_speed_matches_track(folder):
    """V = sqrt(g·R·(h + h_d)/(2·b0)) must give back h_d in ridequal.track's Track.cant_deficiency."""
    # hand value: R = 500 m, h = 100 mm, h_d = 150 mm, 2·b0 = 1.5 m: V = sqrt(9.80665·500·0.25/1.5)
    assert speed_for_cant_deficiency(500.0, 0.1, 0.15) == pytest.approx(math.sqrt(9.80665 * 500 * 0.25 / 1.5))
    # the railway form h + h_d = 11.8·V²/R (mm, km/h): V = sqrt(250·500/11.8) = 102.92 km/h
    assert speed_for_cant_deficiency(500.0, 0.1, 0.15) * 3.6 == pytest.approx(math.sqrt(250 * 500 / 11.8), abs=0.02)
    text = BASE.replace('path = "track.csv"', 'path = "curve_r500.csv"\ns_from = 50\ns_to = 250').replace(
        "speeds = [60, 80]", "speeds = [60]\ncant_deficiencies = [0, 100, 150]")
    cases = load_campaign(write(folder, text)).cases()
    assert [x["cant_deficiency_target"] for x in cases] == [None, 0.0, 0.1, 0.15]
    from ridequal.track import read_track

    track = read_track(folder / "curve_r500.csv")
    for case in cases[1:]:
        assert case["curve"]["radius"] == pytest.approx(500.0)
        assert track.cant_deficiency(case["speed"], 200.0) == pytest.approx(case["cant_deficiency_target"], abs=1e-6)
    # a section without a curve cannot be converted: one line naming the key
    bad = text.replace("s_from = 50\ns_to = 250", "s_from = 0\ns_to = 50")
    with pytest.raises(DefinitionError) as ei:
        load_campaign(write(folder, bad)).cases()
    assert ei.value.column == "cant_deficiencies" and "no curve" in ei.value.message


def test_load_case_applies_to_vehicle_toml(folder):
    text = BASE + '\n[[loads]]\nname = "laden"\nscale = {"bodies.carbody.mass" = 1.25}\n' \
                  'set = {"wheelsets.wheelset1.mass" = 1600.0}\n'
    case = load_campaign(write(folder, text)).cases()[0]
    data = tomllib.loads(vehicle_toml_for(case))
    assert data["bodies"]["carbody"]["mass"] == pytest.approx(32000.0 * 1.25)
    assert data["wheelsets"][0]["mass"] == 1600.0
    assert data["name"] == "test-vehicle"


def test_dumps_toml_round_trip():
    data = {"a": 1, "b": "x\"y", "c": [1.5, 2.0], "t": {"u": True, "v": {"w": -3.25e-7}},
            "arr": [{"name": "n1", "k": {"z": 1}}, {"name": "n2"}], "inline": [{"p": 1}, 2]}
    assert tomllib.loads(dumps_toml(data)) == data


def test_check_inputs_with_the_real_readers(tmp_path, capsys):
    """Sections outside the track, unknown simulation options, invalid load cases: exit 2 before any run."""
    from ridequal.track import sample_line_path
    from ridequal.vehicle import default_vehicle_path

    base = BASE.replace('"vehicle.toml"', f'"{default_vehicle_path()}"').replace('"track.csv"', f'"{sample_line_path()}"')
    cases = [
        (base.replace(f'path = "{sample_line_path()}"', f'path = "{sample_line_path()}"\ns_to = 9000'),
         "tracks[0].s_to", "outside the track"),
        (base + "\n[simulation]\nfsout = 200\n", "simulation.fsout", "unknown simulation option"),
        (base.replace('standard = "en14363-2016"', 'standard = "en14363-2017"'), "standard", "unknown standard"),
        (base.replace('category = "coach"', 'category = "tram"'), "category", "unknown vehicle category"),
        # the coach's end wheelsets are 10.78 m from its centre: s_from = 5 m would put one off the track
        (base.replace(f'path = "{sample_line_path()}"', f'path = "{sample_line_path()}"\ns_from = 5'),
         "tracks[0].s_from", "would leave the track"),
        (base + '\n[[loads]]\nname = "x"\nset = {"bodies.carbody.mass" = -5.0}\n', "loads[0]", "not valid"),
        (base + '\n[[profiles]]\nname = "p"\nwheel = "S1003"\nrail = "UIC60"\n', "profiles[0].wheel",
         "unknown wheel profile"),
    ]
    for text, key, words in cases:
        p = write(tmp_path, text)
        out = tmp_path / "out"
        assert main(["batch", str(p), "--out", str(out), "--serial"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and f"column '{key}'" in err[0] and words in err[0], err
        assert not out.exists()


def test_bundled_sample_campaign_expands():
    """The documented example: 2 sections × (2 speeds + 1 cant deficiency), read from the package data."""
    from importlib.resources import files

    from ridequal.batch.campaign import check_inputs

    p = Path(str(files("ridequal.sample_runs").joinpath("campaigns", "sample_campaign.toml")))
    c = load_campaign(p)
    check_inputs(c)
    cases = c.cases()
    assert len(cases) == 6 and {x["track"] for x in cases} == {"R600", "R450"}
    by = {(x["track"], x["cant_deficiency_target"]): x for x in cases}
    # h_d = 143 mm: R = 600 m, h = 110 mm -> V = sqrt(9.80665·600·0.253/1.5) = 31.50 m/s (113.4 km/h)
    assert by[("R600", 0.143)]["speed"] == pytest.approx(math.sqrt(9.80665 * 600 * 0.253 / 1.5), rel=1e-6)
    # R = 450 m, h = 130 mm -> V = sqrt(9.80665·450·0.273/1.5) = 28.33 m/s (102.0 km/h)
    assert by[("R450", 0.143)]["speed"] == pytest.approx(math.sqrt(9.80665 * 450 * 0.273 / 1.5), rel=1e-6)
    # every run lasts at least the 8 s comfort needs
    assert all((x["s_to"] - x["s_from"]) / x["speed"] >= 8.5 for x in cases)


def test_load_case_and_profiles_on_the_real_vehicle(tmp_path):
    """Vehicle.set applies the load case (a number and a list scaled, a value set) and the profile pair."""
    from ridequal.batch.case import vehicle_for_case
    from ridequal.track import sample_line_path
    from ridequal.vehicle import default_vehicle_path, load_vehicle

    text = BASE.replace('"vehicle.toml"', f'"{default_vehicle_path()}"').replace('"track.csv"', f'"{sample_line_path()}"')
    text += ('\n[[loads]]\nname = "laden"\nscale = {"bodies.carbody.mass" = 1.25, "bodies.carbody.inertia" = 1.25}\n'
             'set = {"bodies.carbody.h" = 1.9}\n\n[[profiles]]\nname = "p"\nwheel = "S1002"\nrail = "60E1"\n')
    case = load_campaign(write(tmp_path, text)).cases()[0]
    ref = load_vehicle(default_vehicle_path())
    veh, changed = vehicle_for_case(case)
    assert changed
    assert veh.get("bodies.carbody.mass") == pytest.approx(1.25 * ref.get("bodies.carbody.mass"))
    assert veh.get("bodies.carbody.inertia") == pytest.approx([1.25 * x for x in ref.get("bodies.carbody.inertia")])
    assert veh.get("bodies.carbody.h") == 1.9
    assert veh.total_mass == pytest.approx(ref.total_mass + 0.25 * ref.get("bodies.carbody.mass"))
    for ws in ref.to_dict()["wheelsets"]:
        assert veh.get(f"wheelsets.{ws}.rail_profile") == "60E1"
    assert veh.get("bodies.bogie1.mass") == ref.get("bodies.bogie1.mass")  # nothing else changed


def test_dry_run_lists_runs_and_writes_nothing(tmp_path, capsys):
    from ridequal.track import sample_line_path
    from ridequal.vehicle import default_vehicle_path

    text = BASE.replace('"vehicle.toml"', f'"{default_vehicle_path()}"').replace('"track.csv"', f'"{sample_line_path()}"')
    p = write(tmp_path, text)
    out = tmp_path / "out"
    assert main(["batch", str(p), "--out", str(out), "--dry-run", "--json"]) == 0
    res = __import__("json").loads(capsys.readouterr().out)
    assert res["n_runs"] == 2 and res["n_todo"] == 2 and [r["speed_kmh"] for r in res["runs"]] == [60, 80]
    assert res["runs"][0]["speed"] == pytest.approx(60 / 3.6, abs=1e-6)
    assert not out.exists()
