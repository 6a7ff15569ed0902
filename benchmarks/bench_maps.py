"""Benchmark: operating maps -- vectorised closed form vs looped single runs; worker scaling.

Part ``pendulum``: a 1000 x 1000 WOB x rpm map of the Tang et al. (2017) pendulum with
:func:`stickslip.sweep` (closed form over whole chunks, one process), against the loop a
user would write with #2's single-run API (``analyse(simulate(case.pendulum(), T))``
per point), timed on a random subsample and scaled to the full grid (ratio printed).
The subsample's answers are checked against the map's.

Part ``workers``: a 2-parameter map of a simulated model (lumped chain, 50 elements,
60 s runs) with 1 and with 2 local worker processes (spawned, one BLAS thread each;
their start-up is included), and with a 2-worker local Dask cluster (start-up
included); prints the scaling ratios.

    python benchmarks/bench_maps.py [--part all|pendulum|workers] [--quick]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import stickslip as ss
from stickslip.analysis.pendulum import analyse
from stickslip.solvers.closed_form import simulate
from timing import best_of


def pendulum_part(quick: bool) -> None:
    n = 300 if quick else 1000
    case = ss.load_case("tang2017")
    ss.sweep(case, "wob=50kN:250kN:11", "rpm=20:200:11")  # imports, Pi_c cache
    t_map, ds = best_of(lambda: ss.sweep(case, f"wob=50kN:250kN:{n}", f"rpm=20:200:{n}"), 1 if quick else 3)
    rng = np.random.default_rng(0)
    count = 60 if quick else 200
    picks = list(zip(rng.integers(0, n, count), rng.integers(0, n, count)))
    start = time.perf_counter()
    agree = 0
    for i, j in picks:
        point = case.replace(wob=float(ds.wob[i]), rotary_speed=float(ds.rpm[j]))
        summary = analyse(simulate(point.pendulum(), point.duration))
        agree += summary.stick_slip == bool(ds.stick_slip.values[i, j])
    t_loop = (time.perf_counter() - start) / count
    full = t_loop * n * n
    print(
        f"pendulum map {n} x {n} = {n * n:,} points (closed form, one process): {t_map:.3f} s "
        f"({t_map / n / n * 1e9:.0f} ns/point); target < 1 s for 1000 x 1000"
    )
    print(
        f"  looped single runs of #2 (simulate + analyse): {t_loop * 1e3:.2f} ms/point on {count} random points "
        f"-> {full:.0f} s for the grid; ratio {full / t_map:.0f}x; stick-slip verdicts agree on {agree}/{count}"
    )


def workers_part(quick: bool) -> None:
    case = ss.load_case("tang2017", ["model.kind=lumped", "model.elements=50"])
    x, y = ("wob=100kN:500kN:4", "rpm=60,120") if quick else ("wob=100kN:500kN:12", "rpm=60,100,140,180")
    points = (4 * 2) if quick else (12 * 4)
    t1, one = best_of(lambda: ss.sweep(case, x, y, workers=1))
    t2, two = best_of(lambda: ss.sweep(case, x, y, workers=2))
    same = bool((one.severity.values == two.severity.values).all())
    print(
        f"lumped map ({points} points, 50 elements, 60 s runs), cpus {os.cpu_count()}: "
        f"1 worker {t1:.2f} s, 2 workers {t2:.2f} s -> scaling {t1 / t2:.2f}x (ideal 2); identical results: {same}"
    )
    try:
        t3, three = best_of(lambda: ss.sweep(case, x, y, dask_local=2))
        same = bool((one.severity.values == three.severity.values).all())
        print(f"  local Dask cluster, 2 workers (start-up included): {t3:.2f} s -> {t1 / t3:.2f}x; identical: {same}")
    except Exception as exc:  # noqa: BLE001 -- a benchmark reports, it does not fail
        print(f"  local Dask cluster: not run ({type(exc).__name__}: {exc})")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", choices=["all", "pendulum", "workers"], default="all")
    parser.add_argument("--quick", action="store_true", help="small grids (a smoke run)")
    args = parser.parse_args()
    if args.part in ("all", "pendulum"):
        pendulum_part(args.quick)
    if args.part in ("all", "workers"):
        workers_part(args.quick)


if __name__ == "__main__":
    main()
