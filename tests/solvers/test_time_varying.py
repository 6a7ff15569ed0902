"""Time-varying table speed and WOB in the chain solver (stickslip.solvers.driven).

References: (1) today's constant-input solver (stickslip.solvers.events.simulate_chain),
which a constant series must reproduce bit for bit; (2) scipy's solve_ivp on the same
ODE (stickslip.testing.reference.integrate_chain with the same inputs: LSODA, rtol = atol
= 1e-10, the inputs evaluated directly in the right-hand side and the break-away event);
(3) solve_ivp on y' = A y + b + b1 t for the exact affine-ramp flow.

Tolerances on event times (exact solver against the reference): 1e-6 s. The exact solver
locates events to ~1e-13 s; the reference's global error at rtol 1e-10 grows over a run
of ~10-25 phases and 40 s to the 1e-8..1e-7 s measured here (max 7e-8 s on the 3-node
chain), so 1e-6 s leaves an order of margin and still catches a wrong forcing (a step
misplaced by one knot moves the events by ~1e-1 s). Speed-dependent friction: both sides
integrate (rtol 1e-9 and 1e-10), measured 4e-8 s, allowed 1e-6 s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from stickslip.config.casefile import load_case
from stickslip.physics.friction import FrictionLaw
from stickslip.physics.geometry import Section
from stickslip.physics.inputs import Inputs, Series
from stickslip.physics.topdrive import TopDrive
from stickslip.solvers.characteristics import WaveString
from stickslip.solvers.driven import DrivenSolution, simulate_driven
from stickslip.solvers.events import BitFriction, simulate_chain
from stickslip.solvers.linear import AffineFlow
from stickslip.solvers.phases import phase_index
from stickslip.systems.chain import Chain
from stickslip.testing.reference import integrate_chain

RPM = math.pi / 30.0
RADIUS = 0.072  # R_bar of the tang2017 case [m]
STEP_RPM = Inputs(rotary_speed=Series([10.0, 10.0], [60 * RPM, 120 * RPM], name="rotary_speed"))
WOB_RAMP = Inputs(wob=Series([0.0, 20.0], [100e3, 180e3], name="wob"), equivalent_radius=RADIUS)
BOTH = Inputs(rotary_speed=STEP_RPM.rotary_speed, wob=WOB_RAMP.wob, equivalent_radius=RADIUS)


def _tang_chain(nodes: int, top: TopDrive | None = None) -> tuple[Chain, BitFriction]:
    """The tang2017 pendulum (J, K, c relative) at 60 rpm, or split into ``nodes`` equal nodes."""
    case = load_case("tang2017")
    p = case.pendulum()
    J, K, c = p.inertia, p.stiffness, p.damping
    friction = BitFriction(FrictionLaw("coulomb", case.mu_static, case.mu_kinetic), case.wob * case.equivalent_radius)
    kwargs = {"top": top} if top is not None else {}
    if nodes == 1:
        return Chain((J,), (K,), (c,), (0.0,), rotary_speed=60 * RPM, **kwargs), friction
    n = nodes
    chain = Chain(
        (J / n,) * n, (n * K,) * n, (c / n,) * n, (0.0,) * (n - 1) + (c / 10,), rotary_speed=60 * RPM, **kwargs
    )
    return chain, friction


def _events(solution):
    stops = [ph.end for ph in solution.phases if ph.outcome == "stop"]
    breaks = [ph.end for ph in solution.phases if ph.outcome == "break-away"]
    return np.array(stops), np.array(breaks)


# -- constant series: today's solver, bit for bit ------------------------------------------
@pytest.mark.parametrize("law", ["coulomb", "stribeck"])
@pytest.mark.parametrize("nodes", [1, 3])
def test_constant_series_reproduces_todays_run_bit_for_bit(law, nodes):
    chain, friction = _tang_chain(nodes)
    friction = BitFriction(FrictionLaw(law, 0.8, 0.5, decay=1.0, reference_speed=1.0), friction.normal_torque)
    today = simulate_chain(chain, friction, 30.0)
    wob = friction.normal_torque / RADIUS
    inputs = Inputs(
        rotary_speed=Series([0.0, 7.0, 20.0], [chain.rotary_speed] * 3),
        wob=Series([3.0, 9.0], [wob, wob]),
        equivalent_radius=RADIUS,
    )
    driven = simulate_driven(chain, BitFriction(friction.law, 1.0), 30.0, inputs=inputs)
    assert [(ph.kind, ph.start, ph.end, ph.outcome) for ph in driven.phases] == [
        (ph.kind, ph.start, ph.end, ph.outcome) for ph in today.phases
    ]
    t = np.linspace(0.0, 30.0, 301)
    a, b = today.sample(t), driven.sample(t)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


# -- steps and ramps against solve_ivp ------------------------------------------------------
@pytest.mark.parametrize("nodes", [1, 3])
@pytest.mark.parametrize("name", ["step_rpm", "wob_ramp", "both"])
def test_step_in_rpm_and_wob_ramp_agree_with_solve_ivp(nodes, name):
    """60 -> 120 rpm at t = 10 s and/or 100 -> 180 kN over 20 s, 40 s run."""
    inputs = {"step_rpm": STEP_RPM, "wob_ramp": WOB_RAMP, "both": BOTH}[name]
    chain, friction = _tang_chain(nodes)
    exact = simulate_driven(chain, friction, 40.0, inputs=inputs)
    reference = integrate_chain(chain, friction, 40.0, inputs=inputs)
    stops, breaks = _events(exact)
    assert len(stops) == len(reference.stop_times) and len(breaks) == len(reference.break_times)
    assert len(stops) >= 1 and len(breaks) >= 2
    np.testing.assert_allclose(stops, reference.stop_times, rtol=0, atol=1e-6)
    np.testing.assert_allclose(breaks, reference.break_times, rtol=0, atol=1e-6)
    scale = np.max(np.abs(reference.final_state))
    np.testing.assert_allclose(exact.states([40.0])[0], reference.final_state, rtol=0, atol=1e-6 * scale)
    knots = [ph.end for ph in exact.phases if ph.outcome == "knot"]
    assert set(knots) <= {10.0, 20.0} and knots  # the knots inside the run are phase boundaries


def test_step_in_rpm_ends_the_stick_slip():
    """At 160 kN the tang2017 pendulum stick-slips at 60 rpm and slips steadily at 120 rpm
    (constant-speed runs of today's solver); after the step at 10 s it settles."""
    chain, friction = _tang_chain(1)
    solution = simulate_driven(chain, friction, 60.0, inputs=STEP_RPM)
    assert any(ph.kind == "stick" and ph.end <= 10.0 for ph in solution.phases)
    assert solution.phases[-1].outcome == "settles" and solution.phases[-1].start < 15.0


def test_pi_drive_set_point_step_agrees_with_solve_ivp():
    top = TopDrive("pi", inertia=500.0, damping=0.0, kp=2000.0, ki=800.0)
    chain, friction = _tang_chain(2, top)
    exact = simulate_driven(chain, friction, 30.0, inputs=BOTH)
    reference = integrate_chain(chain, friction, 30.0, inputs=BOTH)
    stops, breaks = _events(exact)
    assert len(stops) == len(reference.stop_times) >= 1
    np.testing.assert_allclose(stops, reference.stop_times, rtol=0, atol=1e-6)
    np.testing.assert_allclose(breaks, reference.break_times, rtol=0, atol=1e-6)


def test_speed_dependent_friction_with_inputs_agrees_with_solve_ivp():
    chain, friction = _tang_chain(1)
    friction = BitFriction(FrictionLaw("stribeck", 0.8, 0.5, decay=1.0, reference_speed=1.0), friction.normal_torque)
    exact = simulate_driven(chain, friction, 40.0, inputs=BOTH)
    reference = integrate_chain(chain, friction, 40.0, inputs=BOTH)
    stops, breaks = _events(exact)
    assert len(stops) == len(reference.stop_times) >= 3
    np.testing.assert_allclose(stops, reference.stop_times, rtol=0, atol=1e-6)
    np.testing.assert_allclose(breaks, reference.break_times, rtol=0, atol=1e-6)


def test_function_input_is_sampled_and_agrees_with_solve_ivp_on_the_function():
    """phi(t) = 60 + 30 sin(2 pi t / 20) rpm. Sampled at h (default T_1/64 = 0.06 s) the
    input error is <= h^2/8 max|phi''| = 1.4e-4 rad/s, and the event times move by the
    same order (measured 1.4e-4 s, allowed 1e-3 s); at h = 0.02 s the error falls as h^2
    (expected ~1.6e-5 s; allowed 1e-4 s)."""
    chain, friction = _tang_chain(1)

    def phi(t):
        return (60.0 + 30.0 * math.sin(2.0 * math.pi * t / 20.0)) * RPM

    inputs = Inputs(rotary_speed=Series(function=phi))
    reference = integrate_chain(chain, friction, 40.0, inputs=inputs)
    events = np.sort(reference.stop_times + reference.break_times)
    for step, tolerance in ((None, 1e-3), (0.02, 1e-4)):
        solution = simulate_driven(chain, friction, 40.0, inputs=inputs, function_step=step)
        stops, breaks = _events(solution)
        assert len(stops) + len(breaks) == len(events) >= 6
        np.testing.assert_allclose(np.sort(np.concatenate([stops, breaks])), events, rtol=0, atol=tolerance)


def test_samples_report_the_true_table_speed_bit_angle_and_wob():
    chain, friction = _tang_chain(3)
    solution = simulate_driven(chain, friction, 30.0, inputs=BOTH)
    assert isinstance(solution, DrivenSolution)
    t = np.linspace(0.0, 30.0, 3001)
    s = solution.sample(t)
    np.testing.assert_array_equal(s["table_speed"], BOTH.rotary_speed.value(t))
    np.testing.assert_allclose(s["wob"], BOTH.wob.value(t), rtol=1e-15)
    np.testing.assert_allclose(s["bit_angle"], s["relative_angle"] + BOTH.rotary_speed.integral(t), rtol=1e-15)
    # the bit angle's slope is the bit speed: central differences over +-h = 1e-5 s inside
    # one phase (truncation h^2/6 |w'''| ~ 1e-9, round-off 1e-16 x 100 rad / h ~ 1e-9 rad/s)
    h = 1e-5
    ahead, behind = solution.sample(t + h), solution.sample(t - h)
    index = phase_index(solution.phases, t)
    same = (phase_index(solution.phases, t + h) == index) & (phase_index(solution.phases, t - h) == index)
    slope = (ahead["bit_angle"] - behind["bit_angle"]) / (2 * h)
    assert np.max(np.abs(slope - s["bit_speed"])[same]) < 1e-6
    # a stuck bit's angle stays where it stopped, and it holds the string torque
    stuck = s["stuck"]
    assert np.ptp(s["bit_angle"][stuck & (t < 4.0)]) < 1e-9
    np.testing.assert_array_equal(s["friction_torque"][stuck], s["driving_torque"][stuck])


# -- the exact flow under an affine-in-time forcing ---------------------------------------
@settings(max_examples=20, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    zero=st.booleans(),
)
def test_affine_ramp_flow_matches_solve_ivp(seed, zero):
    """y' = A y + b + b1 t: AffineFlow.forced against solve_ivp (DOP853, rtol 1e-12), on a
    stable random A, with a zero eigenvalue (quadratic modal term) when ``zero``."""
    rng = np.random.default_rng(seed)
    n = 4
    A = rng.normal(size=(n, n)) - 3.0 * np.eye(n)
    if zero:
        A[0, :] = 0.0  # y_0' = b_0 + b1_0 t: zero eigenvalue, a t^2 term
    b, b1 = rng.normal(size=n), rng.normal(size=n)
    y0 = rng.normal(size=n)
    flow = AffineFlow(A, np.zeros(n)).forced(b, b1)
    t = np.linspace(0.0, 3.0, 7)
    ref = solve_ivp(lambda s, y: A @ y + b + b1 * s, (0.0, 3.0), y0, method="DOP853", rtol=1e-12, atol=1e-12, t_eval=t)
    np.testing.assert_allclose(flow.state(y0, t), ref.y.T, rtol=0, atol=1e-9 * (1 + np.max(np.abs(ref.y))))
    row = rng.normal(size=n)
    g = flow.functional(y0, row, 0.5, 0.25)
    np.testing.assert_allclose(g(t), ref.y.T @ row + 0.5 + 0.25 * t, rtol=0, atol=1e-9 * (1 + np.max(np.abs(ref.y))))
    slope = g.derivative()
    dy = (A @ ref.y + b[:, None] + np.outer(b1, t)).T @ row + 0.25
    np.testing.assert_allclose(slope(t), dy, rtol=0, atol=1e-8 * (1 + np.max(np.abs(dy))))


# -- the distributed model ----------------------------------------------------------------
PIPE = Section("pipe", 3000.0, 0.127, 0.1086)


def _delay_line_bit_torque(phi_lattice: np.ndarray, n: int, Z: float) -> np.ndarray:
    """Exact bit torque of a uniform string with a fixed (stuck) bit and a prescribed top
    speed, started at rest: a torque wave 2 Z phi enters at the top, takes n steps to the
    bit, reflects there with +1 and at the top with +1 (d = u + 2 Z phi), so
    T_b(k) = T_b(k - 2n) + 2 Z phi((k - n) dt) (d'Alembert on the characteristic lattice)."""
    torque = np.zeros(len(phi_lattice))
    for k in range(n, len(phi_lattice)):
        torque[k] = (torque[k - 2 * n] if k >= 2 * n else 0.0) + 2.0 * Z * phi_lattice[k - n]
    return torque


def test_distributed_rpm_step_is_the_exact_delay_line_solution():
    """60 -> 120 rpm at t = 1 s (between the wave's first arrival at L/c = 0.94 s and its
    return): the recorded bit torque equals the lattice recurrence to round-off (1e-12
    relative: sums of a few hundred terms)."""
    friction = BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 1e12)  # never breaks away
    inputs = Inputs(rotary_speed=Series([1.0, 1.0], [60 * RPM, 120 * RPM]))
    ws = WaveString((PIPE,), friction, 60 * RPM, 10.0, inputs=inputs)
    run = ws.simulate(7.0, start="rest", record_step=ws.time_step)
    k = np.arange(len(run.time))
    phi = inputs.rotary_speed.value(k * ws.time_step)
    expected = _delay_line_bit_torque(phi, ws.cells[0], ws.impedances[0])
    np.testing.assert_array_equal(run.table_speed, phi)
    np.testing.assert_allclose(run.bit_torque, expected, rtol=1e-12, atol=1e-9 * np.max(expected))
    assert np.all(run.bit_speed == 0.0)


