"""Fixtures for the Python-level app tests (no browser, no server)."""

import asyncio

import pytest

import rda_core as rda

PAPER = {"t_final": 100.0, "setpoint": [0.5, 0.0, 1.0, 0.0, 0.0, 0.0], "method": rda.DEFAULT_METHOD,
         "rtol": 1e-3}


_ASYNCIO_RUN = asyncio.run


def _run_anywhere(coro, **kwargs):
    """``asyncio.run``, also when an event loop already runs in this thread.

    Playwright's sync API (the browser tests, in the same pytest session) leaves its loop
    running in the main thread; the coroutine then runs on a fresh loop in a helper thread.
    """
    try:
        asyncio.get_running_loop()
    except RuntimeError:
        return _ASYNCIO_RUN(coro, **kwargs)
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(1) as pool:
        return pool.submit(_ASYNCIO_RUN, coro, **kwargs).result()


@pytest.fixture(autouse=True)
def _asyncio_run_anywhere(monkeypatch):
    monkeypatch.setattr(asyncio, "run", _run_anywhere)


@pytest.fixture(scope="session")
def paper_result():
    """``rda.simulate`` of the paper example, called directly."""
    return rda.simulate(rda.vehicles.load("rrc_rov2"), controller=rda.control.PID.paper(), **PAPER)


@pytest.fixture
def page():
    """A fresh Simulate page, as one browser session would get."""
    from rda_app.pages.simulate import SimulatePage
    return SimulatePage()


def _run(page):
    """Press Run and wait for the job to finish."""
    asyncio.run(page.run())


@pytest.fixture
def run():
    """``run(page)``: press Run and wait for the job to finish."""
    return _run


@pytest.fixture
def paper_kwargs():
    """The paper example's ``rda.simulate`` arguments (besides vehicle and controller)."""
    return dict(PAPER)


@pytest.fixture
def bad_mass_toml():
    """rrc_rov2's own file with ``mass = -1``."""
    text = rda.vehicles.builtin_path("rrc_rov2").read_text(encoding="utf-8")
    assert "mass = 113.2" in text
    return text.replace("mass = 113.2", "mass = -1", 1)
