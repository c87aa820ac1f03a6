"""Pipeline profiles: paths in NED parametrised by arc length, with their exact geometry.

A :class:`Pipeline` is a chain of pieces, each evaluated exactly in its own
arc length:

* straight lines;
* horizontal circular arcs of a turning radius, with the depth varying
  linearly along them (helices; a level arc has curvature exactly 1/R);
* smooth curves (cubic splines through points, a seabed profile), whose arc
  length is integrated by Gauss-Legendre quadrature and inverted by Newton's
  method.

Conventions: NED positions ``(x, y, z)`` [m], z down (a depth).  The azimuth
``chi`` of the tangent is measured from north (x) towards east (y); the
cross-track error is positive to the right (starboard) of the direction of
travel and the vertical error positive below the path (Fossen 2021, ch. 12,
path-tangential frame).
"""

import math
from dataclasses import dataclass

import numpy as np

from rda_core import arguments as A
from rda_core.errors import ConfigurationError

#: largest number of nodes of the guidance table
MAX_NODES = 40001
#: chord tolerance of the guidance table [m]
TABLE_TOLERANCE = 1e-4


# ---------------------------------------------------------------------- pieces
class _Line:
    def __init__(self, p0, p1):
        self.p0 = np.asarray(p0, dtype=float)
        d = np.asarray(p1, dtype=float) - self.p0
        self.length = float(np.linalg.norm(d))
        self.t = d / self.length

    def eval(self, s):
        s = np.asarray(s, dtype=float)[:, None]
        return self.p0 + s * self.t, np.broadcast_to(self.t, s.shape[:1] + (3,)).copy(), np.zeros(s.shape[:1] + (3,))


class _Helix:
    """Horizontal arc about ``center`` of radius R from angle a0, turning sgn (+1: from x towards y), sweep phi."""

    def __init__(self, center, radius, a0, sgn, sweep, z0, z1):
        self.c = np.asarray(center, dtype=float)
        self.R, self.a0, self.sgn, self.phi = float(radius), float(a0), float(sgn), float(sweep)
        self.z0, self.dz = float(z0), float(z1) - float(z0)
        self.length = math.hypot(self.R * self.phi, self.dz)

    def eval(self, s):
        s = np.asarray(s, dtype=float)
        w = self.sgn * self.phi / self.length          # d theta / ds
        th = self.a0 + w * s
        c, sn = np.cos(th), np.sin(th)
        pos = np.column_stack([self.c[0] + self.R * c, self.c[1] + self.R * sn, self.z0 + self.dz * s / self.length])
        d1 = np.column_stack([-self.R * sn * w, self.R * c * w, np.full_like(s, self.dz / self.length)])
        d2 = np.column_stack([-self.R * c * w * w, -self.R * sn * w * w, np.zeros_like(s)])
        return pos, d1, d2