def test_distributed_wob_ramp_releases_the_bit_when_the_limit_falls_below_the_torque():
    """WOB falls 200 -> 20 kN over 10 s at 60 rpm: the stuck bit breaks away at the first
    step k where the exact lattice torque exceeds mu_s W(k dt) R_bar (step resolution)."""
    law = FrictionLaw("coulomb", 0.8, 0.5)
    inputs = Inputs(wob=Series([0.0, 10.0], [200e3, 20e3]), equivalent_radius=RADIUS)
    ws = WaveString((PIPE,), BitFriction(law, 1.0), 60 * RPM, 10.0, inputs=inputs)
    dt = ws.time_step
    run = ws.simulate(12.0, start="rest", record_step=dt)
    steps = len(run.time)
    torque = _delay_line_bit_torque(np.full(steps, 60 * RPM), ws.cells[0], ws.impedances[0])
    limit = law.mu_static * inputs.wob.value(np.arange(steps) * dt) * RADIUS
    first = int(np.argmax(np.abs(torque) > limit))
    assert first > 0
    assert run.phases[0].kind == "stick"
    assert run.phases[0].end == pytest.approx(first * dt, abs=1e-12)


@pytest.mark.parametrize("top", [None, TopDrive("pi", inertia=500.0, damping=0.0, kp=2000.0, ki=800.0)])
def test_distributed_constant_series_reproduces_todays_run_bit_for_bit(top):
    friction = BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 160e3 * RADIUS)
    kwargs = {"top": top} if top is not None else {}
    today = WaveString((PIPE,), friction, 100 * RPM, 10.0, **kwargs).simulate(20.0)
    inputs = Inputs(
        rotary_speed=Series([0.0, 5.0], [100 * RPM, 100 * RPM]),
        wob=Series([0.0], [160e3]),
        equivalent_radius=RADIUS,
    )
    constant = WaveString((PIPE,), BitFriction(friction.law, 1.0), 0.0, 10.0, inputs=inputs, **kwargs).simulate(20.0)
    for key in ("time", "bit_speed", "table_speed", "top_torque", "bit_torque", "stuck_series"):
        np.testing.assert_array_equal(getattr(today, key), getattr(constant, key), err_msg=key)
    assert [(p.kind, p.end) for p in today.phases] == [(p.kind, p.end) for p in constant.phases]


