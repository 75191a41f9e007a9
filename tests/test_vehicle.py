"""Vehicle model: assembly against hand-written equations, physical balances and known formulas."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ridequal.errors import DefinitionError
from ridequal.vehicle import Vehicle, default_vehicle_path, load_vehicle
from ridequal.vehicle.analysis import frequency_response, modes
from ridequal.vehicle.components import DIRECTIONS
from ridequal.vehicle.library import quarter_car_definition, seed003_definition

G = 9.81


@pytest.fixture(scope="module")
def coach():
    return load_vehicle(default_vehicle_path())


# ------------------------------------------------------------------ seed 003: M, C, K by hand
SEED = dict(mg=16000.0, Jg=985000.0, mb=2615.0, Jb=1476.0, ma=3626.0, Ja=5940.0, kes1=430e3, kes2=450e3,
            c1=20e3, c2=22e3, k1=2.44e6, k2=2.5e6, c3=8e3, c4=9e3, kh1=2.29e9, kh2=2.3e9, L1=1.28, L2=1.4)


def seed003_hand_matrices(p):
    """Seed paper 003, equations (9)-(14), multiplied out by hand; DOF order (zg, zb, za, θg, θb, θa)
    (u[1], u[3], u[5], u[7], u[9], u[11] of the seed). Deflections: secondary i: (zg − zb) ∓ L1·θg,
    primary i: (zb − za) ∓ L1·θb, Hertz i: (za − zy_i) ∓ L2·θa (− for spring 1 at the front)."""
    mg, mb, ma, Jg, Jb, Ja = (p[k] for k in ("mg", "mb", "ma", "Jg", "Jb", "Ja"))
    s1, s2, c1, c2 = p["kes1"], p["kes2"], p["c1"], p["c2"]
    k1, k2, c3, c4 = p["k1"], p["k2"], p["c3"], p["c4"]
    h1, h2, L1, L2 = p["kh1"], p["kh2"], p["L1"], p["L2"]
    M = np.diag([mg, mb, ma, Jg, Jb, Ja])

    def mat(a1, a2, b1, b2, e1, e2):
        # a: secondary pair, b: primary pair, e: Hertz pair
        return np.array([
            # zg                zb                          za                   θg                    θb                    θa
            [a1 + a2,          -(a1 + a2),                  0.0,                 L1 * (a2 - a1),       0.0,                  0.0],
            [-(a1 + a2),       a1 + a2 + b1 + b2,           -(b1 + b2),          -L1 * (a2 - a1),      L1 * (b2 - b1),       0.0],
            [0.0,              -(b1 + b2),                  b1 + b2 + e1 + e2,   0.0,                  -L1 * (b2 - b1),      L2 * (e2 - e1)],
            [L1 * (a2 - a1),   -L1 * (a2 - a1),             0.0,                 L1 ** 2 * (a1 + a2),  0.0,                  0.0],
            [0.0,              L1 * (b2 - b1),              -L1 * (b2 - b1),     0.0,                  L1 ** 2 * (b1 + b2),  0.0],
            [0.0,              0.0,                         L2 * (e2 - e1),      0.0,                  0.0,                  L2 ** 2 * (e1 + e2)],
        ])

    K = mat(s1, s2, k1, k2, h1, h2)
    C = mat(c1, c2, c3, c4, 0.0, 0.0)
    # right-hand side of (7)/(8): generalised force per unit track input zy1 (front), zy2 (rear)
    F = np.zeros((6, 2))
    F[2] = [h1, h2]
    F[5] = [-L2 * h1, L2 * h2]
    return M, C, K, F


def test_seed003_six_dof_matches_hand_written_matrices():
    veh = Vehicle.from_dict(seed003_definition(**SEED))
    asm = veh.assemble()
    order = [asm.index(n) for n in ("carbody.z", "bogie.z", "axle.z", "carbody.pitch", "bogie.pitch",
                                    "axle.pitch")]
    M, C, K, F = seed003_hand_matrices(SEED)
    P = np.ix_(order, order)
    np.testing.assert_allclose(asm.M[P], M, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(asm.C[P], C, rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(asm.K[P], K, rtol=1e-12, atol=1e-3)
    # track input: rail points front (+L2) and rear (−L2), vertical component (index 2 of each)
    front = asm.rail_labels.index("rail_front")
    rear = asm.rail_labels.index("rail_rear")
    Fk = asm.K_rail[:, [3 * front + 2, 3 * rear + 2]][order]
    np.testing.assert_allclose(Fk, F, rtol=1e-12, atol=1e-3)


def test_bundled_six_dof_file_loads_and_has_six_dofs():
    from importlib.resources import files

    path = files("ridequal.sample_runs") / "vehicles" / "six_dof_vertical.toml"
    veh = load_vehicle(str(path))
    asm = veh.assemble()
    assert asm.ndof == 6
    assert sorted(asm.dof_names) == sorted(f"{b}.{d}" for b in ("carbody", "bogie", "axle")
                                            for d in ("z", "pitch"))


# ------------------------------------------------------------------ quarter car
@pytest.mark.parametrize("m,k,c", [(8000.0, 3.0e5, 1.2e4), (500.0, 1.0e6, 0.0)])
def test_quarter_car_transmissibility_formula(m, k, c):
    """|H| = sqrt((k² + c²ω²) / ((k − mω²)² + c²ω²)) (reference/vehicle.md §4)."""
    veh = Vehicle.from_dict(quarter_car_definition(mass=m, k=k, c=c))
    f = np.array([0.1, 0.5, 1.0, 2.0, 3.7, 10.0, 25.0])
    fr = frequency_response(veh.assemble(), "P1", f, input="vertical", speed=20.0)
    w = 2 * np.pi * f
    expect = np.sqrt((k ** 2 + (c * w) ** 2) / ((k - m * w ** 2) ** 2 + (c * w) ** 2))
    np.testing.assert_allclose(fr.magnitude("z"), expect, rtol=1e-9)
    assert np.all(fr.magnitude("x") == 0) and np.all(fr.magnitude("y") == 0)


def test_time_delay_between_supports_gives_geometric_filter():
    """A rigid beam (bounce, pitch) on springs k at x = ±a to the rail, undamped: its centre moves by
    2k·cos(ωa/V) / (2k − mω²) (bounce is driven by the mean of the two inputs, which arrive a/V early at
    the front and late at the rear); zero at f = V / (4a)."""
    m, J, k, a, V = 1000.0, 2000.0, 4.0e5, 5.0, 30.0
    d = {
        "vehicle": {"name": "beam"},
        "bodies": {"beam": {"mass": m, "inertia": [1.0, J, 1.0], "x": 0.0, "h": 1.0, "dofs": ["z", "pitch"]}},
        "points": {"f": {"body": "beam", "r": [a, 0, 0]}, "r": {"body": "beam", "r": [-a, 0, 0]},
                   "rf": {"body": "rail", "position": [a, 0, 1.0]}, "rr": {"body": "rail", "position": [-a, 0, 1.0]}},
        "elements": {"sf": {"type": "spring_damper", "points": ["rf", "f"], "kz": k},
                     "sr": {"type": "spring_damper", "points": ["rr", "r"], "kz": k}},
        "floor": {"body": "beam", "points": {"P1": [0, 0, 0], "P2": [a, 0, 0]}},
    }
    asm = Vehicle.from_dict(d).assemble()
    f = np.array([0.2, 0.9, V / (4 * a), 2.1])
    w = 2 * np.pi * f
    fr = frequency_response(asm, "P1", f, speed=V)
    np.testing.assert_allclose(fr.H[:, 2].real, 2 * k * np.cos(w * a / V) / (2 * k - m * w ** 2), atol=1e-12)
    assert abs(fr.H[2, 2]) < 1e-12
    # front point, quasi-static (stiff springs): follows its own input, which leads by ωa/V
    d["elements"]["sf"]["kz"] = d["elements"]["sr"]["kz"] = 1e12
    fr2 = frequency_response(Vehicle.from_dict(d).assemble(), "P2", [V / (2 * np.pi * a)], speed=V)
    np.testing.assert_allclose(fr2.H[0, 2], np.exp(1j), atol=1e-6)


# ------------------------------------------------------------------ the coach: statics
def test_coach_static_wheel_load_is_total_weight_over_8(coach):
    """Q0 = (32 000 + 2·2 615 + 4·1 813)·9.81/8 = 54.55 kN (reference/vehicle.md §1)."""
    loads = coach.assemble().static_wheel_loads()
    assert sorted(loads) == sorted(f"{i}{s}" for i in range(1, 5) for s in "LR")
    expect = (32000 + 2 * 2615 + 4 * 1813) * G / 8
    assert expect == pytest.approx(54546.05, abs=0.01)
    for q in loads.values():
        assert q == pytest.approx(expect, rel=1e-9)


def test_coach_static_spring_deflections(coach):
    """Secondary: a quarter of the car-body weight per spring; primary: (car body/2 + bogie)/4."""
    st = coach.assemble().static
    z = DIRECTIONS.index("z")
    sec = 32000 * G / 4
    pri = (16000 + 2615) * G / 4
    assert st.element_force["secondary_1L"][z] == pytest.approx(-sec, rel=1e-9)  # b (car body) above a
    assert st.element_deflection["secondary_2R"][z] == pytest.approx(-sec / 430e3, rel=1e-9)
    assert st.element_force["primary_3L"][z] == pytest.approx(-pri, rel=1e-9)
    assert st.element_deflection["primary_3L"][z] == pytest.approx(-pri / 1.22e6, rel=1e-9)


def test_gravity_preload_balances_static_wheel_loads(coach):
    asm = coach.assemble()
    gp = asm.gravity_preload
    loads = asm.static_wheel_loads()
    for ws in asm.wheelsets:
        assert gp[ws.dof["z"]] == pytest.approx(-(loads[f"{ws.index}L"] + loads[f"{ws.index}R"]), rel=1e-9)
        assert abs(gp[ws.dof["roll"]]) < 1e-6
    others = [i for i, n in enumerate(asm.dof_names) if not (n.endswith(".z") and n.startswith("wheelset"))
              and not (n.endswith(".roll") and n.startswith("wheelset"))]
    assert np.all(gp[others] == 0.0)


def test_coach_interface_shapes_and_wheelset_dofs(coach):
    asm = coach.assemble()
    assert asm.ndof == 6 * 3 + 5 * 4
    assert asm.M.shape == asm.K.shape == asm.C.shape == (asm.ndof, asm.ndof)
    assert [w.index for w in asm.wheelsets] == [1, 2, 3, 4]
    assert [w.x for w in asm.wheelsets] == pytest.approx([10.78, 8.22, -8.22, -10.78])
    for w in asm.wheelsets:
        assert w.dof["pitch"] == -1 and all(w.dof[d] >= 0 for d in ("x", "y", "z", "roll", "yaw"))
        assert (w.wheel_profile, w.rail_profile, w.contact_base, w.inclination) == ("S1002", "UIC60", 1.5, 0.025)
    assert asm.wheel_labels == ["1L", "1R", "2L", "2R", "3L", "3R", "4L", "4R"]
    assert asm.floor_labels == [f"P{i}" for i in range(1, 16)]
    assert asm.floor_jacobian.shape == (15, 3, asm.ndof)
    # floor point P1 (front end, left): z displacement = z_c + y·roll − x·pitch
    J = asm.floor_jacobian[0]
    x, y, _z = asm.floor_positions[0]
    assert J[2, asm.index("carbody.z")] == 1.0
    assert J[2, asm.index("carbody.roll")] == pytest.approx(y)
    assert J[2, asm.index("carbody.pitch")] == pytest.approx(-x)
    assert len(asm.nonlinear) == 2 and asm.nonlinear[0].kind == "displacement"
    names = asm.signal_names()
    assert {"bogie1.z", "bogie1.z_dot", "secondary_1L.f_z", "bump_stop_2.d_y"} <= set(names)
    assert len(names) == len(set(names))
    fp = asm.floor_points
    assert fp.labels == asm.floor_labels and fp.jacobian.shape == asm.floor_jacobian.shape


def test_matrices_symmetric(coach):
    """M, C, K of the suspension are symmetric (conservative springs, viscous dampers); M positive
    definite; the elastic K positive semi-definite."""
    asm = coach.assemble()
    for A in (asm.M, asm.C, asm.K, asm.K_elastic, asm.K_geometric):
        np.testing.assert_allclose(A, A.T, atol=1e-9 * np.abs(A).max())
    assert np.all(np.linalg.eigvalsh(asm.M) > 0)
    assert np.linalg.eigvalsh(asm.K_elastic).min() > -1e-6 * np.abs(asm.K_elastic).max()


def test_geometric_stiffness_of_car_body_on_secondary_springs(coach):
    """P-delta: the car body's weight is carried 1.8 − 0.8275 m below its CoG: roll and pitch stiffness
    each reduced by m·g·0.9725; yaw unchanged."""
    asm = coach.assemble()
    Kg = asm.K_geometric
    d = 32000 * G * (1.8 - 0.8275)
    assert Kg[asm.index("carbody.roll"), asm.index("carbody.roll")] == pytest.approx(-d, rel=1e-9)
    assert Kg[asm.index("carbody.pitch"), asm.index("carbody.pitch")] == pytest.approx(-d, rel=1e-9)
    assert abs(Kg[asm.index("carbody.yaw"), asm.index("carbody.yaw")]) < 1e-6


# ------------------------------------------------------------------ the coach: vertical modes
def hand_vertical_plane_model():
    """Vertical-plane model of the coach written from the parameter table (reference/vehicle.md §1):
    DOF x, z, pitch of car body, bogie 1, bogie 2, and x of the four wheelsets (z of the wheelsets fixed
    by rigid contact). Each spring pair acts at its attachment point (X, H) in the vehicle frame; a point
    of a body with CoG (xc, hc) moves by ux = x + θ·(H − hc), uz = z − θ·(X − xc). Preload P-delta: a
    vertical load P carried at height e relative to the CoG adds −P·e... (negative pitch stiffness)."""
    mc, Jc, hc = 32000.0, 1.97e6, 1.8
    mb, Jb, hb = 2615.0, 1476.0, 0.6
    mw, r0 = 1813.0, 0.46
    xb = [9.5, -9.5]
    xw = [10.78, 8.22, -8.22, -10.78]
    # DOF indices
    names = ["c.x", "c.z", "c.p", "b1.x", "b1.z", "b1.p", "b2.x", "b2.z", "b2.p", "w1.x", "w2.x", "w3.x", "w4.x"]
    n = len(names)
    idx = {nm: i for i, nm in enumerate(names)}
    M = np.diag([mc, mc, Jc, mb, mb, Jb, mb, mb, Jb, mw, mw, mw, mw])
    K = np.zeros((n, n))
    C = np.zeros((n, n))

    def rows(body, X, H):
        """(ux row, uz row) of the point (X, H) of a body."""
        ux = np.zeros(n)
        uz = np.zeros(n)
        if body == "c":
            xc0, h0 = 0.0, hc
        elif body in ("b1", "b2"):
            xc0, h0 = xb[int(body[1]) - 1], hb
        else:
            ux[idx[body + ".x"]] = 1.0  # a wheelset: x only
            return ux, uz
        ux[idx[body + ".x"]] = 1.0
        ux[idx[body + ".p"]] = H - h0
        uz[idx[body + ".z"]] = 1.0
        uz[idx[body + ".p"]] = -(X - xc0)
        return ux, uz

    def spring(lower, upper, X, H, kx, kz, cx, cz, count):
        lx, lz = rows(lower, X, H)
        ux, uz = rows(upper, X, H)
        dx, dz = ux - lx, uz - lz
        K[:] += count * (kx * np.outer(dx, dx) + kz * np.outer(dz, dz))
        C[:] += count * (cx * np.outer(dx, dx) + cz * np.outer(dz, dz))

    for j in (1, 2):  # secondary: two sides, at 0.8275 m
        spring(f"b{j}", "c", xb[j - 1], 0.8275, 160e3, 430e3, 0.0, 20e3, 2)
    for i in range(4):  # primary: two axleboxes per wheelset, at axle height
        j = 1 if i < 2 else 2
        spring(f"w{i + 1}", f"b{j}", xw[i], r0, 31.391e6, 1.22e6, 15e3, 4e3, 2)
    # P-delta (preloads): car body carried 0.9725 m below its CoG; bogie loaded by mc·g/2 at
    # 0.2275 m above and carried by (mc/2 + mb)·g at 0.14 m below its CoG: all destabilising.
    K[idx["c.p"], idx["c.p"]] -= mc * G * (hc - 0.8275)
    for j in (1, 2):
        K[idx[f"b{j}.p"], idx[f"b{j}.p"]] -= mc * G / 2 * (0.8275 - hb) + (mc / 2 + mb) * G * (hb - r0)
    return M, C, K


def test_coach_vertical_modes_match_hand_built_vertical_plane_model(coach):
    M, C, K = hand_vertical_plane_model()
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    lam = lam[(lam.imag > 1e-6) & (np.abs(lam) > 1e-3)]
    hand = np.sort(np.abs(lam) / (2 * np.pi))
    ms = modes(coach.assemble())
    planar = [m for m in ms if m.kind == "oscillatory"
              and sum(v for k, v in m.energy.items() if k.split(".")[1] in ("x", "z", "pitch")) > 0.999]
    full = np.sort([m.freq_hz for m in planar])
    assert len(full) == len(hand)
    np.testing.assert_allclose(full, hand, rtol=1e-6)
    # and the textbook ranges (reference/vehicle.md §4)
    by = {m.label: m for m in planar}
    assert 0.8 < by["carbody bounce"].freq_hz < 1.4
    assert 0.8 < by["carbody pitch"].freq_hz < 1.6
    assert {"bogie1+bogie2 bounce in phase", "bogie1+bogie2 bounce anti-phase"} <= set(by)
    assert 7.0 < by["bogie1+bogie2 bounce in phase"].freq_hz < 12.0
    assert 7.0 < min(m.freq_hz for m in planar if "pitch" in m.label and "bogie" in m.label) < 12.0
    # car-body bounce: secondary (4·430 kN/m) in series with primary (8·1.22 MN/m), 1 % (coupling)
    k = 1.0 / (1.0 / (4 * 430e3) + 1.0 / (8 * 1.22e6))
    assert by["carbody bounce"].freq_hz == pytest.approx(math.sqrt(k / 32000) / (2 * math.pi), rel=0.01)


def test_coach_modes_include_rigid_body_and_wheelset_modes(coach):
    ms = modes(coach.assemble())
    assert sum(m.freq_hz == 0.0 for m in ms) == 3  # free x, y, yaw of the whole vehicle without creep
    assert any(m.label.startswith("wheelset") for m in ms)
    assert [m.freq_hz for m in ms] == sorted(m.freq_hz for m in ms)
    ms_v = modes(coach.assemble(), speed=100 / 3.6, conicity=0.2)
    assert sum(m.freq_hz == 0.0 for m in ms_v) == 1  # creep restrains y and yaw; x stays free
    assert any("(kinematic)" in m.label for m in ms_v)


def test_lateral_response_follows_track_at_low_frequency(coach):
    """Quasi-static: the whole vehicle follows a long-wavelength alignment (|H_y| → 1) and a
    long-wavelength level (|H_z| → 1)."""
    asm = coach.assemble()
    fl = frequency_response(asm, "P8", [0.02], input="lateral", speed=100 / 3.6, conicity=0.2)
    fv = frequency_response(asm, "P8", [0.02], input="vertical", speed=100 / 3.6)
    assert abs(fl.H[0, 1]) == pytest.approx(1.0, abs=0.02)
    assert abs(fv.H[0, 2]) == pytest.approx(1.0, abs=0.01)


def test_hertz_contact_adds_high_frequency_wheelset_modes(coach):
    ms = modes(coach.assemble(), contact="hertz")
    ws_bounce = [m for m in ms if m.label.startswith("wheelset") and "bounce" in m.label]
    assert ws_bounce and all(m.freq_hz > 100 for m in ws_bounce)


# ------------------------------------------------------------------ invalidation
def test_assembly_cached_and_invalidated_by_any_change(coach):
    veh = load_vehicle(default_vehicle_path())
    a1 = veh.assemble()
    assert veh.assemble() is a1
    veh.set("elements.secondary_1L.kz", 500e3)
    a2 = veh.assemble()
    assert a2 is not a1
    i = a2.index("carbody.z")
    assert a2.K[i, i] - a1.K[i, i] == pytest.approx(70e3)
    assert "500000.0" in veh.toml_text and veh.sha256 != coach.sha256
    veh.elements["secondary_1R"].kz = 500e3  # editing a component in place
    a3 = veh.assemble()
    assert a3 is not a2 and a3.K[i, i] - a2.K[i, i] == pytest.approx(70e3)
    with pytest.raises(DefinitionError) as e:
        veh.set("elements.secondary_1L.kz", -1.0)
    assert e.value.column == "elements.secondary_1L.kz"
    assert veh.get("elements.secondary_1L.kz") == 500e3  # unchanged after a rejected change


def test_from_dict_round_trip_through_toml_text():
    d = quarter_car_definition(mass=100.0, k=1e4, c=10.0)
    v1 = Vehicle.from_dict(d)
    v2 = Vehicle.from_toml_text(v1.toml_text)
    np.testing.assert_array_equal(v1.assemble().K, v2.assemble().K)
    assert v1.sha256 == v2.sha256


def test_rigid_body_modes_are_named_by_the_free_whole_vehicle_motion(coach):
    """Without creep the vehicle is free to move along, across and to yaw on the rails (z, roll, pitch are
    held by the rigid vertical contact); with creep only the longitudinal motion stays free."""
    labels = sorted(m.label for m in modes(coach.assemble()) if m.kind == "rigid-body")
    assert labels == ["vehicle lateral (rigid-body)", "vehicle longitudinal (rigid-body)",
                      "vehicle yaw (rigid-body)"]
    labels = [m.label for m in modes(coach.assemble(), speed=30.0, conicity=0.2) if m.kind == "rigid-body"]
    assert labels == ["vehicle longitudinal (rigid-body)"]


def test_in_phase_and_anti_phase_bogie_bounce_by_symmetry(coach):
    """Fore-aft symmetry: bogies bouncing in phase drive only the car body's bounce, in anti-phase only
    its pitch — so the in-phase mode has no car-body pitch and the anti-phase one no car-body bounce."""
    ms = {m.label: m for m in modes(coach.assemble())}
    inph, anti = ms["bogie1+bogie2 bounce in phase"], ms["bogie1+bogie2 bounce anti-phase"]
    assert inph.energy["carbody.pitch"] < 1e-12 and inph.energy["carbody.z"] > 1e-6
    assert anti.energy["carbody.z"] < 1e-12 and anti.energy["carbody.pitch"] > 1e-6


def test_identity_matches_run_file_contract(coach):
    """vehicle_sha256 of a run file is the SHA-256 of the definition file; the text is the file as read."""
    from ridequal.runfile import file_sha256

    assert coach.sha256 == file_sha256(default_vehicle_path())
    assert coach.toml_text == default_vehicle_path().read_text(encoding="utf-8")
    assert coach.name == "Manchester benchmark coach" and coach.path == default_vehicle_path()
