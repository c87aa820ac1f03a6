"""Imported once by the job runner's forkserver: every forked worker then starts warm.

A worker is forked from the forkserver (:mod:`rda_app.jobs`), so whatever the
forkserver has imported and compiled, each job inherits for free.  A cold
process pays, on its first simulation, about 1.5 s (more on a loaded
machine): importing ``scipy.integrate`` and numba, numba's target set-up,
loading the plant's kernels from the disk cache (:mod:`rda_core.jit`) and,
for an LQR, python-control.  Importing this module pays that once, when the
pool starts: a 0.1 s simulation of every plant a page offers for the library
vehicles (open loop with the default scenario's commands, and every
controller that applies, with its ``default_for`` gains), so their kernels
are loaded.  Gains and set points are parameters of the kernels, so the
user's own runs reuse them; an uploaded vehicle's plant is loaded by its job.

Only non-parallel kernels may run here: a process forked after numba has
started its OpenMP thread pool aborts ("fork() called from a process already
using GNU OpenMP") when it runs a parallel kernel (Monte Carlo, a batched
trim).  Vehicles that run one while they are built are therefore not warmed
(:data:`NOT_WARMED`); their jobs load them as before.

Nothing here may stop the forkserver: a plant that cannot be warmed is
skipped (its job then warms it), and the reason is logged.
"""

import logging

LOG = logging.getLogger("rda_app")
#: duration of each warming run [s]
WARM_T_FINAL = 0.1
#: a small set point on x, z and yaw [m, m, m, rad, rad, rad] (any value: it is a parameter)
WARM_SETPOINT = (0.1, 0.0, 0.1, 0.0, 0.0, 0.1)
#: library vehicles not warmed, and why
NOT_WARMED = {"nps_auv": "its constructor trims the propeller speed with a parallel (batched) kernel"}


def _plants(vehicle):
    """The (controller or None) of every plant a page offers for ``vehicle``."""
    from rda_app.components import controllers
    yield None
    for name in controllers.offered(vehicle)[0]:
        yield controllers.start(vehicle, name)


def warm_vehicle(name):
    """Run every plant of library vehicle ``name`` for :data:`WARM_T_FINAL`; returns how many ran."""
    import rda_core as rda
    vehicle = rda.vehicles.load(name)
    ran = 0
    for controller in _plants(vehicle):
        try:
            if controller is None:
                scenario = rda.vehicles.default_scenario(vehicle)
                rda.simulate(vehicle, WARM_T_FINAL, x0=scenario["x0"], inputs=list(scenario["inputs"]))
            else:  # the tuner's path: the run, its metrics, plot columns and CSV
                from rda_app.components import tuner_model
                _, result = tuner_model.simulate(vehicle, controller, WARM_T_FINAL, list(WARM_SETPOINT))
                result.to_csv()
            ran += 1
        except Exception as exc:  # noqa: BLE001 - warming is an optimisation: the job itself reports problems
            LOG.info("preload: %s with %s not warmed (%s)", name, type(controller).__name__, exc)
    return ran


def warm_all():
    """Warm every library vehicle's plants (:func:`warm_vehicle`); returns how many plants ran."""
    import rda_core as rda
    total = 0
    for name in rda.vehicles.available():
        if name in NOT_WARMED:
            continue
        try:
            total += warm_vehicle(name)
        except Exception as exc:  # noqa: BLE001 - see warm_vehicle
            LOG.info("preload: %s not warmed (%s)", name, exc)
    return total


warm_all()
