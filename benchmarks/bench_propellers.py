"""Propeller thruster benchmark (issue 14): run ``python benchmarks/bench_propellers.py [--repeat N]``.

RRC ROV II under the paper's PID (set point [0.5, 0, 1, 0, 0, 0], 100 s, the
default method) with the ``axial_flow`` model on all four thrusters and each
thruster controller, against the same run with the first-order lag (the
vehicle's default thrusters).  Target: axial_flow with the combined
controller within 5x the first-order run.  Kernels are compiled (and
cached) by a warm-up run first; the runs are interleaved (one of each per
round, so a busy machine slows them alike) and the best of N rounds is
reported, as wall time and as this process's CPU time (less sensitive to
other processes on a shared machine).  ``nfev`` counts right-hand-side calls
from Python (the implicit solvers' Jacobians are extra compiled calls of
n + 1 evaluations each, :meth:`rda_core.model.Plant.jacobian_kernel`).  Timings are
measurements on the machine at hand, never assertions.
"""

import argparse
import platform
import time

import rda_core as rda

PAPER = [0.5, 0, 1, 0, 0, 0]


def run(rov, pid, **kw):
    cpu = time.process_time()
    res = rda.simulate(rov, 100.0, controller=pid, setpoint=PAPER, **kw)
    return res.wall_time, time.process_time() - cpu, res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=9)
    args = ap.parse_args()
    rov = rda.vehicles.load("rrc_rov2")
    pid = rda.control.PID.paper()
    print(f"python {platform.python_version()}, {platform.machine()}, method {rda.DEFAULT_METHOD}")
    th = rda.thrusters.model("axial_flow").default_for(rov)
    cases = {"first_order (default lag)": {}}
    for mode in rda.thrusters.CONTROLLERS:
        cases[f"axial_flow + {mode}"] = dict(actuators=th, thruster_controller=rda.thrusters.controller(mode,
                                                                                                      thrusters=th))
    for kw in cases.values():
        rda.simulate(rov, 1.0, controller=pid, setpoint=PAPER, **kw)          # compile / load kernels
    best = {name: [float("inf"), float("inf"), None] for name in cases}
    for _ in range(args.repeat):
        for name, kw in cases.items():
            wall, cpu, res = run(rov, pid, **kw)
            b = best[name]
            b[0], b[1], b[2] = min(b[0], wall), min(b[1], cpu), res
    w0, c0, _ = best["first_order (default lag)"]
    for name, (wall, cpu, res) in best.items():
        target = "  (target <= 5x)" if name.endswith("combined") else ""
        print(f"{name:28s} wall {wall * 1e3:7.1f} ms ({wall / w0:5.2f}x)  cpu {cpu * 1e3:7.1f} ms "
              f"({cpu / c0:5.2f}x){target}  nfev {res.nfev:5d}  x_max {res['x'].max():.4f} m")


if __name__ == "__main__":
    main()
