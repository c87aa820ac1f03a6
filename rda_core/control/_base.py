"""Shared pieces of the controllers: the controller base (immutable, validated,
self-describing), force-to-command maps, saturation-aware allocation, default
bandwidths from the vehicle's M and D.

Every control law is written once, as a numba-compiled function of one
sample in :mod:`rda_core.laws` (``laws/<controller>.py``); the classes here
validate gains, choose defaults and pack the law's parameter vector
(``bind``).  The single-state kernel of a plant and the batched evaluators
(:func:`rda_core.jit.block_batch`, Monte Carlo) are derived from that one law.

Saturation and anti-windup (common to the controllers with integrators)
-----------------------------------------------------------------------
The law gives a desired generalised force tau_d (6,) [N, N m]; the
allocation matrix A (n, 6) gives thruster forces ``f = A tau_d``; the
achievable forces are ``f_sat = clip(f, f_min, f_max)`` (the thrusters'
static force range).  The *unachieved* generalised force is
``delta = T (f_sat - f)`` (zero while no thruster saturates), expressed in
the controller's NED coordinates as ``[R delta_xyz, delta_K, delta_M,
delta_N]``.  Back-calculation feeds it to the integrators,
``xi' = e + delta_i / (K_i T_aw)``, with the tracking time ``T_aw`` [s]: the
integral stops growing when the thrusters cannot deliver what it asks.  The
commands sent to the actuators are those of the *unsaturated* forces (the
actuator block clips them), so time in saturation stays visible in the
result.
"""

import math
from dataclasses import dataclass

import numpy as np

from rda_core.errors import ConfigurationError
from rda_core.names import DOF_TO_ETA, ETA_NAMES, ETA_TO_DOF, SETPOINT_NAMES, SETPOINT_UNITS, STATE_NAMES
from rda_core.names import NU_NAMES as BODY_DOFS
from rda_core.thrusters.allocation import Allocator


def vehicle_name(vehicle):
    return getattr(vehicle, "name", type(vehicle).__name__)


def require_matrix_vehicle(vehicle, who):
    """Raise :class:`ConfigurationError` unless ``vehicle`` is a 6-DOF vehicle with T, M, D, g."""
    ok = (tuple(getattr(vehicle, "state_names", ())[:12]) == STATE_NAMES
          and all(hasattr(vehicle, a) for a in ("T", "M", "D_lin", "D_quad", "g")))
    if not ok:
        raise ConfigurationError(
            f"{who} needs a 6-DOF thruster-actuated vehicle with matrices M, D, g and a thruster matrix T; "
            f"{vehicle_name(vehicle)!r} (states {tuple(vehicle.state_names)}) is not one. For fin-actuated "
            f"vehicles (DSRV, NPS AUV) use rda.control.LQR.default_for(vehicle), designed on their own DOFs.")


def default_dofs(vehicle):
    """Controlled NED DOFs: those of the actuated body DOFs (RRC ROV II: x, y, z, psi)."""
    dofs = getattr(vehicle, "actuated_dofs", None) or BODY_DOFS
    return tuple(DOF_TO_ETA[d] for d in BODY_DOFS if d in dofs)


