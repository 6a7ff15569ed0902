"""The many-contact exact solver (stickslip.solvers.contact) and wall contact in the lumped model.

References: an independent solve_ivp integration with events of the same chains, written
from the springs node by node (stickslip.testing.contacts; event times agree to its
tolerance, 1e-6 s here for rtol 1e-11 over a few seconds); the bit-only exact solver
(stickslip.solvers.events) where there are no contacts; superposition (constant contact
torques on nodes that never stop only add a static twist: the bit's motion is unchanged).
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import stickslip as ss
from stickslip.errors import InputError
from stickslip.models import build_model
from stickslip.physics.friction import FrictionLaw
from stickslip.solvers.contact import ContactFriction, simulate_contact_chain
from stickslip.solvers.events import BitFriction, simulate_chain
from stickslip.systems.chain import Chain
from stickslip.testing.contacts import integrate_contacts


def _chain(n, draw_j, draw_k, damping, speed):
    return Chain(tuple(draw_j), tuple(draw_k), (damping,) * n, (0.0,) * (n - 1) + (2 * damping,), rotary_speed=speed)


@settings(max_examples=12, deadline=None)
@given(
    n=st.integers(2, 4),
    data=st.data(),
    speed=st.floats(1.0, 8.0),
    damping=st.floats(0.5, 20.0),
    normal=st.floats(500.0, 3000.0),
)
def test_exact_solver_against_solve_ivp_on_random_chains(n, data, speed, damping, normal):
    inertias = data.draw(st.lists(st.floats(10.0, 80.0), min_size=n, max_size=n))
    stiffness = data.draw(st.lists(st.floats(150.0, 900.0), min_size=n, max_size=n))
    nodes = sorted(data.draw(st.sets(st.integers(0, n - 2), min_size=1, max_size=n - 1)))
    kinetic = [data.draw(st.floats(20.0, 400.0)) for _ in nodes]
    extra = [data.draw(st.floats(0.0, 150.0)) for _ in nodes]
    chain = _chain(n, inertias, stiffness, damping, speed)
    law = FrictionLaw("coulomb", 0.8, 0.5)
    bit = BitFriction(law, normal)
    contact = ContactFriction(tuple(nodes), tuple(kinetic), tuple(k + e for k, e in zip(kinetic, extra)))
    duration = 6.0
    ours = simulate_contact_chain(chain, bit, contact, duration)
    reference = integrate_contacts(
        chain,
        (*nodes, n - 1),
        (*kinetic, 0.5 * normal),
        (*[k + e for k, e in zip(kinetic, extra)], 0.8 * normal),
        duration,
        rtol=1e-11,
        atol=1e-11,
    )
    our_events = [ph.end for ph in ours.phases if ph.outcome != "horizon"]
    their_events = [e[0] for e in reference["events"]]
    assert len(our_events) == len(their_events)
    assert np.allclose(our_events, their_events, rtol=0, atol=1e-6)
    final = ours.states(np.array([duration]))[0]
    assert np.allclose(final, reference["final_state"], rtol=1e-6, atol=1e-6)


def test_no_contacts_is_the_bit_only_solver():
    chain = Chain((60.0, 40.0, 30.0), (300.0, 500.0, 400.0), (4.0, 4.0, 4.0), (0.0, 0.0, 30.0), rotary_speed=4.0)
    bit = BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 2500.0)
    ours = simulate_contact_chain(chain, bit, ContactFriction((), ()), 60.0)
    theirs = simulate_chain(chain, bit, 60.0)
    a = [ph.end for ph in ours.phases]
    b = [ph.end for ph in theirs.phases]
    assert len(a) == len(b) and np.allclose(a, b, rtol=0, atol=1e-10)
    t = np.linspace(0, 60, 601)
    assert np.allclose(ours.sample(t)["bit_speed"], theirs.sample(t)["bit_speed"], atol=1e-8)


def test_zero_contact_friction_leaves_the_lumped_run_bit_for_bit():
    """mu_c = 0 (or a vertical hole) takes the unchanged bit-only path: identical samples."""
    base = ss.load_case("volve-f5").replace(model="lumped", elements=12, bha="rigid", duration=20.0, wob=3e5)
    without = base.replace(contact_friction=0.0, mud_density=0.0)
    surveyed = ss.load_case("volve-f5-survey").replace(
        model="lumped", elements=12, bha="rigid", duration=20.0, wob=3e5, contact_friction=0.0
    )
    t = np.linspace(0.0, 20.0, 2001)
    runs = [build_model(c).simulate().sample(t) for c in (base, without, surveyed)]
    for key in ("bit_speed", "top_torque", "friction_torque"):
        assert np.array_equal(runs[0][key], runs[1][key]) and np.array_equal(runs[0][key], runs[2][key])


def test_slipping_contacts_only_add_a_static_twist():
    """At 100 kN no node stops: the contact torques are constant, so (from the matching
    release state) the bit's motion is that of the vertical string, to rounding, and the
    surface torque grows by the contact torque in the chain."""
    case = ss.load_case("volve-f5-survey").replace(model="lumped", elements=12, bha="rigid", duration=30.0)
    vertical = ss.load_case("volve-f5").replace(model="lumped", elements=12, bha="rigid", duration=30.0)
    model = build_model(case)
    run, plain = model.simulate(), build_model(vertical).simulate()
    assert all(ph.outcome != "contact" for ph in run.phases)
    t = np.linspace(0.0, 30.0, 3001)
    a, b = run.sample(t), plain.sample(t)
    assert np.allclose(a["bit_speed"], b["bit_speed"], rtol=0, atol=1e-7)
    from stickslip.models.contact import wall_contact

    contact = wall_contact(model)
    assert np.allclose(a["top_torque"] - b["top_torque"], contact.total, rtol=1e-7)


def test_contact_sticks_the_string_at_the_wall_during_stick_slip():
    """At 300 kN the Volve string sticks; in its hole the lower string also sticks against
    the wall ('contact' events), mostly while the bit is stuck; in the vertical hole no
    string node ever touches the wall."""
    case = ss.load_case("volve-f5-survey").replace(model="lumped", elements=10, bha="rigid", duration=40.0, wob=3e5)
    run = build_model(case).simulate()
    outcomes = {ph.outcome for ph in run.phases}
    assert {"contact", "break-away", "stop"} <= outcomes
    t = np.linspace(20.0, 40.0, 4001)
    stuck = run.stuck_nodes(t)
    string_stuck = stuck[:, :-1].any(axis=1)
    assert string_stuck.any() and (string_stuck & stuck[:, -1]).sum() > 0.5 * string_stuck.sum()
    vertical = build_model(case.replace(survey=None)).simulate()
    assert not hasattr(vertical, "stuck_nodes")  # the bit-only solver: no wall contact at all
    # 40 s hold about three 6.3 s cycles in the window: the one outcome rule (analysis.outcome)
    # calls that stick-slip once the cycle repeats, undetermined before; never steady
    assert build_model(case).summary(run).regime in ("stick-slip", "bistable", "undetermined")


def test_refusals():
    chain = Chain((60.0, 40.0), (300.0, 500.0), (4.0, 4.0), (0.0, 30.0), rotary_speed=4.0)
    stribeck = BitFriction(FrictionLaw("stribeck", 0.8, 0.5, 1.0, 1.0), 2500.0)
    with pytest.raises(InputError, match="coulomb"):
        simulate_contact_chain(chain, stribeck, ContactFriction((0,), (10.0,)), 1.0)
    bit = BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 2500.0)
    with pytest.raises(InputError, match="other than the bit"):
        simulate_contact_chain(chain, bit, ContactFriction((1,), (10.0,)), 1.0)
    with pytest.raises(InputError, match="one torque per contact"):
        ContactFriction((0, 1), (10.0,))


def test_case_wall_law_reaches_the_contact_nodes():
    """contact_static_friction sets every node's break-away limit to mu_c,s / mu_c times its
    kinetic torque (bit node too); a Stribeck wall goes to the lumped model's Stribeck
    many-contact solver (stickslip.solvers.contact_stribeck, tested there) and to the
    distributed one's wall law."""
    from stickslip.models.contact import wall_contact

    case = ss.load_case("volve-f5-survey").replace(model="lumped", elements=12, bha="rigid")
    plain = wall_contact(build_model(case))
    static = wall_contact(build_model(case.replace(contact_static_friction=0.3)))
    assert plain.static == plain.kinetic
    assert static.kinetic == plain.kinetic
    assert np.allclose(static.static, np.array(plain.kinetic) * 0.3 / 0.25, rtol=1e-14)
    assert static.bit_static == pytest.approx(plain.bit_kinetic * 0.3 / 0.25, rel=1e-14)
    stribeck = case.replace(contact_static_friction=0.3, contact_stribeck_speed=0.5)
    from stickslip.solvers.contact_stribeck import StribeckContactSolution

    run = build_model(stribeck).simulate(1.0)
    assert isinstance(run, StribeckContactSolution) and run.law.drops[:-1, 0] == pytest.approx(
        np.array(static.static) - np.array(static.kinetic), rel=1e-12
    )
    ws = build_model(stribeck.replace(model="distributed", elements=None)).wave_string()
    assert ws.wall_law.name == "stribeck" and ws.wall_law.mu_static == 0.3


