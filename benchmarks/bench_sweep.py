"""Scale-out benchmark (issue 17): ``python benchmarks/bench_sweep.py [--samples N] [--chunk C]``.

Monte Carlo of RRC ROV II under the paper's PID over 100 s (the default bounds),
``N`` samples (default 100,000; CI runs ``--samples 4000``):

1. the single-process batched run (one chunk, numba's threads: already every CPU);
2. the same run on one numba thread (what one CPU does: the baseline a cluster's
   speed-up per CPU is measured against);
3. the same samples in chunks on a ``dask.distributed`` LocalCluster of this
   machine (one worker per CPU, one thread each), checked bit for bit against 1;
   the chunks are the library's default (``executors.default_chunk_size``) unless
   ``--chunk`` says otherwise;

and prints samples x simulated seconds per wall second for each, their ratio,
the time to start the LocalCluster, and the overhead per chunk: K chunks of one
sample x 1 s on the cluster (``wall x workers / K`` each) against the same chunks
one after the other in this process (``wall / K``).  The machine may be shared:
the load average (``os.getloadavg``, what ``uptime`` prints) is reported before and
after.  Timings are measurements, never assertions.
"""

import argparse
import os
import platform
import time

import numpy as np

import rda_core as rda
from rda_core import executors, robustness

T_FINAL = 100.0


def run(rov, n, t_final=T_FINAL, **kw):
    t0 = time.perf_counter()
    mc = robustness.monte_carlo(rov, rda.control.PID.paper(), t_final, n, seed=1, nominal=False, n_points=51, **kw)
    return mc, time.perf_counter() - t0


def load():
    return "load average " + ", ".join(f"{v:.2f}" for v in os.getloadavg()) + " (1, 5, 15 min)"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=100_000)
    ap.add_argument("--chunk", type=int, default=None)
    args = ap.parse_args()
    import distributed
    import numba
    n, cpus = args.samples, os.cpu_count()
    print(f"RDA sweep benchmark on {platform.machine()} CPython {platform.python_version()}, {cpus} CPUs, "
          f"{n:,} samples x {T_FINAL:g} s; {load()}")
    rov = rda.vehicles.load("rrc_rov2")
    run(rov, 8)                                       # kernels loaded
    single, wall1 = run(rov, n)
    print(f"single process, one batch:   {wall1:8.2f} s  {n * T_FINAL / wall1:12,.0f} sample-s per s"
          f"  ({numba.get_num_threads()} numba threads)")
    numba.set_num_threads(1)
    one, wall0 = run(rov, n)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    print(f"single process, one thread:  {wall0:8.2f} s  {n * T_FINAL / wall0:12,.0f} sample-s per s"
          f"  (bit for bit: {np.array_equal(single.x, one.x)})")
    # one numba thread per worker: the workers, not numba's threads, share the CPUs
    t0 = time.perf_counter()
    with distributed.LocalCluster(n_workers=cpus, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40, env={"NUMBA_NUM_THREADS": "1"}) as cluster, \
            distributed.Client(cluster) as client:
        print(f"LocalCluster of {cpus} workers started in {time.perf_counter() - t0:.2f} s")
        run(rov, 8, executor=client, chunk_size=4)    # workers load the kernels
        # the library's own chunking (what a user's run gets): chunks of at most 2,000 samples stay in the
        # cache; n / 16 chunks of 6,250 ran 3.0 ms per sample on a worker against 2.7 ms (100,000 samples)
        chunk = args.chunk or executors.default_chunk_size(n, client)
        dist, wall2 = run(rov, n, executor=client, chunk_size=chunk)
        same = np.array_equal(single.x, dist.x) and np.array_equal(single.passed, dist.passed)
        print(f"LocalCluster, chunks of {chunk}: {wall2:8.2f} s  {n * T_FINAL / wall2:12,.0f} sample-s per s"
              f"  (bit for bit: {same})")
        print(f"cluster / single process:    {wall1 / wall2:8.2f} x  (against its {numba.get_num_threads()} threads)")
        print(f"cluster / one thread:        {wall0 / wall2:8.2f} x  (on {cpus} CPUs)")
        k = 20 * cpus
        _, serial = run(rov, k, t_final=1.0, chunk_size=1)
        _, spread = run(rov, k, t_final=1.0, executor=client, chunk_size=1)
        per_in, per_out = serial / k, spread * cpus / k
        print(f"overhead per chunk:          {(per_out - per_in) * 1e3:8.1f} ms "
              f"({k} chunks of 1 sample x 1 s: {per_out * 1e3:.1f} ms each on a worker, {per_in * 1e3:.1f} ms "
              "in process)")
    print(f"after: {load()}")


if __name__ == "__main__":
    main()
