"""Tether forces: the elastic catenary as a boundary-value problem (the RDA toolbox's tether model, Chin et al. 2006).

Frame and unknowns
------------------
NED (z down), arc length s of the unstretched tether from the fixed top end
(surface vessel or TMS, s = 0) to the vehicle's attachment point (s = L).
The state is the position r(s) relative to the top and the tension vector
t(s) (pointing towards increasing s); the unknown parameter of the BVP is the
force F the tether exerts on the vehicle::

    dr/ds = t/|t| (1 + |t|/EA)
    dt/ds = -w_vec - f_d(t/|t|)          w_vec = (0, 0, w)   (wet weight per metre, down)
    r(0) = 0,   r(L) = r_end,   t(L) = -F

solved with :func:`scipy.integrate.solve_bvp`.  The drag per metre of cable in a
uniform horizontal current v_c (speed V, direction beta from north) splits into
normal and tangential parts (Morison form, static cable)::

    f_d = 0.5 rho D (C_n |v_n| v_n + pi C_t |v_t| v_t),   v_t = (v_c . tau) tau,  v_n = v_c - v_t

Without current the elastic catenary has a closed form
(:func:`elastic_catenary`), used as the initial guess and as a test oracle.

Slack
-----
The formulation is singular where the tension vanishes.  A configuration whose
minimum tension falls below ``slack_tension`` (default 0.1 % of the tether's
wet weight) -- e.g. a vertical tether longer than the depth -- raises
:class:`TetherSlackError` instead of returning a meaningless solution.
"""

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_bvp
from scipy.optimize import brentq

from rda_core.design import _checks
from rda_core.errors import DesignError
from rda_core.kinematics import Rzyx

_MAX_BRACKET = 200
#: Longest tether [m]: the deepest ocean is 11 km.
MAX_TETHER_LENGTH = 1e5
_TETHER_BOUNDS = {
    "length": dict(high=MAX_TETHER_LENGTH, unit="m", reason="the deepest ocean is 11 km"),
    "diameter": dict(high=1.0, unit="m", reason="umbilicals are a few centimetres thick"),
    "EA": dict(high=1e13, unit="N", reason="a 1 m steel bar has EA = 1.6e11 N; write inf for inextensible"),
    "weight": dict(high=1e5, unit="N/m", reason="a 1 m steel bar weighs 5.4e4 N/m in water"),
    "rho": dict(low=500.0, high=2000.0, unit="kg/m^3", reason="water is 998-1,030 kg/m^3, dense brines 1,300"),
    "Cn": dict(high=100.0, reason="drag coefficients of cables are about 1"),
    "Ct": dict(high=100.0, reason="drag coefficients of cables are about 1"),
}


def _current(current):
    """(speed [m/s], direction [rad]) of a uniform current, checked."""
    speed, direction = _checks.numbers("tether.current", current, 2, what="numbers (speed [m/s], direction [rad])")
    if speed < 0 or speed > 20.0:
        raise DesignError("tether.current", f"speed must be 0 .. 20 m/s (the strongest tidal races run at about "
                                            f"8 m/s), got {speed:g}")
    return speed, direction


class TetherSlackError(DesignError):
    """The tether is slack (its tension vanishes somewhere): no taut solution."""

    def __init__(self, reason):
        super().__init__("tether", reason)


class TetherSolveError(DesignError):
    """solve_bvp did not converge for this configuration."""

    def __init__(self, reason):
        super().__init__("tether", reason)


@dataclass(frozen=True)
class Tether:
    """Tether properties (SI units).

    Parameters
    ----------
    length : float  unstretched length L [m]
    diameter : float  D [m]
    EA : float  axial stiffness [N] (``np.inf`` for inextensible)
    weight : float  wet weight per metre w [N/m] (> 0 sinks)
    Cn, Ct : float  normal and tangential drag coefficients (1.2, 0.01)
    rho : float  water density [kg/m^3]
    """

    length: float
    diameter: float
    EA: float
    weight: float
    Cn: float = 1.2
    Ct: float = 0.01
    rho: float = 1025.0

    def __post_init__(self):
        for key in ("length", "diameter", "EA", "weight", "rho", "Cn", "Ct"):
            v = getattr(self, key)
            if key == "EA" and _checks.is_real(v) and v == np.inf:
                object.__setattr__(self, key, np.inf)
                continue
            sign = dict(nonnegative=True) if key in ("Cn", "Ct") else dict(positive=True)
            object.__setattr__(self, key, _checks.number(f"tether.{key}", v, **sign, **_TETHER_BOUNDS[key]))

    @classmethod
    def from_material(cls, length, diameter, E, weight, **kw):
        """Tether with EA = E pi D^2 / 4 (a solid section of Young's modulus E [Pa])."""
        return cls(length=length, diameter=diameter, EA=E * np.pi * diameter ** 2 / 4, weight=weight, **kw)


