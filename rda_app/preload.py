"""Imported once by the job runner's forkserver: every forked worker then starts warm.

A worker is forked from the forkserver (:mod:`rda_app.jobs`), so whatever the
forkserver has imported and loaded, each job inherits for free.  A cold
process pays, on its first simulation, about 1.5 s (more on a loaded
machine): importing ``scipy.integrate`` and numba, numba's target set-up,
loading the plant's kernels from the disk cache (:mod:`rda_core.jit`) and,
for an LQR, python-control.  Importing this module pays that once, when the
pool starts: a 0.1 s simulation of every plant a page offers for the library
vehicles (open loop with the default scenario's commands, and every
controller that applies, with its ``default_for`` gains), so their kernels
are loaded.  Gains and set points are parameters of the kernels, so the
user's own runs reuse them; an uploaded vehicle's plant is loaded by its job.

The preload only *loads* kernels (:func:`rda_core.jit.cached_only`): a plant
that no process has compiled in this kernel cache yet is left to its first
job.  Compiling every library plant here would hold the server's first job
until all of them are done: with an empty cache (a new container, whose
cache is in its tmpfs /tmp), 55 s on this project's 2-core machine
(2026-12-24), against about 10 s for the one plant the first Run needs.

Only non-parallel kernels may run here: a process forked after numba has
started its OpenMP thread pool aborts ("fork() called from a process already
using GNU OpenMP") when it runs a parallel kernel (Monte Carlo, a batched
trim).  Vehicles that run one while they are built are therefore not warmed
(:data:`NOT_WARMED`); their jobs load them as before.

Nothing here may stop the forkserver: a plant that cannot be warmed is
skipped (its job then warms it), and the reason is logged.
"""

import logging

import rda_core as rda
from rda_app.components import controllers, tuner_model
from rda_core import jit
from rda_core.errors import KernelNotCachedError

LOG = logging.getLogger("rda_app")
#: duration of each warming run [s]
WARM_T_FINAL = 0.1
#: a small set point on x, z and yaw [m, m, m, rad, rad, rad] (any value: it is a parameter)
WARM_SETPOINT = (0.1, 0.0, 0.1, 0.0, 0.0, 0.1)
#: library vehicles not warmed, and why
NOT_WARMED = {"nps_auv": "its constructor trims the propeller speed with a parallel (batched) kernel"}


def warm_vehicle(name):
    """Run every plant a page offers for library vehicle ``name`` (open loop, and each controller that
    applies) for :data:`WARM_T_FINAL`, if its kernels are in the kernel cache; returns how many ran.
    Call it inside :func:`rda_core.jit.cached_only` (as :func:`warm_all` does)."""
    vehicle = rda.vehicles.load(name)
    ran = 0
    for controller in [None, *controllers.offered(vehicle)[0]]:
        try:
            _run(vehicle, controller)
            ran += 1
        except KernelNotCachedError:
            LOG.info("preload: %s %s not compiled yet (its first job compiles it)", name, controller or "open loop")
        except Exception as exc:  # noqa: BLE001 - warming is an optimisation: the job itself reports problems
            LOG.info("preload: %s %s not warmed (%s)", name, controller or "open loop", exc)
    return ran


def _run(vehicle, controller):
    """One short run of ``vehicle``: open loop (``controller`` None) or under the named controller
    with its ``default_for`` gains (its design, e.g. an LQR's linearisation, included)."""
    if controller is None:
        scenario = rda.vehicles.default_scenario(vehicle)
        rda.simulate(vehicle, WARM_T_FINAL, x0=scenario["x0"], inputs=list(scenario["inputs"]))
    else:  # the tuner's path: the run, its metrics, plot columns and CSV
        _, result = tuner_model.simulate(vehicle, controllers.start(vehicle, controller), WARM_T_FINAL,
                                         list(WARM_SETPOINT))
        result.to_csv()


def warm_all():
    """Warm every library vehicle's plants (:func:`warm_vehicle`) from the kernel cache, compiling
    none (:func:`rda_core.jit.cached_only`); returns how many plants ran."""
    total = 0
    with jit.cached_only():
        for name in rda.vehicles.available():
            if name in NOT_WARMED:
                continue
            try:
                total += warm_vehicle(name)
            except Exception as exc:  # noqa: BLE001 - see warm_vehicle
                LOG.info("preload: %s not warmed (%s)", name, exc)
    return total


warm_all()
