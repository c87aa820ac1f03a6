"""Benchmark of the frequency response analyser (issue 15; not a timed test).

A 20-frequency sweep of RRC ROV II surge (thruster command c_T1 to u, the default
first-order thrusters), 5 settling and 10 measured cycles per point, omega = 0.01 .. 10
rad/s: the batched compiled engine (all frequencies in one parallel fixed-step run),
median of 3 runs after a warm-up (wall time, and this process's CPU time: on a shared
machine the wall time also counts the other processes' turns), against a loop of solve_ivp runs (DOP853, rtol 1e-8),
and the largest difference of the two.  Target: <= 5 s for the batched sweep.  The
machine's load (``uptime``) is printed with the figures.

    python benchmarks/bench_identification.py
"""

import statistics
import subprocess
import time

import numba
import numpy as np

import rda_core as rda


def uptime():
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return "uptime not available"


def main():
    rov = rda.vehicles.load("rrc_rov2")
    omega = np.logspace(-2, 1, 20)
    kw = dict(input="c_T1", output="u", omega=omega, amplitude=5.0, settle_cycles=5, cycles=10)
    print(f"before: {uptime()}")
    t0 = time.perf_counter()
    rda.identification.frequency_response(rov, **dict(kw, omega=[1.0], settle_cycles=0, cycles=1))
    warm = time.perf_counter() - t0
    times, cpu = [], []
    for _ in range(3):
        t0, c0 = time.perf_counter(), time.process_time()
        fra = rda.identification.frequency_response(rov, **kw)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    print(f"warm-up (imports, kernel load or compile): {warm:.2f} s")
    print(f"batched sweep, 20 frequencies x (5 + 10) cycles: median {statistics.median(times):.3f} s, "
          f"runs {', '.join(f'{t:.3f}' for t in times)} s (target <= 5 s)")
    print(f"CPU time of this process per sweep: median {statistics.median(cpu):.3f} s over "
          f"{numba.get_num_threads()} threads (the wall time on an otherwise idle machine is about "
          f"{statistics.median(cpu) / numba.get_num_threads():.2f} s)")
    print(f"after: {uptime()}")
    t0 = time.perf_counter()
    ref = rda.identification.frequency_response(rov, engine="solve_ivp", rtol=1e-8, **kw)
    loop = time.perf_counter() - t0
    print(f"solve_ivp loop (DOP853, rtol 1e-8): {loop:.3f} s")
    print(f"max |G_batch / G_solve_ivp - 1| = {np.abs(fra.response / ref.response - 1).max():.2e}")
    cmp = rda.identification.compare_with_linear(fra)
    print(f"against rda.linearize: gain error {np.abs(cmp.gain_error_db).max():.3f} dB max, "
          f"phase error {np.abs(cmp.phase_error_deg).max():.3f} deg max (quadratic drag at amplitude 5 N)")


if __name__ == "__main__":
    main()
