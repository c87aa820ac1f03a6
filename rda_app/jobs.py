"""Running core work off the event loop, with progress and cancel.

Why a process and not a thread: the core's right-hand sides are Python code,
so a simulation in a worker *thread* holds the GIL and slows every other
session of the server (measured: a 20 ms run in one session took 4 s while
another session ran a long RK4 job).  Each job therefore runs in its own
short-lived process, forked from a ``forkserver`` that has ``rda_core``
preloaded (a few ms to start on Linux; ``spawn`` elsewhere).  The page's
callback awaits it on the event loop (``asyncio``), so the page stays live.

The worker writes its progress into a shared float and watches a shared
cancel flag (what ``rda.simulate(progress=..., cancel=...)`` expects); the
UI reads the float from the event loop, so no widget is ever touched from
another thread or process.  A job that ignores Cancel is terminated after
:data:`CANCEL_GRACE` seconds.
"""

import asyncio
import logging
import multiprocessing
import sys
import time
import traceback

import rda_core as rda
from rda_app.components.errors import InternalError, new_reference

LOG = logging.getLogger("rda_app")
#: Modules the forkserver imports once, so forked workers start warm.  Every
#: worker re-runs the main script (CPython 3.11/3.12 ignore "__main__" in the
#: forkserver preload: forkserver.py asks spawn for a "main_path" key that
#: spawn calls "init_main_from_path"); under ``panel serve`` that script is
#: Panel's launcher, so "panel.command" is preloaded to make it instant
#: (otherwise 1.5 s per run).
PRELOAD = ["panel.command", "rda_app.runner"]
#: seconds a cancelled worker gets to stop by itself before it is terminated
CANCEL_GRACE = 2.0


class JobFailed(rda.RDAError, ValueError):
    """The work raised an :class:`rda_core.RDAError`; the message is the worker's (field and reason)."""


class JobTimeout(JobFailed):
    """The work took longer than the time the caller allowed; the worker was stopped."""


class JobCrashed(InternalError):
    """The work failed unexpectedly (a bug, or the worker died); logged under ``reference``."""


def _context():
    if sys.platform.startswith("linux"):
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(PRELOAD)
        return ctx
    return multiprocessing.get_context("spawn")


def warm_up():
    """Start the forkserver now (it preloads the core while the user reads the page)."""
    ctx = _context()
    if ctx.get_start_method() == "forkserver":
        from multiprocessing import forkserver
        forkserver.ensure_running()


def _worker(target, args, conn, progress, cancel):
    """Body of the worker process.

    Runs ``target(*args, report, cancel)``, an iterator of results, sending
    each as it is produced, then the outcome.
    """
    def report(fraction):
        progress.value = float(fraction)
    try:
        for part in target(*args, report, cancel):
            conn.send(("part", part))
        out = ("done", None)
    except rda.SimulationCancelled as exc:
        out = ("cancelled", str(exc))
    except rda.RDAError as exc:
        out = ("error", str(exc))
    except Exception as exc:  # noqa: BLE001 - a bug: traceback to the server log, a reference to the page
        ref = new_reference()
        print(f"internal error [{ref}] in worker {getattr(target, '__qualname__', target)}:", file=sys.stderr)
        traceback.print_exc()
        sys.stderr.flush()
        out = ("internal", (ref, f"{type(exc).__name__} in the worker"))
    try:
        conn.send(out)
    except Exception:  # noqa: BLE001 - e.g. an unpicklable part or outcome
        ref = new_reference()
        print(f"internal error [{ref}] sending the outcome of {getattr(target, '__qualname__', target)}:",
              file=sys.stderr)
        traceback.print_exc()
        sys.stderr.flush()
        conn.send(("internal", (ref, "the worker's result could not be sent")))
    conn.close()


def _exit_reason(code):
    if code is not None and code < 0:
        return f"killed by signal {-code}"
    return f"exit code {code}"


