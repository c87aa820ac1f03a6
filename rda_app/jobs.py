"""The app's one runner for long work: a bounded pool of worker processes per server.

Every computation that can take more than a moment (a simulation, a tether
sweep, an analysis, auto-tuning, robustness, an identification sweep, the
check of an uploaded file) runs as a :class:`Job`:

* **In a worker process**, never in a thread or on the event loop: the core's
  right-hand sides are Python code, so work in a *thread* holds the GIL and
  slows every other session of the server (measured: a 20 ms run in one
  session took 4 s while another session ran a long RK4 job).  Each job gets
  a fresh process forked from a ``forkserver`` that has ``rda_core``
  preloaded (a few ms to start on Linux; ``spawn`` elsewhere), so the memory
  a job used goes back to the system when it ends.  Workers run at a lower
  CPU priority (:data:`WORKER_NICE`) than the server, which keeps answering
  every session while they compute.
* **Or in the session's warm worker** (``Job(kind, reuse=True)``, e.g. the
  tuner's live response): one long-lived process per browser session and
  kind, fed each job through its pipe, so a job pays no process start and
  no first calls of its own (measured: a fresh worker per slider move cost
  more than the run itself).  It still takes a slot of the pool for every
  job, is told to cancel through its own flag, and is ended when its session
  is destroyed, when a job of it fails to stop or to report, and, least
  recently used first, when more than :data:`MAX_WARM` idle ones exist.
* **From one bounded pool per server**: at most :data:`MAX_WORKERS` jobs run
  at once (``RDA_MAX_WORKERS``, default: the number of CPUs).  The others wait
  in a first-come first-served queue; ``on_queue(position)`` tells the page
  its place (1 = next).  At most :data:`MAX_QUEUE` jobs wait
  (``RDA_MAX_QUEUE``, default 64); beyond that a job is refused with a
  message (:class:`JobRefused`).
* **Checked up front**: a request the core would refuse (``t_final`` outside
  ``rda_core``'s accepted range, e.g. a duration of 1e-300 s) is refused
  before it is queued (:class:`JobRefused`, the core's message).
* **With a wall-clock limit per kind** (:data:`LIMITS`, seconds of running,
  not of waiting; ``RDA_JOB_LIMITS="simulation=300,tune=1800"`` overrides
  them): a job that runs longer is stopped with :class:`JobTimeout`, whose
  message names the limit.  Nothing is stopped silently.
* **Progress and cancel**: the worker writes its progress into a shared float
  and watches a shared cancel flag (what ``rda.simulate(progress=...,
  cancel=...)`` expects); the page reads them from the event loop, so no
  widget is ever touched from another thread or process.  A job that ignores
  Cancel is terminated after :data:`CANCEL_GRACE` seconds.
* **Tied to its browser session**: a job started by a session is cancelled
  when that session is destroyed (``pn.state.on_session_destroyed``: the tab
  was closed and the server dropped the session).
* **Tied to the server**: a worker exits when the server dies, even by
  ``SIGKILL``.  The forkserver exits when the server's end of its pipe
  closes; each worker asks Linux to kill it when its parent dies
  (``prctl(PR_SET_PDEATHSIG, SIGKILL)``) and also polls, every
  :data:`PARENT_POLL` seconds, that its parent is unchanged and the server
  alive (the portable fallback).

:class:`rda_app.components.job_panel.JobPanel` is the page side: a button,
Cancel, a progress bar, the status line and the message.
"""

import asyncio
import itertools
import logging
import multiprocessing
import os
import signal
import sys
import threading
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
PRELOAD = ["panel.command", "rda_app.runner", "rda_app.preload"]  # rda_app.preload: library plants warm
#: seconds a cancelled worker gets to stop by itself before it is terminated
CANCEL_GRACE = 2.0
#: niceness added to every worker (the server's event loop keeps priority)
WORKER_NICE = 10
#: kinds of short interactive jobs whose workers keep the server's priority (on a loaded machine a
#: niced worker waits behind every other process: a slider's 25 ms response then takes seconds)
INTERACTIVE = ("response",)
#: seconds between a worker's checks that the server is still alive
PARENT_POLL = 0.5


def _env_int(name, default, low=1):
    raw = os.environ.get(name, "")
    try:
        value = int(raw) if raw.strip() else default
    except ValueError:
        LOG.warning("%s=%r is not an integer; using %s", name, raw, default)
        value = default
    return max(low, value)


