"""Benchmark the many-contact exact solver against solve_ivp with events, and real time.

The Volve 15/9-F-5 string in its hole (``volve-f5-survey``) as a lumped chain (N elements
over the drill pipe, the BHA rigid on the bit), 100 rpm, 300 kN: stick-slip with the lower
string sticking against the wall (contact events). Ours: :mod:`stickslip.solvers.contact`
(exact, events to ~1e-13 s; each repeat cold, its decompositions not kept from the last).
Baseline: :func:`stickslip.testing.contacts.integrate_contacts`
(DOP853 with terminal events per friction node, the same physics written node by node) at
rtol 1e-8 and 1e-10; its event times are compared with ours (event error = the largest time
difference of matching events, when the event counts agree; the baseline's immediate
break-away of the bit from its start at rest, t ~ 6e-12 s, is not an event of ours, whose
release state starts the bit slipping). CPU time (process_time),
best of ``--repeat``, the two interleaved, BLAS on one thread.

The same case with a Stribeck wall (mu_c,s = 0.3, v_s = 0.5 rad/s, :func:`stribeck`):
:mod:`stickslip.solvers.contact_stribeck` (tolerance 1e-6) against the same solve_ivp
reference with the wall's weakening terms, rtol 1e-8 and 1e-10.

The distributed model with wall contact on the same case (:func:`distributed`): CPU time
and real-time factor per cell, against the same wave string without the wall.

    python benchmarks/bench_contact.py [--quick]
"""

from __future__ import annotations

import argparse
import os
import warnings

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from stickslip.config.casefile import load_case  # noqa: E402
from stickslip.errors import PhysicsWarning  # noqa: E402
from stickslip.models import bit_friction, build_model  # noqa: E402
from stickslip.models.contact import contact_release_state, wall_contact  # noqa: E402
from stickslip.solvers.contact import clear_kept, simulate_contact_chain  # noqa: E402
from stickslip.solvers.contact_stribeck import clear_kept as clear_stribeck  # noqa: E402
from stickslip.solvers.contact_stribeck import simulate_stribeck_contact_chain, stribeck_nodes  # noqa: E402
from stickslip.testing.contacts import integrate_contacts  # noqa: E402
from timing import best_cpu as cpu  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="10 s simulated")
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    warnings.simplefilter("ignore", PhysicsWarning)
    sizes = (6,)
    duration = 10.0 if args.quick else 40.0
    print(f"## many-contact solver vs solve_ivp (volve-f5-survey, 300 kN, {duration:g} s simulated, one core)")
    print("| N | contact nodes | events | ours [s] | real-time factor | baseline rtol | baseline [s] |", end="")
    print(" event error [s] | ratio |")
    print("|---|---|---|---|---|---|---|---|---|")
    for n in sizes:
        case = load_case("volve-f5-survey").replace(model="lumped", elements=n, bha="rigid", wob=3e5)
        model = build_model(case)
        chain = model.chain()
        contact = wall_contact(model)
        friction = bit_friction(case)
        y0 = contact_release_state(chain, friction, contact)
        nodes = (*contact.nodes, chain.bit)
        kinetic = (*contact.kinetic, float(friction.kinetic_torque(1.0)) + contact.bit_kinetic)
        limits = (*contact.static, friction.break_away_torque + contact.bit_static)
        ours_t, ours = cpu(
            lambda: cold(lambda: simulate_contact_chain(chain, friction, contact, duration, y0)), args.repeat
        )
        ours_events = np.array([ph.end for ph in ours.phases if ph.outcome != "horizon"])
        for rtol in (1e-8, 1e-10):
            base_t, base = cpu(
                lambda: integrate_contacts(chain, nodes, kinetic, limits, duration, y0, rtol=rtol, atol=rtol),
                args.repeat,
            )
            # the reference starts the bit at rest exactly at its break-away limit and breaks
            # it away at once (t ~ 6e-12 s); ours starts it slipping (the release state): the
            # same motion, so that first event is not counted
            theirs = np.array([e[0] for e in base["events"] if not (e[0] < 1e-9 and e[2] == "break")])
            error = float(np.max(np.abs(theirs - ours_events))) if theirs.size == ours_events.size else float("nan")
            print(
                f"| {n} | {len(contact.nodes)} | {ours_events.size} | {ours_t:.2f} | {duration / ours_t:.1f}x | "
                f"{rtol:g} | {base_t:.2f} | {error:.1e} | {base_t / ours_t:.1f}x |"
            )
    shipped(duration, args.repeat)
    stribeck(duration, args.repeat)
    distributed(duration, args.repeat)


def shipped(duration: float, repeat: int) -> None:
    """The case as shipped (discretised BHA, 49 wall-contact nodes): ours alone, cold, and its
    real-time factor (solve_ivp with an event per node on 100 states does not finish in
    minutes at rtol 1e-8, so no baseline here)."""
    case = load_case("volve-f5-survey").replace(model="lumped", wob=3e5)
    model = build_model(case)
    chain = model.chain()
    contact = wall_contact(model)
    friction = bit_friction(case)
    y0 = contact_release_state(chain, friction, contact)
    simulate_contact_chain(chain, friction, contact, 0.5, y0)  # compile outside the timing
    t, run = cpu(lambda: cold(lambda: simulate_contact_chain(chain, friction, contact, duration, y0)), repeat)
    print()
    print(f"## many-contact solver, volve-f5-survey as shipped (300 kN, {duration:g} s simulated, one core)")
    print("| nodes | contact nodes | phases | ours [s] | real-time factor | per phase [ms] |")
    print("|---|---|---|---|---|---|")
    print(
        f"| {chain.size} | {len(contact.nodes)} | {len(run.phases)} | {t:.2f} | {duration / t:.1f}x | "
        f"{1e3 * t / len(run.phases):.2f} |"
    )


