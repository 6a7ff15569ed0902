"""Benchmark the #3 models against a solve_ivp baseline on the same physics, one core.

1. Exact N-DOF solver (Coulomb bit) vs solve_ivp (LSODA and Radau) with events on the
   Table 1 string as a lumped chain of N = 10, 50, 200 elements, 60 s simulated. The
   baseline's event-time error is measured against the exact solver; "equal accuracy"
   rows use the loosest baseline tolerance that still matches the exact event count.
2. The nonlinear integrator (Stribeck bit, rigid BHA) vs the same baseline.
3. Real-time factor of a 75-element chain with true sticking (Coulomb and Stribeck).
4. The distributed string (method of characteristics) at 10 m and 1 m cells, 600 s.
5. Peak Python memory (tracemalloc) of a 600 s run of each model.

    python benchmarks/bench_models.py [--quick]
"""

from __future__ import annotations

import argparse
import tracemalloc

import numpy as np

from stickslip.config.casefile import load_case
from stickslip.models import bit_friction, build_model
from stickslip.solvers.events import simulate_chain
from stickslip.systems.chain import release_state
from stickslip.testing.reference import integrate_chain
from timing import best_of


def events(run):
    stops = [ph.end for ph in run.phases if ph.kind == "slip" and ph.outcome == "stop"]
    breaks = [ph.end for ph in run.phases if ph.kind == "stick" and ph.outcome == "break-away"]
    return np.array(stops), np.array(breaks)


def compare(label, case_overrides, sizes, duration, plan):
    """``plan``: {N: [(method, rtol), ...]} baseline runs per size."""
    print(f"\n## {label} ({duration:g} s simulated)")
    print("| N | ours [s] | baseline | rtol | baseline [s] | event error [s] | speed-up |")
    print("|---|---|---|---|---|---|---|")
    for n in sizes:
        case = load_case("tang2017", case_overrides + [f"model.elements={n}", "model.kind=lumped"])
        model = build_model(case)
        chain = model.chain()
        friction = bit_friction(case)
        y0 = release_state(chain, friction.break_away_torque)
        ours_time, ours = best_of(lambda: simulate_chain(chain, friction, duration, y0))
        stops, breaks = events(ours)
        for method, rtol in plan[n]:
            base_time, base = best_of(
                lambda: integrate_chain(chain, friction, duration, y0, method=method, rtol=rtol, atol=rtol)
            )
            same = len(base.stop_times) == len(stops) and len(base.break_times) == len(breaks)
            error = (
                max(
                    np.max(np.abs(np.array(base.stop_times) - stops), initial=0.0),
                    np.max(np.abs(np.array(base.break_times) - breaks), initial=0.0),
                )
                if same
                else float("nan")
            )
            print(
                f"| {n} | {ours_time:.3f} | {method} | {rtol:g} | {base_time:.2f} | "
                f"{error:.1e}{'' if same else ' (event count differs)'} | {base_time / ours_time:.0f}x |"
            )


def real_time(label, overrides, duration):
    case = load_case("tang2017", overrides)
    model = build_model(case)
    wall, run = best_of(lambda: model.simulate(duration))
    summary = model.summary(run)
    print(f"| {label} | {duration:g} | {wall:.3f} | {duration / wall:.0f}x | {summary.regime} |")


def memory(label, overrides, duration):
    case = load_case("tang2017", overrides)
    model = build_model(case)
    tracemalloc.start()
    model.simulate(duration)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    print(f"| {label} | {duration:g} | {peak / 2**20:.1f} MiB |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes, shorter runs")
    parser.add_argument("--part", choices=["all", "exact", "nonlinear", "realtime", "memory"], default="all")
    args = parser.parse_args()
    part = args.part
    sizes = [10, 50] if args.quick else [10, 50, 200]
    duration = 20.0 if args.quick else 60.0
    lsoda = [("LSODA", r) for r in (1e-8, 1e-10, 1e-12)]
    exact_plan = {
        10: lsoda + [("Radau", 1e-8), ("Radau", 1e-10)],
        50: lsoda + [("Radau", 1e-8)],
        200: lsoda[:2] + [("Radau", 1e-6)],
    }
    if part in ("all", "exact"):
        compare("Exact N-DOF solver, Coulomb bit, bit damping", [], sizes, duration, exact_plan)
    stribeck = ["friction.law=stribeck", "friction.reference_speed=2", "model.bha=rigid"]
    nonlinear_plan = {
        10: [("LSODA", 1e-8), ("LSODA", 1e-10), ("Radau", 1e-8)],
        50: [("LSODA", 1e-8), ("LSODA", 1e-10)],
        200: [("LSODA", 1e-8)],
    }
    if part in ("all", "nonlinear"):
        compare(
            "Nonlinear integrator (Stribeck bit, rigid BHA; ours at rtol 1e-9)",
            stribeck,
            sizes,
            duration,
            nonlinear_plan,
        )
    long = 120.0 if args.quick else 600.0
    if part in ("all", "realtime"):
        real_times(stribeck, long)
    if part in ("all", "memory"):
        memories(stribeck, long)


def real_times(stribeck, long):
    print("\n## Real-time factors (one core)")
    print("| run | simulated [s] | wall [s] | real-time factor | regime |")
    print("|---|---|---|---|---|")
    sticky = ["model.kind=lumped", "model.elements=75", "damping.ratio=0.05", "damping.placement=string"]
    real_time("lumped 75 elements, Coulomb (exact), string damping 0.05", sticky, long)
    real_time("lumped 75 elements, Coulomb (exact), bit damping", ["model.kind=lumped", "model.elements=75"], long)
    real_time("lumped 75 elements, Stribeck, rigid BHA", ["model.kind=lumped", "model.elements=75"] + stribeck, long)
    real_time("distributed 10 m cells", ["model.kind=distributed", "model.element_length=10 m"], long)
    real_time("distributed 1 m cells", ["model.kind=distributed", "model.element_length=1 m"], long)
    real_time("distributed 10 m, Stribeck, rigid BHA", ["model.kind=distributed"] + stribeck, long)


def memories(stribeck, long):
    print("\n## Peak memory of a run (tracemalloc)")
    print("| run | simulated [s] | peak |")
    print("|---|---|---|")
    memory("pendulum (closed form)", [], long)
    memory(
        "lumped 75, Coulomb, string damping 0.05",
        ["model.kind=lumped", "model.elements=75", "damping.ratio=0.05", "damping.placement=string"],
        long,
    )
    memory("lumped 75, Stribeck", ["model.kind=lumped", "model.elements=75"] + stribeck, long)
    memory("distributed 1 m", ["model.kind=distributed", "model.element_length=1 m"], long)


if __name__ == "__main__":
    main()
