"""Benchmark: critical WOB from the exact onset condition vs bisection on simulations.

The baseline is the paper's approach made systematic: bisection on WOB, each step a
simulation (exact solver, 3 natural periods) asking "does the bit stick again?", to the
same 1e-6 relative tolerance.

    python benchmarks/bench_critical.py [--repeat 200]
"""

from __future__ import annotations

import argparse
import math
import time

import stickslip as ss
from stickslip.physics.critical import critical_friction_drop_number


def bisection(case, rtol=1e-6):
    low, high, runs = 0.0, 1e6, 0
    while high - low > rtol * high:
        mid = 0.5 * (low + high)
        p = case.replace(wob=mid).pendulum()
        runs += 1
        if any(ph.outcome == "stop" for ph in ss.simulate(p, 6 * math.pi / p.natural_frequency).phases):
            high = mid
        else:
            low = mid
    return 0.5 * (low + high), runs


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=200)
    args = parser.parse_args()
    case = ss.load_case("tang2017")
    times = []
    for _ in range(args.repeat):
        critical_friction_drop_number.cache_clear()  # cold: the onset root is solved every time
        start = time.perf_counter()
        w = case.critical_wob()
        times.append(time.perf_counter() - start)
    cold = min(times)
    start = time.perf_counter()
    for _ in range(args.repeat):
        case.critical_wob()
    warm = (time.perf_counter() - start) / args.repeat
    start = time.perf_counter()
    w_bis, runs = bisection(case)
    t_bis = time.perf_counter() - start
    print(f"critical WOB (exact onset root): {w / 1e3:.7f} kN; cold {cold * 1e3:.3f} ms, cached {warm * 1e6:.1f} us")
    print(
        f"bisection on {runs} simulations: {w_bis / 1e3:.7f} kN in {t_bis * 1e3:.1f} ms; "
        f"relative difference {abs(w_bis - w) / w:.1e}; speed ratio {t_bis / cold:.0f}x"
    )


if __name__ == "__main__":
    main()
