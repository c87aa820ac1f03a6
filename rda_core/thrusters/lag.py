"""Thruster dynamics, first version: a first-order lag per thruster.

Model (the original toolbox's G_T(s) = K / (T_c s + 1), K = 0.97,
T_c = 0.02 s for RRC ROV II)::

    F_i' = (K * sat(c_i) - F_i) / T_c

with ``c_i`` the thrust command [N] and ``sat`` clipping it to the
thruster's [min_force, max_force].  Saturating the *command* (not the state)
models a drive that cannot be asked for more than its rating; the simulation
result reports the commands before saturation, so time in saturation is
visible, never silent.
"""

import numpy as np

from rda_core.errors import ConfigurationError
from rda_core.names import short_names


class FirstOrderThrusters:
    """n independent first-order thrusters (states: their forces F_i [N]).

    Parameters
    ----------
    names : sequence of str
    time_constant : float  [s], > 0
    gain : float  [-], > 0
    limits : array_like (n, 2)  command limits [N]
    """

    def __init__(self, names, time_constant, gain, limits):
        self.names = tuple(names)
        if not time_constant > 0:
            raise ConfigurationError(f"time_constant must be > 0 s, got {time_constant}")
        if not gain > 0:
            raise ConfigurationError(f"gain must be > 0, got {gain}")
        self.time_constant = float(time_constant)
        self.gain = float(gain)
        self.input_limits = np.array(limits, dtype=float).reshape(len(self.names), 2)
        n = len(self.names)
        self.state_names = tuple(f"F_{k}" for k in short_names(self.names))
        self.state_units = ("N",) * n
        self.input_names = tuple(f"c_{k}" for k in short_names(self.names))
        self.input_units = ("N",) * n
        self.output_names = self.state_names
        self.default_atol = (1e-4,) * n

    @classmethod
    def for_vehicle(cls, vehicle):
        """The thruster dynamics declared in a matrix vehicle's file."""
        p = vehicle.params
        return cls(p.thruster_names, p.time_constant, p.gain, vehicle.input_limits)

    def force_space(self, limits):
        """The same dynamics with unit gain and force limits [N]: commands are thrust demands."""
        return FirstOrderThrusters(self.names, self.time_constant, 1.0, limits)

    def initial_state(self):
        return np.zeros(len(self.names))

    def command_for_force(self, force):
        """Commands [N] whose steady thrust is ``force`` [N]: ``force / gain`` (inverse of the static map)."""
        return np.asarray(force, dtype=float) / self.gain

    def steady_state(self, cmd):
        """Forces at equilibrium for constant commands: ``gain * sat(cmd)`` [N]."""
        return self.gain * self.saturate(np.asarray(cmd, dtype=float))

    def saturate(self, cmd):
        """Commands clipped to the limits (array in, array out)."""
        return np.clip(cmd, self.input_limits[:, 0], self.input_limits[:, 1])

    #: the law of :mod:`rda_core.laws.thrusters`
    law = "rda_core.laws.thrusters:first_order"

    @property
    def output_units(self):
        return ("N",) * len(self.names)

    @property
    def stiff_rates(self):
        """The lag's linear rate -1/T_c [1/s] on every state (integrated exactly in batched runs)."""
        return np.full(len(self.names), -1.0 / self.time_constant)

    def parameters(self):
        """``[n, K, 1/T_c, lo (n), hi (n)]`` (see :func:`rda_core.laws.thrusters.first_order`)."""
        n = len(self.names)
        return np.concatenate([[n, self.gain, 1.0 / self.time_constant], self.input_limits[:, 0],
                               self.input_limits[:, 1]])