class _Curve:
    """A smooth curve r(u), u in [u0, u1], given with r' and r''; reparametrised by arc length."""

    def __init__(self, r, u0, u1, breaks=None, n_table=None):
        self.r = r                      # r(u, nu) -> (m, 3): nu-th derivative
        self.u0, self.u1 = float(u0), float(u1)
        breaks = np.unique(np.r_[u0, u1, [] if breaks is None else np.asarray(breaks, dtype=float)])
        breaks = breaks[(breaks >= u0) & (breaks <= u1)]
        # fine intervals: every break interval cut into 16; 8-point Gauss-Legendre on each
        edges = np.unique(np.concatenate([np.linspace(a, b, 17) for a, b in zip(breaks[:-1], breaks[1:])]))
        xg, wg = np.polynomial.legendre.leggauss(8)
        a, b = edges[:-1, None], edges[1:, None]
        uu = (0.5 * (b - a) * xg + 0.5 * (a + b)).ravel()
        speed = np.linalg.norm(self.r(uu, 1), axis=1).reshape(a.shape[0], -1)
        if np.any(speed <= 0):
            raise ConfigurationError("the curve has a point where it stops (zero derivative): points repeat")
        seg = (0.5 * (b - a)[:, 0]) * (speed @ wg)
        self._u = edges
        self._s = np.concatenate([[0.0], np.cumsum(seg)])
        self.length = float(self._s[-1])

    def _speed(self, u):
        return np.linalg.norm(self.r(u, 1), axis=1)

    def s_of_u(self, u):
        """Arc length at parameters u (quadrature from the nearest table edge)."""
        u = np.atleast_1d(np.asarray(u, dtype=float))
        k = np.clip(np.searchsorted(self._u, u, side="right") - 1, 0, len(self._u) - 2)
        a = self._u[k]
        xg, wg = np.polynomial.legendre.leggauss(8)
        h = 0.5 * (u - a)
        uu = a[:, None] + h[:, None] * (xg + 1.0)
        sp = self._speed(uu.ravel()).reshape(uu.shape)
        return self._s[k] + h * (sp @ wg)

    def u_of_s(self, s):
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        u = np.interp(s, self._s, self._u)
        for _ in range(4):
            u = np.clip(u - (self.s_of_u(u) - s) / self._speed(u), self.u0, self.u1)
        return u

    def eval(self, s):
        u = self.u_of_s(s)
        r1, r2 = self.r(u, 1), self.r(u, 2)
        v = np.linalg.norm(r1, axis=1)[:, None]
        t = r1 / v
        d2 = (r2 - np.sum(r2 * t, axis=1)[:, None] * t) / (v * v)
        return self.r(u, 0), t, d2


# ---------------------------------------------------------------------- results
@dataclass(frozen=True)
class Projection:
    """Closest points of positions on a path (arrays, one entry per position).

    Attributes
    ----------
    s : ndarray  arc length of the closest point [m]
    point : ndarray (m, 3)  the closest point [m]
    along : ndarray  along-track error [m]: the distance beyond the ends (< 0 before the start), else 0
    cross : ndarray  horizontal cross-track error [m], > 0 right of the path
    vertical : ndarray  vertical error [m], > 0 below the path
    distance : ndarray  |position - point| [m]
    """

    s: np.ndarray
    point: np.ndarray
    along: np.ndarray
    cross: np.ndarray
    vertical: np.ndarray
    distance: np.ndarray


def frame(tangent):
    """Path-tangential unit vectors (t, n_h, n_v) (m, 3) each, from tangents (m, 3)."""
    t = np.asarray(tangent, dtype=float)
    t = t / np.linalg.norm(t, axis=1)[:, None]
    chi = np.arctan2(t[:, 1], t[:, 0])
    sg = -t[:, 2]
    cg = np.sqrt(np.maximum(0.0, 1.0 - sg * sg))
    n_h = np.column_stack([-np.sin(chi), np.cos(chi), np.zeros_like(chi)])
    n_v = np.column_stack([np.cos(chi) * sg, np.sin(chi) * sg, cg])
    return t, n_h, n_v


