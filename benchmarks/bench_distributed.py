"""Benchmark the distributed wave model's compiled step loop against the pure-Python loop.

Case: tang2017 (3000 m, 160 kN, 100 rpm) with a Stribeck bit (v_f = 1 rad/s), the
discretised BHA with the bit body, 10 m cells; with the default along-string damping
(5 % at 100 rad/s) and lossless. Ours: the numba-compiled loop
(:mod:`stickslip.solvers.wave_steps`), 60 s simulated. Baseline: the same step loop's
source run by the Python interpreter with the friction law's own numpy methods (the path
of a user law, and what the former pure-Python loop was), over a shorter run; both costs
are linear in the simulated time, so they are compared per simulated second. CPU time,
interleaved, best of repeats, BLAS on one thread. Also: the real-time factor, the cost at
60/600 s and the peak Python memory (tracemalloc) of 60 and 600 s runs (bounded by the
recorded series, 2 ms apart, not by the fine grid).

    python benchmarks/bench_distributed.py [--quick]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import tracemalloc  # noqa: E402

from stickslip.config.casefile import load_case  # noqa: E402
from stickslip.models import build_model  # noqa: E402
from stickslip.solvers import wave_steps  # noqa: E402
from timing import best_cpu  # noqa: E402


def cpu(run, repeat: int) -> float:
    """Shortest CPU time of ``repeat`` calls of ``run()`` [s]."""
    return best_cpu(run, repeat)[0]


def interpreted(ws, duration: float) -> None:
    """Run ``ws`` with the interpreted step loop."""
    original = wave_steps.steps
    wave_steps.steps = wave_steps.interpreted_steps(ws.friction.law)
    try:
        ws.simulate(duration)
    finally:
        wave_steps.steps = original


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, shorter baseline")
    args = parser.parse_args()
    repeat = 1 if args.quick else 3
    ours_time, base_time = 60.0, (1.0 if args.quick else 3.0)
    case = load_case("tang2017", ["friction.law=stribeck"]).replace(model="distributed", element_length=10.0)
    damped = build_model(case).wave_string()
    variants = {"damped (5 % at 100 rad/s)": damped, "lossless": dataclasses.replace(damped, string_damping=0.0)}
    damped.simulate(1.0)  # compile (or load the cache) outside the timing
    print("## Distributed, tang2017, Stribeck bit, 10 m cells, CPU time (best of", repeat, ")")
    print("| string | ours [s per simulated s] | real time x | pure-Python loop [s per s] | speed-up |")
    print("|---|---|---|---|---|")
    for label, ws in variants.items():
        ours = base = float("inf")
        for _ in range(repeat):  # interleaved
            ours = min(ours, cpu(lambda ws=ws: ws.simulate(ours_time), 1) / ours_time)
            base = min(base, cpu(lambda ws=ws: interpreted(ws, base_time), 1) / base_time)
        print(f"| {label} | {ours:.2e} | {1.0 / ours:.0f} | {base:.2e} | {base / ours:.0f} |")
    print("\n## Cost and peak memory vs simulated time (damped)")
    print("| duration [s] | CPU [s] | real time x | peak Python memory [MB] |")
    print("|---|---|---|---|")
    for duration in (60.0, 600.0):
        seconds = cpu(lambda d=duration: damped.simulate(d), 1)
        tracemalloc.start()
        damped.simulate(duration)
        peak = tracemalloc.get_traced_memory()[1] / 1e6
        tracemalloc.stop()
        print(f"| {duration:g} | {seconds:.3f} | {duration / seconds:.0f} | {peak:.1f} |")


if __name__ == "__main__":
    main()
