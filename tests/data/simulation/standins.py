"""Test-only stand-ins for the simulator tests: a small assembled-vehicle builder with the
attributes of docs/dev/interfaces.md "Vehicle" (used where ridequal.vehicle is not needed or not
yet available). Not part of the package."""

from __future__ import annotations

import types

import numpy as np

DIRS = ("x", "y", "z", "roll", "pitch", "yaw")
G = 9.80665


def point_jac(dof_names, body, r):
    """(3, ndof) small-motion map for a point at r (body frame, from the CoG)."""
    n = len(dof_names)
    J = np.zeros((3, n))
    rx, ry, rz = r

    def put(row, d, val):
        key = f"{body}.{d}"
        if key in dof_names:
            J[row, dof_names.index(key)] += val

    for row, d, val in ((0, "x", 1.0), (0, "pitch", rz), (0, "yaw", -ry),
                        (1, "y", 1.0), (1, "yaw", rx), (1, "roll", -rz),
                        (2, "z", 1.0), (2, "roll", ry), (2, "pitch", -rx)):
        put(row, d, val)
    return J


class StandinAssembly:
    def __init__(self, bodies, wheelsets, springs, Q0, floor=None, nonlinear=()):
        """bodies/wheelsets: dicts name, mass, inertia, x, h, dofs (tuple of direction names),
        plus for wheelsets r0, contact_base. springs: (body_a, r_a(on a, from CoG), body_b, r_b,
        (kx, ky, kz), (cx, cy, cz)); body None = ground (track frame)."""
        self.bodies = []
        self.wheelsets = []
        names = []
        for b in list(bodies) + list(wheelsets):
            for d in b["dofs"]:
                names.append(f"{b['name']}.{d}")
        self.dof_names = names
        self.ndof = n = len(names)
        M = np.zeros((n, n))
        for b in list(bodies) + list(wheelsets):
            inertia = b["inertia"]
            for d in b["dofs"]:
                i = names.index(f"{b['name']}.{d}")
                M[i, i] = {"x": b["mass"], "y": b["mass"], "z": b["mass"], "roll": inertia[0],
                           "pitch": inertia[1], "yaw": inertia[2]}[d]
        self.M = M
        K = np.zeros((n, n))
        C = np.zeros((n, n))
        for a, ra, b, rb, k, c in springs:
            J = (point_jac(names, a, ra) if a else 0) - (point_jac(names, b, rb) if b else 0)
            K += J.T @ np.diag(k) @ J
            C += J.T @ np.diag(c) @ J
        self.K = K
        self.C = C
        self.bodies = [dict(b) for b in bodies]
        self.wheelsets = [dict(w, index=k + 1) for k, w in enumerate(wheelsets)]
        self._Q0 = np.asarray(Q0, dtype=float)
        self.wheel_labels = [f"{k + 1}{s}" for k in range(len(wheelsets)) for s in "LR"]
        self.wheel_x_offset = np.repeat([w["x"] for w in wheelsets], 2)
        self.nonlinear = list(nonlinear)
        if floor is not None:
            labels, pos = floor
            jac = np.array([point_jac(names, "carbody", p) for p in pos])
            self.floor_points = types.SimpleNamespace(labels=labels, positions=np.asarray(pos, float),
                                                      jacobian=jac)

    def static_wheel_loads(self):
        return self._Q0

    @property
    def total_mass(self):
        return sum(b["mass"] for b in self.bodies) + sum(w["mass"] for w in self.wheelsets)


def single_wheelset(mass=1813.0, inertia=(1120.0, 112.0, 1120.0), ky=0.0, kpsi=0.0, dofs=("y", "z", "roll", "yaw"),
                    r0=0.46, contact_base=1.5, load=None, cy=0.0):
    """One wheelset, optionally restrained laterally (ky [N/m]) and in yaw (kpsi [N·m/rad]) to the
    track frame. ``load`` = static wheel load [N] (default m·g/2)."""
    w = dict(name="wheelset1", mass=mass, inertia=inertia, x=0.0, h=r0, dofs=dofs, r0=r0,
             contact_base=contact_base)
    b0 = 0.5 * contact_base
    springs = []
    if ky or cy:
        springs.append(("wheelset1", (0.0, 0.0, 0.0), None, (0, 0, 0), (0.0, ky, 0.0), (0.0, cy, 0.0)))
    if kpsi:
        # two longitudinal springs at ±b0 give k_psi = 2·kx·b0²
        kx = kpsi / (2 * b0 * b0)
        for sgn in (1, -1):
            springs.append(("wheelset1", (0.0, sgn * b0, 0.0), None, (0, 0, 0), (kx, 0.0, 0.0), (0, 0, 0)))
    Q = mass * G / 2 if load is None else load
    a = StandinAssembly([], [w], springs, [Q, Q])
    # make the stand-in wheelset's CoG the longitudinal reference (x = 0): it is its own car body
    a.carbody_name = "wheelset1"
    return a


def simple_coach():
    """A reduced Manchester-benchmark-like coach (vehicle.md §1): car body, two bogies, four
    wheelsets; linear primary and secondary springs and dampers."""
    cb = dict(name="carbody", mass=32000.0, inertia=(56800.0, 1.97e6, 1.97e6), x=0.0, h=1.8,
              dofs=("y", "z", "roll", "pitch", "yaw"))
    bogies = [dict(name=f"bogie{i + 1}", mass=2615.0, inertia=(1722.0, 1476.0, 3067.0), x=xb, h=0.6,
                   dofs=("y", "z", "roll", "pitch", "yaw")) for i, xb in enumerate((9.5, -9.5))]
    wss = []
    for i, xw in enumerate((9.5 + 1.28, 9.5 - 1.28, -9.5 + 1.28, -9.5 - 1.28)):
        wss.append(dict(name=f"wheelset{i + 1}", mass=1813.0, inertia=(1120.0, 112.0, 1120.0), x=xw, h=0.46,
                        dofs=("y", "z", "roll", "yaw"), r0=0.46, contact_base=1.5))
    springs = []
    for bg in bogies:
        # secondary per side, at 0.8275 m above rail
        for sgn in (1, -1):
            ra = (bg["x"], sgn * 1.0, 0.8275 - cb["h"])
            rb = (0.0, sgn * 1.0, 0.8275 - bg["h"])
            springs.append(("carbody", ra, bg["name"], rb, (160e3, 160e3, 430e3), (0.0, 32e3, 20e3)))
    for k, ws in enumerate(wss):
        bg = bogies[k // 2]
        for sgn in (1, -1):
            ra = (ws["x"] - bg["x"], sgn * 1.0, 0.46 - bg["h"])
            rb = (0.0, sgn * 1.0, 0.0)
            springs.append((bg["name"], ra, ws["name"], rb, (31391e3, 3884e3, 1220e3), (15e3, 2e3, 4e3)))
    mtot = cb["mass"] + 2 * 2615.0 + 4 * 1813.0
    Q0 = np.full(8, mtot * G / 8)
    labels = ["P1", "P2", "P3"]
    pos = [(0.0, 0.0, 1.0), (9.5, 1.0, 1.0), (-9.5, -1.0, 1.0)]
    return StandinAssembly([cb] + bogies, wss, springs, Q0, floor=(labels, pos))