def current_vector(speed, direction):
    """NED current velocity [m/s] for a speed and a direction (rad from north, towards)."""
    return np.array([speed * np.cos(direction), speed * np.sin(direction), 0.0])


# ----------------------------------------------------------------------------- closed form

def _catenary_end(H, V0, L, w, EA):
    """(horizontal, vertical) end of an elastic catenary from top tensions H, V0."""
    inv = 0.0 if np.isinf(EA) else 1.0 / EA
    VL = V0 - w * L
    x = H / w * (np.arcsinh(V0 / H) - np.arcsinh(VL / H)) + H * L * inv
    z = (np.hypot(H, V0) - np.hypot(H, VL)) / w + (V0 * L - 0.5 * w * L * L) * inv
    return x, z


def _solve_v0(H, L, w, EA, depth):
    def f(V0):
        return _catenary_end(H, V0, L, w, EA)[1] - depth
    lo, hi = -w * L, 2 * w * L + H
    for _ in range(_MAX_BRACKET):
        if f(lo) <= 0:
            break
        lo = 2 * lo - abs(hi)
    for _ in range(_MAX_BRACKET):
        if f(hi) >= 0:
            break
        hi = 2 * hi + w * L
    else:
        raise TetherSolveError(f"the tether cannot reach a depth of {depth:g} m")
    return brentq(f, lo, hi, xtol=1e-12 * (w * L + H), rtol=1e-14)


def elastic_catenary(tether, horizontal, depth):
    """Closed-form elastic catenary in still water (top at the origin).

    Parameters
    ----------
    tether : Tether
    horizontal : float  horizontal distance top -> vehicle end (> 0) [m]
    depth : float  vertical distance top -> vehicle end, down positive [m]

    Returns
    -------
    H, V0 : float
        Horizontal tension and the vertical tension component at the top [N]
        (the force on the vehicle is ``(-H, -(V0 - w L))`` in the vertical
        plane through both ends, horizontal part pointing back to the top).
    """
    L, w, EA = tether.length, tether.weight, tether.EA
    if horizontal <= 0:
        raise DesignError("tether.offset", "the closed form needs a horizontal distance > 0")
    chord = np.hypot(horizontal, depth)
    if np.isinf(EA) and chord >= L:
        raise TetherSolveError(f"an inextensible tether of {L:g} m cannot span {chord:.6g} m")
    def g(H):
        return _catenary_end(H, _solve_v0(H, L, w, EA, depth), L, w, EA)[0] - horizontal
    lo = 1e-9 * w * L
    hi = w * L * max(1.0, horizontal / max(L - chord, 1e-9 * L))
    if np.isfinite(EA) and chord >= L:
        hi = max(hi, 2 * EA * (chord / L - 1) + w * L)
    for _ in range(_MAX_BRACKET):
        if g(hi) >= 0:
            break
        hi *= 4
    else:
        raise TetherSolveError(f"no catenary reaches a horizontal distance of {horizontal:g} m")
    if g(lo) > 0:
        raise TetherSlackError(f"horizontal tension below {lo:.3g} N: the tether hangs slack")
    H = brentq(g, lo, hi, xtol=1e-13 * hi, rtol=1e-13)
    return H, _solve_v0(H, L, w, EA, depth)


# ----------------------------------------------------------------------------- BVP

def _drag(tau, tether, v_c):
    """Drag per metre on the cable for unit tangents ``tau`` (3, m)."""
    vt_mag = v_c @ tau
    v_t = tau * vt_mag
    v_n = v_c[:, None] - v_t
    k = 0.5 * tether.rho * tether.diameter
    return k * (tether.Cn * np.linalg.norm(v_n, axis=0) * v_n + np.pi * tether.Ct * np.abs(vt_mag) * v_t)