def stribeck(duration: float, repeat: int) -> None:
    """The Stribeck wall (module doc): ours (each repeat cold, :func:`cold`) against solve_ivp
    with events, interleaved, best of ``repeat``; event error as in :func:`main`; then the
    case as shipped, ours alone."""
    speed = 0.5
    print()
    print(f"## Stribeck wall (mu_c,s 0.3, v_s {speed:g} rad/s; volve-f5-survey, 300 kN, {duration:g} s, one core)")
    print("| N | contact nodes | events | ours [s] | real-time factor | baseline rtol | baseline [s] |", end="")
    print(" event error [s] | ratio |")
    print("|---|---|---|---|---|---|---|---|---|")
    for n in (6, 20):
        case = load_case("volve-f5-survey").replace(
            model="lumped", elements=n, bha="rigid", wob=3e5, contact_static_friction=0.3, contact_stribeck_speed=speed
        )
        model = build_model(case)
        chain = model.chain()
        contact = wall_contact(model)
        friction = bit_friction(case)
        y0 = contact_release_state(chain, friction, contact, speed)
        law = stribeck_nodes(friction, contact, speed)
        nodes = (*contact.nodes, chain.bit)
        ours_t, ours = cpu(
            lambda: cold(lambda: simulate_stribeck_contact_chain(chain, friction, contact, duration, speed, y0)),
            repeat,
        )
        ours_events = np.array([ph.end for ph in ours.phases if ph.outcome != "horizon"])
        for rtol in (1e-8, 1e-10):
            base_t, base = cpu(
                lambda: integrate_contacts(
                    chain, nodes, law.kinetic, law.limits, duration, y0, rtol=rtol, atol=rtol,
                    stribeck=(law.drops, law.rates),
                ),
                repeat,
            )  # fmt: skip
            # the release start's break-away at t = 0 is an event there, the start state here
            theirs = np.array([e[0] for e in base["events"] if e[0] > 1e-9])
            error = float(np.max(np.abs(theirs - ours_events))) if theirs.size == ours_events.size else float("nan")
            print(
                f"| {n} | {len(contact.nodes)} | {ours_events.size} | {ours_t:.2f} | {duration / ours_t:.1f}x | "
                f"{rtol:g} | {base_t:.2f} | {error:.1e} | {base_t / ours_t:.1f}x |"
            )
    # the case as shipped (49 wall nodes, discretised BHA): ours alone, each repeat cold (no
    # stuck set kept from the last run); solve_ivp with an event per node on 100 states does
    # not finish in minutes
    case = load_case("volve-f5-survey").replace(
        model="lumped", wob=3e5, contact_static_friction=0.3, contact_stribeck_speed=speed
    )
    model = build_model(case)
    chain = model.chain()
    contact = wall_contact(model)
    friction = bit_friction(case)
    y0 = contact_release_state(chain, friction, contact, speed)
    simulate_stribeck_contact_chain(chain, friction, contact, 0.5, speed, y0)  # compile outside the timing
    ours_t, ours = cpu(
        lambda: cold(lambda: simulate_stribeck_contact_chain(chain, friction, contact, duration, speed, y0)), repeat
    )
    events = sum(1 for ph in ours.phases if ph.outcome != "horizon")
    print(
        f"| {chain.size} (as shipped) | {len(contact.nodes)} | {events} | {ours_t:.2f} | {duration / ours_t:.1f}x | "
        "- | - | - | - |"
    )


def cold(run):
    """``run()`` with the process-wide decompositions and the last run forgotten
    (solvers.contact.clear_kept, and the Stribeck solver's kept stuck sets), so each repeat
    times what one run costs on its own, not one after another of the same chain."""
    clear_kept()
    clear_stribeck()
    return run()


def distributed(duration: float, repeat: int) -> None:
    """The distributed model with wall contact (per-node junction friction) on the same case:
    CPU time, its real-time factor, and the same wave string without the wall (mu_c = 0: the
    plain transport) as the baseline, interleaved, best of ``repeat``."""
    print()
    print(f"## distributed model with wall contact (volve-f5-survey, 300 kN, {duration:g} s simulated, one core)")
    print("| cell [m] | cells | contact nodes | stick phases | ours [s] | real-time factor | no wall [s] | ratio |")
    print("|---|---|---|---|---|---|---|---|")
    for cell in (10.0, 5.0, 2.5):
        case = load_case("volve-f5-survey").replace(model="distributed", element_length=cell, bha="rigid", wob=3e5)
        walled = build_model(case).wave_string()
        plain = build_model(case.replace(contact_friction=0.0)).wave_string()
        walled.simulate(0.1), plain.simulate(0.1)  # compile outside the timing
        best_w = best_p = float("inf")
        run = None
        for _ in range(repeat):
            t, run = cpu(lambda: walled.simulate(duration), 1)
            best_w = min(best_w, t)
            best_p = min(best_p, cpu(lambda: plain.simulate(duration), 1)[0])
        sticks = sum(1 for ph in run.phases if ph.kind == "stick")
        nodes = int(np.count_nonzero(np.asarray(walled.wall)))
        print(
            f"| {cell:g} | {sum(walled.cells)} | {nodes} | {sticks} | {best_w:.2f} | {duration / best_w:.0f}x | "
            f"{best_p:.2f} | {best_w / best_p:.1f}x |"
        )


if __name__ == "__main__":
    main()
