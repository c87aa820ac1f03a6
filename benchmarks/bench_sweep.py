"""Scale-out benchmark (issue 17): ``python benchmarks/bench_sweep.py [--samples N] [--chunk C]``.

Monte Carlo of RRC ROV II under the paper's PID over 100 s (the default bounds),
``N`` samples (default 100,000; CI runs ``--samples 4000``):

1. the single-process batched run (one chunk, numba's threads);
2. the same samples in chunks on a ``dask.distributed`` LocalCluster of this
   machine (one worker per CPU, one thread each), checked bit for bit against 1;

and prints samples x simulated seconds per wall second for each, their ratio,
and the overhead per chunk (the cluster's time for one tiny chunk against the
same chunk in process).  Timings are measurements, never assertions.
"""

import argparse
import os
import platform
import time

import numpy as np

import rda_core as rda
from rda_core import robustness

T_FINAL = 100.0


def run(rov, n, **kw):
    t0 = time.perf_counter()
    mc = robustness.monte_carlo(rov, rda.control.PID.paper(), T_FINAL, n, seed=1, nominal=False, n_points=51, **kw)
    return mc, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=100_000)
    ap.add_argument("--chunk", type=int, default=None)
    args = ap.parse_args()
    import distributed
    n, cpus = args.samples, os.cpu_count()
    print(f"RDA sweep benchmark on {platform.machine()} CPython {platform.python_version()}, {cpus} CPUs, "
          f"{n:,} samples x {T_FINAL:g} s")
    rov = rda.vehicles.load("rrc_rov2")
    run(rov, 8)                                       # kernels loaded
    single, wall1 = run(rov, n)
    print(f"single process, one batch:   {wall1:8.2f} s  {n * T_FINAL / wall1:12,.0f} sample-s per s")
    # one numba thread per worker: the workers, not numba's threads, share the CPUs
    with distributed.LocalCluster(n_workers=cpus, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40, env={"NUMBA_NUM_THREADS": "1"}) as cluster, \
            distributed.Client(cluster) as client:
        run(rov, 8, executor=client, chunk_size=4)    # workers load the kernels
        chunk = args.chunk or max(50, n // (8 * cpus))
        dist, wall2 = run(rov, n, executor=client, chunk_size=chunk)
        same = np.array_equal(single.x, dist.x) and np.array_equal(single.passed, dist.passed)
        print(f"LocalCluster, chunks of {chunk}: {wall2:8.2f} s  {n * T_FINAL / wall2:12,.0f} sample-s per s"
              f"  (bit for bit: {same})")
        print(f"cluster / single process:    {wall1 / wall2:8.2f} x")
        _, tiny_in = run(rov, 10)
        _, tiny_out = run(rov, 10, executor=client, chunk_size=10)
        print(f"overhead per chunk:          {max(0.0, tiny_out - tiny_in) * 1e3:8.1f} ms "
              f"(a 10-sample chunk: {tiny_out * 1e3:.0f} ms on the cluster, {tiny_in * 1e3:.0f} ms in process)")


if __name__ == "__main__":
    main()