def _make_rhs(tether, v_c):
    inv = 0.0 if np.isinf(tether.EA) else 1.0 / tether.EA
    w_vec = np.array([0.0, 0.0, tether.weight])[:, None]
    still = not np.any(v_c)

    def rhs(s, y, p):
        t = y[3:]
        T = np.linalg.norm(t, axis=0)
        tau = t / T
        dr = tau * (1 + T * inv)
        dt = -np.broadcast_to(w_vec, t.shape) if still else -(w_vec + _drag(tau, tether, v_c))
        return np.vstack([dr, dt])
    return rhs


def _guess(tether, end, s):
    """Initial guess (6, m) and F (3,) from the still-water closed form."""
    L, w = tether.length, tether.weight
    h = np.hypot(end[0], end[1])
    inv = 0.0 if np.isinf(tether.EA) else 1.0 / tether.EA
    if h < 1e-9 * L:
        V0 = vertical_top_tension(tether, end[2])
        Vs = V0 - w * s
        y = np.vstack([0 * s, 0 * s, s + (V0 * s - 0.5 * w * s * s) * inv, 0 * s, 0 * s, Vs])
        return y, np.array([0.0, 0.0, -(V0 - w * L)])
    H, V0 = elastic_catenary(tether, h, end[2])
    Vs = V0 - w * s
    x = H / w * (np.arcsinh(V0 / H) - np.arcsinh(Vs / H)) + H * s * inv
    z = (np.hypot(H, V0) - np.hypot(H, Vs)) / w + (V0 * s - 0.5 * w * s * s) * inv
    u = np.array([end[0], end[1]]) / h
    y = np.vstack([u[0] * x, u[1] * x, z, u[0] * H + 0 * s, u[1] * H + 0 * s, Vs])
    return y, -y[3:, -1]


def vertical_top_tension(tether, depth):
    """Top tension [N] of a vertical elastic tether reaching ``depth``; slack raises."""
    L, w = tether.length, tether.weight
    if np.isinf(tether.EA):
        raise TetherSlackError("an inextensible vertical tether is taut only at depth == length")
    V0 = tether.EA * (depth - L) / L + 0.5 * w * L
    if V0 - w * L <= 1e-3 * w * L:
        raise TetherSlackError(f"vertical tether of length {L:g} m reaching {depth:g} m carries no "
                               "tension at the vehicle: it is slack")
    return V0


@dataclass(frozen=True)
class TetherSolution:
    """A solved tether configuration (NED, relative to the top end).

    Attributes
    ----------
    force : ndarray (3,)  force of the tether on the vehicle, NED [N]
    top_force : ndarray (3,)  force of the tether on the top fixture, NED [N]
    s : ndarray (m,)  unstretched arc length [m]
    r : ndarray (3, m)  positions [m]
    tension : ndarray (m,)  [N]
    end : ndarray (3,)  vehicle end relative to the top [m]
    """

    force: np.ndarray
    top_force: np.ndarray
    s: np.ndarray
    r: np.ndarray
    tension: np.ndarray
    end: np.ndarray

    @property
    def horizontal_force(self):
        """Magnitude of the horizontal force on the vehicle [N]."""
        return float(np.hypot(self.force[0], self.force[1]))

    def body_load(self, attitude=(0.0, 0.0, 0.0), attachment=(0.0, 0.0, 0.0)):
        """Generalised force tau (6,) on the vehicle in its body frame.

        Parameters
        ----------
        attitude : array_like (3,)  (phi, theta, psi) [rad]
        attachment : array_like (3,)  attachment point in the body frame [m]

        Returns
        -------
        ndarray (6,)  [X, Y, Z, K, M, N] in N and N m (moment about the body origin)
        """
        f_b = Rzyx(*attitude).T @ self.force
        return np.concatenate([f_b, np.cross(np.asarray(attachment, dtype=float), f_b)])


