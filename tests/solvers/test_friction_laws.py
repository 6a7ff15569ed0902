"""The solvers run any friction law of the protocol (stickslip.physics.friction): registered,
smooth (Ritto-type) and user laws, on the chain solver and the wave string.

References: event times of the code at commit 3078044 (the former string-dispatched
``FrictionLaw``); an independent solve_ivp of the 1-DOF Ritto pendulum written here; the
solve_ivp oracle (stickslip.testing.reference.integrate_chain) for a law registered in the
test; the built-in Stribeck law for a user callable that reproduces it; lumped chains of
30 and 60 elements for the distributed model.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from stickslip.config.casefile import load_case
from stickslip.models import build_model
from stickslip.physics.friction import CallableFriction, FrictionLaw, friction_law, register_friction_law
from stickslip.physics.friction import base as friction_base
from stickslip.physics.friction.base import StaticLimitLaw
from stickslip.solvers.events import BitFriction, simulate_chain
from stickslip.systems.chain import Chain
from stickslip.testing.reference import integrate_chain

# two-node chain (table at 5 rad/s), bit load 1.2e4 N m, 20 s from rest
TWO_NODES = Chain((124.7, 50.0), (335.6, 900.0), (0.0, 5.0), (40.9, 2.0), rotary_speed=5.0)
LOAD = 1.2e4

# event times of FrictionLaw("stribeck", 0.8, 0.5, decay=0.9, reference_speed=2.0) on
# TWO_NODES, computed with the code at commit 3078044 (before the protocol): bit-identical
# (float.hex) to the refactored solver on the development machine with the scipy of then.
# They are DOP853 runs at rtol 1e-9, so another scipy's DOP853 (its step control) may move
# them within that error: scipy 1.17.1 moved three by up to 2.6e-10 s (measured)
STRIBECK_3078044 = [
    7.8448609539433045,
    10.214301831208227,
    14.198215831249097,
    15.340592921684607,
    15.476475565659124,
    16.339765285437622,
    18.865087259546584,
    19.746502638897073,
    20.0,
]
TANH_3078044 = [7.8448609539433045, 10.281336556346563, 14.19604709703728, 16.346876638211413, 20.0]


def _tang_pendulum_chain():
    case = load_case("tang2017")
    p = case.pendulum()
    chain = Chain((p.inertia,), (p.stiffness,), (0.0,), (p.damping,), rotary_speed=p.rotary_speed)
    return case, p, chain


def test_classic_laws_keep_their_event_times():
    """The solve_ivp path (method DOP853, the default before the modal integrator) and the
    default modal integrator (issue #10) agree with the pinned times to 1e-8 s and with the
    truth (DOP853 at rtol 1e-13, which LSODA at 1e-12 confirms in tests/solvers/test_modal.py)
    to 5e-9 s: all carry their rtol = 1e-9 error (up to 3.8e-9 s for the DOP853 pins,
    3.0e-9 s for the modal run). A pin to round-off (1e-13) failed on a new scipy's DOP853,
    which is free to move within its tolerance; the bit-identity of the refactor was checked
    once, at 3078044."""
    for name, expected in (("stribeck", STRIBECK_3078044), ("tanh", TANH_3078044)):
        law = FrictionLaw(name, 0.8, 0.5, decay=0.9, reference_speed=2.0)
        truth = simulate_chain(TWO_NODES, BitFriction(law, LOAD), 20.0, rtol=1e-13, atol=1e-14, method="DOP853")
        truth = [ph.end for ph in truth.phases]
        assert truth == pytest.approx(expected, rel=0, abs=5e-9)
        dop853 = [ph.end for ph in simulate_chain(TWO_NODES, BitFriction(law, LOAD), 20.0, method="DOP853").phases]
        assert dop853 == pytest.approx(expected, rel=0, abs=1e-8)
        assert dop853 == pytest.approx(truth, rel=0, abs=5e-9)
        modal = [ph.end for ph in simulate_chain(TWO_NODES, BitFriction(law, LOAD), 20.0).phases]
        assert modal == pytest.approx(expected, rel=0, abs=1e-8)
        assert modal == pytest.approx(truth, rel=0, abs=5e-9)


def test_ritto_pendulum_agrees_with_an_independent_solve_ivp():
    """The Table 1 pendulum (absolute damping) with the Ritto law (issue #9's values, WOB
    160 kN): J th'' = K (phi t - th) - c th' - W a (tanh(a1 th') + a2 th' / (1 + a3 th'^2)),
    from rest, integrated here by DOP853 at rtol = atol = 1e-12. The bit swings between
    ~0 and 37 rad/s (a smooth stick-slip cycle, no true sticking). At the solver's step
    ends (the modal integrator's states, default rtol 1e-9) the speeds agree to 2e-5 rad/s (5e-7
    of the swing; measured 2.6e-6); the sample() series in between adds the cubic Hermite
    interpolation over the T_1/2000 record grid, where the bit's time constant near rest
    J / (W a (a1 + a2)) = 3 ms is close to the 1.9 ms grid step: measured 4.2e-5 rad/s,
    allowed 2e-4 (5e-6 of the swing)."""
    case, p, chain = _tang_pendulum_chain()
    law = friction_law("ritto", equivalent_radius=case.equivalent_radius)
    sol = simulate_chain(chain, BitFriction(law, case.wob * case.equivalent_radius), 15.0)
    assert [ph.kind for ph in sol.phases] == ["smooth"]
    J, K, c, phi, W = p.inertia, p.stiffness, p.damping, p.rotary_speed, case.wob

    def rhs(t, z):
        theta, w = z
        bit = W * 0.024 * (np.tanh(1.91 * w) + 8.5 * w / (1.0 + 5.47 * w * w))
        return [w, (K * (phi * t - theta) - c * w - bit) / J]

    ref = solve_ivp(rhs, (0.0, 15.0), [0.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    dense = sol.phases[0].dense
    assert np.max(np.abs(dense(dense.times)[1] - ref.sol(dense.times)[1])) < 2e-5  # the step-end states
    t = np.linspace(0.0, 15.0, 1501)
    s = sol.sample(t)
    r = ref.sol(t)
    assert 30.0 < s["bit_speed"].max() < 45.0 and s["bit_speed"].min() < 0.5
    assert np.max(np.abs(s["bit_speed"] - r[1])) < 2e-4
    assert not s["stuck"].any()
    published = W * 0.024 * (np.tanh(1.91 * s["bit_speed"]) + 8.5 * s["bit_speed"] / (1 + 5.47 * s["bit_speed"] ** 2))
    assert np.allclose(s["friction_torque"], published, rtol=1e-14, atol=1e-9)


def test_a_smooth_user_law_runs_like_the_ritto_law():
    """The Ritto torque written as a user callable (signed mu(w), no static limit) gives the
    same chain run to the integrator's tolerance: the integrands differ by the round-off of
    a / R_bar, which changes DOP853's step choices, so the runs differ by the integration
    error (rtol 1e-9) carried along the cycle: measured 1.1e-6 rad/s over 10 s on a ~30 rad/s
    swing, allowed 2e-5 (the record-point bound against solve_ivp above)."""
    case, _, chain = _tang_pendulum_chain()
    law = friction_law("ritto", equivalent_radius=case.equivalent_radius)
    scale = 0.024 / case.equivalent_radius
    user = CallableFriction(lambda w: scale * (np.tanh(1.91 * w) + 8.5 * w / (1.0 + 5.47 * w**2)))
    normal = case.wob * case.equivalent_radius
    t = np.linspace(0.0, 10.0, 1001)
    a = simulate_chain(chain, BitFriction(law, normal), 10.0).sample(t)["bit_speed"]
    b = simulate_chain(chain, BitFriction(user, normal), 10.0).sample(t)["bit_speed"]
    assert np.max(np.abs(a - b)) < 2e-5


def test_a_user_stribeck_callable_matches_the_builtin_stribeck():
    """CallableFriction with the Stribeck formula and a static limit runs the same phases as
    the built-in law: the slip right-hand sides are equal numbers (same expression), so the
    event times agree to round-off (allowed 1e-9 s; measured 0)."""
    builtin = FrictionLaw("stribeck", 0.8, 0.5, decay=0.9, reference_speed=2.0)
    user = CallableFriction(lambda w: 0.5 + 0.3 * np.exp(-0.9 * w / 2.0), mu_static=0.8)
    a = simulate_chain(TWO_NODES, BitFriction(builtin, LOAD), 20.0)
    b = simulate_chain(TWO_NODES, BitFriction(user, LOAD), 20.0)
    assert [ph.kind for ph in a.phases] == [ph.kind for ph in b.phases]
    assert np.max(np.abs(np.array([ph.end for ph in a.phases]) - [ph.end for ph in b.phases])) < 1e-9


def test_a_user_law_with_a_static_limit_sticks_truly():
    """Break-away at mu_s = 0.8, then a user weakening mu(|w|) = 0.45 + 0.3 / (1 + |w|): the
    bit speed is exactly 0 in every stick phase, and stick phases last (not a smooth dip)."""
    user = CallableFriction(lambda w: 0.45 + 0.3 / (1.0 + w), mu_static=0.8)
    sol = simulate_chain(TWO_NODES, BitFriction(user, LOAD), 20.0)
    sticks = [ph for ph in sol.phases if ph.kind == "stick"]
    assert len(sticks) >= 2 and all(ph.duration > 0.1 for ph in sticks)
    for ph in sticks:
        t = np.linspace(ph.start, ph.end, 50, endpoint=False)
        s = sol.sample(t)
        assert np.all(s["bit_speed"] == 0.0) and np.all(s["stuck"])


@dataclasses.dataclass(frozen=True)
class _Hyperbolic(StaticLimitLaw):
    """A law defined only in this test: mu = mu_k + (mu_s - mu_k) / (1 + |w| / v)."""

    mu_static: float = 0.8
    mu_kinetic: float = 0.5
    speed: float = 1.0
    regularisation: float = 0.0
    name = "hyperbolic"

    def coefficient(self, speed):
        w = np.abs(np.asarray(speed, dtype=float))
        return self.mu_kinetic + (self.mu_static - self.mu_kinetic) / (1.0 + w / self.speed)

    def slope(self, speed):
        w = np.abs(np.asarray(speed, dtype=float))
        return -(self.mu_static - self.mu_kinetic) / self.speed / (1.0 + w / self.speed) ** 2


@pytest.fixture
def hyperbolic():
    register_friction_law(
        "hyperbolic",
        _Hyperbolic,
        [("mu_static", None, 0.8), ("mu_kinetic", None, 0.5), ("speed", "bit_speed", 1.0)],
    )
    yield friction_law("hyperbolic", speed=1.5)
    friction_base._REGISTRY.pop("hyperbolic", None)


def test_a_law_registered_in_a_test_runs_in_the_chain_solver(hyperbolic):
    """One class + one register call: simulate_chain runs it, and its stick/slip event times
    agree with the solve_ivp oracle (integrate_chain, LSODA at 1e-10) to 1e-6 s, the
    oracle's event location at its tolerance (the events of test_chain_solver.py)."""
    friction = BitFriction(hyperbolic, LOAD)
    sol = simulate_chain(TWO_NODES, friction, 20.0)
    ref = integrate_chain(TWO_NODES, friction, 20.0)
    stops = [ph.end for ph in sol.phases if ph.outcome == "stop"]
    breaks = [ph.end for ph in sol.phases if ph.outcome == "break-away"]
    assert len(stops) >= 2 and len(stops) == len(ref.stop_times) and len(breaks) == len(ref.break_times)
    assert np.max(np.abs(np.array(stops) - ref.stop_times)) < 1e-6
    assert np.max(np.abs(np.array(breaks) - ref.break_times)) < 1e-6