#: most jobs running at once in this server (``RDA_MAX_WORKERS``, default: the CPU count)
MAX_WORKERS = _env_int("RDA_MAX_WORKERS", os.cpu_count() or 1)
#: most jobs waiting for a worker (``RDA_MAX_QUEUE``, default 64); more are refused
MAX_QUEUE = _env_int("RDA_MAX_QUEUE", 64, low=0)
#: most idle warm workers kept (``RDA_MAX_WARM``, default 16); beyond, the least recently used is ended
MAX_WARM = _env_int("RDA_MAX_WARM", 16, low=0)

#: Wall-clock limit of one job's run [s], by kind (waiting in the queue does not count).
LIMITS = {
    "simulation": 600.0,      # Simulate page: one rda.simulate
    "analysis": 120.0,        # Analysis page: rda.linearize + rda.analysis.analyse
    "tether": 300.0,          # Vehicle designer: tether offset sweep and fits
    "identification": 900.0,  # Identification page: the sine-correlation sweep
    "damping_fit": 120.0,     # Identification page: damping runs (or an uploaded log) and their fit
    "tune": 900.0,            # Controller tuner: rda.tuning.tune
    "robustness": 900.0,      # Controller tuner: Monte Carlo or worst case
    "response": 60.0,         # Controller tuner: the live response of the sliders
    "vehicle_file": 20.0,     # checking an uploaded vehicle file
    "pipeline": 600.0,        # Pipeline page: one guided rda.simulate
    "sweep": 1800.0,          # Sweeps page: Monte Carlo, worst case or a grid (in chunks)
}
#: limit of a kind not in LIMITS [s]
DEFAULT_LIMIT = 600.0


def _limits_from_env():
    for item in os.environ.get("RDA_JOB_LIMITS", "").split(","):
        kind, _, seconds = item.partition("=")
        if not kind.strip():
            continue
        try:
            value = float(seconds)
        except ValueError:
            LOG.warning("RDA_JOB_LIMITS: %r is not kind=seconds; ignored", item)
            continue
        if value > 0:
            LIMITS[kind.strip()] = value


_limits_from_env()


def limit(kind):
    """The wall-clock limit [s] of a job of ``kind``."""
    return LIMITS.get(kind, DEFAULT_LIMIT)


class JobFailed(rda.RDAError, ValueError):
    """The work raised an :class:`rda_core.RDAError`; the message is the worker's (field and reason)."""


class JobRefused(JobFailed):
    """The job was not started: its request is invalid, or the queue is full; the message says which."""


class JobTimeout(JobFailed):
    """The work ran longer than its kind's limit (:data:`LIMITS`); the worker was stopped."""


class JobCrashed(InternalError):
    """The work failed unexpectedly (a bug, or the worker died); logged under ``reference``."""


