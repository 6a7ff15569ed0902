"""The lumped chain solver with nonlinear (Stribeck) and Coulomb bit friction against a
solve_ivp LSODA script with a stick/slip switch on the same chain, one core (issue #10).

Every timing is CPU time (``time.process_time``), best of ``--repeat`` interleaved runs,
BLAS pinned to one thread, the eigen-decomposition cache cleared before each of our runs
(the cold cost). The baseline is :func:`stickslip.testing.reference.integrate_chain`
(LSODA, stick phase with the bit held, slip phase with the friction torque, terminal
events at the stop and at break-away).

"Equal accuracy": the event times (stops and break-aways) of each run are compared with a
reference -- for Stribeck, LSODA at rtol = atol = 1e-12 (an independent method); for
Coulomb, the exact solver (roots of exponential sums to 1e-13 s). The baseline runs at the
loosest of rtol = 1e-5 ... 1e-11 whose event error is no larger than ours (Stribeck), or at
most 1e-6 s (Coulomb, where ours is exact).

1. Stribeck, Table 1 string, 75 elements, rigid BHA, 60 s: real-time factor and ratio.
2. Coulomb, same chain, 60 s and 600 s: ratio.
3. Growth: CPU time and peak memory (tracemalloc: every numpy and Python allocation) of a
   run and its summary, vs duration (60/600/6000 s at N = 50) and vs N (10/50/200/500 at
   600 s), Stribeck; with the full record and solved for the summary only
   (:meth:`~stickslip.models.base.BaseModel.summary_only`: memory bounded in the duration).

    python benchmarks/bench_nonlinear.py [--quick] [--repeat 3] [--growth]
"""

from __future__ import annotations

import argparse
import tracemalloc

import numpy as np
from threadpoolctl import threadpool_limits

from stickslip.analysis.outcome import streamed
from stickslip.config.casefile import load_case
from stickslip.models import bit_friction, build_model
from stickslip.solvers.events import simulate_chain
from stickslip.solvers.linear import clear_decompositions
from stickslip.systems.chain import release_state
from stickslip.testing.reference import integrate_chain
from timing import best_cpu as cpu

STRIBECK = ["friction.law=stribeck", "friction.reference_speed=2"]


def setup(overrides, n):
    case = load_case("tang2017", [*overrides, "model.kind=lumped", f"model.elements={n}"])
    model = build_model(case)
    chain = model.chain()
    friction = bit_friction(case)
    return model, chain, friction, release_state(chain, friction.break_away_torque)


def ours(chain, friction, duration, y0):
    clear_decompositions()
    return simulate_chain(chain, friction, duration, y0)


def event_times(run) -> np.ndarray:
    if hasattr(run, "stop_times"):
        return np.sort(np.concatenate([run.stop_times, run.break_times]))
    return np.array([ph.end for ph in run.phases if ph.outcome in ("stop", "break-away")])


def error(times, reference) -> float:
    if len(times) != len(reference):
        return float("inf")
    return float(np.max(np.abs(times - reference), initial=0.0))


def baseline_at(chain, friction, duration, y0, target, reference, repeat):
    """(rtol, CPU time, error) of the loosest LSODA run with event error <= target."""
    for rtol in (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11):
        run = integrate_chain(chain, friction, duration, y0, method="LSODA", rtol=rtol, atol=rtol)
        err = error(event_times(run), reference)
        if err <= target:
            seconds, _ = cpu(
                lambda r=rtol: integrate_chain(chain, friction, duration, y0, method="LSODA", rtol=r, atol=r), repeat
            )
            return rtol, seconds, err
    return None, float("nan"), float("nan")


def versus(label, overrides, n, duration, repeat, coulomb):
    _model, chain, friction, y0 = setup(overrides, n)
    if coulomb:
        reference = event_times(simulate_chain(chain, friction, duration, y0))
    else:
        reference = event_times(integrate_chain(chain, friction, duration, y0, method="LSODA", rtol=1e-12, atol=1e-12))
    mine, run = cpu(lambda: ours(chain, friction, duration, y0), repeat)
    mine_error = error(event_times(run), reference)
    target = 1e-6 if coulomb else mine_error
    rtol, base, base_error = baseline_at(chain, friction, duration, y0, target, reference, repeat)
    mine_again, _ = cpu(lambda: ours(chain, friction, duration, y0), repeat)  # interleaved
    mine = min(mine, mine_again)
    print(
        f"| {label} | {n} | {duration:g} | {mine:.3f} | {duration / mine:.0f}x | {mine_error:.1e} | "
        f"{rtol:g} | {base:.3f} | {base_error:.1e} | {base / mine:.1f}x |"
    )


def _peak(call) -> float:
    """Peak traced memory [MB] of ``call()``."""
    tracemalloc.start()
    try:
        call()
        return tracemalloc.get_traced_memory()[1] / 1e6
    finally:
        tracemalloc.stop()


def growth(overrides, runs, repeat):
    print("\n## Growth (Stribeck, rigid BHA): CPU time and peak memory of run + summary")
    print("full record: every slip step kept; summary only: the run solved for its summary (BaseModel.summary_only)")
    print("| N | duration [s] | CPU [s] | per simulated s [ms] | peak, full [MB] | peak, summary only [MB] | phases |")
    print("|---|---|---|---|---|---|---|")
    for n, duration in runs:
        model, chain, friction, y0 = setup(overrides, n)

        def run_and_summary():
            run = ours(chain, friction, duration, y0)
            model.summary(run)
            return run

        def summary_only():
            clear_decompositions()
            with streamed(model.first_period):
                model.summary(simulate_chain(chain, friction, duration, y0))

        seconds, run = cpu(run_and_summary, repeat)
        full, bounded = _peak(run_and_summary), _peak(summary_only)
        print(
            f"| {n} | {duration:g} | {seconds:.3f} | {1e3 * seconds / duration:.2f} | {full:.1f} | {bounded:.1f} | "
            f"{len(run.phases)} |"
        )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="shorter growth table (no 6000 s, no N = 500)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--growth", action="store_true", help="the growth table (section 3) only")
    args = parser.parse_args()
    rigid = [*STRIBECK, "model.bha=rigid"]
    durations = (60.0, 600.0) if args.quick else (60.0, 600.0, 6000.0)
    sizes = (10, 50, 200) if args.quick else (10, 50, 200, 500)
    runs = [(50, d) for d in durations] + [(n, 600.0) for n in sizes if n != 50]
    with threadpool_limits(limits=1):
        if args.growth:
            growth(rigid, runs, 1)
            return
        print("## Lumped chain vs solve_ivp LSODA with a stick/slip switch (CPU time, one core)")
        print(
            "| friction | N | duration [s] | ours [s] | real time | our event error [s] | LSODA rtol | "
            "LSODA [s] | LSODA event error [s] | speed-up |"
        )
        print("|---|---|---|---|---|---|---|---|---|---|")
        versus("Stribeck, rigid BHA", rigid, 75, 60.0, args.repeat, coulomb=False)
        versus("Coulomb, rigid BHA", ["model.bha=rigid"], 75, 60.0, args.repeat, coulomb=True)
        versus("Coulomb, rigid BHA", ["model.bha=rigid"], 75, 600.0, 1, coulomb=True)
        growth(rigid, runs, 1)


if __name__ == "__main__":
    main()
