"""The kernel cache (rda_core.jit): within ``cached_only`` a kernel is loaded or refused, never compiled.

Each case runs in a new process with a cache directory of its own (``RDA_CACHE_DIR``), so that
"compiled on this machine" means compiled into that directory.
"""

import os
import subprocess
import sys

PROBE = """
import sys
from rda_core import jit
restoring = ("rda_core.laws.vehicle:restoring", "W, B, r_G, r_B, phi, theta")
args = (1000.0, 1010.0, (0.0, 0.0, 0.02), (0.0, 0.0, 0.0), 0.1, -0.2)
if sys.argv[1] == "cached-only":
    try:
        with jit.cached_only():
            jit.cached_function(*restoring)
    except jit.NotCompiled as exc:
        print("refused", exc)
    else:
        print("loaded", jit.cached_function(*restoring)(*args))
else:
    print("compiled", jit.cached_function(*restoring)(*args))
"""


def _probe(cache, mode):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["RDA_CACHE_DIR"] = str(cache)
    out = subprocess.run([sys.executable, "-c", PROBE, mode], env=env, capture_output=True, text=True, check=True)
    return out.stdout.strip()


def _index_files(cache):
    return sorted(p.name for p in cache.rglob("*.nbi"))


def test_cached_only_refuses_to_compile_then_loads_what_was_compiled(tmp_path):
    cache = tmp_path / "kernels"
    refused = _probe(cache, "cached-only")
    assert refused.startswith("refused kernel rda_entry_"), refused
    assert _index_files(cache) == []          # nothing was compiled
    compiled = _probe(cache, "compile")
    assert compiled.startswith("compiled") and _index_files(cache)
    loaded = _probe(cache, "cached-only")
    assert loaded == compiled.replace("compiled", "loaded", 1)   # the same g(eta), from the cache
