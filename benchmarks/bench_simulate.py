"""Benchmark: 1000 s of the Tang et al. (2017) 160 kN case, exact solver vs solve_ivp+events.

Both runs are made here, in the same process, on the same physics; the baseline is
scipy's solve_ivp (DOP853) with terminal events on the bit speed and the stuck torque,
at rtol = atol = 1e-10. The accuracy of each is measured against the exact event times.

    python benchmarks/bench_simulate.py [--duration 1000] [--repeat 5]
"""

from __future__ import annotations

import argparse

import numpy as np

import stickslip as ss
from stickslip.testing.reference import integrate
from timing import best_of


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1000.0)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    case = ss.load_case("tang2017")
    p = case.pendulum()

    t_exact, solution = best_of(lambda: ss.simulate(p, args.duration), args.repeat)
    t_analysis, summary = best_of(lambda: ss.analyse(ss.simulate(p, args.duration)), args.repeat)
    grid = np.arange(0.0, args.duration, 0.01)
    t_sample, _ = best_of(lambda: ss.simulate(p, args.duration).sample(grid), args.repeat)

    for rtol in (1e-8, 1e-10, 1e-12):
        t_ivp, ref = best_of(
            lambda rtol=rtol: integrate(p, args.duration, rtol=rtol, atol=rtol), max(1, args.repeat // 2)
        )
        n = min(len(ref.stop_times), len(solution.stop_times))
        dev_stop = np.max(np.abs(np.array(ref.stop_times[:n]) - solution.stop_times[:n]))
        exact_breaks = solution.break_away_times[1:]
        m = min(len(ref.break_times), len(exact_breaks))
        dev_break = np.max(np.abs(np.array(ref.break_times[:m]) - exact_breaks[:m]))
        dev_peak = abs(ref.max_bit_speed - summary.max_bit_speed)
        print(
            f"baseline solve_ivp DOP853 rtol={rtol:g}: {t_ivp * 1e3:9.2f} ms, {ref.evaluations} RHS evaluations, "
            f"max |event time error| {max(dev_stop, dev_break):.2e} s, peak-speed error {dev_peak:.2e} rad/s"
        )
        print(
            f"    speed ratio (baseline / exact solver): {t_ivp / t_exact:8.1f}x   "
            f"(/ exact solve+analysis: {t_ivp / t_analysis:.1f}x, / solve+sample 10 ms grid: {t_ivp / t_sample:.1f}x)"
        )
    print(
        f"exact solver: {t_exact * 1e3:.3f} ms for {args.duration:g} s simulated, {len(solution.phases)} phases, "
        f"{len(solution.stop_times)} stops; solve+analysis {t_analysis * 1e3:.3f} ms; "
        f"solve+sample {grid.size} points {t_sample * 1e3:.2f} ms"
    )
    print(f"event times of the exact solver are root-found to {ss.solvers.closed_form.ROOT_XTOL:g} s")


if __name__ == "__main__":
    main()