def _wave_string(law_for, bha):
    case = load_case("tang2017", ["model.kind=distributed", f"model.bha={bha}", "model.element_length=20"])
    ws = build_model(case).wave_string()
    normal = case.wob * case.equivalent_radius
    return case, dataclasses.replace(ws, friction=BitFriction(law_for(case), normal))


@pytest.mark.parametrize("bha", ["rigid", "discretised"])
def test_wave_string_runs_the_ritto_law_and_a_user_law(bha):
    """The distributed model with a smooth law: one ``smooth`` phase, never stuck; with a
    massless bit (discretised BHA) the bit balance d - (Z + c_b) W = T(W) holds to the
    Newton tolerance (1e-13 relative; allowed 1e-9 of the torque); the same torque as a
    user callable gives the same run (Newton to 1e-13: allowed 1e-9 rad/s)."""
    case, ws = _wave_string(lambda c: friction_law("ritto", equivalent_radius=c.equivalent_radius), bha)
    run = ws.simulate(10.0, "rest")
    assert [ph.kind for ph in run.phases] == ["smooth"] and not run.stuck_series.any()
    assert np.all(np.isfinite(run.bit_speed)) and run.bit_speed.max() > ws.rotary_speed
    law, normal = ws.friction.law, ws.friction.normal_torque
    if ws.bit_inertia == 0.0:
        balance = run.bit_torque - ws.bit_damping * run.bit_speed - law.torque(run.bit_speed, normal)
        assert np.max(np.abs(balance)) < 1e-9 * np.max(np.abs(run.bit_torque))
    scale = law.scale
    _, user_ws = _wave_string(
        lambda c: CallableFriction(lambda w: scale * (np.tanh(1.91 * w) + 8.5 * w / (1.0 + 5.47 * w**2))), bha
    )
    user = user_ws.simulate(10.0, "rest")
    assert np.max(np.abs(user.bit_speed - run.bit_speed)) < 1e-9


