"""Propeller thruster benchmark (issue 14): run ``python benchmarks/bench_propellers.py [--repeat N]``.

RRC ROV II under the paper's PID (set point [0.5, 0, 1, 0, 0, 0], 100 s, the
default method) with the ``axial_flow`` model on all four thrusters and each
thruster controller, against the same run with the first-order lag (the
vehicle's default thrusters).  Target: axial_flow with the combined
controller within 5x the first-order run.  Kernels are compiled (and
cached) by a warm-up run first; the best of N runs is reported.  Timings
are measurements on the machine at hand, never assertions.
"""

import argparse
import platform

import rda_core as rda

PAPER = [0.5, 0, 1, 0, 0, 0]


def best(rov, pid, repeat, **kw):
    rda.simulate(rov, 1.0, controller=pid, setpoint=PAPER, **kw)          # compile / load kernels
    times, res = [], None
    for _ in range(repeat):
        res = rda.simulate(rov, 100.0, controller=pid, setpoint=PAPER, **kw)
        times.append(res.wall_time)
    return min(times), res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    rov = rda.vehicles.load("rrc_rov2")
    pid = rda.control.PID.paper()
    print(f"python {platform.python_version()}, {platform.machine()}, method {rda.DEFAULT_METHOD}")
    t0, ref = best(rov, pid, args.repeat)
    print(f"{'first_order (default lag)':34s} {t0 * 1e3:8.1f} ms  nfev {ref.nfev:6d}  x_max {ref['x'].max():.4f} m")
    th = rda.thrusters.model("axial_flow").default_for(rov)
    for mode in rda.thrusters.CONTROLLERS:
        ctrl = rda.thrusters.controller(mode, thrusters=th)
        t, res = best(rov, pid, args.repeat, actuators=th, thruster_controller=ctrl)
        print(f"{'axial_flow + ' + mode:34s} {t * 1e3:8.1f} ms  nfev {res.nfev:6d}  x_max {res['x'].max():.4f} m"
              f"  {t / t0:5.2f}x first_order{'  (target <= 5x)' if mode == 'combined' else ''}")


if __name__ == "__main__":
    main()
