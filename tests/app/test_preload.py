"""The forkserver's preload (rda_app.preload): warm kernels, and no thread pool to fork."""

import os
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


COMPILE = """
import rda_app.preload as preload
import rda_core as rda
for name in rda.vehicles.available():
    if name not in preload.NOT_WARMED:
        preload.warm_vehicle(name)
"""


def test_preload_warms_plants_and_starts_no_thread_pool():
    """A process forked after numba's OpenMP pool started aborts when it runs a parallel kernel:
    the preload must leave the pool unstarted, and it must have loaded the plants' kernels
    (compiled first, by another process: the preload itself only loads)."""
    assert "rda_app.preload" in jobs.PRELOAD
    subprocess.run([sys.executable, "-c", COMPILE], capture_output=True, text=True, check=True)
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, check=True)
    started, kernels, vehicles = out.stdout.split()
    assert started == "False", out.stderr
    # open loop plus at least one controller for every warmed vehicle
    assert int(kernels) >= 2 * int(vehicles) > 0, out.stderr


def test_preload_on_a_new_machine_compiles_nothing(tmp_path):
    """An empty kernel cache (a new machine, a container's tmpfs): the preload loads no plant and
    compiles none, so the forkserver is ready at once and each job compiles only its own plant."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["RDA_CACHE_DIR"] = str(tmp_path)
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True)
    started, kernels, vehicles = out.stdout.split()
    assert (started, kernels) == ("False", "0") and int(vehicles) > 0, out.stderr
    assert list(tmp_path.rglob("*.nbi")) == []