def gain_vector(name, values, n, who, allow_zero=True):
    """Validate per-DOF gains: n finite, non-negative (positive when ``allow_zero`` is False)."""
    arr = np.atleast_1d(np.asarray(values, dtype=float))
    if arr.shape == (1,) and n > 1:
        arr = np.full(n, arr[0])
    if arr.shape != (n,):
        raise ConfigurationError(f"{who}.{name} needs {n} values (one per DOF), got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0) or (not allow_zero and np.any(arr == 0)):
        rule = ">= 0" if allow_zero else "> 0"
        raise ConfigurationError(f"{who}.{name} must be finite and {rule}, got {arr.tolist()}")
    return arr


# ---------------------------------------------------------------------- the controller base
@dataclass(frozen=True)
class Gain:
    """A tunable gain, declared once by its controller class (read by rda.tuning and the app).

    Attributes
    ----------
    name : str
        Constructor argument.
    unit : tuple of str
        Unit on a position DOF and on an angle DOF.
    lower, upper : float
        Bounds a tuner or a page may explore (the constructor accepts any value
        ``>= 0``, or ``> 0`` when ``positive``).
    positive : bool
        Zero is not allowed.
    description : str
    """

    name: str
    unit: tuple
    lower: float = 0.0
    upper: float = 1e5
    positive: bool = False
    description: str = ""
    #: searched by :func:`rda_core.tuning.tune` by default (design limits such as a
    #: boundary layer or a speed limit are not)
    tunable: bool = True

    def unit_for(self, dof):
        return self.unit[1] if dof in ETA_NAMES[3:] else self.unit[0]


class Controller:
    """Base of the controllers: immutable, validated, self-describing.

    Subclasses declare ``GAINS`` (a tuple of :class:`Gain`), validate their
    arguments in ``__init__`` and call :meth:`_freeze` with the arguments
    that rebuild them; :meth:`with_gains` returns a new controller, validated
    by the same constructor.  ``applies_to(vehicle)`` says whether (and why
    not) the controller can run on a vehicle.
    """

    GAINS = ()

    def _freeze(self, **arguments):
        object.__setattr__(self, "_arguments", dict(arguments))
        for key, value in arguments.items():
            if isinstance(value, np.ndarray):
                value = value.copy()
                value.setflags(write=False)
            object.__setattr__(self, key, value)

    def __setattr__(self, key, value):
        raise AttributeError(f"{type(self).__name__} is immutable; use with_gains(...) for new gains")

    @property
    def arguments(self):
        """The constructor arguments (a copy)."""
        return dict(self._arguments)

    def with_gains(self, **gains):
        """A new controller with some gains replaced (validated by the constructor)."""
        unknown = [k for k in gains if k not in {g.name for g in self.GAINS} | set(self._arguments)]
        if unknown:
            raise ConfigurationError(f"{type(self).__name__} has no gain {unknown[0]!r}; its gains are "
                                     f"{[g.name for g in self.GAINS]}")
        return type(self)(**{**self._arguments, **gains})

    def gains(self):
        """The tunable gains ``{name: ndarray (one per DOF)}``."""
        return {g.name: np.asarray(getattr(self, g.name), dtype=float) for g in self.GAINS}

    @classmethod
    def applies_to(cls, vehicle):
        """``(True, "")`` when the controller can run on ``vehicle``, else ``(False, reason)``."""
        try:
            require_matrix_vehicle(vehicle, cls.__name__)
        except ConfigurationError as exc:
            return False, str(exc)
        return True, ""

    def __repr__(self):
        args = ", ".join(f"{k}={np.asarray(v).tolist() if isinstance(v, np.ndarray) else v!r}"
                         for k, v in self._arguments.items() if k != "model")
        return f"{type(self).__name__}({args})"


class BoundController:
    """A controller bound to a vehicle: a block of the plant (see :mod:`rda_core.model`).

    Parameters
    ----------
    controller : Controller
    law : str
        ``"module:function"`` in :mod:`rda_core.laws`.
    parameters : ndarray
        The law's parameter vector.
    state_names, state_units : sequence of str
    n_commands : int
    """

    setpoint_names = SETPOINT_NAMES
    setpoint_units = SETPOINT_UNITS
    input_names = SETPOINT_NAMES
    input_units = SETPOINT_UNITS

    def __init__(self, controller, law, parameters, state_names, state_units, n_commands, atol=1e-6):
        self.controller = controller
        self.law = law
        self._p = np.ascontiguousarray(parameters, dtype=float)
        self._p.setflags(write=False)
        self.state_names = tuple(state_names)
        self.state_units = tuple(state_units)
        self.default_atol = (atol,) * len(self.state_names)
        self.output_names = tuple(f"cmd_{i + 1}" for i in range(n_commands))
        self.output_units = ("-",) * n_commands

    def parameters(self):
        return self._p

    def initial_state(self):
        return np.zeros(len(self.state_names))


def integral_state_names(prefix, dofs):
    """Names and units of per-DOF integrator states (``xi_x`` [m s], ``xi_psi`` [rad s])."""
    return (tuple(f"{prefix}_{d}" for d in dofs),
            tuple("rad s" if d in ETA_NAMES[3:] else "m s" for d in dofs))


# ---------------------------------------------------------------------- force <-> command
def _file_drive(vehicle, actuators):
    """The thruster controller a vehicle's file puts in front of ``actuators``, or None."""
    make = getattr(vehicle, "default_thruster_controller", None)
    drive = make() if make is not None else None
    return drive if drive is not None and getattr(drive, "thrusters", None) is actuators else None


class CommandMap:
    """Thruster forces [N] -> actuator commands, and the thrusters' force range.

    * no actuator block: commands are forces, range = the vehicle's input limits;
    * a linear static map with a ``gain`` (FirstOrderThrusters): ``c = f / gain``;
    * a static curve (PolynomialThrusters): the inverse of the monotone branch
      through 0 (``monotone_range``), tabulated on 401 points and interpolated
      linearly, extended beyond the range with the branch's mean slope so that demands
      beyond the limits give commands beyond the command limits (visible as
      saturation; the actuator block clips them).

    Parameters
    ----------
    vehicle : model with ``input_limits``
    actuators : actuator block or None
    """

    def __init__(self, vehicle, actuators):
        lim = np.asarray(vehicle.input_limits, dtype=float)
        self.kind = "identity"
        if actuators is None:
            self.force_limits = lim.copy()
        elif hasattr(actuators, "curve") and hasattr(actuators, "monotone_range"):
            self.kind = "table"
            n = len(actuators.input_limits)
            self.tables = []
            fl = np.empty((n, 2))
            for i in range(n):
                lo, hi = actuators.monotone_range(i)
                V = np.linspace(lo, hi, 401)
                F = actuators.curve(V)
                if F[0] > F[-1]:
                    V, F = V[::-1], F[::-1]
                mean_slope = (V[-1] - V[0]) / (F[-1] - F[0])   # beyond the range: the mean slope
                self.tables.append((F, V, mean_slope, mean_slope))
                fl[i] = F[0], F[-1]
            self.force_limits = fl
        elif hasattr(actuators, "gain"):
            self.kind = "gain"
            self.gain = float(actuators.gain)
            self.force_limits = np.asarray(actuators.input_limits, dtype=float) * self.gain
        elif _file_drive(vehicle, actuators) is not None:
            # the vehicle file's thruster controller drives these thrusters: its inputs are thrust demands
            self.kind = "gain"
            self.gain = 1.0
            self.force_limits = np.asarray(_file_drive(vehicle, actuators).input_limits, dtype=float).copy()
        else:
            raise ConfigurationError(
                f"cannot map forces to commands for actuators {type(actuators).__name__}: "
                "they need a 'gain' (linear) or a 'curve' with 'monotone_range'")
        self.f_min = self.force_limits[:, 0].copy()
        self.f_max = self.force_limits[:, 1].copy()

    def __call__(self, f):
        """Commands (N, n) for forces (N, n) [N]."""
        if self.kind == "identity":
            return f
        if self.kind == "gain":
            return f / self.gain
        out = np.empty_like(f)
        for i, (F, V, s_lo, s_hi) in enumerate(self.tables):
            x = f[:, i]
            y = np.interp(x, F, V)
            y = np.where(x < F[0], V[0] + (x - F[0]) * s_lo, y)
            out[:, i] = np.where(x > F[-1], V[-1] + (x - F[-1]) * s_hi, y)
        return out


class SaturatingAllocation:
    """tau_d -> unsaturated forces f, the unachieved force delta = T (sat(f) - f).

    Parameters
    ----------
    vehicle : MatrixVehicle
    actuators : actuator block or None
    method : str
        ``"auto"``: exact on the actuated rows (``"actuated"``) for an
        underactuated vehicle, the minimum-norm pseudo-inverse otherwise; or
        any linear method of :class:`~rda_core.thrusters.Allocator`.
    """

    def __init__(self, vehicle, actuators, method="auto"):
        dofs = getattr(vehicle, "actuated_dofs", None)
        if method == "auto":
            method = "actuated" if dofs and len(dofs) < 6 else "pinv"
        alloc = Allocator(vehicle.T, method, dofs=dofs, limits=vehicle.input_limits)
        if alloc.matrix is None:
            raise ConfigurationError("this controller needs a linear allocation ('pinv', 'weighted', 'actuated')")
        self.method = method
        self.T = np.asarray(vehicle.T, dtype=float)
        self.A = alloc.matrix
        self.cmap = CommandMap(vehicle, actuators)
        n_cmd = len(actuators.input_names) if actuators is not None else len(vehicle.input_names)
        if self.A.shape[0] != n_cmd:
            raise ConfigurationError(f"allocation gives {self.A.shape[0]} forces, actuators take {n_cmd} commands")

    def parameters(self, identity=False):
        """Parameter vector of :func:`rda_core.laws.allocation.allocate` (layout documented there).

        ``identity=True`` sends the allocated forces as commands (the paper's PID with
        linear thrusters); a thrust-curve map is always inverted.
        """
        return allocation_parameters(self.A, self.T, self.cmap, identity)

    def dof_authority(self):
        """Largest generalised force per body DOF (6,) [N, N m] with no thruster beyond its range."""
        out = np.zeros(6)
        fmax = np.minimum(np.abs(self.cmap.f_min), np.abs(self.cmap.f_max))
        for i in range(6):
            e = np.zeros(6)
            e[i] = 1.0
            f = self.A @ e
            peak = np.max(np.abs(f) / fmax)
            out[i] = 1.0 / peak if peak > 0 else 0.0
        return out


# ---------------------------------------------------------------------- default gains
def bandwidths(vehicle, actuators, dofs, step=1.0, fraction=0.5, w_max=2.0):
    """Per-DOF closed-loop bandwidth [rad/s] from the vehicle's M and thrust authority.

    ``omega_i = min(sqrt(fraction * F_i / (m_i * step)), w_max)`` with ``m_i`` the
    diagonal of M, ``F_i`` the DOF's thrust authority (:meth:`SaturatingAllocation.dof_authority`)
    and ``step`` a reference step [m or rad]: a linear law of that bandwidth
    asks for ``fraction`` of the thrust authority at the start of a ``step``.
    """
    alloc = SaturatingAllocation(vehicle, actuators)
    auth = alloc.dof_authority()
    idx = [ETA_NAMES.index(d) for d in dofs]
    m = np.diag(vehicle.M)[idx]
    return np.minimum(np.sqrt(fraction * auth[idx] / (m * step)), w_max)


def pd_pole_placement(m, d, w, zeta=1.0):
    """Kp, Kd placing the poles of ``m s^2 + (d + Kd) s + Kp`` (per DOF, arrays).

    A double pole at ``-zeta w`` ... with ``Kp = m w^2``, ``Kd = 2 zeta m w - d``
    when the vehicle's own linear damping ``d`` allows it (``d <= 2 zeta m w``);
    for a DOF damped more than that (RRC ROV II heave, sway) ``Kd = 0`` and
    ``Kp = d w - m w^2``, which puts the slow pole at ``-w`` and the other at
    ``-(d/m - w)``, faster.
    """
    m, d, w = (np.asarray(a, dtype=float) for a in (m, d, w))
    over = d > 2 * zeta * m * w
    Kp = np.where(over, d * w - m * w * w, m * w * w)
    Kd = np.where(over, 0.0, 2 * zeta * m * w - d)
    return Kp, Kd


def design_model(controller, vehicle):
    """The vehicle a model-based law is written on: the controller's own (nominal) model if set."""
    return controller.model if getattr(controller, "model", None) is not None else vehicle


def model_parameters(model):
    """The design-model block of a model-based law (layout in :mod:`rda_core.laws.design_model`)."""
    return np.concatenate([np.asarray(model.M, dtype=float).ravel(), np.asarray(model.D_lin, dtype=float).ravel(),
                           np.asarray(model.D_quad, dtype=float).ravel(), [float(model.W), float(model.B)],
                           np.asarray(model.r_G, dtype=float).ravel(), np.asarray(model.r_B, dtype=float).ravel()])


def allocation_parameters(A, T, cmap, identity=False):
    """Parameter vector of :func:`rda_core.laws.allocation.allocate` (layout documented there).

    Parameters
    ----------
    A : ndarray (n, 6)  allocation matrix
    T : ndarray (6, n)  thruster matrix
    cmap : CommandMap
    identity : bool
        Send the forces as commands even for linear thrusters (a thrust-curve
        map is always inverted).
    """
    n = A.shape[0]
    kind = {"identity": 0, "gain": 1, "table": 2}[cmap.kind]
    if identity and kind == 1:
        kind = 0
    m = len(cmap.tables[0][0]) if kind == 2 else 0
    parts = [[n, kind, m], A.ravel(), T.ravel(), cmap.f_min, cmap.f_max, [getattr(cmap, "gain", 1.0)]]
    if kind == 2:
        parts += [np.concatenate([tab[0] for tab in cmap.tables]), np.concatenate([tab[1] for tab in cmap.tables]),
                  [tab[2] for tab in cmap.tables]]
    return np.concatenate([np.asarray(a, dtype=float).ravel() for a in parts])


def aw_time_value(value, who):
    """A positive, finite anti-windup tracking time T_aw [s]."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigurationError(f"{who}.aw_time must be a number [s], got {value!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise ConfigurationError(f"{who}.aw_time must be finite and > 0 [s], got {v}")
    return v


def model_value(model, who):
    """A design model: None or a 6-DOF matrix vehicle (M, D, g)."""
    if model is not None:
        require_matrix_vehicle(model, f"{who}.model")
    return model


def expand(dofs, values):
    """Per-DOF values on the controlled ``dofs`` -> a (6,) vector over x..psi (zeros elsewhere)."""
    out = np.zeros(6)
    out[[ETA_NAMES.index(d) for d in dofs]] = values
    return out


def check_dofs(dofs, who):
    dofs = tuple(dofs)
    if not dofs or len(set(dofs)) != len(dofs) or any(d not in ETA_NAMES for d in dofs):
        raise ConfigurationError(f"{who}.dofs must be distinct names from {ETA_NAMES}, got {dofs}")
    return dofs


def check_actuated(vehicle, dofs, who):
    """Refuse controlled DOFs the thrusters cannot move (never a silent no-op)."""
    act = getattr(vehicle, "actuated_dofs", None)
    if act is None:
        return
    missing = [d for d in dofs if ETA_TO_DOF[d] not in act]
    if missing:
        raise ConfigurationError(
            f"{who}: {vehicle_name(vehicle)!r} cannot actuate {missing} (its actuated body DOFs are "
            f"{tuple(act)}); control {default_dofs(vehicle)} instead")
