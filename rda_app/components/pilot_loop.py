"""The Pilot page's stepping thread: one per running pilot session, off the server's event loop.

A Bokeh server runs every session's callbacks on one event loop.  Stepping a
pilot's simulation there ties each session's real time to the loop's
latency: while the loop draws another session's update (or waits for a CPU)
its ticks fall late and, beyond the clock's catch-up, are lost.  A
:class:`TickThread` instead calls ``on_tick(now)`` when the session's
:class:`rda_core.piloting.RealTimeClock` says a tick is due, from its own
thread, so the operating system schedules each pilot's stepping on its own;
the loop only sends the samples to the browser.

The simulator is pure Python around a compiled kernel: the threads share the
interpreter lock, so they do not step faster than one thread would, but no
session waits for another's page update (Python hands the lock over every
``sys.getswitchinterval()`` = 5 ms).
"""

import logging
import threading
import time

LOG = logging.getLogger("rda_app.pilot")


class TickThread:
    """Call ``on_tick(now)`` in a thread at the times ``next_due()`` gives, until :meth:`stop`.

    Parameters
    ----------
    on_tick : callable
        ``on_tick(now)`` with ``now`` the wall-clock time [s] (``time.perf_counter``).
    next_due : callable
        ``next_due()`` -> the wall-clock time [s] of the next tick (None: at once).
    name : str
        The thread's name (seen in the server's thread list).
    """

    def __init__(self, on_tick, next_due, name="rda-pilot"):
        self._on_tick = on_tick
        self._next_due = next_due
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)

    def start(self):
        self._thread.start()
        return self

    def stop(self):
        """Stop after the tick running now, if any (does not wait for it)."""
        self._stop.set()

    @property
    def stopped(self):
        return self._stop.is_set()

    def alive(self):
        return self._thread.is_alive()

    def join(self, timeout=None):
        self._thread.join(timeout)

    def _run(self):
        while not self._stop.is_set():
            due = self._next_due()
            wait = 0.0 if due is None else due - time.perf_counter()
            if wait > 0 and self._stop.wait(wait):
                break
            try:
                self._on_tick(time.perf_counter())
            except Exception:  # noqa: BLE001 - a thread has nobody to raise to; the page was told by on_tick
                LOG.exception("pilot stepping thread failed")
                self._stop.set()
