"""The forkserver's preload (rda_app.preload): warm kernels, and no thread pool to fork."""

import subprocess
import sys

from rda_app import jobs

PROBE = """
import rda_app.preload as preload
import numba.np.ufunc.parallel as parallel
import rda_core as rda
from rda_core import jit
print(parallel._is_initialized, jit.plant_kernels.cache_info().currsize,
      len([n for n in rda.vehicles.available() if n not in preload.NOT_WARMED]))
"""


def test_preload_warms_plants_and_starts_no_thread_pool():
    """A process forked after numba's OpenMP pool started aborts when it runs a parallel kernel:
    the preload must leave the pool unstarted, and it must have loaded the plants' kernels."""
    assert "rda_app.preload" in jobs.PRELOAD
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, check=True)
    started, kernels, vehicles = out.stdout.split()
    assert started == "False", out.stderr
    # open loop plus at least one controller for every warmed vehicle
    assert int(kernels) >= 2 * int(vehicles) > 0, out.stderr
