"""Settings for the whole test suite.

Hypothesis: no per-example deadline.  The first example of a test may load
compiled kernels from the cache (a few hundred ms); tests assert behaviour,
and time belongs in the benchmarks.

Parallel runs (``pytest -n auto --dist loadgroup``, the README's test command):
every test that uses the real app server (the ``app_server`` fixture, also
through ``open_app``) is in one ``xdist_group``, so one worker runs them all
against one ``panel serve`` and one Chromium; every other test file is a group
of its own, so a file's module and session fixtures, and the plant kernels its
tests compile, are built once, by one worker.  Without ``-n`` the marks do
nothing.  The groups are handed out longest first (:func:`schedule_rank`, with
xdist's own reordering by test count turned off in ``addopts``): by count, a
file of three long server tests came last and was the run's tail.

Bytecode: the test processes write ``__pycache__`` even where the environment
says not to (``PYTHONDONTWRITEBYTECODE``): otherwise every worker recompiles
every module it imports and pytest rewrites the asserts of every test file,
each run (seconds of every run's collection).
"""

import sys
from pathlib import Path

import pytest
from hypothesis import settings

sys.dont_write_bytecode = False

settings.register_profile("rda", deadline=None)
settings.load_profile("rda")

ROOT = Path(__file__).resolve().parents[1]
#: the xdist group of the tests that share the session's app server and browser
APP_SERVER_GROUP = "app_server"


def xdist_group_of(item):
    """The group an item is scheduled in: the app server's, or its own file's."""
    if "app_server" in getattr(item, "fixturenames", ()):
        return APP_SERVER_GROUP
    return item.path.relative_to(ROOT).as_posix()


def schedule_rank(item):
    """Longest work first (the order the groups are handed to the workers, ``--no-loadscope-reorder``):
    the app server's group, then the files that start servers of their own (tests/ui), then the app's
    tests, then the core's many short files, which fill the workers' last minutes evenly."""
    group = xdist_group_of(item)
    if group == APP_SERVER_GROUP:
        return 0
    return {"ui": 1, "app": 2}.get(item.path.parent.name, 3)


def pytest_collection_modifyitems(config, items):
    for item in items:
        item.add_marker(pytest.mark.xdist_group(xdist_group_of(item)))
    items.sort(key=schedule_rank)   # stable: a file's tests keep their order