# ---------------------------------------------------------------------- the pool
class Pool:
    """The server's bounded set of worker slots and the queue in front of it.

    One per server process (:func:`pool`).  A slot is held from the moment a
    job is admitted until its worker process has ended.
    """

    def __init__(self, max_workers=None, max_queue=None, max_warm=None):
        self.max_workers = max_workers or MAX_WORKERS
        self.max_queue = MAX_QUEUE if max_queue is None else max_queue
        self.max_warm = MAX_WARM if max_warm is None else max_warm
        self._lock = threading.Lock()
        self._running = []
        self._waiting = []
        self._sessions = {}
        self._warm = {}   # (session, kind) -> WarmWorker
        #: most jobs that ever ran at once (for tests and the log)
        self.peak = 0

    # -- admission
    def enqueue(self, job):
        """Put ``job`` in the queue; raises :class:`JobRefused` when the queue is full."""
        with self._lock:
            self._promote()
            if len(self._running) >= self.max_workers and len(self._waiting) >= self.max_queue:
                raise JobRefused(f"the server is busy: {len(self._running)} jobs running and "
                                 f"{len(self._waiting)} waiting (RDA_MAX_QUEUE = {self.max_queue}); "
                                 "try again in a moment")
            self._waiting.append(job)
            self._promote()
            if job.session is not None:
                self._sessions.setdefault(job.session, set()).add(job)

    def position(self, job):
        """0 when ``job`` holds a worker slot, else its place in the queue (1 = next)."""
        with self._lock:
            self._promote()
            if job in self._running:
                return 0
            return self._waiting.index(job) + 1

    def release(self, job):
        """``job`` is over (ran, failed, was cancelled or never started): free its place."""
        with self._lock:
            if job in self._running:
                self._running.remove(job)
            if job in self._waiting:
                self._waiting.remove(job)
            jobs = self._sessions.get(job.session)
            if jobs is not None:
                jobs.discard(job)
                if not jobs:
                    del self._sessions[job.session]
            self._promote()

    def _promote(self):
        while self._waiting and len(self._running) < self.max_workers:
            self._running.append(self._waiting.pop(0))
        self.peak = max(self.peak, len(self._running))

    # -- state
    @property
    def running(self):
        """Jobs holding a worker slot now."""
        with self._lock:
            return list(self._running)

    @property
    def waiting(self):
        """Jobs in the queue, first one first."""
        with self._lock:
            return list(self._waiting)

    def session_jobs(self, session):
        """The queued or running jobs of a browser session (its id)."""
        with self._lock:
            return set(self._sessions.get(session, ()))

    def cancel_session(self, session, reason="the browser session was closed"):
        """Cancel every job of ``session`` and end its warm workers; returns how many jobs."""
        jobs = self.session_jobs(session)
        for job in jobs:
            job.stop(reason)
        if jobs:
            LOG.info("cancelled %d job(s) of session %s: %s", len(jobs), session, reason)
        with self._lock:
            warm = [self._warm.pop(key) for key in list(self._warm) if key[0] == session]
        for worker in warm:
            worker.close()
        return len(jobs)

    # -- warm workers
    def warm_worker(self, session, kind, nice):
        """The warm worker of ``session`` for jobs of ``kind`` (a new, unstarted one if it has none
        or its process ended); idle ones beyond :attr:`max_warm` are ended, least recently used first."""
        evicted = []
        with self._lock:
            worker = self._warm.get((session, kind))
            if worker is not None and worker.ended():
                del self._warm[(session, kind)]
                worker = None
            if worker is None:
                worker = self._warm[(session, kind)] = WarmWorker(session, kind, nice)
                idle = sorted((w for w in self._warm.values() if not w.busy and w is not worker),
                              key=lambda w: w.used)
                while idle and len(self._warm) > max(self.max_warm, 1):
                    evicted.append(idle.pop(0))
                    del self._warm[(evicted[-1].session, evicted[-1].kind)]
        for old in evicted:
            old.close()
        return worker

    def discard_warm(self, worker):
        """End ``worker`` (its job did not finish cleanly) and forget it."""
        with self._lock:
            if self._warm.get((worker.session, worker.kind)) is worker:
                del self._warm[(worker.session, worker.kind)]
        worker.close()

    def warm_workers(self, session=None):
        """The warm workers kept (of ``session`` only, when given)."""
        with self._lock:
            return [w for (s, _), w in self._warm.items() if session is None or s == session]


_POOL = None
_POOL_PID = None
_POOL_LOCK = threading.Lock()


def pool():
    """This server's :class:`Pool` (created on first use, one per process)."""
    global _POOL, _POOL_PID
    with _POOL_LOCK:
        if _POOL is None or _POOL_PID != os.getpid():
            _POOL, _POOL_PID = Pool(), os.getpid()
        return _POOL


def set_max_workers(n):
    """Change this server's maximum of jobs running at once (tests, embedding)."""
    pool().max_workers = max(1, int(n))


# ---------------------------------------------------------------------- sessions
_WATCHED = set()


def _session_destroyed(session_context):
    _WATCHED.discard(session_context.id)
    pool().cancel_session(session_context.id)


def _current_session():
    """The id of the browser session running this callback (registering the cancel hook), or None."""
    try:
        import panel as pn
    except ImportError:  # pragma: no cover - panel is a dependency
        return None
    doc = pn.state.curdoc
    context = getattr(doc, "session_context", None) if doc is not None else None
    if context is None:
        return None
    sid = context.id
    if sid not in _WATCHED:
        _WATCHED.add(sid)
        pn.state.on_session_destroyed(_session_destroyed)
    return sid


# ---------------------------------------------------------------------- workers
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


