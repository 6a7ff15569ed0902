"""Exact N-DOF event-driven solver (stickslip.solvers.events) against independent references.

References: (1) the 1-DOF closed form of #2 (stickslip.solvers.closed_form) for the pendulum case;
(2) scipy's solve_ivp with events (stickslip.testing.reference.integrate_chain) on random chains;
(3) the energy balance work in - dissipated = stored, integrated by Gauss-Legendre
quadrature on the exact solution.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st

from stickslip.config.casefile import load_case
from stickslip.errors import PhysicsWarning
from stickslip.physics.friction import FrictionLaw
from stickslip.physics.topdrive import TopDrive
from stickslip.solvers.closed_form import simulate
from stickslip.solvers.events import BitFriction, simulate_chain
from stickslip.systems.chain import Chain, release_state
from stickslip.testing.reference import integrate_chain

SLOW = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _pendulum_chain(p):
    if p.damping_model.slip_relative:
        return Chain((p.inertia,), (p.stiffness,), (p.damping,), (0.0,), rotary_speed=p.rotary_speed)
    return Chain((p.inertia,), (p.stiffness,), (0.0,), (p.damping,), rotary_speed=p.rotary_speed)


@pytest.mark.parametrize("model", ["absolute", "relative"])
def test_one_node_chain_is_the_closed_form_pendulum(model):
    """The 1-DOF chain reproduces #2's exact phase times (Table 1 case, 120 s) to 2e-10 s.

    The chain solver breaks away 1e-12 (relative) beyond the static limit, 2.6e-12 s
    later per cycle at K phi = 3.5 kN m/s; over 28 cycles that drifts up to ~7e-11 s."""
    case = load_case("tang2017").replace(damping_model=model)
    p = case.pendulum()
    exact = simulate(p, 120.0)
    friction = BitFriction(FrictionLaw("coulomb", case.mu_static, case.mu_kinetic), case.wob * case.equivalent_radius)
    chain = simulate_chain(_pendulum_chain(p), friction, 120.0, [p.break_away_angle(), 0.0])
    a = [ph.end for ph in exact.phases]
    b = [ph.end for ph in chain.phases]
    assert len(a) == len(b)
    assert np.max(np.abs(np.array(a) - np.array(b))) < 2e-10


@SLOW
@example(J=16.0, K=135.4375, zeta=1.25, phi=0.0, mus=1.0, drop=0.00390625, load=1000.0, relative=False)
@example(J=10.0, K=50.0, zeta=0.9921875, phi=0.0, mus=1.0, drop=0.5, load=1000.0, relative=False)
@example(J=10.0, K=60.0, zeta=1.5, phi=0.0, mus=1.0, drop=1e-06, load=1000.0, relative=False)
@example(J=10.0, K=50.0, zeta=0.9375, phi=0.0, mus=1.0, drop=1e-05, load=1000.0, relative=False)
@given(
    J=st.floats(10.0, 500.0),
    K=st.floats(50.0, 2000.0),
    zeta=st.floats(0.0, 1.5),
    phi=st.one_of(st.just(0.0), st.floats(0.01, 15.0), st.floats(-15.0, -0.01)),
    # a friction drop within ~1e-12 of zero sits on the break-away decision's round-off
    # threshold (1e-12 relative), where either outcome is right: exactly 0 or >= 1e-6
    mus=st.floats(0.1, 1.0),
    drop=st.one_of(st.just(0.0), st.floats(1e-6, 0.9)),
    load=st.floats(1e3, 2e4),
    relative=st.booleans(),
)
def test_one_node_chain_matches_closed_form_randomly(J, K, zeta, phi, mus, drop, load, relative):
    """Random pendulums, under/critically/over-damped, reversed and zero table speed."""
    from stickslip.systems.pendulum import Pendulum

    c = 2 * zeta * math.sqrt(K * J)
    assume(abs(zeta - 1.0) > 1e-3)  # an exactly critical mode is defective for the eigen-solver
    # undamped with no friction drop: the bit speed touches zero tangentially every period,
    # an exact graze whose outcome (touch or stop) is decided by round-off in either solver
    assume(not (zeta < 1e-3 and drop < 1e-3))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)  # overdamped draws are intended
        p = Pendulum(J, K, c, phi, mus * load, mus * (1 - drop) * load, "relative" if relative else "absolute")
    duration = 12 * 2 * math.pi / p.natural_frequency
    exact = simulate(p, duration)
    friction = BitFriction(FrictionLaw("coulomb", mus, mus * (1 - drop)), load)
    chain = simulate_chain(_pendulum_chain(p), friction, duration, [p.break_away_angle(), 0.0])
    # with the table at rest an overdamped bit creeps to rest without stopping; once its
    # speed *and* its change over 1e-3 / omega_n are below the round-off of the angles
    # (1e-12 of |x| omega_n, ~1e-14 rad/s) the exponential sum may cross zero there: such a
    # "stop" is round-off, not an event (a true stop decelerates at ~T_k / J). The same
    # holds the other way round: just below critical damping (zeta = 0.992) the speed's
    # first zero comes after a decay of e^-25, at ~1e-11 of the swing, where the closed
    # form resolves a stop that is inside the chain solver's round-off (ExpSum.noise): an
    # event of neither solver's physics, so it is dropped from both lists by one rule
    scale = abs(p.break_away_angle()) * p.natural_frequency + abs(phi)
    h = 1e-3 / p.natural_frequency

    def round_off_stop(ph):
        if ph.kind != "slip" or ph.outcome != "stop" or not h < ph.end < duration - h:
            return False
        v = exact.sample(np.array([ph.end - h, ph.end, ph.end + h]))["bit_speed"]
        return bool(np.all(np.abs(v) < 1e-12 * scale))

    # round-off can leave a zero-length (~1e-15 s) stop right after a release with no
    # friction drop (zero initial acceleration); such phases are not physical
    kept = [ph for ph in exact.phases if ph.end - ph.start > 1e-12 and not round_off_stop(ph)]
    a = np.array([ph.end for ph in kept])
    b = np.array([ph.end for ph in chain.phases if ph.end - ph.start > 1e-12 and not round_off_stop(ph)])
    assert len(a) == len(b)

    # a stop time is the zero of the bit speed, so a speed round-off dv moves it by dv / |a|;
    # a bit creeping to rest against nearly balanced friction (table at rest, a tiny friction
    # drop: J = 10, K = 50, zeta = 0.94, drop = 1e-5) stops at ~2e-7 rad/s^2, where the
    # solvers' ~1e-14 rad/s difference in speed is a 1e-7 s difference in the stop time.
    # Each stop's tolerance adds that conditioning: 1e-12 of the speed scale over the
    # deceleration, measured from the exact speed h before the stop
    def tolerance(ph):
        if ph.kind != "slip" or ph.outcome != "stop" or ph.end - h <= 0.0:
            return 1e-9 * duration
        slope = abs(float(exact.sample(np.array([ph.end - h]))["bit_speed"][0])) / h
        return 1e-9 * duration + (1e-12 * scale / slope if slope > 0 else math.inf)

    atol = np.array([tolerance(ph) for ph in kept])
    assert np.all(np.abs(a - b) <= atol), (a, b, atol)


def _random_chain(draw_values):
    n, J, k, d, a, phi = draw_values
    return Chain(tuple(J[:n]), tuple(k[:n]), tuple(d[:n]), tuple(a[:n]), rotary_speed=phi)


chains = st.tuples(
    st.integers(2, 4),
    st.lists(st.floats(5.0, 200.0), min_size=4, max_size=4),
    st.lists(st.floats(100.0, 2000.0), min_size=4, max_size=4),
    st.lists(st.floats(0.0, 30.0), min_size=4, max_size=4),
    st.lists(st.floats(0.0, 30.0), min_size=4, max_size=4),
    st.floats(2.0, 12.0),
)


@SLOW
# the speed dips 1.4e-5 rad/s below zero for ~1 ms at t = 12.974 s, within one solve_ivp
# step (max_step 6.8 ms): the reference once missed that stop (it now finds the dip by the
# speed minimum below zero), and the runs parted there by 0.2 s
@example(
    values=(
        4,
        [5.0, 5.0, 5.0, 5.0],
        [751.0, 100.0, 585.125, 606.0],
        [1.375, 17.28125, 1.0, 0.0],
        [24.0, 0.0, 0.0, 0.0],
        2.0,
    ),
    mus=0.5,
    drop=0.2,
    load=2000.0,
)
@given(values=chains, mus=st.floats(0.5, 1.0), drop=st.floats(0.2, 0.6), load=st.floats(2e3, 2e4))
def test_random_chains_agree_with_solve_ivp(values, mus, drop, load):
    """Event times agree to 1e-6 s and speed peaks to 1e-6 (relative) with solve_ivp at
    rtol = atol = 1e-11 and max_step = T_1/400: the integrator's own error, not ours.

    The first 6 stops and break-aways are compared: weakly damped chains with a light
    bit can be chaotic (many short stick-slip events), where 1e-11 differences grow."""
    chain = _random_chain(values)
    friction = BitFriction(FrictionLaw("coulomb", mus, mus * (1 - drop)), load)
    omega_1 = chain.natural_frequencies(1)[0][0]
    duration = 8 * 2 * math.pi / omega_1
    y0 = release_state(chain, friction.break_away_torque)
    exact = simulate_chain(chain, friction, duration, y0)
    ref = integrate_chain(
        chain, friction, duration, y0, method="DOP853", rtol=1e-11, atol=1e-11, max_step=2 * math.pi / omega_1 / 400
    )
    stops = [ph.end for ph in exact.phases if ph.kind == "slip" and ph.outcome == "stop"]
    breaks = [ph.end for ph in exact.phases if ph.kind == "stick" and ph.outcome == "break-away"]
    # grazing contacts (bit speed touching zero for < 1 ms) are seen by one method only
    assume(all(b - a > 1e-3 for a, b in zip(stops, breaks)))
    assume(len(stops) <= 30)
    n_stop, n_break = min(6, len(stops), len(ref.stop_times)), min(6, len(breaks), len(ref.break_times))
    if len(stops) < 6 or len(ref.stop_times) < 6:  # all events: the counts agree (one may fall at the horizon)
        assert abs(len(stops) - len(ref.stop_times)) <= 1 and abs(len(breaks) - len(ref.break_times)) <= 1
    assert (len(stops) == 0) == (len(ref.stop_times) == 0)
    assert np.allclose(stops[:n_stop], ref.stop_times[:n_stop], rtol=0, atol=1e-6)
    assert np.allclose(breaks[:n_break], ref.break_times[:n_break], rtol=0, atol=1e-6)
    if ref.peak_speeds:
        t_peak = np.array(ref.peak_times)
        inside = t_peak < (stops[n_stop - 1] if n_stop else duration)
        ours = exact.sample(t_peak[inside])["bit_speed"]
        scale = max(1.0, float(np.max(np.abs(ref.peak_speeds))))
        assert np.allclose(ours, np.array(ref.peak_speeds)[inside], rtol=0, atol=1e-6 * scale)


def _energy_terms(solution, points_per_piece=24):
    """(stored(T) - stored(0), work in, dissipated) by Gauss-Legendre on each phase [J]."""
    chain, fr = solution.chain, solution.friction
    m = chain.size
    nodes, weights = np.polynomial.legendre.leggauss(points_per_piece)
    omega_max = float(np.max(np.abs(np.linalg.eigvals(chain.matrices("slip", 1, 0.0)[0]))))
    work = dissipated = 0.0
    for ph in solution.phases:
        pieces = max(1, int(math.ceil((ph.end - ph.start) * omega_max / 2.0)))
        edges = np.linspace(ph.start, ph.end, pieces + 1)
        t = (0.5 * (edges[1:, None] - edges[:-1, None]) * nodes + 0.5 * (edges[1:, None] + edges[:-1, None])).ravel()
        w = (0.5 * (edges[1:, None] - edges[:-1, None]) * weights).ravel()
        y = solution.states(t)
        x, speed = y[:, :m], y[:, m:]
        power_in = np.zeros(len(t))
        loss = np.zeros(len(t))
        for upper, lower, k, d in chain.springs():
            x_up = 0.0 if upper < 0 else x[:, upper]
            w_up = chain.rotary_speed if upper < 0 else speed[:, upper]
            loss += d * (w_up - speed[:, lower]) ** 2
            if upper < 0:  # the prescribed table drives spring 1
                power_in += chain.rotary_speed * (k * (x_up - x[:, lower]) + d * (w_up - speed[:, lower]))
        loss += (speed**2) @ chain.node_absolute_damping()
        if chain.top.kind == "motor":
            power_in += chain.top.torque * speed[:, 0]
        if chain.top.kind == "pi":
            power_in += (chain.top.kp * (chain.rotary_speed - speed[:, 0]) - chain.top.ki * x[:, 0]) * speed[:, 0]
        if ph.kind == "slip":
            loss += fr.kinetic_torque(speed[:, chain.bit]) * np.abs(speed[:, chain.bit])
        work += float(w @ power_in)
        dissipated += float(w @ loss)
    stored = solution.stored_energy(np.array([0.0, solution.duration]))
    return stored[1] - stored[0], work, dissipated


@pytest.mark.parametrize(
    "top", [TopDrive(), TopDrive("motor", 900.0, 40.0, 9000.0), TopDrive("pi", 900.0, 10.0, 0.0, 400.0, 900.0)]
)
def test_energy_balance_is_exact(top):
    """Work in - dissipated = stored change over 40 s, to 1e-9 of the work (stick-slip
    with the prescribed speed; the motor run settles, the PI run sticks once)."""
    chain = Chain(
        (300.0, 150.0, 80.0), (900.0, 1200.0, 1500.0), (20.0, 10.0, 5.0), (0.0, 0.0, 30.0), top, rotary_speed=6.0
    )
    friction = BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 1.2e4)
    solution = simulate_chain(chain, friction, 40.0, release_state(chain, friction.break_away_torque))
    if top.kind == "speed":
        assert sum(ph.kind == "stick" for ph in solution.phases) >= 5
    stored, work, dissipated = _energy_terms(solution)
    assert abs(work - dissipated - stored) < 1e-9 * max(abs(work), abs(dissipated))


def test_defective_matrix_is_refused_clearly():
    """A free (motor-driven) chain with no damping at all has a Jordan block."""
    from stickslip.errors import SolverError

    chain = Chain((10.0,), (100.0,), (0.0,), (0.0,), TopDrive("motor", 5.0, 0.0, 100.0), rotary_speed=1.0)
    friction = BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 10.0)
    with pytest.raises(SolverError, match="defective"):
        simulate_chain(chain, friction, 1.0)


def test_exponential_sum_derivatives_match_finite_differences():
    """ExpSum.derivative (used by the exclusion bounds) against central differences."""
    from stickslip.solvers.linear import ExpSum

    g = ExpSum(0.3, 0.7, np.array([1.0 + 2.0j, 1.0 - 2.0j, -0.5]), np.array([-0.2 + 3.0j, -0.2 - 3.0j, -4.0]))
    t, h = np.linspace(0.1, 3.0, 7), 1e-6
    assert np.allclose(g.derivative()(t), (g(t + h) - g(t - h)) / (2 * h), rtol=1e-7, atol=1e-7)
    assert np.allclose(g.derivative().derivative()(t), (g(t + h) - 2 * g(t) + g(t - h)) / h**2, rtol=1e-3, atol=1e-3)


def test_table1_lumped_chain_events_match_lsoda():
    """50-element Table 1 chain: the bit speed crosses zero several times within one scan
    interval before its third stop (14.14996 s); the solver must find the first crossing.
    Reference: solve_ivp LSODA at rtol = atol = 1e-10 (event error ~2e-7 s)."""
    from stickslip.models import bit_friction, build_model

    case = load_case("tang2017", ["model.elements=50", "model.kind=lumped"])
    chain = build_model(case).chain()
    friction = bit_friction(case)
    y0 = release_state(chain, friction.break_away_torque)
    ours = simulate_chain(chain, friction, 20.0, y0)
    ref = integrate_chain(chain, friction, 20.0, y0, method="LSODA", rtol=1e-10, atol=1e-10)
    stops = [ph.end for ph in ours.phases if ph.kind == "slip" and ph.outcome == "stop"]
    breaks = [ph.end for ph in ours.phases if ph.kind == "stick" and ph.outcome == "break-away"]
    assert np.allclose(stops, ref.stop_times, rtol=0, atol=1e-5)
    assert np.allclose(breaks, ref.break_times, rtol=0, atol=1e-5)
