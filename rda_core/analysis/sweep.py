"""The toolbox's input sweep: unactuated roll and pitch under differential thrust."""

from dataclasses import dataclass

import numpy as np

from rda_core import arguments as Arg
from rda_core.errors import ConfigurationError
from rda_core.simulation import simulate

#: Most amplitudes of a sweep (each is one simulation of ``t_final`` seconds).
MAX_AMPLITUDES = 1000
#: Largest |amplitude| [N] (as rda.simulate's bound on commands).
MAX_AMPLITUDE = 1e9


@dataclass(frozen=True)
class InputSweep:
    """Peak and final roll/pitch for each thrust amplitude.

    Attributes
    ----------
    amplitudes : ndarray (n,)  [N]
    peak_roll, peak_pitch : ndarray (n,)  max |phi|, |theta| [rad]
    final_roll, final_pitch : ndarray (n,)  at t_final [rad]
    final_rate : ndarray (n,)  max(|p|, |q|) at t_final [rad/s]: ~0 once settled
    results : list of SimulationResult
    """

    amplitudes: np.ndarray
    peak_roll: np.ndarray
    peak_pitch: np.ndarray
    final_roll: np.ndarray
    final_pitch: np.ndarray
    final_rate: np.ndarray
    results: list


def input_sweep(vehicle, amplitudes=None, thrusters=(0, 1), t_final=60.0, pattern=(1.0, -1.0), **sim_options):
    """Apply +-a on two thrusters for each amplitude a and record roll and pitch.

    Parameters
    ----------
    vehicle : MatrixVehicle
    amplitudes : array_like, optional
        Default 5, 10, ..., 70 N (the toolbox's sweep); 1 .. :data:`MAX_AMPLITUDES`
        finite numbers.
    thrusters : (int, int)
        Indices of the two thrusters (RRC ROV II: the horizontal pair).
    pattern : (float, float)
        Signs applied to the two thrusters (default differential: +a, -a).
    **sim_options
        Passed to :func:`rda_core.simulate` (method, rtol, actuators, ...).
    """
    if not hasattr(vehicle, "input_names") or not hasattr(vehicle, "state_names"):
        raise ConfigurationError(f"vehicle must be a vehicle (rda.vehicles.load), got {type(vehicle).__name__}")
    n = len(vehicle.input_names)
    if isinstance(thrusters, str) or not isinstance(thrusters, (list, tuple, np.ndarray)) or len(thrusters) != 2:
        raise ConfigurationError(f"thrusters must be two indices in 0..{n - 1}, got {thrusters!r:.40}")
    thrusters = tuple(Arg.count(f"thrusters[{i}]", k, 0, n - 1) for i, k in enumerate(thrusters))
    if thrusters[0] == thrusters[1]:
        raise ConfigurationError(f"thrusters must be two different indices, got {thrusters}")
    if isinstance(pattern, str) or not isinstance(pattern, (list, tuple, np.ndarray)) or len(pattern) != 2:
        raise ConfigurationError(f"pattern must be two signs (or factors), e.g. (1.0, -1.0), got {pattern!r:.40}")
    pattern = tuple(Arg.real(f"pattern[{i}]", p, low=-1e3, high=1e3) for i, p in enumerate(pattern))
    if amplitudes is None:
        amplitudes = np.arange(5.0, 75.0, 5.0)
    else:
        amplitudes = Arg.vector("amplitudes", amplitudes, MAX_AMPLITUDES, bound=MAX_AMPLITUDE, unit="N",
                                what="thrusts")
    results = []
    for a in amplitudes:
        cmd = np.zeros(n)
        cmd[thrusters[0]] = pattern[0] * a
        cmd[thrusters[1]] = pattern[1] * a
        results.append(simulate(vehicle, t_final, inputs=cmd, **sim_options))
    peak = lambda name: np.array([np.abs(r[name]).max() for r in results])  # noqa: E731
    final = lambda name: np.array([r[name][-1] for r in results])  # noqa: E731
    rate = np.array([max(abs(r["p"][-1]), abs(r["q"][-1])) for r in results])
    return InputSweep(amplitudes=amplitudes, peak_roll=peak("phi"), peak_pitch=peak("theta"),
                      final_roll=final("phi"), final_pitch=final("theta"), final_rate=rate, results=results)
