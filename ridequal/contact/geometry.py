"""Contact pre-processor: wheel–rail contact tables on a uniform lateral grid.

Frames and signs (see docs/contact.md for the full contract)
----------------------------------------------------------
*Per-wheel local frame*: lateral ``η`` in the track plane, **positive toward the field side** of that
wheel's rail (outward, away from the track centre), origin at the taping line of the wheel when the
wheelset is centred; vertical positive up.  The left wheel's outward is the track's +y, the right
wheel's is −y, so for a wheelset at lateral displacement ``y`` (track frame, + left) relative to the
rails, the relative lateral displacement of each wheel toward the field side of its rail is::

    u_L = +(y_ws − y_rail_L)        u_R = −(y_ws − y_rail_R)

(``y_rail`` the lateral rail irregularity, + left).  ``u > 0`` closes the flange clearance.

*Per-wheel table* (wheel axis parallel to the track plane, wheel lowered until first contact):
arrays over ``u`` for ``npatch = 2`` patches ``k`` (0: tread, 1: flange/second patch).  Patch 1 is the
contact on the flange side of ``s_split`` (wheel-profile coordinate of the largest jump of the contact
point).  A patch exists where the wheel–rail distance has a local minimum on its side; elsewhere (and
for patch 1 of a pair without a jump) its gap is ``GAP_NONE``.

*Wheelset table*: both wheels in rigid contact, wheelset free to roll: ``Δr``, roll, centre rise.

Contact angle ``γ_k`` is the slope angle of the contact tangent in the local frame, ``tan γ = dz/dη``;
it is positive for tread and flange contact alike.  The normal force ``N`` of the rail on the wheel
has, in the local frame, components ``(−N sin γ, +N cos γ)``: its lateral component points toward the
track centre for γ > 0.  In the track frame: left wheel ``F_y = −N sin γ_L``, right wheel
``F_y = +N sin γ_R``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ridequal.contact import hertz as _hertz
from ridequal.contact.creep import kalker_coefficients
from ridequal.contact.profiles import Profile, get_profile
from ridequal.errors import InputError

__all__ = ["ContactTable", "contact_table", "build_contact_table", "GAP_NONE", "TABLE_VERSION"]

GAP_NONE = 1.0
"""Gap [m] stored for a patch that does not exist at that displacement (never closes)."""
TABLE_VERSION = 2
"""Bumped whenever table content changes (part of the cache key)."""

_PER_WHEEL = ("gap", "r", "gamma", "eta", "y_wheel", "y_rail", "A", "B", "C", "a1", "b1", "c11",
              "c22", "c23")
_WHEELSET = ("y", "dr", "r_L", "r_R", "phi", "z", "gamma_L", "gamma_R", "yc_L", "yc_R")


@dataclasses.dataclass(eq=False)
class ContactTable:
    """Wheel–rail contact tables on a uniform grid (all SI: m, rad, N).

    Per wheel (one wheel on its rail; the same table serves left and right), over ``u`` (n_u,):

    =========  ===========  ================================================================
    name       shape        meaning
    =========  ===========  ================================================================
    u          (n_u,)       relative lateral displacement of the wheel toward the field side [m]
    h          (n_u,)       rise of the wheel centre at rest on the rail, relative to u = 0 [m]
    gap        (2, n_u)     vertical gap at patch k when the wheel rests (0 in contact;
                            GAP_NONE = 1 m where the patch does not exist) [m]
    r          (2, n_u)     rolling radius at patch k [m]
    gamma      (2, n_u)     contact angle, tan γ = dz/dη in the local frame (+ tread & flange) [rad]
    eta        (2, n_u)     lateral contact position, local frame (origin nominal taping line) [m]
    y_wheel    (2, n_u)     contact position on the wheel profile (profile frame) [m]
    y_rail     (2, n_u)     contact position on the rail, from the rail profile origin [m]
    A, B       (2, n_u)     relative curvature terms, rolling / lateral (gap = A x² + B y²) [1/m]
    C          (2, n_u)     Hertz constant, N = C·δ^1.5 [N/m^1.5]
    a1, b1     (2, n_u)     semi-axes per N^(1/3): a = a1·N^(1/3) (rolling), b (lateral)
    c11 …      (2, n_u)     Kalker coefficients c11, c22, c23 at a/b = a1/b1 [-]
    =========  ===========  ================================================================

    Per wheelset (rigid, both wheels in contact, free roll), over ``y`` (n_y,) = the same grid:
    ``dr`` = r_L − r_R, ``r_L``, ``r_R``, ``phi`` (roll, + = left side up) [rad], ``z`` (centre rise
    relative to y = 0) [m], ``gamma_L``, ``gamma_R`` (local convention as above, relative to the track
    plane) [rad], ``yc_L``, ``yc_R`` (track-frame lateral position of the contact points from the
    track centreline, + left) [m]; ``e0`` = half the distance between the contact points at y = 0.

    Simulator use: for a wheel of actual height ``z_w`` (its centre, relative to the rest position at
    u = 0, including the roll's effect at the patch, ``z_ws ± φ·(b_w + eta_k)``), the vertical
    penetration of patch k is ``Δ_k = h(u) − z_w − gap_k(u)`` and the normal approach
    ``δ_k = Δ_k·cos γ_k``; ``N_k = C_k·max(δ_k, 0)^1.5``.
    """

    u: np.ndarray
    h: np.ndarray
    gap: np.ndarray
    r: np.ndarray
    gamma: np.ndarray
    eta: np.ndarray
    y_wheel: np.ndarray
    y_rail: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    a1: np.ndarray
    b1: np.ndarray
    c11: np.ndarray
    c22: np.ndarray
    c23: np.ndarray
    y: np.ndarray
    dr: np.ndarray
    r_L: np.ndarray
    r_R: np.ndarray
    phi: np.ndarray
    z: np.ndarray
    gamma_L: np.ndarray
    gamma_R: np.ndarray
    yc_L: np.ndarray
    yc_R: np.ndarray
    r0: float
    e0: float
    b_w: float
    npatch: int
    s_split: float
    params: dict = dataclasses.field(default_factory=dict)
    flange_clearance: float = math.inf
    flange_stiffness: float = 0.0

    # ------------------------------------------------------------------ grid helpers
    @property
    def u0(self) -> float:
        """First grid value [m]."""
        return float(self.u[0])

    @property
    def du(self) -> float:
        """Grid step [m]."""
        return float(self.u[1] - self.u[0])

    def arrays(self) -> dict:
        """All arrays as a dict of plain contiguous float64 numpy arrays (for numba)."""
        out = {k: np.ascontiguousarray(getattr(self, k), dtype=float)
               for k in ("u", "h") + _PER_WHEEL + _WHEELSET}
        return out

    def at(self, name: str, u, patch: int | None = None):
        """Linear interpolation of a per-wheel (``patch`` given) or 1-D array at ``u`` [m]."""
        arr = getattr(self, name)
        if arr.ndim == 2:
            arr = arr[0 if patch is None else patch]
        return np.interp(u, self.u, arr)

    def normal_approach(self, u, z_w, patch: int):
        """Normal approach δ ≥ 0 [m] of ``patch`` for a wheel at ``u`` [m] whose centre is ``z_w`` [m]
        above its rest position at u = 0 (at that patch, roll included): ``(h − z_w − gap)·cos γ``."""
        h = np.interp(u, self.u, self.h)
        g = np.interp(u, self.u, self.gap[patch])
        gam = np.interp(u, self.u, self.gamma[patch])
        return np.maximum((h - np.asarray(z_w, float) - g) * np.cos(gam), 0.0)

    # ------------------------------------------------------------------ derived figures
    def conicity(self, amplitude=(0.001, 0.002, 0.003, 0.004, 0.005, 0.006),
                 method: str = "wavelength"):
        """Equivalent conicity at the amplitudes [m]: EN 15302 Annex B (``"wavelength"``), or
        ``"harmonic"`` / ``"regression"`` (Annex C); see :mod:`ridequal.contact.conicity`."""
        from ridequal.contact.conicity import equivalent_conicity

        return equivalent_conicity(self.y, self.dr, amplitude, method=method, e0=self.e0, r0=self.r0)

    def summary(self) -> dict:
        """Key figures as plain JSON-ready values (SI units)."""
        amps = (0.001, 0.002, 0.003, 0.004, 0.005, 0.006)
        inside = [a for a in amps if a <= self.u[-1]]

        def f(x):
            return None if x is None or not math.isfinite(x) else float(x)

        return {
            "params": dict(self.params),
            "npatch": int(self.npatch),
            "e0": float(self.e0),
            "jump_onset": f(self.jump_onset()),
            "flange_onset": f(self.flange_onset()),
            "conicity": {f"{a * 1000:g}mm": float(c)
                         for a, c in zip(inside, self.conicity(inside), strict=True)} if inside else {},
        }

    def contact_patch(self) -> np.ndarray:
        """Index (0/1) of the patch in rigid contact at each u (the one with zero gap)."""
        return np.argmin(self.gap, axis=0)

    def flange_onset(self, angle: float = math.radians(45.0)) -> float:
        """Smallest u > 0 [m] at which the rigid contact's angle exceeds ``angle`` [rad] (flange).

        NaN when it does not happen within the table.
        """
        k = self.contact_patch()
        g = self.gamma[k, np.arange(self.u.size)]
        m = (self.u > 0) & (g > angle)
        return float(self.u[int(np.argmax(m))]) if np.any(m) else math.nan

    def jump_onset(self) -> float:
        """Smallest u > 0 [m] at which the rigid contact moves to patch 1 (two-point contact)."""
        if self.npatch < 2:
            return math.nan
        m = (self.u > 0) & (self.contact_patch() == 1)
        return float(self.u[int(np.argmax(m))]) if np.any(m) else math.nan

    def second_patch_onset(self, delta: float = 1e-4) -> float:
        """Smallest u > 0 [m] at which patch 1 is within ``delta`` [m] of the rail (elastic overlap)."""
        if self.npatch < 2:
            return math.nan
        m = (self.u > 0) & (self.gap[1] <= delta)
        if not np.any(m):
            return math.nan
        return float(self.u[int(np.argmax(m))])

    # ------------------------------------------------------------------ persistence
    def to_npz_dict(self) -> dict:
        """Everything as arrays (for the disk cache)."""
        import json

        d = self.arrays()
        d["_scalars"] = np.array([self.r0, self.e0, self.b_w, self.npatch, self.s_split,
                                  self.flange_clearance, self.flange_stiffness])
        d["_params"] = np.array(json.dumps(self.params, sort_keys=True, default=str))
        return d

    @classmethod
    def from_npz_dict(cls, d) -> "ContactTable":
        import json

        sc = d["_scalars"]
        kw = {k: np.array(d[k]) for k in ("u", "h") + _PER_WHEEL + _WHEELSET}
        return cls(**kw, r0=float(sc[0]), e0=float(sc[1]), b_w=float(sc[2]), npatch=int(sc[3]),
                   s_split=float(sc[4]), flange_clearance=float(sc[5]),
                   flange_stiffness=float(sc[6]), params=json.loads(str(d["_params"])))

    # ------------------------------------------------------------------ analytic cone
    @classmethod
    def conical(cls, conicity: float, r0: float = 0.46, b: float = 0.75, *, u_max: float = 0.02,
                du: float = 1e-4, gamma: float | None = None, rail_radius: float = 0.3,
                E: float = _hertz.E_STEEL, nu: float = _hertz.NU_STEEL,
                flange_clearance: float = math.inf, flange_stiffness: float = 0.0) -> "ContactTable":
        """Tables of an ideal conical wheelset on knife-edge-like rails (tests: Klingel, V_crit).

        ``r = r0 + λu`` per wheel (so Δr = 2λy exactly), ``h = λu``, contact at ``η = 0`` (lateral
        positions ±b), constant contact angle ``γ = atan(λ)`` unless given, Hertz constants of a
        laterally straight cone on a rail crown of ``rail_radius`` [m]; no second patch
        (``gap[1] = GAP_NONE``).  A flange may be represented by the simulator as a lateral spring
        ``flange_stiffness`` [N/m] beyond ``flange_clearance`` [m] (stored, not applied here).

        Parameters
        ----------
        conicity : float
            λ [-].
        r0 : float
            Nominal rolling radius [m].
        b : float
            Half the distance between the contact points [m].
        """
        if not (0 <= conicity < 1):
            raise InputError(f"conicity must be in [0, 1), got {conicity}")
        if r0 <= 0 or b <= 0:
            raise InputError("r0 and b must be > 0")
        u = _grid(u_max, du)
        n = u.size
        g = math.atan(conicity) if gamma is None else float(gamma)
        r = np.vstack([r0 + conicity * u, r0 + conicity * u])
        A = 0.5 * math.cos(g) / r
        B = np.full_like(A, 0.5 / rail_radius)
        a1, b1, C = _hertz.hertz_constants(A.ravel(), B.ravel(), E, nu)
        a1, b1, C = a1.reshape(A.shape), b1.reshape(A.shape), C.reshape(A.shape)
        c11, c22, c23 = (c.reshape(A.shape) for c in kalker_coefficients((a1 / b1).ravel(), nu))
        gap = np.vstack([np.zeros(n), np.full(n, GAP_NONE)])
        zeros = np.zeros((2, n))
        y = u.copy()
        dr = 2 * conicity * y
        return cls(u=u, h=conicity * u, gap=gap, r=r, gamma=np.full((2, n), g), eta=zeros.copy(),
                   y_wheel=np.vstack([-u, -u]), y_rail=zeros.copy(), A=A, B=B, C=C, a1=a1, b1=b1,
                   c11=c11, c22=c22, c23=c23, y=y, dr=dr, r_L=r0 + conicity * y,
                   r_R=r0 - conicity * y, phi=conicity * y / b, z=np.zeros(n),
                   gamma_L=np.full(n, g), gamma_R=np.full(n, g), yc_L=np.full(n, b),
                   yc_R=np.full(n, -b), r0=float(r0), e0=float(b), b_w=float(b), npatch=1,
                   s_split=math.nan,
                   params={"kind": "conical", "conicity": conicity, "r0": r0, "b": b, "E": E,
                           "nu": nu},
                   flange_clearance=float(flange_clearance),
                   flange_stiffness=float(flange_stiffness))


def _grid(u_max, du):
    if not (du > 0 and u_max > 0):
        raise InputError(f"u_max and du must be > 0, got {u_max}, {du}")
    m = int(round(u_max / du))
    if m < 2:
        raise InputError("u_max must be at least 2 grid steps")
    return np.arange(-m, m + 1) * du


def _incline(p: Profile, beta: float, depth: float = 0.030):
    """Rail points rotated by the inclination β (top tilted toward the track centre)."""
    cb, sb = math.cos(beta), math.sin(beta)
    y = p.y * cb - p.z * sb
    z = p.y * sb + p.z * cb
    keep = z >= z.max() - depth
    y, z = y[keep], z[keep]
    order = np.argsort(y)
    y, z = y[order], z[order]
    ok = np.concatenate([[True], np.diff(y) > 1e-10])
    return y[ok], z[ok]


def _gauge_point(y, z, depth):
    """Lateral position of the gauge-side point ``depth`` below the top (rail frame)."""
    itop = int(np.argmax(z))
    zt = z[itop] - depth
    ys, zs = y[: itop + 1], z[: itop + 1]
    below = np.nonzero(zs <= zt)[0]
    if below.size == 0:
        raise InputError(f"rail profile does not reach {depth * 1000:.0f} mm below its top on the "
                         "gauge side (needed to place it at the gauge)")
    j = below[-1]
    return float(np.interp(zt, [zs[j], zs[j + 1]], [ys[j], ys[j + 1]]))


def _parabolic_min(vals, j):
    """Sub-grid refinement of a discrete minimum: (offset in [-0.5, 0.5] steps, refined value)."""
    n = vals.shape[1]
    jm = np.clip(j - 1, 0, n - 1)
    jp = np.clip(j + 1, 0, n - 1)
    rows = np.arange(vals.shape[0])
    f0 = vals[rows, j]
    fm = vals[rows, jm]
    fp = vals[rows, jp]
    ok = np.isfinite(fm) & np.isfinite(fp) & (jm != j) & (jp != j) & (fm < 1.0) & (fp < 1.0)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        den = fm - 2 * f0 + fp
        off = np.where(ok & (den > 0), 0.5 * (fm - fp) / den, 0.0)
        off = np.clip(np.nan_to_num(off), -0.5, 0.5)
        val = f0 - 0.25 * (fm - fp) * off
    val = np.where(ok & (den > 0), np.minimum(val, f0), f0)
    return off, val


def build_contact_table(wheel: Profile, rail: Profile, *, gauge: float, back_to_back: float,
                        r0: float, inclination: float, u_max: float, du: float,
                        E: float = _hertz.E_STEEL, nu: float = _hertz.NU_STEEL,
                        gauge_depth: float = 0.014, smoothing: float = 0.0,
                        max_step: float = 2e-5, s_split: float | None = None) -> ContactTable:
    """Compute the tables (no cache); see :func:`contact_table`."""
    if not (1.0 < gauge < 2.0) or not (0.9 * gauge - 0.5 < back_to_back < gauge):
        raise InputError(f"implausible gauge/back-to-back {gauge} m / {back_to_back} m")
    if not (0.2 < r0 < 0.7):
        raise InputError(f"r0 must be a wheel radius in m (0.2 … 0.7), got {r0}")
    if not (0 <= inclination < 0.2):
        raise InputError(f"inclination must be a slope in [0, 0.2), got {inclination}")
    u = _grid(u_max, du)
    m = (u.size - 1) // 2
    nsub = max(1, int(math.ceil(du / max_step - 1e-9)))
    de = du / nsub
    b_w = back_to_back / 2 - wheel.flange_back  # taping-line semi-distance
    beta = math.atan(inclination)
    yr, zr = _incline(rail, beta)
    yg = _gauge_point(yr, zr, gauge_depth)
    shift = (gauge / 2 - b_w) - yg  # rail frame -> local frame (η = y_rail_frame + shift)
    ztop = zr.max()
    rail_inc = Profile(rail.name, "rail", yr, zr - ztop)
    eta0 = yr[0] + shift
    n_eta = int(math.floor((yr[-1] - yr[0]) / de)) + 1
    eta = eta0 + np.arange(n_eta) * de
    zr_s, dzr, d2zr = rail_inc.sample(eta - shift, smoothing)
    # wheel grid s_q = eta0 - m du + q de, q = j + (2m - i) nsub
    nq = n_eta + 2 * m * nsub
    s = eta0 - m * du + np.arange(nq) * de
    zw_s, dzw, d2zw = wheel.sample(s, smoothing)
    outside = (s < wheel.y[0]) | (s > wheel.y[-1])
    zw_gap = np.where(outside, 10.0, zw_s)
    ii = np.arange(u.size)
    Q = np.arange(n_eta)[None, :] + ((2 * m - ii) * nsub)[:, None]
    D = zw_gap[Q] - zr_s[None, :]  # (n_u, n_eta) wheel above rail when the wheel centre is at 0
    S = s[Q]  # wheel coordinate of each cell
    jmin = np.argmin(D, axis=1)
    s_star = S[ii, jmin]
    # split between tread and flange patch: the largest jump of the single contact point
    js = np.abs(np.diff(s_star))
    k = int(np.argmax(js))
    if s_split is not None:
        npatch = 2
    elif js[k] > 1.5e-3:
        s_split = 0.5 * (s_star[k] + s_star[k + 1])  # the largest jump of the contact point
        npatch = 2
    else:
        s_split = math.nan
        npatch = 1
    off_all, dmin = _parabolic_min(D, jmin)
    lift = -dmin
    h = lift - lift[m]
    out = {name: np.empty((2, u.size)) for name in _PER_WHEEL}
    for p in range(2):
        if npatch == 1 and p == 1:
            for name in _PER_WHEEL:
                out[name][1] = out[name][0]
            out["gap"][1] = GAP_NONE
            break
        if npatch == 1:
            Dp = D
        else:
            mask = (S > s_split) if p == 0 else (S <= s_split)
            Dp = np.where(mask, D, np.inf)
        jp = np.argmin(Dp, axis=1)
        empty = ~np.isfinite(Dp[ii, jp]) | (Dp[ii, jp] > 1.0)
        if npatch == 2 and p == 1 and np.any(empty):
            jp = np.where(empty, jmin, jp)  # no flange-side material over the rail: use patch 0
        offp, vp = _parabolic_min(Dp, jp)
        gap = np.where(empty, GAP_NONE, np.maximum(vp - dmin, 0.0))
        if npatch == 2:
            # a minimum on the split line or at the rail's end is not a contact of its own (the
            # distance there still falls toward the other patch): that patch does not exist here
            pseudo = (np.abs(S[ii, jp] - s_split) < 2.5 * de) | (jp == 0) | (jp == n_eta - 1)
            gap = np.where(pseudo & (gap > 1e-9), GAP_NONE, gap)
        eta_c = eta[jp] + offp * de
        qc = (jp + (2 * m - ii) * nsub) + offp
        sw = eta0 - m * du + qc * de  # = eta_c - u
        zw_c = np.interp(sw, s, zw_s)
        dzw_c = np.interp(sw, s, dzw)
        d2zw_c = np.interp(sw, s, d2zw)
        dzr_c = np.interp(eta_c, eta, dzr)
        d2zr_c = np.interp(eta_c, eta, d2zr)
        slope = 0.5 * (dzw_c + dzr_c)
        gam = np.arctan(slope)
        rr = r0 - zw_c
        kw = d2zw_c / (1 + dzw_c**2) ** 1.5
        kr = -d2zr_c / (1 + dzr_c**2) ** 1.5
        A = 0.5 * np.cos(gam) / rr
        B = 0.5 * (kw + kr)
        B = np.maximum(B, A / 50.0)  # conformal limit: keep the ellipse a/b ≤ ~ 25 (documented)
        a1, b1, C = _hertz.hertz_constants(A, B, E, nu)
        c11, c22, c23 = kalker_coefficients(a1 / b1, nu)
        out["gap"][p] = gap
        out["r"][p] = rr
        out["gamma"][p] = gam
        out["eta"][p] = eta_c
        out["y_wheel"][p] = sw
        out["y_rail"][p] = eta_c - shift
        out["A"][p], out["B"][p], out["C"][p] = A, B, C
        out["a1"][p], out["b1"][p] = a1, b1
        out["c11"][p], out["c22"][p], out["c23"][p] = c11, c22, c23
    if npatch == 2:
        # the patch in contact has gap exactly 0 (the other one carries the sub-grid residue)
        g0 = out["gap"]
        both = np.minimum(g0[0], g0[1])
        g0 -= np.where(both < GAP_NONE, both, 0.0)[None, :]
    ws = _wheelset(D, eta, de, u, m, s, zw_s, dzr, b_w, r0)
    params = {"wheel": wheel.name, "rail": rail.name, "gauge": gauge, "back_to_back": back_to_back,
              "r0": r0, "inclination": inclination, "u_max": float(u[-1]), "du": du, "E": E,
              "nu": nu, "gauge_depth": gauge_depth, "smoothing": smoothing, "grid_step": de,
              "rail_shift": shift}
    return ContactTable(u=u, h=h, **out, **ws, r0=float(r0), b_w=float(b_w), npatch=npatch,
                        s_split=float(s_split), params=params)


def _wheelset(D, eta, de, u, m, s, zw_s, dzr, b_w, r0, iters: int = 6):
    """Rigid wheelset in two-point contact with free roll, for y on the u grid."""
    n = u.size
    iL = np.arange(n)  # u_L = y
    iR = iL[::-1]  # u_R = -y
    lever = b_w + eta  # distance from the wheelset centre of the local positions
    DL, DR = D[iL], D[iR]
    phi = np.zeros(n)
    rows = np.arange(n)
    for _ in range(iters):
        dL = DL + phi[:, None] * lever[None, :]
        dR = DR - phi[:, None] * lever[None, :]
        jL = np.argmin(dL, axis=1)
        jR = np.argmin(dR, axis=1)
        oL, mL = _parabolic_min(dL, jL)
        oR, mR = _parabolic_min(dR, jR)
        eL = eta[jL] + oL * de
        eR = eta[jR] + oR * de
        f = mL - mR
        phi = phi - f / ((b_w + eL) + (b_w + eR))
    z = -(mL + mR) / 2 + phi * 0.0
    z = z - z[m]
    nsub = int(round((u[1] - u[0]) / de))
    sL = eta[0] - m * (u[1] - u[0]) + ((jL + oL) + (2 * m - iL) * nsub) * de
    sR = eta[0] - m * (u[1] - u[0]) + ((jR + oR) + (2 * m - iR) * nsub) * de
    rL = r0 - np.interp(sL, s, zw_s)
    rR = r0 - np.interp(sR, s, zw_s)
    # contact angle relative to the track plane: the rail slope at the contact point (local frame)
    gL = np.arctan(np.interp(eL, eta, dzr))
    gR = np.arctan(np.interp(eR, eta, dzr))
    del rows
    e0 = 0.5 * ((b_w + eL[m]) + (b_w + eR[m]))
    return {"y": u.copy(), "dr": rL - rR, "r_L": rL, "r_R": rR, "phi": phi, "z": z,
            "gamma_L": gL, "gamma_R": gR, "yc_L": b_w + eL, "yc_R": -(b_w + eR), "e0": float(e0)}


def contact_table(wheel="S1002", rail="UIC60", gauge: float = 1.435, back_to_back: float = 1.360,
                  r0: float = 0.46, inclination: float = 1 / 40, u_max: float = 0.02,
                  du: float = 1e-4, *, y_max: float | None = None, dy: float | None = None,
                  E: float = _hertz.E_STEEL, nu: float = _hertz.NU_STEEL,
                  gauge_depth: float = 0.014, smoothing: float = 0.0,
                  s_split: float | None = None, cache: bool = True) -> ContactTable:
    """Contact tables for a wheel profile on a rail profile (cached).

    Parameters
    ----------
    wheel, rail : str, path or Profile
        ``"S1002"`` / ``"UIC60"`` (``"60E1"``), a profile file (:func:`read_profile`), or a Profile.
    gauge : float
        Track gauge, measured ``gauge_depth`` below the rail top [m].
    back_to_back : float
        Distance between the wheels' flange back faces [m].
    r0 : float
        Rolling radius at the taping line [m].
    inclination : float
        Rail inclination (slope, 1/40) [-]; 0 for rails already inclined in their file.
    u_max, du : float
        Grid half-range and step of the relative lateral displacement [m] (``y_max``, ``dy``:
        aliases of docs/dev/interfaces.md).
    E, nu : float
        Elastic constants of wheel and rail [Pa], [-].
    s_split : float, optional
        Wheel-profile coordinate [m] separating patch 0 (field side) from patch 1 (flange side);
        default: the middle of the largest jump of the rigid contact point over the grid.
    cache : bool
        Use the in-memory and on-disk caches (:mod:`ridequal.contact.cache`).

    Returns
    -------
    ContactTable

    References
    ----------
    EN 13715:2006+A1:2010 (S1002); EN 13674-1:2011 (60E1); EN 15302:2008+A1:2010 (conicity);
    Hertz/Johnson and Kalker (see :mod:`ridequal.contact.hertz`, :mod:`ridequal.contact.creep`).
    """
    if y_max is not None:
        u_max = y_max
    if dy is not None:
        du = dy
    w = get_profile(wheel, "wheel")
    r = get_profile(rail, "rail")
    kw = dict(gauge=float(gauge), back_to_back=float(back_to_back), r0=float(r0),
              inclination=float(inclination), u_max=float(u_max), du=float(du), E=float(E),
              nu=float(nu), gauge_depth=float(gauge_depth), smoothing=float(smoothing),
              s_split=None if s_split is None else float(s_split))
    if not cache:
        return build_contact_table(w, r, **kw)
    from ridequal.contact.cache import cached_table

    return cached_table(w, r, kw, build_contact_table)
