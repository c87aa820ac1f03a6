"""rda_core: headless numerics of RDA (ROV Design and Analysis).

The public API::

    import rda_core as rda
    rov = rda.vehicles.load("rrc_rov2")
    pid = rda.control.PID(Kp=[11, 11, 9, 1], Ki=[2, 4, 1, 2], Kd=[1, 1, 2, 1])
    res = rda.simulate(rov, 100.0, controller=pid, setpoint=[0.5, 0, 1, 0, 0, 0])

The modules built on python-control (``analysis``, ``linearize`` and the
other names of :mod:`rda_core.linear`, ``tuning``, ``robustness``) and the
parameter calculator ``design`` are imported on first use (PEP 562):
python-control pulls in matplotlib and scipy.signal, about 1.3 s, which a
simulation-only script or an app worker process should not pay.
"""

import importlib

from rda_core import control, kinematics, thrusters, vehicles
from rda_core.environment import Current
from rda_core.errors import (
    ConfigurationError,
    RDAError,
    SimulationCancelled,
    SimulationError,
    SingularityError,
    VehicleFileError,
)
from rda_core.model import Plant
from rda_core.simulation import DEFAULT_METHOD, METHODS, SimulationResult, build_plant, simulate

__version__ = "0.1.0"

#: attribute -> (module, name in it or None for the module itself), loaded on first access
_LAZY = {
    "analysis": ("rda_core.analysis", None),
    "identification": ("rda_core.identification", None),
    "design": ("rda_core.design", None),
    "guidance": ("rda_core.guidance", None),
    "units": ("rda_core.units", None),
    "scope": ("rda_core.scope", None),
    "tuning": ("rda_core.tuning", None),
    "robustness": ("rda_core.robustness", None),
    "sweep": ("rda_core.sweep", None),
    "executors": ("rda_core.executors", None),
    "linearize": ("rda_core.linear", "linearize"),
    "find_trim": ("rda_core.linear", "find_trim"),
    "Linearization": ("rda_core.linear", "Linearization"),
}


def __getattr__(name):
    if name not in _LAZY:
        raise AttributeError(f"module 'rda_core' has no attribute {name!r}")
    module, attr = _LAZY[name]
    value = importlib.import_module(module)
    return value if attr is None else getattr(value, attr)


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__all__ = ["analysis", "control", "design", "kinematics", "thrusters", "vehicles", "tuning", "robustness", "sweep",
           "executors",
           "Plant", "simulate", "build_plant", "linearize", "find_trim", "Linearization", "SimulationResult",
           "DEFAULT_METHOD", "METHODS", "Current", "RDAError", "VehicleFileError", "SingularityError",
           "SimulationError", "SimulationCancelled", "ConfigurationError", "__version__"]