# ---------------------------------------------------------------------- the pipeline
class Pipeline:
    """A path in NED made of pieces, parametrised by arc length s in [0, length].

    Build one with :meth:`from_waypoints`, :meth:`from_spline`, :meth:`seabed`,
    or the generators :meth:`straight`, :meth:`s_bend`, :meth:`arc`.

    Attributes
    ----------
    length : float  [m]
    kind : str  how it was built
    seabed_depth : callable or None
        ``seabed_depth(x) -> depth [m]`` of a seabed profile (:meth:`seabed`).
    altitude : float or None  [m]
    """

    def __init__(self, pieces, kind="path", seabed_depth=None, altitude=None, description=""):
        pieces = [p for p in pieces if p.length > 1e-12]
        if not pieces:
            raise ConfigurationError("a pipeline needs a length > 0")
        self._pieces = pieces
        self._start = np.concatenate([[0.0], np.cumsum([p.length for p in pieces])])
        self.length = float(self._start[-1])
        self.kind = kind
        self.seabed_depth = seabed_depth
        self.altitude = altitude
        self.description = description
        self._table = {}
        self._spacing = None

    def __repr__(self):
        return f"<Pipeline {self.kind}: {len(self._pieces)} pieces, {self.length:.4g} m>"

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_waypoints(cls, waypoints, radius=5.0):
        """Straight legs between NED waypoints joined by horizontal circular arcs of ``radius`` [m].

        Each corner is cut by an arc tangent to both legs (the waypoint itself
        is not on the path); the depth varies linearly along every straight and
        every arc between the tangent points.  ``radius=0`` keeps sharp corners.

        Parameters
        ----------
        waypoints : sequence of (x, y, z) [m]  (at least 2; (x, y) pairs are at z = 0)
        radius : float  turning radius [m], >= 0
        """
        W = A.array("waypoints", waypoints, bound=1e7)
        if W.ndim != 2 or W.shape[1] not in (2, 3) or W.shape[0] < 2:
            raise ConfigurationError(f"waypoints must be at least 2 points (x, y, z) [m], got shape {W.shape}")
        if W.shape[1] == 2:
            W = np.column_stack([W, np.zeros(len(W))])
        R = A.real("radius", radius, low=0.0, high=1e6, unit="m")
        legs = W[1:, :2] - W[:-1, :2]
        H = np.linalg.norm(legs, axis=1)
        for k, h in enumerate(H):
            if h < 1e-9:
                raise ConfigurationError(f"waypoints {k} and {k + 1} have the same horizontal position "
                                         f"{W[k, :2].tolist()}: a leg needs a horizontal length")
        dirs = legs / H[:, None]
        n = len(W)
        d = np.zeros(n)               # tangent length at each corner
        turn = np.zeros(n)
        for k in range(1, n - 1):
            a, b = dirs[k - 1], dirs[k]
            cross, dot = a[0] * b[1] - a[1] * b[0], float(a @ b)
            turn[k] = math.atan2(cross, dot)
            if abs(abs(turn[k]) - math.pi) < 1e-9:
                raise ConfigurationError(f"waypoint {k}: the path turns back on itself (180 deg)")
            d[k] = R * math.tan(abs(turn[k]) / 2)
        for k in range(n - 1):
            need = d[k] + d[k + 1]
            if need > H[k] * (1 + 1e-12):
                raise ConfigurationError(
                    f"radius = {R:g} m does not fit between waypoints {k} and {k + 1}: the arcs need "
                    f"{need:.4g} m of a {H[k]:.4g} m leg; choose a smaller radius")

        def point_on_leg(k, dist):
            frac = dist / H[k]
            xy = W[k, :2] + dirs[k] * dist
            return np.array([xy[0], xy[1], W[k, 2] + frac * (W[k + 1, 2] - W[k, 2])])

        pieces = []
        for k in range(n - 1):
            p_in = point_on_leg(k, d[k])
            p_out = point_on_leg(k, H[k] - d[k + 1])
            pieces.append(_Line(p_in, p_out) if np.linalg.norm(p_out - p_in) > 1e-12 else None)
            if k + 1 < n - 1 and d[k + 1] > 0:
                t1, t2 = p_out, point_on_leg(k + 1, d[k + 1])
                a = dirs[k]
                sgn = 1.0 if turn[k + 1] > 0 else -1.0
                c = t1[:2] + R * sgn * np.array([-a[1], a[0]])
                a0 = math.atan2(t1[1] - c[1], t1[0] - c[0])
                pieces.append(_Helix(c, R, a0, sgn, abs(turn[k + 1]), t1[2], t2[2]))
        return cls([p for p in pieces if p is not None], kind="waypoints",
                   description=f"{n} waypoints, turning radius {R:g} m")

    @classmethod
    def from_spline(cls, points, bc_type="natural"):
        """A cubic spline through NED points (scipy CubicSpline on the chord length), by arc length.

        Parameters
        ----------
        points : sequence of (x, y, z) [m]  (at least 2, consecutive points distinct)
        bc_type : str  end conditions of :class:`scipy.interpolate.CubicSpline` ("natural", "not-a-knot", ...)
        """
        from scipy.interpolate import CubicSpline
        P = A.array("points", points, bound=1e7)
        if P.ndim != 2 or P.shape[1] not in (2, 3) or P.shape[0] < 2:
            raise ConfigurationError(f"points must be at least 2 points (x, y, z) [m], got shape {P.shape}")
        if P.shape[1] == 2:
            P = np.column_stack([P, np.zeros(len(P))])
        chord = np.linalg.norm(np.diff(P, axis=0), axis=1)
        if np.any(chord < 1e-9):
            k = int(np.argmax(chord < 1e-9))
            raise ConfigurationError(f"points {k} and {k + 1} coincide: a spline needs distinct points")
        u = np.concatenate([[0.0], np.cumsum(chord)])
        try:
            sp = CubicSpline(u, P, bc_type=bc_type if len(P) > 2 else "not-a-knot")
        except ValueError as exc:
            raise ConfigurationError(f"bc_type: {exc}") from None

        def r(uu, nu):
            return sp(uu, nu)
        return cls([_Curve(r, 0.0, u[-1], breaks=u)], kind="spline", description=f"spline through {len(P)} points")

    @classmethod
    def seabed(cls, xs, depths, altitude=2.0, y=0.0):
        """A path at ``altitude`` [m] over a seabed profile along north: z(x) = depth(x) - altitude.

        The seabed is the natural cubic spline of ``depths`` [m] at the
        northings ``xs`` [m] (increasing); the vehicle keeping this path keeps
        its altitude over the bed (see :func:`rda_core.guidance.altitude`).
        """
        from scipy.interpolate import CubicSpline
        xs = A.array("xs", xs, bound=1e7).reshape(-1)
        zs = A.array("depths", depths, bound=1e5).reshape(-1)
        if xs.shape != zs.shape or xs.size < 2:
            raise ConfigurationError(f"xs and depths need the same length >= 2, got {xs.size} and {zs.size}")
        if np.any(np.diff(xs) <= 0):
            raise ConfigurationError("xs must be increasing northings [m]")
        alt = A.real("altitude", altitude, low=0.0, high=1e4, unit="m")
        y0 = A.real("y", y, low=-1e7, high=1e7, unit="m")
        bed = CubicSpline(xs, zs, bc_type="natural" if xs.size > 2 else "not-a-knot")

        def r(u, nu):
            u = np.asarray(u, dtype=float)
            if nu == 0:
                return np.column_stack([u, np.full_like(u, y0), bed(u) - alt])
            return np.column_stack([np.full_like(u, 1.0 if nu == 1 else 0.0), np.zeros_like(u), bed(u, nu)])

        def seabed_depth(x):
            return bed(np.clip(np.asarray(x, dtype=float), xs[0], xs[-1]))
        return cls([_Curve(r, xs[0], xs[-1], breaks=xs)], kind="seabed", seabed_depth=seabed_depth, altitude=alt,
                   description=f"seabed profile of {xs.size} points at {alt:g} m altitude")

    @classmethod
    def straight(cls, length=50.0, depth=10.0, heading=0.0, start=(0.0, 0.0)):
        """A straight level pipe of ``length`` [m] at ``depth`` [m], azimuth ``heading`` [rad] from ``start``."""
        L = A.real("length", length, low=0.0, low_open=True, high=1e6, unit="m")
        z = A.real("depth", depth, low=-1e4, high=1e5, unit="m")
        h = A.real("heading", heading, low=-1e3, high=1e3, unit="rad")
        x0, y0 = (float(v) for v in A.array("start", start, shape=(2,)))
        end = (x0 + L * math.cos(h), y0 + L * math.sin(h), z)
        p = cls.from_waypoints([(x0, y0, z), end], radius=0.0)
        p.kind, p.description = "straight", f"straight, {L:g} m at {z:g} m depth"
        return p

    @classmethod
    def s_bend(cls, length=60.0, offset=10.0, depth=10.0, radius=5.0):
        """An S-bend along north: straight, a diagonal jog of ``offset`` [m] to the east, straight.

        Waypoints (0, 0), (L/3, 0), (2L/3, offset), (L, offset) at ``depth``,
        corners rounded with ``radius`` [m].
        """
        L = A.real("length", length, low=0.0, low_open=True, high=1e6, unit="m")
        o = A.real("offset", offset, low=-1e6, high=1e6, unit="m")
        z = A.real("depth", depth, low=-1e4, high=1e5, unit="m")
        p = cls.from_waypoints([(0, 0, z), (L / 3, 0, z), (2 * L / 3, o, z), (L, o, z)], radius=radius)
        p.kind, p.description = "s_bend", f"S-bend, {L:g} m long, {o:g} m offset, radius {radius:g} m"
        return p

    @classmethod
    def arc(cls, radius=20.0, angle=math.pi / 2, depth=10.0, lead_in=10.0):
        """A straight ``lead_in`` [m] north, then a level arc of ``radius`` [m] turning ``angle`` [rad].

        ``angle > 0`` turns to the east (right).
        """
        R = A.real("radius", radius, low=0.0, low_open=True, high=1e6, unit="m")
        ang = A.real("angle", angle, low=-2 * math.pi, high=2 * math.pi, unit="rad")
        z = A.real("depth", depth, low=-1e4, high=1e5, unit="m")
        li = A.real("lead_in", lead_in, low=0.0, high=1e6, unit="m")
        sgn = 1.0 if ang >= 0 else -1.0
        pieces = [_Line((0.0, 0.0, z), (li, 0.0, z))] if li > 0 else []
        pieces.append(_Helix((li, sgn * R), R, -sgn * math.pi / 2, sgn, abs(ang), z, z))
        return cls(pieces, kind="arc", description=f"arc of radius {R:g} m over {math.degrees(ang):.4g} deg")

    # ------------------------------------------------------------------ evaluation
    def _eval(self, s):
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.length)
        k = np.clip(np.searchsorted(self._start, s, side="right") - 1, 0, len(self._pieces) - 1)
        pos, d1, d2 = np.empty((s.size, 3)), np.empty((s.size, 3)), np.empty((s.size, 3))
        for i in np.unique(k):
            m = k == i
            pos[m], d1[m], d2[m] = self._pieces[i].eval(s[m] - self._start[i])
        return pos, d1, d2

    def position(self, s):
        """Points (m, 3) [m] at arc lengths s (clipped to [0, length])."""
        return self._eval(s)[0]

    def tangent(self, s):
        """Unit tangents (m, 3)."""
        return self._eval(s)[1]

    def curvature(self, s):
        """Curvature |d^2 P / ds^2| [1/m] (m,)."""
        return np.linalg.norm(self._eval(s)[2], axis=1)

    def azimuth(self, s):
        """Azimuth chi of the tangent [rad] (m,), from north towards east."""
        t = self.tangent(s)
        return np.arctan2(t[:, 1], t[:, 0])

    def frame(self, s):
        """Path-tangential unit vectors ``(t, n_h, n_v)`` at s, each (m, 3)."""
        return frame(self.tangent(s))

    # ------------------------------------------------------------------ the guidance table
    def table(self, spacing=None):
        """Nodes equally spaced in arc length for the guidance law (see :mod:`rda_core.laws.guidance`).

        Returns ``(ds, xyz (n, 3), chi (n,) unwrapped, t_z (n,))``.  The default
        spacing keeps the chords within :data:`TABLE_TOLERANCE` of the path
        (``ds <= sqrt(8 tol / kappa_max)``, at most 0.25 m, at most
        :data:`MAX_NODES` nodes).
        """
        if spacing is None:
            spacing = self._default_spacing()
        n = int(min(MAX_NODES, max(2, math.ceil(self.length / spacing) + 1)))
        if n not in self._table:
            s = np.linspace(0.0, self.length, n)
            pos, d1, _ = self._eval(s)
            chi = np.unwrap(np.arctan2(d1[:, 1], d1[:, 0]))
            self._table[n] = (self.length / (n - 1), pos, chi, d1[:, 2].copy())
        return self._table[n]

    def _default_spacing(self):
        """The table's default node spacing [m] (computed once: a pipeline does not change)."""
        if self._spacing is None:
            probe = np.linspace(0.0, self.length, min(MAX_NODES, max(2001, int(self.length / 0.05))))
            kmax = float(np.max(self.curvature(probe)))
            self._spacing = min(0.25, math.sqrt(8 * TABLE_TOLERANCE / kmax) if kmax > 0 else 0.25)
        return self._spacing

    # ------------------------------------------------------------------ projection
    def project(self, points, track=False, window=None):
        """Closest points on the path of positions (m, 3) [m], refined on the exact geometry.

        A coarse search over the table's polyline (all of it, or with
        ``track=True`` a window of ``window`` [m] about the previous sample's
        closest point, so that a trajectory is followed along paths that come
        close to themselves) is refined by Newton's method on
        ``(P(s) - p) . P'(s) = 0`` (exact on lines and arcs).

        Returns
        -------
        Projection
        """
        p = np.atleast_2d(np.asarray(points, dtype=float))
        if p.shape[1] == 2:
            p = np.column_stack([p, np.zeros(len(p))])
        if p.ndim != 2 or p.shape[1] != 3:
            raise ConfigurationError(f"points must be (m, 3) NED positions, got shape {p.shape}")
        ds, Q, _, _ = self.table()
        if track:
            w = float(window) if window is not None else max(10.0, 40 * ds)
            s = np.empty(len(p))
            prev = None
            for i, pt in enumerate(p):
                if prev is None:
                    s[i] = _coarse(Q, ds, pt[None])[0]
                else:
                    k0 = max(0, int((prev - w) / ds))
                    k1 = min(len(Q), int((prev + w) / ds) + 2)
                    s[i] = _coarse(Q[k0:k1], ds, pt[None])[0] + k0 * ds
                prev = s[i]
        else:
            step = max(1, int(1e6 // max(1, len(Q))))
            s = np.concatenate([_coarse(Q, ds, p[i:i + step]) for i in range(0, len(p), step)])
        s = self._refine(p, s)
        pos, d1, _ = self._eval(s)
        r = p - pos
        t, n_h, n_v = frame(d1)
        along = np.where(s <= 0.0, np.minimum(0.0, np.sum(r * t, 1)),
                         np.where(s >= self.length, np.maximum(0.0, np.sum(r * t, 1)), 0.0))
        return Projection(s=s, point=pos, along=along, cross=np.sum(r * n_h, 1), vertical=np.sum(r * n_v, 1),
                          distance=np.linalg.norm(r, axis=1))

    def _refine(self, p, s):
        best = s.copy()
        dbest = np.linalg.norm(p - self.position(s), axis=1)
        for _ in range(6):
            pos, d1, d2 = self._eval(s)
            r = pos - p
            f = np.sum(r * d1, 1)
            fp = np.sum(d1 * d1, 1) + np.sum(r * d2, 1)
            step = np.where(fp > 1e-9, f / np.where(fp > 1e-9, fp, 1.0), 0.0)
            s = np.clip(s - step, 0.0, self.length)
            d = np.linalg.norm(p - self.position(s), axis=1)
            better = d <= dbest
            best[better], dbest[better] = s[better], d[better]
        return best

    def errors(self, points, track=False):
        """``(along, cross, vertical)`` errors [m] of positions (see :class:`Projection`)."""
        pr = self.project(points, track=track)
        return pr.along, pr.cross, pr.vertical

    def sample(self, n=500):
        """``(s, points (n, 3))``: n points equally spaced in arc length, for plots."""
        s = np.linspace(0.0, self.length, int(n))
        return s, self.position(s)


def _coarse(Q, ds, p):
    """Arc lengths of the closest points of the polyline Q (nodes ds apart) to points p (m, 3)."""
    a, d = Q[:-1], np.diff(Q, axis=0)
    dd = np.sum(d * d, 1)
    if len(d) == 0:
        return np.zeros(len(p))
    r = p[:, None, :] - a[None]
    lam = np.clip(np.einsum("mkj,kj->mk", r, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    diff = r - lam[..., None] * d[None]
    k = np.argmin(np.einsum("mkj,mkj->mk", diff, diff), axis=1)
    return (k + lam[np.arange(len(p)), k]) * ds


__all__ = ["Pipeline", "Projection", "frame"]