def test_wave_string_with_the_ritto_law_matches_refined_lumped_chains():
    """Independent methods on one string (rigid BHA, Ritto bit, 8 s from rest): the wave
    model (5 m cells) against lumped chains of 30 and 60 elements by the chain solver. The
    RMS bit-speed difference halves as the chain is refined (measured 0.85 -> 0.46 rad/s,
    120 elements 0.22) on a swing of ~29 rad/s: the chain converges to the wave model."""
    case = load_case("tang2017", ["model.bha=rigid", "damping.string_ratio=0"])  # both lossless along the string
    law = friction_law("ritto", equivalent_radius=case.equivalent_radius)
    friction = BitFriction(law, case.wob * case.equivalent_radius)
    ws = dataclasses.replace(
        build_model(case.replace(model="distributed", element_length=5.0)).wave_string(), friction=friction
    )
    wave = ws.simulate(8.0, "rest")
    t = np.linspace(0.0, 8.0, 801)
    w_wave = np.interp(t, wave.time, wave.bit_speed)
    rms = []
    for n in (30, 60):
        chain = build_model(case.replace(model="lumped", elements=n)).chain()
        w_chain = simulate_chain(chain, friction, 8.0).sample(t)["bit_speed"]
        rms.append(float(np.sqrt(np.mean((w_chain - w_wave) ** 2))))
    assert rms[1] < 0.65 * rms[0]
    assert rms[1] < 0.03 * np.max(w_wave)


