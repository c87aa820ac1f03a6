"""Kernel benchmark (issue 10, one law with two evaluators): ``python benchmarks/bench_kernels.py``.

Prints, for RRC ROV II (public API only; timings are measurements, never assertions):

1. ``import rda_core`` in a fresh process, and the first-call cost of a plant's
   kernels in a fresh process with a cold kernel cache and with a warm one;
2. ``rov.nu_dot`` per call, and one closed-loop right-hand side from Python
   (vehicle + thrusters + controller) per call, for every controller;
3. 100 s closed-loop runs with the default method for every controller's
   ``default_for(rrc_rov2)`` and the paper's PID example (best of 5);
4. Monte Carlo of 1,000 perturbed samples x 100 s under the paper's PID,
   the batched compiled integrator, and the agreement of two samples with
   their own adaptive runs.
"""

import os
import platform
import subprocess
import sys
import tempfile
import time
import timeit

import numpy as np

import rda_core as rda
from rda_core import robustness

SETPOINT = [0.5, 0, 1, 0, 0, 0]
FIRST_CALL = ("import time; t0 = time.perf_counter(); import rda_core as rda; t1 = time.perf_counter(); "
              "rov = rda.vehicles.load('rrc_rov2'); "
              "rda.simulate(rov, 1.0, controller=rda.control.PID.paper(), setpoint=[0.5, 0, 1, 0, 0, 0]); "
              "print(t1 - t0, time.perf_counter() - t1)")


def best_of(fn, repeat, number=1):
    return min(timeit.repeat(fn, repeat=repeat, number=number)) / number


def fresh_process(env):
    out = subprocess.run([sys.executable, "-c", FIRST_CALL], capture_output=True, text=True, env=env, check=True)
    return [float(v) for v in out.stdout.split()]


def bench_first_call():
    env = dict(os.environ)
    imp, warm = fresh_process(env)
    with tempfile.TemporaryDirectory() as cold_dir:
        cold_env = {**env, "RDA_CACHE_DIR": cold_dir}
        _, cold = fresh_process(cold_env)
        _, cached = fresh_process(cold_env)
    print(f"import rda_core (fresh process):                      {imp * 1e3:7.0f} ms")
    print(f"first 1 s PID run, cold kernel cache (compiles):      {cold:7.2f} s")
    print(f"first 1 s PID run, kernels cached by an earlier process: {cached:7.2f} s "
          f"(this machine's own cache: {warm:.2f} s)")


def controllers(rov):
    out = {"PID (paper)": rda.control.PID.paper()}
    for name, cls in rda.control.CONTROLLERS.items():
        ok, _ = cls.applies_to(rov) if hasattr(cls, "applies_to") else (True, "")
        if ok:
            out[f"{name}.default_for"] = cls.default_for(rov)
    return out


def bench_per_call(rov, ctrls):
    rng = np.random.default_rng(0)
    eta, nu, tau = rng.normal(size=6) * 0.3, rng.normal(size=6), rng.normal(size=6) * 20
    per_call = best_of(lambda: rov.nu_dot(eta, nu, tau), 5, 20000)
    print(f"\nrov.nu_dot from Python:                               {per_call * 1e6:6.2f} us")
    print(f"{'closed-loop right-hand side from Python':<40} {'us':>8}")
    for label, ctrl in ctrls.items():
        plant = rda.build_plant(rov, controller=ctrl)
        f = plant.kernel()
        x = plant.default_state() + 0.01
        r = np.array(SETPOINT, dtype=float)
        f(0.0, x, r)
        per_call = best_of(lambda f=f, x=x, r=r: f(0.0, x, r), 5, 20000)
        print(f"  {label:<38} {per_call * 1e6:8.2f}")


def bench_runs(rov, ctrls):
    print(f"\n100 s runs, default method ({rda.DEFAULT_METHOD}), best of 5")
    print(f"{'controller':<40} {'nfev':>6} {'wall [ms]':>10}")
    for label, ctrl in ctrls.items():
        res = rda.simulate(rov, 100.0, controller=ctrl, setpoint=SETPOINT)
        wall = best_of(lambda ctrl=ctrl: rda.simulate(rov, 100.0, controller=ctrl, setpoint=SETPOINT), 5)
        print(f"  {label:<38} {res.nfev:>6} {wall * 1e3:>10.1f}")


def bench_monte_carlo(rov):
    pid = rda.control.PID.paper()
    robustness.monte_carlo(rov, pid, 10.0, n_samples=4, seed=0, nominal=False)
    t0 = time.perf_counter()
    mc = robustness.monte_carlo(rov, pid, 100.0, n_samples=1000, seed=0, nominal=False)
    wall = time.perf_counter() - t0
    idx = [mc.state_names.index(n) for n in ("x", "y", "z", "psi")]
    diffs = []
    for k in (0, 1):
        single = rda.simulate(robustness.sample_vehicle(mc.samples, k, SETPOINT), 100.0, controller=pid,
                              setpoint=SETPOINT, t_eval=mc.t, rtol=1e-8, atol=1e-10)
        diffs.append(np.abs(single.x[:, idx] - mc.x[k][:, idx]).max())
    print(f"\nMonte Carlo, 1,000 samples x 100 s, paper PID: {wall:.2f} s "
          f"(batched integration {mc.wall_time:.2f} s); samples 0, 1 against their own adaptive runs: "
          f"max |diff| {max(diffs):.1e} m/rad")


def main():
    print(f"RDA kernel benchmark on {platform.machine()} {platform.python_implementation()} "
          f"{platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} CPUs")
    rov = rda.vehicles.load("rrc_rov2")
    ctrls = controllers(rov)
    bench_first_call()
    bench_per_call(rov, ctrls)
    bench_runs(rov, ctrls)
    bench_monte_carlo(rov)


if __name__ == "__main__":
    main()
