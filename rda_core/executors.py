"""Running chunks of a sweep on any executor, with progress, cancel and a resumable store.

A sweep (Monte Carlo, worst case, a parameter grid) is split into chunks of
samples; each chunk runs the batched compiled kernel of its samples
(:mod:`rda_core.batch_simulation`).  Chunks run

* in this process, one after the other (``executor=None``);
* on any :class:`concurrent.futures.Executor` (a thread or process pool);
* on a Dask cluster: pass a ``dask.distributed.Client`` (its
  ``get_executor()`` is used), e.g. ``Client(LocalCluster(n_workers=2))`` on
  one machine or ``Client("tcp://scheduler:8786")`` for a real cluster.

Every sample draws from its own random stream (:func:`rda_core.robustness.sample`)
and is integrated on its own, so results are identical, bit for bit, whatever the
executor and the chunk size.  A chunk that a dead worker never returned is
re-run by Dask; each chunk's result is kept once, by its first sample's index.

With a ``store`` directory, every finished chunk is written at once to a Parquet
file (pyarrow) next to a ``sweep.json`` manifest of the run's arguments; a run
started again with the same arguments skips the chunks already on disk (resume
after a crash), and :func:`load_store` reads the rows back.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from rda_core.errors import ConfigurationError, SimulationCancelled

MANIFEST = "sweep.json"


def as_executor(executor):
    """A ``concurrent.futures``-style executor, or None to run in this process."""
    if executor is None:
        return None
    if hasattr(executor, "get_executor") and hasattr(executor, "scheduler"):   # dask.distributed.Client
        return executor.get_executor()
    if not callable(getattr(executor, "submit", None)):
        raise ConfigurationError("executor must be None, a concurrent.futures.Executor or a dask.distributed.Client, "
                                 f"got {type(executor).__name__}")
    return executor


def chunks(n: int, chunk_size: int) -> list[tuple[int, int]]:
    """``[(start, stop), ...]`` covering ``range(n)`` in chunks of at most ``chunk_size``."""
    if not (isinstance(chunk_size, (int, np.integer)) and chunk_size >= 1):
        raise ConfigurationError(f"chunk_size must be an integer >= 1, got {chunk_size!r}")
    return [(a, min(n, a + chunk_size)) for a in range(0, n, int(chunk_size))]


def run_chunks(fn: Callable, tasks: list, executor=None, progress: Callable[[float], None] | None = None, cancel=None,
               on_result: Callable | None = None) -> list:
    """Run ``fn(task)`` for every task and return the results in task order.

    Parameters
    ----------
    fn : callable
        A module-level function (picklable for process pools and Dask).
    tasks : list
    executor : None, Executor or dask.distributed.Client
    progress : callable, optional
        ``progress(fraction)`` after each finished chunk.
    cancel : threading.Event, optional
        Set it to stop: pending chunks are cancelled and
        :class:`SimulationCancelled` is raised.
    on_result : callable, optional
        ``on_result(index, result)`` as each chunk finishes (e.g. to store it).
    """
    ex = as_executor(executor)
    results = [None] * len(tasks)
    if ex is None:
        for i, task in enumerate(tasks):
            _check_cancel(cancel)
            results[i] = fn(task)
            if on_result is not None:
                on_result(i, results[i])
            if progress is not None:
                progress((i + 1) / len(tasks))
        return results
    from concurrent.futures import FIRST_COMPLETED, wait
    futures = {ex.submit(fn, task): i for i, task in enumerate(tasks)}
    pending, done_count = set(futures), 0
    try:
        while pending:
            done, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            _check_cancel(cancel)
            for fut in done:
                i = futures[fut]
                results[i] = fut.result()
                done_count += 1
                if on_result is not None:
                    on_result(i, results[i])
                if progress is not None:
                    progress(done_count / len(tasks))
    except BaseException:
        for fut in pending:
            fut.cancel()
        raise
    return results


def _check_cancel(cancel):
    if cancel is not None and cancel.is_set():
        raise SimulationCancelled("sweep cancelled")


# ---------------------------------------------------------------------- the store
class Store:
    """A directory of Parquet chunk files and the run's manifest (resumable).

    Parameters
    ----------
    path : str or Path
    manifest : dict
        The run's arguments (JSON-serialisable); a store written by a run with
        other arguments is refused rather than mixed.
    """

    def __init__(self, path, manifest):
        self.path = Path(path)
        self.path.mkdir(parents=True, exist_ok=True)
        file = self.path / MANIFEST
        text = json.dumps(manifest, sort_keys=True, default=str)
        if file.exists():
            if json.loads(file.read_text()) != json.loads(text):
                raise ConfigurationError(f"store {str(self.path)!r} holds a sweep with other arguments; "
                                         "choose another directory")
        else:
            file.write_text(text)

    def chunk_file(self, start, stop):
        return self.path / f"chunk-{start:09d}-{stop:09d}.parquet"

    def has(self, start, stop):
        return self.chunk_file(start, stop).exists()

    def write(self, start, stop, columns):
        """Write one chunk's columns (dict of name -> 1-D array or list of arrays) atomically."""
        import pyarrow as pa
        import pyarrow.parquet as pq
        table = pa.table({k: (pa.array([np.asarray(v, dtype=float) for v in col]) if _is_nested(col)
                              else pa.array(np.asarray(col))) for k, col in columns.items()})
        final = self.chunk_file(start, stop)
        tmp = final.with_suffix(".tmp")
        pq.write_table(table, tmp)
        tmp.replace(final)

    def read(self, start, stop):
        """One chunk's columns as numpy arrays (nested columns as 2-D arrays)."""
        import pyarrow.parquet as pq
        table = pq.read_table(self.chunk_file(start, stop))
        return {name: _column(table[name]) for name in table.column_names}


def _is_nested(col):
    return isinstance(col, (list, tuple)) or (isinstance(col, np.ndarray) and col.ndim == 2)


def _column(col):
    import pyarrow as pa
    if pa.types.is_list(col.type) or pa.types.is_large_list(col.type):
        return np.array(col.to_pylist(), dtype=float)
    return col.to_numpy()


def load_store(path) -> tuple[dict, dict[str, np.ndarray]]:
    """The manifest and all chunk rows of a store, concatenated in sample order."""
    path = Path(path)
    file = path / MANIFEST
    if not file.exists():
        raise ConfigurationError(f"{str(path)!r} is not a sweep store (no {MANIFEST})")
    manifest = json.loads(file.read_text())
    files = sorted(path.glob("chunk-*.parquet"))
    if not files:
        raise ConfigurationError(f"store {str(path)!r} has no finished chunk")
    store = Store(path, manifest)
    parts = []
    for f in files:
        start, stop = (int(v) for v in f.stem.split("-")[1:3])
        parts.append(store.read(start, stop))
    rows = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    return manifest, rows


def worker_count(executor):
    """How many chunks ``executor`` runs at once (its workers; 2 when it does not say)."""
    if hasattr(executor, "scheduler_info"):     # dask.distributed.Client: its workers' threads
        workers = executor.scheduler_info().get("workers", {})
        return max(1, sum(int(w.get("nthreads", 1)) for w in workers.values()))
    return getattr(executor, "_max_workers", None) or 2


def default_chunk_size(n, executor):
    """About 4 chunks per worker of the executor (at least 50 samples, at most 2,000 per chunk)."""
    workers = worker_count(executor)
    return int(min(2000, max(50, math.ceil(n / (4 * workers)))))


__all__ = ["as_executor", "worker_count", "chunks", "run_chunks", "Store", "load_store", "default_chunk_size"]
