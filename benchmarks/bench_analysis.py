"""Analysis benchmark (issue 5): ``python benchmarks/bench_analysis.py``.

Server-side cost of the Analysis page's dashboard: linearisation plus every
analysis (200 frequencies; staircase ranks, normal rank, exact bandwidth), best
of several runs, for each library vehicle and each plant it offers
(``rda.analysis.plant_kinds``; target for RRC ROV II + thrusters: <= 300 ms),
with the controllable/observable ranks found.
"""

import time

import rda_core as rda


def main():
    print(f"{'vehicle':<16} {'plant':<11} {'states':>6} {'ctrb':>5} {'obsv':>5} {'rank G':>6} "
          f"{'linearize [ms]':>15} {'analyse [ms]':>13} {'total [ms]':>11}")
    for name in rda.vehicles.available():
        vehicle = rda.vehicles.load(name)
        for kind in rda.analysis.plant_kinds(vehicle):
            plant = rda.analysis.build_analysis_plant(vehicle, kind)
            best = None
            for _ in range(3):
                t0 = time.perf_counter()
                lin = rda.linearize(plant)
                t1 = time.perf_counter()
                d = rda.analysis.analyse(lin, vehicle)
                t2 = time.perf_counter()
                if best is None or t2 - t0 < best[2]:
                    best = (t1 - t0, t2 - t1, t2 - t0)
            print(f"{name:<16} {kind:<11} {lin.sys.nstates:>6} {d.controllability.rank:>5} "
                  f"{d.observability.rank:>5} {d.normal_rank.rank:>6} {best[0] * 1e3:>15.1f} "
                  f"{best[1] * 1e3:>13.1f} {best[2] * 1e3:>11.1f}")


if __name__ == "__main__":
    main()
