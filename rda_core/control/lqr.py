"""LQR (with optional integral action) designed on :func:`rda.linearize` (law: :func:`rda_core.laws.lqr.lqr`).

Design
------
1. The design plant: a matrix vehicle with its thrusters expressed in *force
   space* (the thrusters' linear dynamics with a unit static curve and force
   limits; the controller inverts the real static curve with
   :class:`~rda_core.control._base.CommandMap`), or a fin-actuated vehicle
   (DSRV, NPS AUV) as it is (its actuator states are vehicle states).
2. ``rda.linearize`` about the operating point: hover trim (``trim={}``) for
   matrix vehicles; the default state and default-scenario inputs (level flight
   at U0, cruise at 1.5 m/s) for the others.
3. The feedback state: all plant states but the positions that are neither
   tracked nor steady (DSRV: x; NPS AUV: x, y), augmented with the integrals
   of the tracked-output errors.  ``K = lqr(A, B, Q, R)`` with Bryson
   weights ``Q = diag(1/s_i^2)``, ``R = diag(1/u_max^2)`` (scales in
   :data:`STATE_SCALES`), solved by :func:`rda_core.analysis.riccati.lqr_gain`
   (relative Riccati residual <= 1e-9).

Control law (delta = deviation from the operating point)::

    e     = x - x0 with tracked outputs replaced by (y - y_d) (psi wrapped; for a
            6-DOF vehicle the horizontal error is rotated into the yaw frame,
            R_z(psi)^T (p - p_d), so the design at psi = 0 holds at any heading)
    u     = u0 - K [e; xa_hat - xa0; z]
    z'    = (y - y_d) - K_z^+ (sat(u) - u) / T_aw         (back-calculation)
    xa_hat' = A_a (xa_hat - xa0) + B_a (sat(u) - u0)       (actuator model copy)

The controller does not measure the thruster states: it integrates an exact
copy of the (linear) thruster dynamics driven by its own saturated demands,
as controller states.

Tuning parameters: the state scales (acceptable excursion per state, m, m/s,
rad, rad/s) and ``integral_scale`` [m s]; smaller scale = tighter control.
"""

import numpy as np

from rda_core.control import _base as B
from rda_core.errors import ConfigurationError
from rda_core.model import Plant


def _linearize():
    """rda_core.linear.linearize, imported on first use (it loads python-control)."""
    from rda_core.linear import linearize
    return linearize

#: Bryson scale by unit: acceptable excursion of a state of that unit
STATE_SCALES = {"m/s": 0.2, "rad/s": 0.2, "m": 0.1, "rad": 0.1, "rpm": 200.0}
#: overrides for fin-actuated vehicles (DSRV, NPS AUV), and the factor on ``integral_scale``
FIN_VEHICLE_SCALES = {"m": 2.0, "rad": 0.2}
FIN_VEHICLE_INTEGRAL_FACTOR = 100.0


def _force_space_actuators(vehicle, cmap):
    """The vehicle's thruster dynamics with thrust demands [N] as commands (``force_space`` of the block)."""
    acts = vehicle.default_actuators()
    if not hasattr(acts, "force_space"):
        raise ConfigurationError(f"LQR: the actuators {type(acts).__name__} have no force-space model "
                                 "(a force_space(limits) method)")
    return acts.force_space(cmap.force_limits)


def _riccati_gain(A, B_, Q, R, who):
    """K of the LQR problem: :func:`rda_core.analysis.riccati.lqr_gain` (accurate, residual-checked)."""
    from rda_core.analysis.riccati import lqr_gain
    from rda_core.errors import RiccatiError
    try:
        K, _, residual = lqr_gain(A, B_, Q, R)
    except RiccatiError as exc:
        raise ConfigurationError(f"LQR design failed for {who!r}: {exc}") from None
    return K, residual