def _alive(pid):
    """True when process ``pid`` exists and is not a zombie."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as f:
            return f.read().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    except (OSError, IndexError):
        return True


def _die_with_parent(server_pid):
    """Make this worker exit when its parent (the forkserver) or the server dies."""
    parent = os.getppid()
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):
            pass

    def watch():
        while True:
            if os.getppid() != parent or not _alive(server_pid):
                os._exit(70)
            time.sleep(PARENT_POLL)
    if os.getppid() != parent or not _alive(server_pid):  # died before prctl took effect
        os._exit(70)
    threading.Thread(target=watch, name="rda-parent-watch", daemon=True).start()


def _start_worker(server_pid, nice):
    _die_with_parent(server_pid)
    try:
        os.nice(nice)
    except (OSError, AttributeError):
        pass


def _internal(what, target):
    ref = new_reference()
    print(f"internal error [{ref}] {what} {getattr(target, '__qualname__', target)}:", file=sys.stderr)
    traceback.print_exc()
    sys.stderr.flush()
    return ref


def _run_target(target, args, conn, progress, cancel):
    """Run ``target(*args, report, cancel)``, an iterator of results, sending each as it is
    produced, then the outcome."""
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
        out = ("internal", (_internal("in worker", target), f"{type(exc).__name__} in the worker"))
    try:
        conn.send(out)
    except Exception:  # noqa: BLE001 - e.g. an unpicklable part or outcome
        conn.send(("internal", (_internal("sending the outcome of", target), "the worker's result could not be sent")))


def _worker(target, args, conn, progress, cancel, server_pid, nice=WORKER_NICE):
    """Body of a worker process for one job (:func:`_run_target`)."""
    _start_worker(server_pid, nice)
    _run_target(target, args, conn, progress, cancel)
    conn.close()


def _serve(conn, progress, cancel, server_pid, nice):
    """Body of a warm worker: ``(target, args)`` after ``(target, args)`` from ``conn``
    (:func:`_run_target` each) until None or the server's end of the pipe closes."""
    _start_worker(server_pid, nice)
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            break
        if task is None:
            break
        _run_target(*task, conn, progress, cancel)
    conn.close()


class WarmWorker:
    """A long-lived worker process of one browser session for its jobs of one kind
    (``Job(kind, reuse=True)``; made by :meth:`Pool.warm_worker`).

    It has its own cancel flag and progress value (a running process cannot be
    handed new ones); the job forwards its Cancel to it.  ``busy`` while a job
    uses it.
    """

    def __init__(self, session, kind, nice):
        self.session, self.kind = session, kind
        self._ctx = _context()
        self.cancel = self._ctx.Event()
        self.progress = self._ctx.Value("d", 0.0, lock=False)
        self.conn, self._child = self._ctx.Pipe(duplex=True)
        self.proc = self._ctx.Process(target=_serve, args=(self._child, self.progress, self.cancel, os.getpid(),
                                                           nice), daemon=True, name=f"rda-warm-{kind}")
        self.busy = False
        self.used = time.monotonic()
        self.jobs = 0
        self._closed = False

    def __repr__(self):
        return f"<WarmWorker {self.kind} of {self.session} pid={self.proc.pid} jobs={self.jobs}>"

    @property
    def started(self):
        return self.proc.pid is not None

    def ended(self):
        """True once closed or its process has exited."""
        return self._closed or (self.started and not self.proc.is_alive())

    async def start(self):
        await asyncio.to_thread(self.proc.start)
        self._child.close()

    def submit(self, target, args):
        """Start a job: a fresh cancel flag and progress, then the task through the pipe."""
        self.cancel.clear()
        self.progress.value = 0.0
        self.jobs += 1
        self.conn.send((target, args))

    def release(self, reusable):
        """The job using it is over; a worker that is not ``reusable`` (or was closed meanwhile) is ended."""
        self.busy, self.used = False, time.monotonic()
        if not reusable or self._closed:
            pool().discard_warm(self)

    def close(self):
        """End the process (it holds nothing to save); idempotent.  A job using it sees the
        process end; its pipe is closed once that job lets go of it (:meth:`release`)."""
        self._closed = True
        self.cancel.set()
        if not self.started:
            self._child.close()
        elif self.proc.is_alive():
            self.proc.terminate()
        if not self.busy:
            self.conn.close()


def _exit_reason(code):
    if code is not None and code < 0:
        return f"killed by signal {-code}"
    return f"exit code {code}"


