"""Many-contact solvers started exactly at a static limit, against solve_ivp.

A start = release state (stickslip.models.contact.contact_release_state, the lumped model's
'start = release') holds the bit stuck with its reaction at its break-away torque, the
contact nodes slipping in steady motion. Whether the bit is inside or past its limit there
is decided by round-off: the rest rule reads the state's reaction, the event margins the
same reaction on the mode's modal rows. A margin that starts a phase below zero is never
searched (the searches look for margins reaching zero from above), so a node at its limit
could stay stuck however far its torque grew (a3f823c: volve-f5-survey, Stribeck wall,
130 kN). Second start: random states with stuck contact nodes whose static limits are drawn
as exactly their reactions there (the same round-off, at a contact node).

Reference: stickslip.testing.contacts.integrate_contacts (solve_ivp DOP853, rtol = atol =
1e-11, events node by node, independent of the solvers' modal forms); its break-away
margin is |reaction| - limit (1 + 1e-12), so a node at its limit breaks away at the first
instant its torque grows, ~1e-10 s in.
"""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.models.contact import contact_release_state
from stickslip.physics.friction import FrictionLaw
from stickslip.solvers.contact import ContactFriction, simulate_contact_chain
from stickslip.solvers.contact_stribeck import simulate_stribeck_contact_chain
from stickslip.solvers.events import BitFriction
from stickslip.systems.chain import Chain
from stickslip.testing.contacts import integrate_contacts

START = 1e-3  # [s]: events before it are the start's break-aways (see _compare)


def _chain(data, n, speed, damping):
    inertias = data.draw(st.lists(st.floats(10.0, 80.0), min_size=n, max_size=n))
    stiffness = data.draw(st.lists(st.floats(150.0, 900.0), min_size=n, max_size=n))
    return Chain(
        tuple(inertias), tuple(stiffness), (damping,) * n, (0.0,) * (n - 1) + (2 * damping,), rotary_speed=speed
    )


def _wall(data, n):
    nodes = sorted(data.draw(st.sets(st.integers(0, n - 2), min_size=1, max_size=n - 1)))
    kinetic = [data.draw(st.floats(20.0, 400.0)) for _ in nodes]
    static = [k * (1.0 + data.draw(st.floats(0.0, 0.8))) for k in kinetic]
    return nodes, kinetic, static


def _reference(chain, nodes, kinetic, static, law, normal, duration, y0, v_s=None):
    k = len(nodes)
    stribeck = None
    if v_s is not None:
        drops, rates = np.zeros((k + 1, 2)), np.ones((k + 1, 2))
        drops[:k, 0] = np.subtract(static, kinetic)
        rates[:k, 0] = 1.0 / v_s
        if law.name == "stribeck":
            drops[k, 1] = normal * (law.mu_static - law.mu_kinetic)
            rates[k, 1] = law.decay / law.reference_speed
        stribeck = (drops, rates)
    return integrate_contacts(
        chain,
        (*nodes, chain.size - 1),
        (*kinetic, normal * law.mu_kinetic),
        (*static, normal * law.mu_static),
        duration,
        y0,
        rtol=1e-11,
        atol=1e-11,
        stribeck=stribeck,
    )


def _compare(ours, reference, duration):
    """The same events after START (count, order, times within 1e-6 s) and the same final
    state within 1e-6, the existing random-chain tests' tolerance (solve_ivp's rtol 1e-11
    gives event times ~1e-9 s, ours ~1e-10 s; 1e-6 leaves room for the margins' slopes near
    grazing). Events before START are the start's: a node at its limit breaks away at t = 0
    (ours, the rest rule's band: no phase of zero length) or ~1e-10 s (the reference's
    1e-12 margin); their count differs by construction, what follows them must not. A node
    left stuck past its limit (the bug) shows as missing events or a wrong final state."""
    events = np.array([ph.end for ph in ours.phases if ph.outcome != "horizon" and ph.end > START])
    theirs = np.array([e[0] for e in reference["events"] if e[0] > START])
    assert len(events) == len(theirs), (events[:5], theirs[:5])
    assert np.allclose(events, theirs, rtol=0, atol=1e-6)
    final = ours.states(np.array([duration]))[0]
    assert np.allclose(final, reference["final_state"], rtol=1e-6, atol=1e-6)


SIZES = dict(
    n=st.integers(2, 4),
    data=st.data(),
    speed=st.floats(1.0, 8.0),
    damping=st.floats(0.5, 20.0),
    normal=st.floats(500.0, 3000.0),
)


