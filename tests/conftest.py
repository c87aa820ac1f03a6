"""Settings for the whole test suite.

Hypothesis: no per-example deadline.  The first example of a test may load
compiled kernels from the cache (a few hundred ms); tests assert behaviour,
and time belongs in the benchmarks.

Parallel runs (``pytest -n auto --dist loadgroup``, the README's test command):
the test files that use the real app server (the ``app_server`` fixture, also
through ``open_app``) are dealt into two xdist groups, so each of the two workers
runs half of them against its own ``panel serve`` and Chromium; every other
test file is a group of its own, so a file's module and session fixtures, and the plant kernels its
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
#: the xdist groups of the tests that use an app server (each group: one worker, one server, one browser)
APP_SERVER_GROUP = "app_server"
#: how many such groups: one per worker of this 2-core machine, so that the browser work is shared
APP_SERVER_GROUPS = 2


def uses_app_server(item):
    return "app_server" in getattr(item, "fixturenames", ())


def xdist_groups(items):
    """Each item's group: the app-server files dealt in turn into :data:`APP_SERVER_GROUPS` groups
    (in name order), every other file a group of its own."""
    server_files = sorted({item.path for item in items if uses_app_server(item)})
    dealt = {path: f"{APP_SERVER_GROUP}-{k % APP_SERVER_GROUPS}" for k, path in enumerate(server_files)}
    return {item.nodeid: dealt[item.path] if uses_app_server(item) else item.path.relative_to(ROOT).as_posix()
            for item in items}


def schedule_rank(item):
    """Longest work first (the order the groups are handed to the workers, ``--no-loadscope-reorder``):
    the app server's groups, then the files that start servers of their own (tests/ui), then the app's
    tests, then the core's many short files, which fill the workers' last minutes evenly."""
    if uses_app_server(item):
        return 0
    return {"ui": 1, "app": 2}.get(item.path.parent.name, 3)


def pytest_collection_modifyitems(config, items):
    groups = xdist_groups(items)
    for item in items:
        item.add_marker(pytest.mark.xdist_group(groups[item.nodeid]))
    items.sort(key=schedule_rank)   # stable: a file's tests keep their order