class LQR(B.Controller):
    """Linear-quadratic regulator on the linearised vehicle (+ thrusters).

    Build it with :meth:`default_for`; the design is stored (gain ``K``,
    operating point, feedback states) and bound to a vehicle with the same
    states.  The law's one definition is :func:`rda_core.laws.lqr.lqr`.

    Parameters
    ----------
    K : array_like (n_u, n_fb + n_act + n_int)
        Feedback gain (finite), in the design's units.
    design : dict
        What :meth:`default_for` stores: ``outputs``, ``fb``, ``n_act``,
        ``n_int``, ``x0``, ``u0``, ``A_act``, ``B_act``, ``u_lim``,
        ``matrix``, ``names`` (and ``linearization``, ``residual``).
    anti_windup : bool
    aw_time : float  [s], > 0
    model : vehicle, optional  the design vehicle

    Attributes
    ----------
    K : ndarray (read-only)
    outputs : tuple of str   tracked outputs
    linearization : rda_core.Linearization
    """

    #: LQR is tuned through its Bryson scales (default_for), not gain by gain
    GAINS = ()

    def __init__(self, K, design, anti_windup=True, aw_time=1.0, model=None):
        K = np.atleast_2d(np.asarray(K, dtype=float))
        try:
            n_u = len(design["u0"])
            n_cols = len(design["fb"]) + int(design["n_act"]) + int(design["n_int"])
            outputs = tuple(design["outputs"])
        except (KeyError, TypeError) as exc:
            raise ConfigurationError(f"LQR.design is incomplete ({exc}); build the LQR with LQR.default_for") \
                from None
        if K.shape != (n_u, n_cols):
            raise ConfigurationError(f"LQR.K must be {n_u} x {n_cols} (inputs x feedback states), got {K.shape}")
        if not np.all(np.isfinite(K)):
            raise ConfigurationError("LQR.K must be finite")
        self._freeze(K=K, design=dict(design), anti_windup=bool(anti_windup),
                     aw_time=B.aw_time_value(aw_time, "LQR"), model=model)
        object.__setattr__(self, "outputs", outputs)
        object.__setattr__(self, "dofs", outputs)

    @property
    def linearization(self):
        """The linearisation the gain was designed on (or None)."""
        return self.design.get("linearization")

    def __repr__(self):
        return f"LQR(outputs={self.outputs}, K shape {self.K.shape}, integral={self.design['n_int'] > 0})"

    @classmethod
    def applies_to(cls, vehicle):
        """6-DOF matrix vehicles and the fin-actuated vehicles (anything :func:`rda.linearize` takes with a depth)."""
        names = tuple(getattr(vehicle, "state_names", ()))
        if names[:12] == B.STATE_NAMES and hasattr(vehicle, "T"):
            return True, ""
        if "z" in names and hasattr(vehicle, "input_limits"):
            return True, ""
        return False, (f"LQR needs a 6-DOF matrix vehicle or a vehicle with a depth state z; "
                       f"{B.vehicle_name(vehicle)!r} has states {names}")

    @classmethod
    def default_for(cls, vehicle, outputs=None, integral=True, scales=None, integral_scale=0.5,
                    anti_windup=True):
        """Design an LQR for ``vehicle`` (see the module docstring).

        The gain comes from :func:`rda_core.analysis.riccati.lqr_gain` (balanced
        Schur solve with Newton refinement; relative CARE residual <= 1e-9,
        stored as ``design["residual"]``).

        Parameters
        ----------
        vehicle : model
            Matrix vehicle, DSRV or NPS AUV (anything :func:`rda.linearize` takes).
        outputs : sequence of str, optional
            Tracked states from ``x y z phi theta psi``; default the actuated
            DOFs (matrix vehicles), ``("z",)`` (DSRV), ``("z", "psi")`` (NPS AUV).
        integral : bool
        scales : dict, optional  unit -> scale, overriding :data:`STATE_SCALES`
        integral_scale : float  [m s or rad s]
        """
        from rda_core.vehicles.scenarios import default_scenario
        names = tuple(vehicle.state_names)
        matrix = hasattr(vehicle, "T") and names[:12] == B.STATE_NAMES
        if outputs is None:
            if matrix:
                outputs = B.default_dofs(vehicle)
            elif "psi" in names and "y" in names:
                outputs = ("z", "psi")
            else:
                outputs = ("z",)
        outputs = tuple(outputs)
        bad = [o for o in outputs if o not in names or o not in B.ETA_NAMES]
        if bad:
            raise ConfigurationError(f"LQR: {B.vehicle_name(vehicle)!r} has no tracked output {bad} "
                                     f"(states {names})")
        if matrix:
            B.check_actuated(vehicle, outputs, "LQR")
            cmap = B.CommandMap(vehicle, vehicle.default_actuators())
            acts = _force_space_actuators(vehicle, cmap)
            lin = _linearize()(Plant(vehicle, actuators=acts), trim={})
            u_lim = cmap.force_limits
        else:
            cmap = None
            sc = default_scenario(vehicle)
            lin = _linearize()(vehicle, x0=sc["x0"], u0=sc["inputs"])
            u_lim = np.asarray(vehicle.input_limits, dtype=float)
        A, Bm = lin.sys.A, lin.sys.B
        all_names = tuple(lin.sys.state_labels)
        nv = len(names)
        steady_pos = ("x", "y", "z", "psi")
        fb = [i for i, nm in enumerate(names) if nm in outputs or nm not in steady_pos or matrix]
        act_idx = list(range(nv, len(all_names)))
        keep = fb + act_idx
        out_idx = [all_names.index(o) for o in outputs]
        n_int = len(outputs) if integral else 0
        nk = len(keep)
        Aa = np.zeros((nk + n_int, nk + n_int))
        Aa[:nk, :nk] = A[np.ix_(keep, keep)]
        Ba = np.zeros((nk + n_int, Bm.shape[1]))
        Ba[:nk] = Bm[keep]
        for k, oi in enumerate(out_idx[:n_int]):
            Aa[nk + k, keep.index(oi)] = 1.0
        if not matrix:
            # fin-actuated vehicles move metres per fin degree: looser position/integral scales
            sc_ = {**STATE_SCALES, **FIN_VEHICLE_SCALES, **(scales or {})}
            integral_scale = integral_scale * FIN_VEHICLE_INTEGRAL_FACTOR
        else:
            sc_ = {**STATE_SCALES, **(scales or {})}
        units = tuple(lin_units(vehicle, acts if matrix else None))
        # actuator states are not penalised (they follow the demand; only u is, through R)
        q = [1.0 / sc_.get(units[i], 1.0) ** 2 if i < nv else 0.0 for i in keep] + \
            [1.0 / integral_scale ** 2] * n_int
        umax = np.minimum(np.abs(u_lim[:, 0]), np.abs(u_lim[:, 1]))
        R = np.diag(1.0 / umax ** 2)
        K, residual = _riccati_gain(Aa, Ba, np.diag(q), R, B.vehicle_name(vehicle))
        design = {"outputs": outputs, "fb": fb, "n_act": len(act_idx), "n_int": n_int, "x0": lin.x0,
                  "u0": lin.u0, "A_act": A[np.ix_(act_idx, act_idx)], "B_act": Bm[act_idx],
                  "u_lim": u_lim, "matrix": matrix, "names": names, "linearization": lin,
                  "residual": residual}
        return cls(K, design, anti_windup=anti_windup, model=vehicle)

    def bind(self, vehicle, actuators=None):
        """The law as a block of the plant (states: the actuator-model copy, then the integrals)."""
        d = self.design
        if tuple(vehicle.state_names) != tuple(d["names"]):
            raise ConfigurationError("LQR: bound to a vehicle with other states than the design vehicle")
        names = tuple(d["names"])
        nv = len(names)
        x0 = np.asarray(d["x0"], dtype=float)
        x0v, xa0 = x0[:nv], x0[nv:]
        outputs = tuple(d["outputs"])
        out_state = [names.index(o) for o in outputs]
        out_eta = [B.ETA_NAMES.index(o) for o in outputs]
        fb = list(d["fb"])
        na, ni = int(d["n_act"]), int(d["n_int"])
        m = len(d["u0"])
        K = self.K
        nfb = len(fb)
        Kfb, Ka, Kz = K[:, :nfb], K[:, nfb:nfb + na], K[:, nfb + na:]
        Kzp = np.linalg.pinv(Kz) / self.aw_time if (ni and self.anti_windup) else np.zeros((ni, m))
        lim = np.asarray(d["u_lim"], dtype=float)
        psi_k = outputs.index("psi") if "psi" in outputs else -1
        rot = bool(d["matrix"]) and "x" in outputs and "y" in outputs
        ix = out_state.index(6) if rot else -1
        iy = out_state.index(7) if rot else -1
        mapped = bool(d["matrix"])
        tail = []
        if mapped:
            cmap = B.CommandMap(vehicle, actuators)
            tail = [B.allocation_parameters(np.zeros((m, 6)), np.zeros((6, m)), cmap)]
        p = np.concatenate([[nv, na, ni, m, nfb, len(outputs), float(mapped), psi_k, float(rot), ix, iy],
                            fb, out_state, out_eta, x0v, xa0, np.asarray(d["u0"], dtype=float), lim[:, 0], lim[:, 1],
                            Kfb.ravel(), Ka.ravel(), Kz.ravel(), Kzp.ravel(),
                            np.asarray(d["A_act"], dtype=float).ravel(), np.asarray(d["B_act"], dtype=float).ravel(),
                            *tail])
        state_names = tuple(f"xhat_{i}" for i in range(na)) + tuple(f"z_{o}" for o in outputs[:ni])
        state_units = ("-",) * na + tuple("m s" if o in "xyz" else "rad s" for o in outputs[:ni])
        bound = BoundLQR(self, "rda_core.laws.lqr:lqr", p, state_names, state_units, m)
        bound.default_atol = (1e-4,) * na + (1e-6,) * ni
        bound._x_init = np.concatenate([xa0, np.zeros(ni)])
        return bound


def lin_units(vehicle, acts):
    units = tuple(vehicle.state_units)
    if acts is not None:
        units += tuple(acts.state_units)
    return units


class BoundLQR(B.BoundController):
    """:class:`LQR` bound to a vehicle: starts with the actuator-model copy at its operating point."""

    def initial_state(self):
        return self._x_init.copy()


__all__ = ["LQR", "STATE_SCALES"]