def test_a_run_samples_every_phase_after_its_flows_were_dropped(monkeypatch):
    """The solver keeps only the most recently used stuck sets' decompositions
    (KEPT_STUCK_SETS); sampling a run afterwards recomputes a dropped phase's flow. Reference:
    the same run keeping every set (the samples must be identical: the flows are rebuilt from
    the same matrices). Before the fix, sampling an early phase raised KeyError (main, the
    lumped critical on volve-f5-survey)."""
    import stickslip.solvers.contact as contact_module

    case = ss.load_case("volve-f5-survey").replace(model="lumped", elements=10, bha="rigid", duration=40.0, wob=3e5)
    model = build_model(case)
    t = np.linspace(0.0, 40.0, 4001)
    kept = model.simulate().sample(t)
    monkeypatch.setattr(contact_module, "KEPT_STUCK_SETS", 1)
    run = model.simulate()
    assert len({ph.mode for ph in run.phases}) > 2 * contact_module.KEPT_STUCK_SETS  # some were dropped
    dropped = run.sample(t)
    for key in ("bit_speed", "top_torque", "friction_torque"):
        assert np.array_equal(kept[key], dropped[key])


def test_a_longer_run_of_the_same_chain_goes_on_from_the_shorter_one():
    """A run of 2D after the same run of D (a probe doubling its run length) reuses D's phases
    and redoes the phase D's horizon cut. Reference: the 2D run solved from t = 0 with no
    earlier run kept: the same phases (kinds, outcomes, stuck sets), event times to 1e-12 s
    (the root tolerance; identical but for an event in the shorter run's last scan interval)."""
    import stickslip.solvers.contact as contact_module

    case = ss.load_case("volve-f5-survey").replace(model="lumped", elements=10, bha="rigid", wob=3e5)
    model = build_model(case)
    contact_module._LAST_RUN.clear()
    fresh = model.simulate(40.0)
    contact_module._LAST_RUN.clear()
    short = model.simulate(20.0)
    assert short.phases[-1].outcome == "horizon"
    resumed = model.simulate(40.0)
    assert resumed.phases[: len(short.phases) - 1] == short.phases[:-1]  # taken over, not recomputed
    assert [(p.kind, p.outcome, p.mode) for p in resumed.phases] == [(p.kind, p.outcome, p.mode) for p in fresh.phases]
    assert np.allclose([p.end for p in resumed.phases], [p.end for p in fresh.phases], rtol=0, atol=1e-12)
    t = np.linspace(0.0, 40.0, 4001)
    assert np.allclose(resumed.sample(t)["bit_speed"], fresh.sample(t)["bit_speed"], rtol=0, atol=1e-9)