class Job:
    """One run of a long computation in a worker process.

    Attributes
    ----------
    cancel : multiprocessing.Event
        Set it (e.g. from a Cancel button) to stop the work; the core raises
        :class:`rda_core.SimulationCancelled`, re-raised here.
    """

    def __init__(self):
        self._ctx = _context()
        self.cancel = self._ctx.Event()
        self._progress = self._ctx.Value("d", 0.0, lock=False)

    @staticmethod
    def _died(proc):
        ref = new_reference()
        LOG.error("internal error [%s]: worker process %s stopped unexpectedly (%s)", ref, proc.pid,
                  _exit_reason(proc.exitcode))
        return JobCrashed(ref, f"the worker process stopped unexpectedly ({_exit_reason(proc.exitcode)})")

    @property
    def fraction(self):
        """Last progress reported by the work, 0..1."""
        return self._progress.value

    async def run(self, target, args=(), on_part=None, on_progress=None, poll=0.02, timeout=None):
        """Run ``target(*args, report, cancel)`` in a worker process.

        Parameters
        ----------
        target : callable
            A module-level generator function (it runs in another process)
            yielding picklable results, e.g. the plot data, then the CSV.
        args : tuple
            Picklable arguments.
        on_part : callable, optional
            Called on the event loop with each result as it arrives.
        on_progress : callable, optional
            Called on the event loop with the fraction while the work runs.
        poll : float
            Refresh period [s].
        timeout : float, optional
            Stop the worker and raise :class:`JobTimeout` after this many seconds.

        Returns
        -------
        list
            Every result ``target`` yielded.

        Raises
        ------
        rda_core.SimulationCancelled
        JobFailed
            The work raised an RDAError; the message names the field and the reason.
        JobTimeout
            ``timeout`` passed.
        JobCrashed
            Anything else (logged with its traceback under the reference id).
        """
        recv, send = self._ctx.Pipe(duplex=False)
        proc = self._ctx.Process(target=_worker, args=(target, args, send, self._progress, self.cancel),
                                 daemon=True)
        await asyncio.to_thread(proc.start)
        send.close()
        parts = []
        cancelled_at = None
        started = time.monotonic()
        try:
            while True:
                if recv.poll():
                    try:
                        status, payload = await asyncio.to_thread(recv.recv)
                    except EOFError:  # the worker died before it could report (e.g. at start-up)
                        proc.join(1.0)
                        raise self._died(proc) from None
                    if status != "part":
                        break
                    parts.append(payload)
                    if on_part is not None:
                        on_part(payload)
                    continue
                if not proc.is_alive() and not recv.poll():
                    raise self._died(proc)
                if timeout is not None and time.monotonic() - started > timeout:
                    raise JobTimeout(f"took longer than {timeout:g} s and was stopped")
                if self.cancel.is_set():
                    cancelled_at = cancelled_at or time.monotonic()
                    if time.monotonic() - cancelled_at > CANCEL_GRACE:
                        raise rda.SimulationCancelled("cancelled (worker terminated)")
                if on_progress is not None:
                    on_progress(self.fraction)
                await asyncio.sleep(poll)
        finally:
            recv.close()
            if proc.is_alive():
                proc.join(0.5)
            if proc.is_alive():
                proc.terminate()
                proc.join(1.0)
        if status == "cancelled":
            raise rda.SimulationCancelled(payload)
        if status == "error":
            raise JobFailed(payload)
        if status == "internal":
            raise JobCrashed(*payload)
        if on_progress is not None:
            on_progress(1.0)
        return parts


def check_vehicle_file(text, filename, report=None, cancel=None):
    """Worker: parse and validate an uploaded vehicle file (``rda.vehicles.loads``); yields the vehicle.

    Yields None instead when the vehicle cannot be pickled back to the page
    (the page then loads the validated text itself, in a thread).
    """
    import pickle
    vehicle = rda.vehicles.loads(text, source=filename)
    try:
        pickle.dumps(vehicle)
    except Exception:  # noqa: BLE001 - e.g. compiled kernels: the page reloads the validated text
        yield None
    else:
        yield vehicle