def test_wave_string_regularised_law_no_longer_sticks():
    """A regularised classic law (eps > 0: no static limit) takes the smooth path in the
    wave string as it does in the chain solver (at 3078044 the wave string ignored eps
    and stuck truly)."""
    _, ws = _wave_string(lambda c: FrictionLaw("stribeck", 0.8, 0.5, 1.0, 2.0, regularisation=0.05), "rigid")
    run = ws.simulate(10.0, "rest")
    assert [ph.kind for ph in run.phases] == ["smooth"] and not run.stuck_series.any()
    moving = run.time > 1.5  # the first wave reaches the bit after ~0.9 s
    assert np.count_nonzero(run.bit_speed[moving] == 0.0) == 0


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    nodes=st.integers(1, 3),
    J=st.floats(50.0, 500.0),
    K=st.floats(100.0, 2000.0),
    zeta=st.floats(0.02, 0.5),
    phi=st.floats(2.0, 15.0),
    load=st.floats(5e2, 5e3),
    arm=st.floats(0.005, 0.05),
    alpha1=st.floats(0.5, 4.0),
    alpha2=st.floats(0.0, 10.0),
    alpha3=st.floats(0.5, 10.0),
)
def test_random_ritto_chains_agree_with_solve_ivp(nodes, J, K, zeta, phi, load, arm, alpha1, alpha2, alpha3):
    """Random 1-3 node chains with random Ritto coefficients: the chain solver's smooth run
    (DOP853, rtol 1e-9) and the solve_ivp oracle (integrate_chain's smooth branch, LSODA at
    1e-10) end in the same state after 3 first-mode periods: measured within 1.4e-9 of the
    speed scale and 6e-11 of the angle scale (12 random draws); allowed 1e-7, the
    integrators' tolerances with room for their growth along a velocity-weakening cycle."""
    law = friction_law("ritto", equivalent_radius=0.072, torque_arm=arm, alpha1=alpha1, alpha2=alpha2, alpha3=alpha3)
    damping = 2.0 * zeta * math.sqrt(K * J)
    chain = Chain((J,) * nodes, (K * nodes,) * nodes, (damping,) * nodes, (0.0,) * nodes, rotary_speed=phi)
    friction = BitFriction(law, load)
    duration = 3.0 * 2.0 * math.pi / chain.natural_frequencies(1)[0][0]
    sol = simulate_chain(chain, friction, duration)
    ref = integrate_chain(chain, friction, duration)
    end = sol.states(np.array([duration]))[0]
    speeds = sol.sample(np.linspace(0.0, duration, 200))["bit_speed"]
    speed_scale = max(phi, float(np.max(np.abs(speeds))))
    angle_scale = speed_scale * duration
    m = chain.size
    assert np.max(np.abs(end[m:] - ref.final_state[m:])) < 1e-7 * speed_scale
    assert np.max(np.abs(end[:m] - ref.final_state[:m])) < 1e-7 * angle_scale
