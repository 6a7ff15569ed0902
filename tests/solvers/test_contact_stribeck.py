"""Stribeck friction at many nodes of a lumped chain (stickslip.solvers.contact_stribeck).

References: the exact Coulomb many-contact solver (stickslip.solvers.contact) where the
law has no weakening (mu_s = mu_k: the same affine phases, our events root-found to 1e-13 s
on the exact flow) and in the limit v_s -> 0 (static/kinetic jump); an independent
solve_ivp (DOP853, rtol = atol = 1e-11) integration with events written node by node
(stickslip.testing.contacts.integrate_contacts with ``stribeck``), whose event times are
good to ~1e-9 s here; the solver's own tolerance ladder (its error falls with the tolerance).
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
from stickslip.solvers.contact_stribeck import simulate_stribeck_contact_chain
from stickslip.solvers.events import BitFriction
from stickslip.systems.chain import Chain
from stickslip.testing.contacts import integrate_contacts, stick_episodes

CHAIN = Chain((40.0, 30.0, 50.0), (300.0, 500.0, 400.0), (4.0,) * 3, (0.0, 0.0, 8.0), rotary_speed=4.0)
BIT = BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 2000.0)


def _events(run):
    return np.array([ph.end for ph in run.phases if ph.outcome != "horizon"])


def test_no_weakening_is_the_exact_coulomb_solver():
    """mu_s = mu_k at the wall (every drop zero): the phases are the Coulomb solver's affine
    flows, propagated exactly; the event times agree to the root tolerances (1e-13 s here,
    the Coulomb solver's first_root ~1e-13 s) and the states to rounding."""
    contact = ContactFriction((0, 1), (100.0, 200.0))
    duration = 15.0
    exact = simulate_contact_chain(CHAIN, BIT, contact, duration)
    ours = simulate_stribeck_contact_chain(CHAIN, BIT, contact, duration, stribeck_speed=0.5)
    assert [ph.mode for ph in ours.phases] == [ph.mode for ph in exact.phases]
    assert np.max(np.abs(_events(ours) - _events(exact))) < 1e-10
    t = np.linspace(0.0, duration, 1501)
    assert np.max(np.abs(ours.states(t) - exact.states(t))) < 1e-9
    a, b = ours.sample(t), exact.sample(t)
    for key in ("bit_speed", "friction_torque", "top_torque"):
        assert np.allclose(a[key], b[key], rtol=0, atol=1e-7 * max(1.0, np.max(np.abs(b[key]))))


def test_vanishing_stribeck_speed_tends_to_the_coulomb_jump():
    """v_s -> 0: mu(w) -> mu_k for every w > 0 with the limit mu_s at rest, the Coulomb law
    with a static/kinetic jump that the exact solver solves. The event times approach its
    (the friction differs from the jump law only while |w| ~ v_s, just after a break-away):
    measured 1.5e-3, 2.9e-4, 4.6e-5 s at v_s = 1e-2, 1e-3, 1e-4 rad/s (order ~0.75), so each
    decade must cut the error by at least 3."""
    contact = ContactFriction((0, 1), (100.0, 200.0), (150.0, 260.0))
    duration = 8.0
    exact = _events(simulate_contact_chain(CHAIN, BIT, contact, duration))
    errors = []
    for speed in (1e-2, 1e-3, 1e-4):
        run = simulate_stribeck_contact_chain(CHAIN, BIT, contact, duration, stribeck_speed=speed, tolerance=1e-9)
        events = _events(run)
        assert len(events) == len(exact)
        errors.append(np.max(np.abs(events - exact)))
    assert errors[0] > errors[1] > errors[2]
    assert errors[1] / errors[0] < 1 / 3 and errors[2] / errors[1] < 1 / 3
    assert errors[2] < 1e-4


def _reference(chain, nodes, kinetic, static, speed, bit_law, normal, duration):
    """solve_ivp events of the same chain (module doc): the wall terms and the bit law's."""
    k = len(nodes)
    drops = np.zeros((k + 1, 2))
    rates = np.ones((k + 1, 2))
    drops[:k, 0] = np.subtract(static, kinetic)
    rates[:k, 0] = 1.0 / speed
    if bit_law.name == "stribeck":
        drops[k, 1] = normal * (bit_law.mu_static - bit_law.mu_kinetic)
        rates[k, 1] = bit_law.decay / bit_law.reference_speed
    return integrate_contacts(
        chain,
        (*nodes, chain.size - 1),
        (*kinetic, normal * bit_law.mu_kinetic),
        (*static, normal * bit_law.mu_static),
        duration,
        rtol=1e-11,
        atol=1e-11,
        stribeck=(drops, rates),
    )


@settings(max_examples=8, deadline=None)
@given(
    n=st.integers(2, 4),
    data=st.data(),
    speed=st.floats(1.0, 8.0),
    damping=st.floats(0.5, 20.0),
    normal=st.floats(500.0, 3000.0),
    v_s=st.floats(0.05, 3.0),
    stribeck_bit=st.booleans(),
)
def test_against_solve_ivp_on_random_chains(n, data, speed, damping, normal, v_s, stribeck_bit):
    """Random chains of 2-4 nodes, 1-3 Stribeck wall nodes (drops up to 80 % of the kinetic
    torque, Stribeck speeds 0.05-3 rad/s), a Coulomb or Stribeck bit: the same events (count
    and order) within 1e-6 s and the same final state within 1e-6 over 4 s (our tolerance
    1e-9 gives ~1e-10 s; solve_ivp's rtol 1e-11 ~1e-9 s: 1e-6 leaves room for the event
    functions' slopes near grazing)."""
    inertias = data.draw(st.lists(st.floats(10.0, 80.0), min_size=n, max_size=n))
    stiffness = data.draw(st.lists(st.floats(150.0, 900.0), min_size=n, max_size=n))
    nodes = sorted(data.draw(st.sets(st.integers(0, n - 2), min_size=1, max_size=n - 1)))
    kinetic = [data.draw(st.floats(20.0, 400.0)) for _ in nodes]
    static = [k * (1.0 + data.draw(st.floats(0.0, 0.8))) for k in kinetic]
    chain = Chain(
        tuple(inertias), tuple(stiffness), (damping,) * n, (0.0,) * (n - 1) + (2 * damping,), rotary_speed=speed
    )
    law = FrictionLaw("stribeck", 0.8, 0.5, 1.0, 1.5) if stribeck_bit else FrictionLaw("coulomb", 0.8, 0.5)
    contact = ContactFriction(tuple(nodes), tuple(kinetic), tuple(static))
    duration = 4.0
    ours = simulate_stribeck_contact_chain(chain, BitFriction(law, normal), contact, duration, v_s, tolerance=1e-9)
    reference = _reference(chain, nodes, kinetic, static, v_s, law, normal, duration)
    theirs = np.array([e[0] for e in reference["events"]])
    events = _events(ours)
    assert len(events) == len(theirs)
    assert np.allclose(events, theirs, rtol=0, atol=1e-6)
    final = ours.states(np.array([duration]))[0]
    assert np.allclose(final, reference["final_state"], rtol=1e-6, atol=1e-6)


def test_the_error_falls_with_the_tolerance():
    """The one approximation is the cubic input (fourth order, module doc): against the
    solve_ivp reference (~1e-9 s) the largest event-time error falls with the tolerance
    (measured 2e-6, 5e-7, 9e-9 s at 1e-5, 1e-6, 1e-7 on this chain), and at 1e-8 it is
    within 1e-8 s."""
    contact = ContactFriction((0, 1), (100.0, 200.0), (150.0, 260.0))
    duration = 8.0
    reference = _reference(CHAIN, (0, 1), (100.0, 200.0), (150.0, 260.0), 0.5, BIT.law, 2000.0, duration)
    theirs = np.array([e[0] for e in reference["events"]])
    errors = []
    for tolerance in (1e-5, 1e-6, 1e-7, 1e-8):
        run = simulate_stribeck_contact_chain(CHAIN, BIT, contact, duration, 0.5, tolerance=tolerance)
        events = _events(run)
        assert len(events) == len(theirs)
        errors.append(np.max(np.abs(events - theirs)))
    assert errors[0] > errors[1] > errors[2] > errors[3]
    assert errors[3] < 1e-8


def test_compiled_step_equals_the_interpreted_source():
    """The numba step (contact_stribeck_steps) is the numpy step (interpreted_step) in the
    same arithmetic: the same phases and steps, event times and states to round-off."""
    from stickslip.solvers import contact_stribeck

    law = FrictionLaw("stribeck", 0.8, 0.5, 1.0, 1.5)
    contact = ContactFriction((0, 1), (100.0, 200.0), (150.0, 260.0))
    compiled = simulate_stribeck_contact_chain(CHAIN, BitFriction(law, 2000.0), contact, 6.0, 0.5)
    original = contact_stribeck.step
    try:
        contact_stribeck.step = contact_stribeck.interpreted_step
        interpreted = simulate_stribeck_contact_chain(CHAIN, BitFriction(law, 2000.0), contact, 6.0, 0.5)
    finally:
        contact_stribeck.step = original
    assert [ph.mode for ph in compiled.phases] == [ph.mode for ph in interpreted.phases]
    assert [len(ph.dense.starts) for ph in compiled.phases] == [len(ph.dense.starts) for ph in interpreted.phases]
    assert np.max(np.abs(_events(compiled) - _events(interpreted))) < 1e-11
    t = np.linspace(0.0, 6.0, 601)
    assert np.max(np.abs(compiled.states(t) - interpreted.states(t))) < 1e-9


def test_evicted_phases_are_rebuilt_to_the_same_numbers(monkeypatch):
    """Only the most recently used modes' decompositions are kept (bounded memory); with
    room for one, every phase met again or sampled is rebuilt from its mode: the same run."""
    from stickslip.solvers import contact_stribeck

    contact = ContactFriction((0, 1), (100.0, 200.0), (150.0, 260.0))
    kept = simulate_stribeck_contact_chain(CHAIN, BIT, contact, 8.0, 0.5)
    monkeypatch.setattr(contact_stribeck, "KEPT_STUCK_SETS", 1)
    rebuilt = simulate_stribeck_contact_chain(CHAIN, BIT, contact, 8.0, 0.5)
    assert len({ph.mode for ph in rebuilt.phases}) > 2
    assert np.array_equal(_events(kept), _events(rebuilt))
    t = np.linspace(0.0, 8.0, 801)
    assert np.max(np.abs(kept.states(t) - rebuilt.states(t))) < 1e-12


def test_refusals():
    chain = Chain((60.0, 40.0), (300.0, 500.0), (4.0, 4.0), (0.0, 30.0), rotary_speed=4.0)
    tanh = BitFriction(FrictionLaw("tanh", 0.8, 0.5), 2500.0)
    with pytest.raises(InputError, match="coulomb or stribeck"):
        simulate_stribeck_contact_chain(chain, tanh, ContactFriction((0,), (10.0,), (12.0,)), 1.0, 0.5)
    with pytest.raises(InputError, match="other than the bit"):
        simulate_stribeck_contact_chain(chain, BIT, ContactFriction((1,), (10.0,)), 1.0, 0.5)
    with pytest.raises(InputError, match="contact_stribeck_speed"):
        simulate_stribeck_contact_chain(chain, BIT, ContactFriction((0,), (10.0,)), 1.0, 0.0)


def test_the_lumped_model_runs_a_stribeck_wall():
    """volve-f5-survey with a Stribeck wall (mu_c,s = 0.3, v_s = 0.5 rad/s): the lumped
    model now solves it (it refused it before) and the wall sticks during stick-slip; the
    friction torque of the slipping bit is its whole node law (bit and wall)."""
    case = ss.load_case("volve-f5-survey").replace(
        model="lumped", elements=8, bha="rigid", duration=14.0, wob=3e5, contact_static_friction=0.3,
        contact_stribeck_speed=0.5,
    )  # fmt: skip
    run = build_model(case).simulate()
    outcomes = {ph.outcome for ph in run.phases}
    assert {"contact", "break-away", "stop"} <= outcomes
    t = np.linspace(0.0, 14.0, 1401)
    s = run.sample(t)
    slipping = ~s["stuck"] & (np.abs(s["bit_speed"]) > 1.0)
    law = run.law
    expected = law.slipping_torque(len(law.nodes) - 1, s["bit_speed"][slipping])
    assert np.allclose(s["friction_torque"][slipping], expected, rtol=1e-12)
    assert run.stuck_nodes(t)[:, :-1].any()  # string nodes stuck at the wall at times


def test_the_lumped_ladder_approaches_the_distributed_stribeck_wall():
    """volve-f5-survey, rigid BHA, 200 kN, 100 rpm, Stribeck wall mu_c = 0.25, mu_c,s = 0.3,
    v_s = 0.5 rad/s, in both models (independent methods: the wave lattice with junction
    friction against the modal exponential integrator with node events). The distributed
    run is converged (5 m against 2.5 m cells: stick starts and durations within 0.001 s over
    25 s). Measured over 25 s, lumped against distributed 2.5 m, largest difference of stick
    starts / durations: 20 elements 0.16 / 0.46 s, 40 elements 0.052 / 0.14 s, 80 elements
    0.029 / 0.021 s (the Coulomb wall's ladder, test_wall_contact_wave, is alike). The test
    runs 17 s (three stick episodes) at 20 and 40 elements against 5 m cells: the same
    episodes, the difference at 40 elements below the 20-element one and within 0.1 s
    (starts) and 0.25 s (durations), about 2 and 5 % of the 5.2 s cycle."""
    base = ss.load_case("volve-f5-survey").replace(
        duration=17.0, wob=2e5, bha="rigid", contact_static_friction=0.3, contact_stribeck_speed=0.5
    )
    wave = build_model(base.replace(model="distributed", element_length=5.0)).simulate()
    a = stick_episodes(wave.phases)
    assert len(a) >= 3
    differences = []
    for elements in (20, 40):
        b = stick_episodes(build_model(base.replace(model="lumped", elements=elements)).simulate().phases)
        assert len(b) == len(a)
        start = np.max(np.abs(a[:, 0] - b[:, 0]))
        length = np.max(np.abs((a[:-1, 1] - a[:-1, 0]) - (b[:-1, 1] - b[:-1, 0])))
        differences.append((start, length))
    (s20, d20), (s40, d40) = differences
    assert s40 < s20 and d40 < d20
    assert s40 < 0.1 and d40 < 0.25
    assert 0.2 < np.max(wave.wall_stuck) < 1.0  # part of the string sticks at the wall


def test_release_state_is_steady_under_the_stribeck_wall():
    """The release start with a Stribeck wall: every string node's acceleration is zero at
    t = 0 with each wall torque the law's at the node's own speed (written here from the
    friction-free chain matrices and the wall law mu_c + (mu_c,s - mu_c) exp(-|w| / v_s))."""
    from stickslip.models import bit_friction
    from stickslip.models.contact import contact_release_state, wall_contact

    case = ss.load_case("volve-f5-survey").replace(
        model="lumped", elements=10, bha="rigid", wob=3e5, contact_static_friction=0.3, contact_stribeck_speed=0.5
    )
    model = build_model(case)
    chain, contact = model.chain(), wall_contact(model)
    y0 = contact_release_state(chain, bit_friction(case), contact, 0.5)
    A, b = chain.matrices("slip", 0, 0.0)
    m = chain.size
    J = chain.node_inertias()
    accel = (A @ y0 + b)[m : 2 * m]
    for node, kinetic, static in zip(contact.nodes, contact.kinetic, contact.static):
        speed = y0[m + node]
        assert speed > 0.0
        accel[node] -= (kinetic + (static - kinetic) * np.exp(-speed / 0.5)) / J[node]
    torque_scale = max(contact.static) / np.min(J)
    assert np.max(np.abs(accel[: chain.bit])) < 1e-9 * torque_scale


def test_event_bracket_is_checked_with_the_dense_margin():
    """The quarter-point values and the dense margin are two evaluations of one margin and
    may disagree in the last bits near a zero: `critical volve-f5-survey --model lumped`
    with a Stribeck wall stopped with brentq's "f(a) and f(b) must have different signs".
    The bracket is now checked with the dense margin: positive at the far end by round-off
    -> the event at the far end; already non-positive at the near end -> the event there."""
    from stickslip.solvers.contact_stribeck import _earliest

    values = np.array([[1.0], [0.75], [0.5], [0.25], [0.0]])  # margin at 0 and the quarter points
    slopes = np.full_like(values, -1.0)
    # dense margin +1e-17 above the values: positive at tau = 1 where the values give 0
    assert _earliest(values, slopes, 1.0, None, lambda e, tau: 1.0 - tau + 1e-17) == (1.0, 0)
    # dense margin already negative at the bracket's near end (0.75)
    values[-1] = -0.25
    assert _earliest(values, slopes, 1.0, None, lambda e, tau: 0.74 - tau) == (0.75, 0)
    # consistent evaluations: the root itself, by brentq
    tau, e = _earliest(values, slopes, 1.0, None, lambda e, tau: 1.0 - 1.25 * tau)
    assert e == 0 and abs(tau - 0.8) < 1e-12


def test_an_event_on_a_rounding_plateau_is_taken_at_its_zero():
    """Near a zero the dense margin is a sum of terms far larger than itself and is flat
    within its rounding over more than EVENT_XTOL (on volve-f5-survey's shipped chain:
    +2.3e-9 N m over 2.5e-13 s about a break-away, terms of 3e7 N m). brentq stopped on the
    positive side of such a plateau; the old rule (one step of EVENT_XTOL, then the
    bracket's far end) took the step's end: that break-away came 4.4e-5 s late (found by
    comparing two runs of the case). _far_side steps on, doubling, to the plateau's far
    side: here a plateau of +1e-9 over [0.6, 0.6 + 1e-12] (10 EVENT_XTOL), the margin
    0.6 - tau elsewhere; the event must be past 0.6 + 1e-12 (margin <= 0) by at most the
    last doubling (< 2e-12), not at the far end 0.75."""
    from stickslip.solvers.contact_stribeck import EVENT_XTOL, _far_side

    def margin(e, tau):
        return 1e-9 if 0.6 <= tau <= 0.6 + 1e-12 else 0.6 - tau

    assert margin(0, 0.6 + EVENT_XTOL) > 0.0  # the old rule's single step stays on the plateau
    tau = _far_side(margin, 0, 0.6, 0.75)
    assert margin(0, tau) <= 0.0
    assert 0.6 + 1e-12 < tau < 0.6 + 3e-12
    assert _far_side(margin, 0, 0.7, 0.75) == 0.7  # already past: kept
    assert _far_side(lambda e, tau: 1.0, 0, 0.7, 0.75) == 0.75  # positive throughout: the far end


def test_a_longer_run_of_the_same_goes_on_from_the_last():
    """A run of the same chain, law and start, longer than the last (a probe doubling its
    run length), takes the last run's phases and redoes only the phase its horizon cut, from
    that phase's start and step level: the same phases, bit for bit, as a run from t = 0
    with nothing kept (the step constants are the same numbers either way)."""
    from stickslip.solvers import contact_stribeck

    contact = ContactFriction((0, 1), (100.0, 200.0), (150.0, 260.0))
    contact_stribeck.clear_kept()
    short = simulate_stribeck_contact_chain(CHAIN, BIT, contact, 4.0, 0.5)
    longer = simulate_stribeck_contact_chain(CHAIN, BIT, contact, 8.0, 0.5)
    assert longer.phases[: len(short.phases) - 1] == short.phases[:-1]  # taken over
    contact_stribeck.clear_kept()
    fresh = simulate_stribeck_contact_chain(CHAIN, BIT, contact, 8.0, 0.5)
    assert len(fresh.phases) == len(longer.phases) > len(short.phases)
    assert [ph.mode for ph in fresh.phases] == [ph.mode for ph in longer.phases]
    assert np.array_equal(_events(fresh), _events(longer))
    t = np.linspace(0.0, 8.0, 801)
    assert np.array_equal(fresh.states(t), longer.states(t))


def test_a_stuck_node_past_its_limit_by_round_off_of_the_modal_rows_is_released():
    """volve-f5-survey as shipped with a Stribeck wall (mu_c,s = 0.3, v_s = 0.5 rad/s) at
    130 kN, released: the state's reaction puts the bit 1.9e-11 of its limit below it (the
    rest rule: stuck), the mode's modal rows 5.5e-8 N m past it. The search looks for margins
    reaching zero from above, so the bit stayed stuck for the whole run (one phase, 'stuck'
    at 130-139 kN in `critical`; from 17a0975 on). Reference: the solver before
    its compiled loop (9633f86), which evaluated the margins on dense rows and took a
    break-away at 6.2e-11 s, then the first wall contact at 3.7620335865037 s; the released
    bit slips from t = 0 to the same contact (measured 3.4e-12 s apart; allowed 1e-9 s, well
    inside the solver's ~1e-6 s step tolerance, as the two runs differ only by round-off)."""
    case = ss.load_case("volve-f5-survey").replace(
        model="lumped", wob=1.3e5, duration=5.0, contact_static_friction=0.3, contact_stribeck_speed=0.5
    )
    run = build_model(case).simulate()
    assert len(run.phases) > 50
    first = next(ph for ph in run.phases if ph.end > 1e-9)
    assert first.kind == "slip" and first.outcome == "contact"
    assert first.end == pytest.approx(3.7620335865037022, abs=1e-9)


def test_a_reversed_node_whose_speed_margin_starts_below_zero_is_searched():
    """Found by test_contact_release_start (hypothesis, its boundary draws): wall node 0
    reverses at 2.7458 s, its speed margin in the new mode starts below zero by round-off,
    so it was never searched (only margins > 0 or == 0 were) and the node slipped backwards
    at a positive speed to the end; the reference (solve_ivp, ~1e-9 s) stops it again at
    2.785249524111 s. Allowed 1e-6 s, the random-chain test's tolerance (measured 1e-9 s)."""
    from stickslip.models.contact import contact_release_state

    chain = Chain((10.0,) * 3, (150.0,) * 3, (1.0,) * 3, (0.0, 0.0, 2.0), rotary_speed=1.0)
    bit = BitFriction(FrictionLaw("stribeck", 0.8, 0.5, 1.0, 1.5), 500.0)
    contact = ContactFriction((0,), (20.0,), (20.0,))
    y0 = contact_release_state(chain, bit, contact, 1.0)
    run = simulate_stribeck_contact_chain(chain, bit, contact, 3.0, 1.0, y0, tolerance=1e-9)
    assert [ph.mode for ph in run.phases] == [(1, 1), (1, 0), (-1, 0), (0, 0)]
    assert run.phases[2].end == pytest.approx(2.785249524111336, abs=1e-6)
