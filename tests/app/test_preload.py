"""The forkserver's preload (rda_app.preload): warm kernels, no thread pool to fork, nothing compiled."""

import json
import os
import subprocess
import sys

import rda_core as rda
from rda_app import jobs
from rda_core import jit

PROBE = """
import json, logging, sys
logging.basicConfig(level=logging.INFO)
import rda_app.preload as preload
import numba.np.ufunc.parallel as parallel
from rda_core import jit
print(json.dumps({"pool started": parallel._is_initialized,
                  "plants": sorted(m for m in sys.modules if m.startswith("rda_plant_")),
                  "cache": str(jit.cache_dir())}))
"""


def _preload(env=None):
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, check=True,
                         env={**os.environ, **(env or {})})
    return json.loads(out.stdout.splitlines()[-1]), out.stderr


def test_preload_loads_compiled_plants_and_starts_no_thread_pool():
    """A process forked after numba's OpenMP pool started aborts when it runs a parallel kernel:
    the preload must leave the pool unstarted, and it must load the plants compiled before."""
    assert "rda_app.preload" in jobs.PRELOAD
    vehicle = rda.vehicles.load("rrc_rov2")
    scenario = rda.vehicles.default_scenario(vehicle)
    plant = rda.build_plant(vehicle)             # what simulate(vehicle) runs: the open-loop plant
    rda.simulate(plant, 0.1, x0=scenario["x0"], inputs=list(scenario["inputs"]))   # compiled (or loaded) here
    out, log = _preload()
    assert out["cache"] == str(jit.cache_dir())
    assert out["pool started"] is False, log
    assert plant.kernels().__name__ in out["plants"], (out, log)


def test_preload_compiles_nothing_into_an_empty_cache(tmp_path):
    """A new container's kernel cache is empty: the preload loads nothing and writes nothing, and
    says which plants their first jobs compile (instead of holding the first job for all of them)."""
    cache = tmp_path / "kernels"
    out, log = _preload({"RDA_CACHE_DIR": str(cache), "NUMBA_CACHE_DIR": str(tmp_path / "numba")})
    assert out["cache"] == str(cache)
    assert out["plants"] == [] and out["pool started"] is False, (out, log)
    assert list(cache.glob("*.py")) == [] and not (tmp_path / "numba").exists()
    assert "preload: rrc_rov2 open loop not compiled yet (its first job compiles it)" in log
