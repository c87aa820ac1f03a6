"""The block protocol and plant composition.

The block protocol
------------------
Vehicles, actuator blocks (thrusters) and bound controllers are *blocks*.
Each declares

``law`` : str
    ``"module:function"`` of its law in :mod:`rda_core.laws`, the one
    definition of its dynamics, with the signature
    ``law(t, x, u, xv, p, dx, y)`` (see :mod:`rda_core.laws`).
``parameters()`` : ndarray
    Its parameter vector ``p`` (flat float64; layout documented with the law).
``state_names``, ``state_units``, ``default_atol`` : tuples, one per state.
``input_names``, ``input_units`` : the input signal ``u``.
``output_names``, ``output_units`` : the output signal ``y``.

and, by role:

* vehicle: ``default_state()``, ``input_limits`` (n_in, 2),
  ``disturbance_port`` (True when 6 external body forces [N, N m] follow its
  inputs), optionally ``default_actuators()``, ``actuated_dofs``, ``T``;
  ``parameters(current=None)`` takes the ocean current.
* actuators: ``initial_state()``, ``input_limits`` (the commands),
  optionally ``stiff_rates`` (the diagonal linear part of its dynamics
  [1/s], integrated exactly by the batched integrator).
* drive (a thruster controller, optional): between the controller's thrust
  demands and the actuators; its law measures the actuators' states (its
  ``xv``); ``initial_state()``, ``input_limits`` (the thrust demands).
* controller: ``bind(vehicle, actuators)`` returns the bound block, with
  ``initial_state()`` and ``setpoint_names``/``setpoint_units`` (its input);
  with a drive, the controller is bound to the drive (its commands are the
  drive's thrust demands).

A plain model of a user's (any object with ``state_names``, ``input_names``,
``default_state()`` and ``derivative(t, x, u)`` but no ``law``) can be
simulated and linearised on its own: the plant then calls its
``derivative`` from Python.  Composition with actuators or a controller,
and batched runs, need compiled laws.

Block states are ODE states of the plant, never attributes, because adaptive
solvers evaluate trial points and reject steps.  Signals that are not states
(commands, forces, tau) are recomputed from accepted states by
:meth:`Plant.outputs`.

Both evaluators of a plant come from :mod:`rda_core.jit`: the single-state
kernel (:meth:`Plant.kernel`) and the batched kernel
(:meth:`Plant.batch_kernel`, and :func:`rda_core.batch.simulate_batch`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from rda_core import jit
from rda_core.errors import ConfigurationError
from rda_core.names import TAU_NAMES

_EMPTY = np.zeros(0)


def evaluate(block, t: float, x: ArrayLike, u: ArrayLike, xv: ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray]:
    """One evaluation of a block's law: ``(dx, y)`` for states x, input u and vehicle states xv.

    Parameters
    ----------
    block : block of the protocol (with ``law`` and ``parameters()``)
    t : float  [s]
    x, u : array_like
    xv : array_like, optional
        The vehicle's states (default 12 zeros).

    Returns
    -------
    dx : ndarray (n_states,)
    y : ndarray (n_outputs,)
    """
    x = np.ascontiguousarray(x, dtype=float).reshape(-1)
    dx, y = np.empty(len(block.state_names)), np.empty(len(block.output_names))
    xv = np.zeros(12) if xv is None else np.ascontiguousarray(xv, dtype=float)
    jit.law_function(block.law)(float(t), x, np.ascontiguousarray(u, dtype=float).reshape(-1), xv,
                                block.parameters(), dx, y)
    return dx, y


class Plant:
    """A vehicle composed with optional actuator and controller blocks.

    Parameters
    ----------
    vehicle : vehicle block
    actuators : actuator block, optional
        Dynamics from commands to the vehicle's inputs.  ``None``: the
        commands are the vehicle's inputs directly.
    controller : controller, optional
        Bound to the vehicle here.  With a controller the plant's input is
        the set point (``setpoint_names`` of the controller); without one it
        is the commands.
    current : Current, optional
        Constant ocean current, passed to the vehicle's parameters.
    external_force : bool
        The plant input ends with 6 external body forces [N, N m] (a
        disturbance evaluated by the caller, e.g. a tether); needs a vehicle
        with a disturbance port.
    drive : drive block, optional
        A thruster controller between the thrust demands and the actuators.

    Notes
    -----
    State vector: ``[vehicle states, actuator states, drive states, controller states]``.
    """

    def __init__(self, vehicle, actuators=None, controller=None, current=None, external_force: bool = False,
                 drive=None) -> None:
        self.vehicle = vehicle
        self.actuators = actuators
        self.drive = drive
        if drive is not None and (actuators is None or len(drive.output_names) != len(actuators.input_names)):
            raise ConfigurationError("a thruster drive needs actuators taking its outputs "
                                     f"({len(drive.output_names)} commands)")
        self.current = current
        self.external_force = bool(external_force)
        if self.external_force and not getattr(vehicle, "disturbance_port", False):
            raise ConfigurationError(
                f"an external force needs a 6-DOF matrix vehicle; {getattr(vehicle, 'name', vehicle)!r} has no "
                "force input")
        if actuators is not None and len(actuators.output_names) != len(vehicle.input_names):
            raise ConfigurationError(
                f"actuators produce {len(actuators.output_names)} outputs but the vehicle "
                f"{getattr(vehicle, 'name', '')!r} takes {len(vehicle.input_names)} inputs")
        self.controller = controller.bind(vehicle, self.command_source if drive is not None else actuators) \
            if controller is not None else None
        if not hasattr(vehicle, "law"):
            if actuators is not None or self.controller is not None or self.external_force:
                raise ConfigurationError(
                    f"{getattr(vehicle, 'name', type(vehicle).__name__)!r} has no compiled law (rda_core.laws): "
                    "it can be simulated on its own, not with actuators, a controller or an external force")
            self.wiring = None
            n = len(vehicle.state_names)
            self.slices = (slice(0, n), slice(n, n), slice(n, n), slice(n, n))
            return
        n_cmd = len(self.command_source.input_names)
        if self.controller is not None and len(self.controller.output_names) != n_cmd:
            raise ConfigurationError(f"the controller gives {len(self.controller.output_names)} commands, "
                                     f"the plant takes {n_cmd}")
        self.wiring = jit.Wiring(
            vehicle=vehicle.law, nv=len(vehicle.state_names), n_in=len(vehicle.input_names),
            ny=len(vehicle.output_names), port=bool(getattr(vehicle, "disturbance_port", False)),
            actuators=actuators.law if actuators is not None else None,
            na=len(actuators.state_names) if actuators is not None else 0,
            drive=drive.law if drive is not None else None,
            nd=len(drive.state_names) if drive is not None else 0,
            n_drv=len(drive.output_names) if drive is not None else 0,
            controller=self.controller.law if self.controller is not None else None,
            nc=len(self.controller.state_names) if self.controller is not None else 0,
            n_sp=len(self.controller.setpoint_names) if self.controller is not None else 0,
            n_cmd=n_cmd, external=self.external_force)
        w = self.wiring
        a1 = w.nv + w.na
        self.slices = (slice(0, w.nv), slice(w.nv, a1), slice(a1 + w.nd, w.n_states), slice(a1, a1 + w.nd))

    # ------------------------------------------------------------------ protocol
    @property
    def blocks(self):
        """The blocks in state order: vehicle, actuators, drive, controller (those present)."""
        return tuple(b for b in (self.vehicle, self.actuators, self.drive, self.controller) if b is not None)

    @property
    def state_names(self):
        return tuple(n for b in self.blocks for n in b.state_names)

    @property
    def state_units(self):
        return tuple(u for b in self.blocks for u in b.state_units)

    @property
    def default_atol(self):
        return tuple(a for b in self.blocks
                     for a in getattr(b, "default_atol", (1e-6,) * len(b.state_names)))

    @property
    def command_source(self):
        """The block whose inputs are the commands (the drive, else the actuators, else the vehicle)."""
        for block in (self.drive, self.actuators):
            if block is not None:
                return block
        return self.vehicle

    @property
    def input_names(self):
        base = self.controller.setpoint_names if self.controller is not None else \
            tuple(self.command_source.input_names)
        return base + (("X_ext", "Y_ext", "Z_ext", "K_ext", "M_ext", "N_ext") if self.external_force else ())

    @property
    def input_units(self):
        base = self.controller.setpoint_units if self.controller is not None else \
            tuple(self.command_source.input_units)
        return base + (("N",) * 3 + ("N m",) * 3 if self.external_force else ())

    @property
    def input_limits(self):
        if self.controller is not None or self.external_force:
            lim = np.full((len(self.input_names), 2), [-np.inf, np.inf])
            if self.controller is None:
                lim[:-6] = self.command_source.input_limits
            return lim
        return np.asarray(self.command_source.input_limits, dtype=float)

    @property
    def stiff_rates(self):
        """Diagonal linear rates [1/s] of every state (zero where a block declares none)."""
        parts = []
        for b in self.blocks:
            rates = getattr(b, "stiff_rates", None)
            parts.append(np.zeros(len(b.state_names)) if rates is None else np.asarray(rates, dtype=float))
        return np.concatenate(parts)

    def default_state(self) -> np.ndarray:
        parts = [np.asarray(self.vehicle.default_state(), dtype=float)]
        parts += [b.initial_state() for b in (self.actuators, self.drive, self.controller) if b is not None]
        return np.concatenate(parts)

    def parameters(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The blocks' parameter vectors ``(pv, pa, pd, pc)`` (empty for an absent block)."""
        if self.wiring is None:
            return _EMPTY, _EMPTY, _EMPTY, _EMPTY
        pv = self.vehicle.parameters(self.current) if self.current is not None else self.vehicle.parameters()
        pa = self.actuators.parameters() if self.actuators is not None else _EMPTY
        pd = self.drive.parameters() if self.drive is not None else _EMPTY
        pc = self.controller.parameters() if self.controller is not None else _EMPTY
        return pv, pa, pd, pc

    # ------------------------------------------------------------------ evaluators
    def kernels(self):
        """The compiled kernel module of this plant's structure (see :mod:`rda_core.jit`)."""
        if self.wiring is None:
            raise ConfigurationError(f"{getattr(self.vehicle, 'name', type(self.vehicle).__name__)!r} has no "
                                     "compiled law: batched evaluation needs one (rda_core.laws)")
        return jit.plant_kernels(self.wiring)

    def kernel(self) -> Callable[[float, np.ndarray, np.ndarray], np.ndarray]:
        """Single-state right-hand side ``f(t, x, r) -> ndarray`` (x, r float64 arrays)."""
        if self.wiring is None:
            derivative = self.vehicle.derivative
            return lambda t, x, r: np.asarray(derivative(t, x, r), dtype=float)
        rhs = self.kernels().rhs
        pv, pa, pd, pc = self.parameters()
        n, n_sig = self.wiring.n_states, self.wiring.n_sig
        sig = np.empty(n_sig)

        def f(t, x, r):
            dx = np.empty(n)
            rhs(t, x, r, pv, pa, pd, pc, dx, sig)
            return dx
        return f

    def jacobian_kernel(self) -> Callable[[float, np.ndarray, np.ndarray], np.ndarray] | None:
        """Compiled forward-difference Jacobian ``J(t, x, r) -> (n, n)`` of :meth:`kernel` (input r fixed).

        ``None`` for a plain Python model (no compiled law).  See :func:`rda_core.jit.plant_jacobian`.
        """
        if self.wiring is None:
            return None
        jac = jit.plant_jacobian(self.wiring)
        pv, pa, pd, pc = self.parameters()
        n = self.wiring.n_states

        def f(t, x, r):
            J = np.empty((n, n))
            jac(t, x, r, pv, pa, pd, pc, J)
            return J
        return f

    def derivative(self, t: float, x: ArrayLike, u: ArrayLike) -> np.ndarray:
        """Plant state derivative for input ``u`` (set point or commands)."""
        return self.kernel()(float(t), np.ascontiguousarray(x, dtype=float), np.ascontiguousarray(u, dtype=float))

    def batch_kernel(self, parameters: tuple | None = None) -> Callable[[float, np.ndarray, np.ndarray], np.ndarray]:
        """Batched right-hand side ``f(t, X (N, n), R (N or 1, n_r)) -> DX (N, n)``.

        Parameters
        ----------
        parameters : tuple of ndarray, optional
            ``(PV, PA, PD, PC)``, each (N or 1, n_p): one parameter set per
            sample (or one for all); default this plant's own.
        """
        rhs_batch = self.kernels().rhs_batch
        PV, PA, PD, PC = (np.atleast_2d(p) for p in (parameters or self.parameters()))

        def f(t, X, R):
            X = np.ascontiguousarray(X, dtype=float)
            DX = np.empty_like(X)
            SIG = np.empty((X.shape[0], self.wiring.n_sig))
            rhs_batch(float(t), X, np.atleast_2d(np.asarray(R, dtype=float)), PV, PA, PD, PC, DX, SIG)
            return DX
        return f

    # ------------------------------------------------------------------ outputs
    def outputs(self, t: ArrayLike, X: ArrayLike, U: ArrayLike) -> dict[str, np.ndarray]:
        """Non-state signals recomputed from accepted states.

        Parameters
        ----------
        t : ndarray (n,)
        X : ndarray (n, n_states)
        U : ndarray (n, n_inputs)  the plant input at each time

        Returns
        -------
        dict
            ``"commands"`` (n, n_cmd) and ``"inputs"`` (n, n_vehicle_inputs),
            the vehicle's inputs (forces); ``"drive"`` (n, n_drv), the drive's
            outputs, with a drive; ``"tau"`` (n, 6) when the vehicle's output is
            its generalised force.
        """
        t = np.ascontiguousarray(t, dtype=float)
        X = np.ascontiguousarray(X, dtype=float).reshape(len(t), -1)
        U = np.ascontiguousarray(U, dtype=float).reshape(len(t), -1)
        if self.wiring is None:
            return {"commands": U, "inputs": U}
        SIG = np.empty((len(t), self.wiring.n_sig))
        self.kernels().signals(t, X, U, *self.parameters(), SIG)
        s_cmd, s_drv, s_in, s_y = self.wiring.slices()
        out = {"commands": SIG[:, s_cmd], "inputs": SIG[:, s_in]}
        if self.drive is not None:
            out["drive"] = SIG[:, s_drv]
        if tuple(self.vehicle.output_names) == TAU_NAMES:
            out["tau"] = SIG[:, s_y]
        return out


__all__ = ["Plant", "evaluate"]