# -- random chains and inputs -------------------------------------------------------------
@pytest.mark.parametrize("seed", range(8))
def test_random_chains_and_inputs_agree_with_solve_ivp(seed):
    """Random 1-3 node chains (J 20-200 kg m^2, K 100-1500 N m/rad, zeta 0.02-0.6) under
    random piecewise-linear rpm (20-150) and WOB (50-250 kN) series with 1-3 knots each,
    15 s: event counts equal, times within 1e-6 s (the module doc's reference budget).
    Seeded numpy draws, not hypothesis: hypothesis's extreme draws (stiff, lightly damped
    3-node chains) made the Python-callback reference run for minutes."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 4))
    J, K, zeta = rng.uniform(20.0, 200.0), rng.uniform(100.0, 1500.0), rng.uniform(0.02, 0.6)
    speed_times = np.sort(rng.uniform(0.0, 12.0, int(rng.integers(1, 4))))
    wob_times = np.sort(rng.uniform(0.0, 12.0, int(rng.integers(1, 4))))
    c = 2 * zeta * math.sqrt(K * J)
    chain = Chain((J / n,) * n, (n * K,) * n, (c / n,) * n, (0.0,) * (n - 1) + (c / 20,), rotary_speed=0.0)
    friction = BitFriction(FrictionLaw("coulomb", 0.8, rng.uniform(0.3, 0.7)), 1.0)
    inputs = Inputs(
        rotary_speed=Series(speed_times, rng.uniform(20.0, 150.0, len(speed_times)) * RPM),
        wob=Series(wob_times, rng.uniform(50e3, 250e3, len(wob_times))),
        equivalent_radius=RADIUS,
    )
    exact = simulate_driven(chain, friction, 15.0, inputs=inputs)
    reference = integrate_chain(chain, friction, 15.0, inputs=inputs)
    stops, breaks = _events(exact)
    assert len(stops) == len(reference.stop_times) and len(breaks) == len(reference.break_times)
    np.testing.assert_allclose(stops, reference.stop_times, rtol=0, atol=1e-6)
    np.testing.assert_allclose(breaks, reference.break_times, rtol=0, atol=1e-6)


def test_regularised_friction_with_inputs_matches_an_independent_solve_ivp():
    """A regularised (non-sticking) tanh law: integrated per segment; against solve_ivp of
    the 1-node ODE written out here (x' = w - phi(t), J w' = -K x - c (w - phi) -
    W(t) R mu(|w|) tanh(w / eps)) with the knots as breakpoints, DOP853 rtol 1e-11. The
    solver's rtol 1e-9 over 30 s: states agree to 1e-6 of their scale."""
    chain, friction = _tang_chain(1)
    law = FrictionLaw("tanh", 0.8, 0.5, reference_speed=1.0, regularisation=0.05)
    solution = simulate_driven(chain, BitFriction(law, friction.normal_torque), 30.0, inputs=BOTH)
    J, K, c = chain.inertias[0], chain.stiffnesses[0], chain.spring_damping[0]

    def rhs(t, y):
        phi, normal = BOTH.speed(t, 0.0), BOTH.normal_torque(t, 0.0)
        return [y[1] - phi, (-K * y[0] - c * (y[1] - phi) - law.regularised_torque(y[1], normal)) / J]

    y, out = np.zeros(2), []
    for a, b in ((0.0, 10.0), (10.0, 20.0), (20.0, 30.0)):
        sol = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=1e-11, atol=1e-11, dense_output=True)
        y = sol.y[:, -1]
        out.append(sol)
    t = np.linspace(0.5, 29.5, 59)
    ref = np.column_stack([out[min(int(s // 10), 2)].sol(s) for s in t]).T
    got = solution.states(t)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-6 * np.max(np.abs(ref)))
    assert [ph.outcome for ph in solution.phases] == ["knot", "knot", "horizon"]
