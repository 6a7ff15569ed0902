"""Benchmark: time-varying inputs on a 10-element chain (tang2017 pendulum split), 200 s.

Runs, in one process on the same physics: today's constant-input exact solver
(``simulate_chain``); the exact solver under a 60 -> 120 rpm step at 100 s
(``simulate_driven``); the same under a 100 -> 180 kN WOB ramp over the whole run (every
phase has an affine-in-time forcing); and the solve_ivp reference on the ramp
(``integrate_chain(inputs=...)``, LSODA rtol = atol = 1e-10), with the largest event-time
difference between the exact solver and the reference.

    python benchmarks/bench_inputs.py [--duration 200] [--repeat 3]
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import stickslip as ss
from stickslip.physics.friction import FrictionLaw
from stickslip.physics.inputs import Inputs, Series
from stickslip.solvers.driven import simulate_driven
from stickslip.solvers.events import BitFriction, simulate_chain
from stickslip.systems.chain import Chain
from stickslip.testing.reference import integrate_chain
from timing import best_of

RPM = math.pi / 30.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=200.0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--elements", type=int, default=10)
    args = parser.parse_args()
    case = ss.load_case("tang2017")
    p = case.pendulum()
    n = args.elements
    J, K, c = p.inertia, p.stiffness, p.damping
    chain = Chain((J / n,) * n, (n * K,) * n, (c / n,) * n, (0.0,) * (n - 1) + (c / 10,), rotary_speed=60 * RPM)
    R = case.equivalent_radius
    friction = BitFriction(FrictionLaw("coulomb", case.mu_static, case.mu_kinetic), case.wob * R)
    step = Inputs(rotary_speed=Series([args.duration / 2] * 2, [60 * RPM, 120 * RPM]))
    ramp = Inputs(wob=Series([0.0, args.duration], [100e3, 180e3]), equivalent_radius=R)
    d = args.duration
    t_const, const = best_of(lambda: simulate_chain(chain, friction, d), args.repeat)
    t_step, _ = best_of(lambda: simulate_driven(chain, friction, d, inputs=step), args.repeat)
    t_ramp, exact = best_of(lambda: simulate_driven(chain, friction, d, inputs=ramp), args.repeat)
    t_ref, ref = best_of(lambda: integrate_chain(chain, friction, d, inputs=ramp), 1)
    stops = np.array([ph.end for ph in exact.phases if ph.outcome == "stop"])
    m = min(len(stops), len(ref.stop_times))
    dev = float(np.max(np.abs(stops[:m] - np.array(ref.stop_times[:m])))) if m else math.nan
    print(f"{n}-element chain, {d:g} s")
    print(f"  constant inputs (simulate_chain)     {t_const * 1e3:9.1f} ms  ({len(const.phases)} phases)")
    print(f"  rpm step (simulate_driven)           {t_step * 1e3:9.1f} ms")
    print(f"  WOB ramp (simulate_driven)           {t_ramp * 1e3:9.1f} ms  ({len(exact.phases)} phases)")
    print(f"  WOB ramp (integrate_chain, solve_ivp) {t_ref * 1e3:8.1f} ms  ({t_ref / t_ramp:.0f} x)")
    print(f"  stops: exact {len(stops)}, reference {len(ref.stop_times)}; max |dt| = {dev:.2e} s")


if __name__ == "__main__":
    main()
