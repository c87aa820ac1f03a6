"""A thruster test bench: thrusters alone, in a steady flow, through the same plant and laws as a vehicle.

:class:`TestBench` is a vehicle block whose states never change: its constant body
velocity is the flow the thrusters see (their ambient flow ``u_a = (1 - w) u`` along their
axis).  ``rda.simulate(TestBench(th, speed), ..., thrusters=th, thruster_controller=ctrl)``
then runs the thruster model (and its controller) exactly as on a vehicle, with every
signal of the result (commands, drive outputs, thrusts) and ``th.signals_of(result)``.
"""

import numpy as np

from rda_core import arguments as A
from rda_core.names import STATE_NAMES, STATE_UNITS


class TestBench:
    """A carrier at a constant velocity for testing thrusters.

    Parameters
    ----------
    thrusters : actuator block
        Its outputs are the bench's inputs (thrusts [N]).
    velocity : array_like (6,), optional
        The carrier's body velocity nu [m/s, rad/s]; default at rest.
    """

    __test__ = False      # not a pytest test class
    law = "rda_core.laws.test_bench:test_bench"
    state_names = STATE_NAMES
    state_units = STATE_UNITS
    default_atol = (1e-6,) * 12
    disturbance_port = False

    def __init__(self, thrusters, velocity=None):
        n = len(thrusters.output_names)
        self.name = "thruster test bench"
        self.velocity = np.zeros(6) if velocity is None else A.array("velocity", velocity, shape=(6,), bound=1e3)
        self.input_names = tuple(thrusters.output_names)
        self.input_units = ("N",) * n
        self.input_limits = np.tile([-np.inf, np.inf], (n, 1))
        self.output_names = tuple(f"load_{name}" for name in thrusters.output_names)
        self.output_units = ("N",) * n
        self._p = np.array([float(n)])

    def parameters(self, current=None):
        """``[n]`` (see :mod:`rda_core.laws.test_bench`); a current has no meaning on a bench."""
        return self._p

    def default_state(self):
        return np.concatenate([self.velocity, np.zeros(6)])


__all__ = ["TestBench"]