def solve_tether(tether, end, current=(0.0, 0.0), slack_tension=None, tol=1e-6, nodes=41):
    """Solve the tether BVP for a vehicle end point relative to the top.

    Parameters
    ----------
    tether : Tether
    end : array_like (3,)
        Attachment point relative to the top end, NED [m] (z = depth below the top).
    current : (float, float)
        Uniform current (speed [m/s], direction [rad] from north, towards).
    slack_tension : float or None
        Minimum admissible tension [N] (default ``1e-3 * w * L``).
    tol : float
        solve_bvp tolerance.
    nodes : int
        Initial mesh size.

    Returns
    -------
    TetherSolution

    Raises
    ------
    TetherSlackError
        The configuration is slack.
    TetherSolveError
        solve_bvp did not converge.
    """
    if not isinstance(tether, Tether):
        raise DesignError("tether", f"must be a Tether, got {type(tether).__name__}")
    end = np.array(_checks.numbers("tether.end", end, 3, what="numbers [m]", high=MAX_TETHER_LENGTH, unit="m",
                                   reason="the deepest ocean is 11 km"))
    current = _current(current)
    tol = _checks.number("tether.tol", tol, positive=True, high=1.0, low=1e-12)
    if isinstance(nodes, bool) or not isinstance(nodes, (int, np.integer)) or not 3 <= nodes <= 10000:
        raise DesignError("tether.nodes", f"must be an integer 3 .. 10000, got {nodes!r}")
    L = tether.length
    slack = 1e-3 * tether.weight * L if slack_tension is None else _checks.number(
        "tether.slack_tension", slack_tension, nonnegative=True, high=1e13, unit="N")
    s = L * (1 - np.cos(np.linspace(0, np.pi, nodes))) / 2
    y0, p0 = _guess(tether, end, s)
    v_c = current_vector(*current)

    def bc(ya, yb, p):
        return np.concatenate([ya[:3], yb[:3] - end, yb[3:] + p])

    sol = solve_bvp(_make_rhs(tether, v_c), bc, s, y0, p=p0, tol=tol, max_nodes=20000)
    if sol.status != 0:
        raise TetherSolveError(f"solve_bvp failed for end {end.round(3).tolist()}: {sol.message}")
    tension = np.linalg.norm(sol.y[3:], axis=0)
    if tension.min() < slack:
        raise TetherSlackError(f"minimum tension {tension.min():.3g} N < {slack:.3g} N: slack tether")
    return TetherSolution(force=-sol.y[3:, -1].copy(), top_force=sol.y[3:, 0].copy(), s=sol.x,
                          r=sol.y[:3], tension=tension, end=end)


def tether_force(tether, offset, depth, bearing=0.0, current=(0.0, 0.0), attachment=(0.0, 0.0, 0.0),
                 attitude=(0.0, 0.0, 0.0), **options):
    """Force and moment of the tether on the vehicle.

    Parameters
    ----------
    tether : Tether
    offset : float
        Horizontal distance of the attachment point from the top end [m].
    depth : float
        Depth of the attachment point below the top end [m].
    bearing : float
        Direction of the offset from north [rad].
    current : (float, float)
        (speed [m/s], direction [rad]) of a uniform current.
    attachment : array_like (3,)
        Attachment point in the body frame [m] (for the moment).
    attitude : array_like (3,)
        Vehicle (phi, theta, psi) [rad].
    **options
        Passed to :func:`solve_tether`.

    Returns
    -------
    tau : ndarray (6,)
        Body-frame force [N] and moment about the body origin [N m].
    solution : TetherSolution
    """
    offset = _checks.number("tether.offset", offset, nonnegative=True, high=MAX_TETHER_LENGTH, unit="m",
                            reason="the deepest ocean is 11 km")
    depth = _checks.number("tether.depth", depth, high=MAX_TETHER_LENGTH, unit="m", reason="the deepest ocean is 11 km")
    bearing = _checks.number("tether.bearing", bearing, high=1e3, unit="rad")
    attachment = _checks.numbers("tether.attachment", attachment, 3, what="numbers [m]", **_checks.LENGTH)
    attitude = _checks.numbers("tether.attitude", attitude, 3, what="angles [rad]", high=1e3, unit="rad")
    end = np.array([offset * np.cos(bearing), offset * np.sin(bearing), depth])
    sol = solve_tether(tether, end, current, **options)
    return sol.body_load(attitude, attachment), sol
