"""Settings for the whole test suite.

Hypothesis: no per-example deadline.  The first example of a test may load
compiled kernels from the cache (a few hundred ms); tests assert behaviour,
and time belongs in the benchmarks.
"""

from hypothesis import settings

settings.register_profile("rda", deadline=None)
settings.load_profile("rda")
