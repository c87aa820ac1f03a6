"""Propeller thruster benchmark (issue 14): ``python benchmarks/bench_propellers.py [--repeat N] [--page] [--mc N]``.

RRC ROV II under the paper's PID (set point [0.5, 0, 1, 0, 0, 0], 100 s, the
default method) with the ``axial_flow`` model on all four thrusters and each
thruster controller, against the same run with the first-order lag (the
vehicle's default thrusters).  Target: axial_flow with the combined
controller within 5x the first-order run.  Kernels are compiled (and
cached) by a warm-up run first; the runs are interleaved (one of each per
round, so a busy machine slows them alike) and the best of N rounds is
reported, as wall time and as this process's CPU time (less sensitive to
other processes on a shared machine).  ``--mc N``: the batched Monte Carlo
(``rda.robustness.monte_carlo``, N samples, default bounds, 100 s, no nominal run)
per sample, first_order against axial_flow (+ combined) and the other voltage,
torque and speed models, with the step each one's rule chose.  ``nfev`` counts right-hand-side calls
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


def page_latency(repeat):
    """The Thrusters page's server-side work after a parameter change (the stages its update thread runs).

    A constant of the edited model (axial_flow's J) changes each round, open loop and
    under the combined controller: the response plots (``_args``, ``tm.response_data``,
    ``_show``: every change), then the steady-thrust curves (when their tab is shown), then
    the tracking table (8 runs, when its tab is shown and the tracked model or its settings
    changed, as here).  Best of ``repeat``, wall and CPU.
    """
    from rda_app.components import thrusters_model as tm
    from rda_app.pages.thrusters import ThrustersPage
    page = ThrustersPage()
    print("Thrusters page, a parameter change (server side, best of", repeat, "rounds):")
    for drive in ("open_loop", "combined"):
        page.drive.value = drive
        best = {}
        for k in range(repeat):
            page.edits.setdefault("axial_flow", {})["J"] = 8.0e-4 * (1.0 + 0.01 * (k + 1))
            marks = [(time.perf_counter(), time.process_time())]
            spec, ths, drives, _ = page._args()
            page._show(tm.response_data(ths, spec, drives), list(ths), spec)
            marks.append((time.perf_counter(), time.process_time()))
            page._show_steady(None, tm.steady_curves(ths, page._steady_fraction(spec), spec.u_a))
            marks.append((time.perf_counter(), time.process_time()))
            th, tspec = page.tracking_spec()
            page._show_tracking(None, tspec, tm.tracking(th, tspec))
            marks.append((time.perf_counter(), time.process_time()))
            for stage, j in (("response plots shown", 1), ("+ steady-thrust curves", 2),
                             ("+ tracking table", 3)):
                wall, cpu = marks[j][0] - marks[0][0], marks[j][1] - marks[0][1]
                w0, c0 = best.get(stage, (float("inf"), float("inf")))
                best[stage] = (min(w0, wall), min(c0, cpu))
        for stage, (wall, cpu) in best.items():
            print(f"  {drive:10s} {stage:26s} wall {wall * 1e3:7.1f} ms  cpu {cpu * 1e3:7.1f} ms")


def monte_carlo_cost(rov, pid, n, repeat):
    """Batched Monte Carlo time per sample [ms] of each thruster model (best of ``repeat``, after a warm-up)."""
    import os

    import tomli_w

    from rda_core import robustness as rb
    from rda_core.thrusters.vehicle_file import with_model
    cases = {"first_order (default lag)": rov}
    for model, form, ctrl in (("axial_flow", None, "combined"), ("axial_flow", None, "shaft_speed"),
                              ("ambient_flow", None, "combined"), ("shaft", "two_state", "torque"),
                              ("shaft", None, "shaft_speed"), ("motor_lag", None, "shaft_speed")):
        data = with_model(rov, model, form=form, controller=ctrl)
        cases[f"{model}{'/' + form if form else ''} + {ctrl}"] = rda.vehicles.loads(tomli_w.dumps(data))
    print(f"Batched Monte Carlo, {n} samples x 100 s (best of {repeat}; load average "
          f"{' '.join(f'{v:.1f}' for v in os.getloadavg())} at the start):")
    base = None
    for name, veh in cases.items():
        rb.monte_carlo(veh, pid, 2.0, 2, seed=0, setpoint=PAPER, nominal=False)          # compile / load
        dt = rb.default_step(veh, None, controller=pid, setpoint=PAPER)
        wall = cpu = float("inf")
        for _ in range(repeat):
            c0 = time.process_time()
            mc = rb.monte_carlo(veh, pid, 100.0, n, seed=1, setpoint=PAPER, nominal=False)
            wall, cpu = min(wall, mc.wall_time), min(cpu, time.process_time() - c0)
        base = base or wall
        print(f"  {name:34s} dt {dt * 1e3:5.1f} ms  {wall / n * 1e3:7.2f} ms/sample ({wall / base:5.1f}x)  "
              f"cpu {cpu / n * 1e3:7.2f} ms/sample")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--page", action="store_true", help="also time the Thrusters page's response to a change")
    ap.add_argument("--mc", type=int, default=0, metavar="N",
                    help="also time the batched Monte Carlo of N samples per thruster model")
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
    if args.page:
        page_latency(max(3, args.repeat // 3))
    if args.mc:
        monte_carlo_cost(rov, pid, args.mc, max(1, args.repeat // 3))


if __name__ == "__main__":
    main()
