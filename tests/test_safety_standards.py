"""Standards data: values, clauses and confidence tags as in docs/safety.md (reference notes §2, §3)."""

import math

import pytest

from ridequal.safety.evaluate import STANDARDS, _limit_value, resolve_standard
from ridequal.standards import aar_chapter_xi, en_14363_2005, en_14363_2016, fra_49cfr238, gb_t_5599_2019, jnr


def test_every_constant_has_clause_and_confidence():
    d = en_14363_2016.load()
    for table in ("processing", "limits", "zones"):
        for key, entry in d[table].items():
            assert entry["clause"] and entry["confidence"] in ("S", "S2", "K", "S2/K"), (table, key)
    for mod in (fra_49cfr238, aar_chapter_xi, jnr):
        for name in dir(mod):
            obj = getattr(mod, name)
            if isinstance(obj, dict) and "value" in obj:
                assert obj["clause"] and obj["confidence"] in ("S", "K"), (mod.__name__, name)
    for entry in gb_t_5599_2019.load()["limits"].values():
        assert entry["confidence"] == "S2"


def test_en14363_limits_from_reference_notes():
    # safety.md §2
    L = en_14363_2016.load()["limits"]
    assert L["yq_2m"]["value"] == 0.8
    assert L["alpha"]["value"] == {"coach": 1.0, "loco": 1.0, "wagon": 0.85}
    assert L["yqst"]["value"] == 60.0 and L["qqst"]["value"] == 145.0
    assert en_14363_2016.sum_y_limit(80e3, 1.0) == pytest.approx(63333.33, abs=0.01)
    assert en_14363_2016.sum_y_limit(112.5e3, 0.85) == pytest.approx(72250.0)


@pytest.mark.parametrize("Q0, kmh, expected_kN", [
    (80e3, 150, 170.0),   # 90 + 80 below the 200 kN cap of V <= 160
    (120e3, 150, 200.0),  # 90 + 120 = 210 capped at 200 (V <= 160)
    (120e3, 190, 190.0),  # cap 190 (V <= 200)
    (120e3, 240, 180.0),
    (120e3, 280, 170.0),
    (80e3, 320, 160.0),   # cap 160 above 300 km/h
])
def test_qmax_speed_bands(Q0, kmh, expected_kN):
    # safety.md §2: Qmax = 90 kN + Q0 capped 200/190/180/170/160 kN by speed band
    assert en_14363_2016.qmax_limit(Q0, kmh / 3.6) == pytest.approx(expected_kN * 1e3)
    spec = next(c for c in en_14363_2016.criteria("coach") if c["name"] == "Qmax")
    assert _limit_value(spec["limit"], Q0, None, kmh / 3.6) == pytest.approx(expected_kN * 1e3)


def test_yqst_conversion_to_250m():
    # safety.md §2: Ya = Ym - (10500/Rm - 42) kN: unchanged at 250 m; +7 kN at 300 m
    assert en_14363_2016.yqst_converted(50e3, 250.0) == pytest.approx(50e3)
    assert en_14363_2016.yqst_converted(50e3, -300.0) == pytest.approx(57e3)


def test_sum_y_limit_through_criteria_by_category():
    # the wheelset limit uses the axle load P = Q0L + Q0R: 10 + P/3 = 10 + 2·Q0/3
    for cat, alpha in (("coach", 1.0), ("loco", 1.0), ("wagon", 0.85)):
        spec = next(c for c in en_14363_2016.criteria(cat) if c["name"] == "SumY")
        assert _limit_value(spec["limit"], None, 2 * 112.5e3, 20.0) == pytest.approx(alpha * 85e3)
        rms = next(c for c in en_14363_2016.criteria(cat) if c["name"] == "SumY_rms")
        assert _limit_value(rms["limit"], None, 2 * 112.5e3, 20.0) == pytest.approx(alpha * 85e3 / 2)


def test_edition_2005_differs_only_in_statistics():
    assert en_14363_2016.processing()["zone_statistic"] == "max"
    assert en_14363_2005.processing()["zone_statistic"] == "one_dimensional"
    assert en_14363_2005.processing()["k_safety"] == 3.0 and en_14363_2005.processing()["k_track_ride"] == 2.2
    a = [(c["name"], c["limit"]) for c in en_14363_2016.criteria("wagon")]
    b = [(c["name"], c["limit"]) for c in en_14363_2005.criteria("wagon")]
    assert a == b


def test_fra_wheel_limit_is_nadal_mu_05():
    # 49 CFR 238 App. C: Nadal with μ = 0.5; at 75°: (3.7321 - 0.5)/(1 + 0.5·3.7321) = 1.1277
    spec = fra_49cfr238.criteria("coach")[0]
    assert spec["window"] == pytest.approx(1.524)
    assert _limit_value(spec["limit"], None, None, 30.0) == pytest.approx(1.1277, abs=1e-4)
    spec70 = fra_49cfr238.criteria("coach", flange_angle=70.0)[0]
    t = math.tan(math.radians(70))
    assert _limit_value(spec70["limit"], None, None, 30.0) == pytest.approx((t - 0.5) / (1 + 0.5 * t))
    names = {c["name"]: c for c in fra_49cfr238.criteria("coach")}
    assert names["truck_side_Y/Q"]["limit"]["value"] == 0.6
    assert names["net_axle_Y/P"]["limit"]["value"] == 0.5
    assert names["Q/Q0_min"]["limit"]["value"] == 0.10 and names["Q/Q0_min"]["bound"] == "lower"
    assert fra_49cfr238.processing()["lowpass_forces"] == 25.0


def test_aar_jnr_gb_values():
    assert aar_chapter_xi.criteria("wagon")[0]["limit"]["value"] == 1.0
    assert aar_chapter_xi.criteria("wagon")[0]["window"] == 0.050
    assert aar_chapter_xi.criteria("wagon")[1]["limit"]["value"] == 0.82
    assert jnr.limit_for_duration(0.05) == 0.8 and jnr.limit_for_duration(0.02) == pytest.approx(2.0)
    gb = {c["name"]: c for c in gb_t_5599_2019.criteria("coach")}
    assert gb["Y/Q"]["limit"]["value"] == 0.8
    assert _limit_value(gb["unloading"]["limit"], None, None, 150 / 3.6) == 0.65
    assert _limit_value(gb["unloading"]["limit"], None, None, 200 / 3.6) == 0.80
    # H <= 15 + P0/3 kN: P0 = 150 kN -> 65 kN
    assert _limit_value(gb["H"]["limit"], None, 150e3, 30.0) == pytest.approx(65e3)


def test_unknown_standard_and_category_raise_input_error():
    from ridequal.errors import InputError

    with pytest.raises(InputError, match="en14363-2016"):
        resolve_standard("uic518")
    assert resolve_standard("EN14363")[0] == "en14363-2016"
    assert set(STANDARDS) == {"en14363-2016", "en14363-2005", "fra-238", "aar-xi", "jnr", "gbt5599-2019"}
    with pytest.raises(ValueError, match="coach"):
        en_14363_2016.criteria("tram")