def check_request(args):
    """Refuse up front what the core would refuse: every argument with a ``t_final`` is checked
    against rda_core's accepted range (``rda_core.simulation.MIN_T_FINAL`` .. ``MAX_T_FINAL``)."""
    from rda_core import arguments
    low, high = rda.simulation.MIN_T_FINAL, rda.simulation.MAX_T_FINAL
    for arg in args:
        t_final = getattr(arg, "t_final", None)
        if t_final is not None and not isinstance(arg, type):
            arguments.real("t_final", t_final, low=low, high=high, unit="s")


_IDS = itertools.count(1)


class Job:
    """One run of a long computation in a worker process of the server's pool.

    Parameters
    ----------
    kind : str
        What the job is (a key of :data:`LIMITS`): sets its wall-clock limit.
    session : str, optional
        The browser session it belongs to; by default the current one (in a
        server), whose end cancels the job.
    reuse : bool
        Run in the session's warm worker for this kind (:class:`WarmWorker`,
        started by the first such job, ended with the session) instead of a
        fresh process: for short interactive jobs, one at a time per session.

    Attributes
    ----------
    cancel : multiprocessing.Event
        Set it (e.g. from a Cancel button) to stop the work; the core raises
        :class:`rda_core.SimulationCancelled`, re-raised here.
    state : str
        ``"new"``, ``"queued"``, ``"running"``, ``"done"``, ``"failed"`` or ``"cancelled"``.
    position : int
        Place in the queue while queued (1 = next), 0 once running.
    reason : str
        Why the job was stopped by the server (e.g. its session closed), else "".
    pid : int or None
        The worker's process id while it runs.
    """

    def __init__(self, kind="default", session=None, reuse=False):
        self.kind = kind
        self.reuse = bool(reuse)
        self.id = next(_IDS)
        self.session = session if session is not None else _current_session()
        self._ctx = _context()
        self.cancel = self._ctx.Event()
        self._progress = self._ctx.Value("d", 0.0, lock=False)
        self.state = "new"
        self.position = None
        self.reason = ""
        self.pid = None

    def __repr__(self):
        return f"<Job {self.id} {self.kind} {self.state}>"

    @property
    def limit(self):
        """This job's wall-clock limit [s]."""
        return limit(self.kind)

    @property
    def fraction(self):
        """Last progress reported by the work, 0..1."""
        return self._progress.value

    def stop(self, reason=""):
        """Cancel the job (queued or running), recording why."""
        if reason and not self.reason:
            self.reason = reason
        self.cancel.set()

    def _cancelled(self, what):
        if self.reason:
            return rda.SimulationCancelled(f"{what}: {self.reason}")
        return rda.SimulationCancelled(what)

    @staticmethod
    def _died(proc):
        ref = new_reference()
        LOG.error("internal error [%s]: worker process %s stopped unexpectedly (%s)", ref, proc.pid,
                  _exit_reason(proc.exitcode))
        return JobCrashed(ref, f"the worker process stopped unexpectedly ({_exit_reason(proc.exitcode)})")

    def _lost(self, proc):
        """What a worker that ended without reporting means: the job's Cancel if it was asked for, else a crash."""
        return self._cancelled("cancelled (worker terminated)") if self.cancel.is_set() else self._died(proc)

    async def run(self, target, args=(), on_part=None, on_progress=None, poll=0.02, timeout=None,
                  on_queue=None, check=check_request):
        """Run ``target(*args, report, cancel)`` in a worker process of the pool.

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
            Wall-clock limit of the run [s]; default: the kind's (:data:`LIMITS`).
        on_queue : callable, optional
            Called on the event loop with the queue position when it changes
            (1 = next; 0 when the job starts).
        check : callable, optional
            ``check(args)`` before queueing; an RDAError refuses the job
            (default :func:`check_request`).

        Returns
        -------
        list
            Every result ``target`` yielded.

        Raises
        ------
        rda_core.SimulationCancelled
            Cancelled (Cancel, or the session closed), while queued or running.
        JobRefused
            The request is invalid, or the queue is full; never started.
        JobFailed
            The work raised an RDAError; the message names the field and the reason.
        JobTimeout
            The kind's wall-clock limit (or ``timeout``) passed.
        JobCrashed
            Anything else (logged with its traceback under the reference id).
        """
        if check is not None:
            try:
                check(args)
            except rda.RDAError as exc:
                self.state = "failed"
                raise JobRefused(str(exc)) from None
        limit_s = self.limit if timeout is None else float(timeout)
        workers = pool()
        workers.enqueue(self)
        self.state = "queued"
        try:
            await self._wait_for_slot(workers, on_queue, poll)
            self.state = "running"
            parts = await self._run(target, args, on_part, on_progress, poll, limit_s)
        except rda.SimulationCancelled:
            self.state = "cancelled"
            raise
        except BaseException:
            self.state = "failed"
            raise
        finally:
            self.pid = None
            workers.release(self)
        self.state = "done"
        return parts

    async def _wait_for_slot(self, workers, on_queue, poll):
        while True:
            position = workers.position(self)
            if position != self.position:
                self.position = position
                if on_queue is not None:
                    on_queue(position)
            if position == 0:
                return
            if self.cancel.is_set():
                raise self._cancelled("cancelled while waiting for a worker")
            await asyncio.sleep(poll)

    async def _run(self, target, args, on_part, on_progress, poll, limit_s):
        if self.cancel.is_set():
            raise self._cancelled("cancelled before it started")
        nice = 0 if self.kind in INTERACTIVE else WORKER_NICE
        if self.reuse:
            warm = await self._warm_worker(nice, poll)
            proc, conn, flag = warm.proc, warm.conn, warm.cancel
            self._progress = warm.progress
        else:
            warm, flag = None, self.cancel
            conn, send = self._ctx.Pipe(duplex=False)
            proc = self._ctx.Process(target=_worker, args=(target, args, send, self._progress, self.cancel,
                                                           os.getpid(), nice), daemon=True)
            await asyncio.to_thread(proc.start)
            send.close()
        self.pid = proc.pid
        clean = False
        try:
            if warm is not None:
                try:
                    warm.submit(target, args)
                except (BrokenPipeError, ConnectionError, OSError):  # it ended since (e.g. its session closed)
                    raise self._lost(proc) from None
            status, payload, parts = await self._collect(proc, conn, flag, on_part, on_progress, poll, limit_s)
            clean = True
        finally:
            if warm is not None:  # unclean: it may still be computing, or be half-way through a message
                warm.release(reusable=clean)
            else:
                conn.close()
                await self._end(proc)
        if status == "cancelled":
            raise self._cancelled(payload)
        if status == "error":
            raise JobFailed(payload)
        if status == "internal":
            raise JobCrashed(*payload)
        if on_progress is not None:
            on_progress(1.0)
        return parts

    async def _warm_worker(self, nice, poll):
        """The session's warm worker for this kind, once the job before it has finished (started if new)."""
        workers = pool()
        while True:
            warm = workers.warm_worker(self.session, self.kind, nice)
            if not warm.busy:
                break
            if self.cancel.is_set():
                raise self._cancelled("cancelled while waiting for its worker")
            await asyncio.sleep(poll)
        warm.busy = True
        if not warm.started:
            try:
                await warm.start()
            except BaseException:
                warm.release(reusable=False)
                raise
        return warm

    @staticmethod
    async def _end(proc):
        if proc.is_alive():
            await asyncio.to_thread(proc.join, 0.5)
        if proc.is_alive():
            proc.terminate()
            await asyncio.to_thread(proc.join, 1.0)
        if proc.is_alive():
            proc.kill()
            await asyncio.to_thread(proc.join, 1.0)

    async def _collect(self, proc, conn, flag, on_part, on_progress, poll, limit_s):
        """Parts until the outcome: ``(status, payload, parts)``; the job's Cancel goes to ``flag``."""
        parts = []
        cancelled_at = None
        started = time.monotonic()
        while True:
            if conn.poll():
                try:
                    status, payload = await asyncio.to_thread(conn.recv)
                except EOFError:  # the worker died before it could report (e.g. at start-up)
                    await asyncio.to_thread(proc.join, 1.0)
                    raise self._lost(proc) from None
                if status != "part":
                    return status, payload, parts
                parts.append(payload)
                if on_part is not None:
                    on_part(payload)
                continue
            if not proc.is_alive() and not conn.poll():
                raise self._lost(proc)
            if time.monotonic() - started > limit_s:
                raise JobTimeout(f"took longer than {limit_s:g} s, the limit for a {self.kind} job "
                                 "on this server, and was stopped")
            if self.cancel.is_set():
                flag.set()
                cancelled_at = cancelled_at or time.monotonic()
                if time.monotonic() - cancelled_at > CANCEL_GRACE:
                    raise self._cancelled("cancelled (worker terminated)")
            if on_progress is not None:
                on_progress(self.fraction)
            await asyncio.sleep(poll)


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