@settings(max_examples=6, deadline=None, derandomize=True)  # fixed draws: bounded CPU
@given(**SIZES, v_s=st.floats(0.05, 3.0), stribeck_bit=st.booleans())
def test_stribeck_solver_from_release_against_solve_ivp(n, data, speed, damping, normal, v_s, stribeck_bit):
    """Random 2-4 node chains and Stribeck walls as in test_contact_stribeck's random test,
    started from the release state (bit stuck at its break-away torque)."""
    chain = _chain(data, n, speed, damping)
    nodes, kinetic, static = _wall(data, n)
    law = FrictionLaw("stribeck", 0.8, 0.5, 1.0, 1.5) if stribeck_bit else FrictionLaw("coulomb", 0.8, 0.5)
    bit, contact = BitFriction(law, normal), ContactFriction(tuple(nodes), tuple(kinetic), tuple(static))
    y0 = contact_release_state(chain, bit, contact, v_s)
    duration = 3.0
    ours = simulate_stribeck_contact_chain(chain, bit, contact, duration, v_s, y0, tolerance=1e-9)
    _compare(ours, _reference(chain, nodes, kinetic, static, law, normal, duration, y0, v_s), duration)


@settings(max_examples=6, deadline=None, derandomize=True)  # fixed draws: bounded CPU
@given(**SIZES)
def test_coulomb_solver_from_release_against_solve_ivp(n, data, speed, damping, normal):
    """The same for the exact Coulomb solver (Coulomb wall and bit)."""
    chain = _chain(data, n, speed, damping)
    nodes, kinetic, static = _wall(data, n)
    law = FrictionLaw("coulomb", 0.8, 0.5)
    bit, contact = BitFriction(law, normal), ContactFriction(tuple(nodes), tuple(kinetic), tuple(static))
    y0 = contact_release_state(chain, bit, contact)
    duration = 3.0
    ours = simulate_contact_chain(chain, bit, contact, duration, y0)
    _compare(ours, _reference(chain, nodes, kinetic, static, law, normal, duration, y0), duration)


def _at_limit_with_zero_rate(data, chain, nodes, kinetic, static, law):
    """A random state with the bit stuck at exactly its limit and its torque rate zero (the
    node above it at rest: only the torque's second derivative decides whether it breaks
    away), the contact nodes slipping at random speeds; the bit's normal torque is drawn as
    its reaction there over mu_s, so the limit is the reaction to round-off. The bit law has
    no static/kinetic jump (mu_s = mu_k): with one, a node exactly at its limit may stick or
    slip (both consistent; the solvers' rest rule slips, the reference sticks), with none
    both stick until the torque grows past the limit."""
    m = chain.size
    y = np.zeros(2 * m)
    y[:m] = [data.draw(st.floats(-3.0, 0.0)) for _ in range(m)]
    y[m - 1] = y[m - 2] - data.draw(st.sampled_from((-1.0, 1.0))) * data.draw(st.floats(0.2, 2.0))  # wound
    y[m : 2 * m - 2] = [data.draw(st.floats(-2.0, 8.0)) for _ in range(m - 2)]
    k, d = chain.stiffnesses[-1], chain.spring_damping[-1]
    torque = k * (y[m - 2] - y[m - 1]) + d * (y[2 * m - 2] - y[2 * m - 1])  # spring m-1 on the bit
    return y, abs(torque) / law.mu_static


@settings(max_examples=6, deadline=None, derandomize=True)  # fixed draws: bounded CPU
@given(**SIZES, v_s=st.floats(0.05, 3.0))
def test_stribeck_solver_from_a_limit_at_zero_rate_against_solve_ivp(n, data, speed, damping, normal, v_s):
    chain = _chain(data, n, speed, damping)
    nodes, kinetic, static = _wall(data, n)
    law = FrictionLaw("coulomb", 0.5, 0.5)  # no jump: at rest past nothing (see _at_limit_with_zero_rate)
    y0, normal = _at_limit_with_zero_rate(data, chain, nodes, kinetic, static, law)
    bit, contact = BitFriction(law, normal), ContactFriction(tuple(nodes), tuple(kinetic), tuple(static))
    duration = 3.0
    ours = simulate_stribeck_contact_chain(chain, bit, contact, duration, v_s, y0, tolerance=1e-9)
    _compare(ours, _reference(chain, nodes, kinetic, static, law, normal, duration, y0, v_s), duration)


@settings(max_examples=6, deadline=None, derandomize=True)  # fixed draws: bounded CPU
@given(**SIZES)
def test_coulomb_solver_from_a_limit_at_zero_rate_against_solve_ivp(n, data, speed, damping, normal):
    chain = _chain(data, n, speed, damping)
    nodes, kinetic, static = _wall(data, n)
    law = FrictionLaw("coulomb", 0.5, 0.5)  # no jump: at rest past nothing (see _at_limit_with_zero_rate)
    y0, normal = _at_limit_with_zero_rate(data, chain, nodes, kinetic, static, law)
    bit, contact = BitFriction(law, normal), ContactFriction(tuple(nodes), tuple(kinetic), tuple(static))
    duration = 3.0
    ours = simulate_contact_chain(chain, bit, contact, duration, y0)
    _compare(ours, _reference(chain, nodes, kinetic, static, law, normal, duration, y0), duration)
