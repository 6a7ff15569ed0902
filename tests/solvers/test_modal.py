"""The modal exponential integrator of slip phases with speed-dependent bit friction
(solvers/modal.py), checked against independent methods."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from stickslip.config.casefile import load_case
from stickslip.models import bit_friction, build_model
from stickslip.physics.friction import CallableFriction, FrictionLaw
from stickslip.solvers.events import BitFriction, simulate_chain
from stickslip.solvers.modal import ModalSamples, phi_functions
from stickslip.systems.chain import Chain, release_state
from stickslip.testing.reference import integrate_chain

TWO_NODES = Chain((124.7, 50.0), (335.6, 900.0), (0.0, 5.0), (40.9, 2.0), rotary_speed=5.0)
LOAD = 1.2e4


def _phi_by_quadrature(k: int, z: complex) -> complex:
    """phi_k(z) = int_0^1 e^{(1 - t) z} t^{k-1} / (k-1)! dt (the definition), by quad."""
    if k == 0:
        return complex(np.exp(z))

    def part(t, which):
        value = np.exp((1 - t) * z) * t ** (k - 1) / math.factorial(k - 1)
        return value.real if which == 0 else value.imag

    re = quad(part, 0.0, 1.0, args=(0,), epsabs=0.0, epsrel=1e-13, limit=200)[0]
    im = quad(part, 0.0, 1.0, args=(1,), epsabs=0.0, epsrel=1e-13, limit=200)[0]
    return complex(re, im)


@settings(max_examples=20, deadline=None)
@given(st.complex_numbers(max_magnitude=40.0, allow_nan=False, allow_infinity=False).filter(lambda z: z.real < 5.0))
def test_phi_functions_match_their_integral_definition(z):
    """phi_0..phi_4 by the series/recurrence of solvers/modal.py against adaptive
    quadrature of the integral definition (Hochbruck & Ostermann 2010, eq. 2.10), over
    random z including |z| ~ 1 (where the two formulas meet) and stiff Re z << 0: agreement
    to 1e-11 relative (quadrature's 1e-13 and the recurrence's loss near |z| = 1)."""
    phis = phi_functions(np.array([z]))
    for k in range(5):
        exact = _phi_by_quadrature(k, z)
        assert abs(phis[k][0] - exact) <= 1e-11 * max(abs(exact), 1e-300), (k, z)


def test_phi_functions_at_zero_and_the_boundary():
    phis = phi_functions(np.array([0.0, 1.0 - 1e-12, 1.0 + 1e-12, -1e-9]))
    for k in range(5):
        assert phis[k][0] == pytest.approx(1.0 / math.factorial(k), rel=1e-15)
        assert phis[k][1] == pytest.approx(phis[k][2], rel=1e-10)  # continuous across |z| = 1


def test_constant_friction_is_exact():
    """With a constant slip coefficient the cubic input is exact, so the modal integrator
    is exact: a user law mu = 0.5 (not flagged piecewise linear, so it is integrated) gives
    the Coulomb law's event times from the exact solver (roots of exponential sums), to
    1e-10 s over 20 s (the integrator's round-off and the stop search's 1e-14 s)."""
    user = CallableFriction(lambda w: 0.5 + 0.0 * w, mu_static=0.8, slope=lambda w: 0.0 * w)
    coulomb = FrictionLaw("coulomb", 0.8, 0.5)
    a = simulate_chain(TWO_NODES, BitFriction(user, LOAD), 20.0)
    b = simulate_chain(TWO_NODES, BitFriction(coulomb, LOAD), 20.0)
    assert [ph.kind for ph in a.phases] == [ph.kind for ph in b.phases]
    assert np.allclose([ph.end for ph in a.phases], [ph.end for ph in b.phases], rtol=0, atol=1e-10)


@pytest.mark.parametrize("law", ["stribeck", "tanh"])
def test_two_nodes_agree_with_lsoda(law):
    """TWO_NODES with a velocity-weakening law, 20 s from rest: every event time agrees with
    the independent LSODA reference at rtol = atol = 1e-12 to 5e-9 s. The reference is
    within ~1e-12 s of DOP853 at rtol 1e-13 (and of our own rtol 1e-13 run); ours at the
    default rtol = 1e-9 is off by a few rtol seconds (measured 3.0e-9 s on Stribeck)."""
    friction = BitFriction(FrictionLaw(law, 0.8, 0.5, decay=0.9, reference_speed=2.0), LOAD)
    ours = simulate_chain(TWO_NODES, friction, 20.0)
    ref = integrate_chain(TWO_NODES, friction, 20.0, method="LSODA", rtol=1e-12, atol=1e-12)
    stops = [ph.end for ph in ours.phases if ph.outcome == "stop"]
    breaks = [ph.end for ph in ours.phases if ph.outcome == "break-away"]
    assert np.allclose(stops, ref.stop_times, rtol=0, atol=5e-9)
    assert np.allclose(breaks, ref.break_times, rtol=0, atol=5e-9)
    # tight: within LSODA's own error (1.2e-10 s by 20 s) and 1e-11 s of DOP853 at rtol 1e-13
    tight = [ph.end for ph in simulate_chain(TWO_NODES, friction, 20.0, rtol=1e-13).phases]
    dop = [ph.end for ph in simulate_chain(TWO_NODES, friction, 20.0, rtol=1e-13, atol=1e-14, method="DOP853").phases]
    assert np.allclose(tight, dop, rtol=0, atol=1e-11)
    assert np.allclose([t for t, ph in zip(tight, ours.phases) if ph.outcome == "stop"], ref.stop_times, atol=2e-10)


def test_a_long_chain_agrees_with_lsoda_and_converges_with_rtol():
    """Table 1 string, 40 elements, rigid BHA, Stribeck: the event times approach the LSODA
    reference (rtol 1e-12) as rtol falls -- the error about 5 x rtol in seconds (the
    torque defect per step is bounded by rtol W R; the Hermite step is fourth order)."""
    case = load_case(
        "tang2017", ["friction.law=stribeck", "friction.reference_speed=2", "model.bha=rigid", "model.elements=40"]
    )
    chain = build_model(case.replace(model="lumped")).chain()
    friction = bit_friction(case)
    y0 = release_state(chain, friction.break_away_torque)
    ref = integrate_chain(chain, friction, 12.0, y0, method="LSODA", rtol=1e-12, atol=1e-12)
    expected = np.sort(np.concatenate([ref.stop_times, ref.break_times]))
    errors = []
    for rtol in (1e-6, 1e-8, 1e-10):
        run = simulate_chain(chain, friction, 12.0, y0, rtol=rtol)
        times = np.array([ph.end for ph in run.phases if ph.outcome in ("stop", "break-away")])
        assert len(times) == len(expected)
        errors.append(np.max(np.abs(times - expected)))
    assert errors[2] < 1e-8
    assert errors[0] > errors[1] > errors[2] or errors[1] < 1e-9


def test_samples_replay_matches_the_kept_columns():
    """The full state rebuilt by replaying the steps equals the kept columns at the step
    ends (same arithmetic up to the products' order: 1e-9 of the state scale) and between
    them (cubic Hermite on exact end values and slopes: within 1e-6 of the scale)."""
    case = load_case("tang2017", ["friction.law=stribeck", "friction.reference_speed=2", "model.elements=20"])
    chain = build_model(case.replace(model="lumped")).chain()
    friction = bit_friction(case)
    run = simulate_chain(chain, friction, 8.0, release_state(chain, friction.break_away_torque))
    slip = next(ph for ph in run.phases if ph.kind == "slip" and isinstance(ph.dense, ModalSamples))
    samples = slip.dense
    nodes = samples.times[1:-1]
    full = samples(nodes)[samples.keep].T
    scale = np.max(np.abs(full))
    assert np.allclose(full, samples.columns(nodes), rtol=0, atol=1e-9 * scale)
    mids = 0.5 * (samples.times[1:] + samples.times[:-1])
    assert np.allclose(samples(mids)[samples.keep].T, samples.columns(mids), rtol=0, atol=1e-6 * scale)
    # the run's samples use the kept columns; the full states agree with them
    t = np.linspace(slip.start, slip.end, 57)
    sampled = run.sample(t)
    assert np.allclose(run.states(t)[:, chain.size + chain.bit], sampled["bit_speed"], rtol=0, atol=1e-6 * scale)


def test_smooth_law_runs_modal_and_agrees_with_lsoda():
    """A regularised law (no sticking, one phase): the bit speed over 4 s agrees with the
    solve_ivp DOP853 run of the whole state (rtol 1e-11) to 1e-5 rad/s on a ~5 rad/s swing."""
    friction = BitFriction(FrictionLaw("stribeck", 0.8, 0.5, decay=0.9, reference_speed=2.0, regularisation=0.5), LOAD)
    ours = simulate_chain(TWO_NODES, friction, 4.0, method="modal")  # auto keeps DOP853 for smooth laws
    ref = simulate_chain(TWO_NODES, friction, 4.0, rtol=1e-11, atol=1e-12, method="DOP853")
    assert ours.phases[0].kind == "smooth" and isinstance(ours.phases[0].dense, ModalSamples)
    t = np.linspace(0.0, 4.0, 41)
    assert np.allclose(ours.sample(t)["bit_speed"], ref.sample(t)["bit_speed"], rtol=0, atol=1e-5)


def test_unknown_method_is_refused():
    from stickslip.errors import InputError

    friction = BitFriction(FrictionLaw("stribeck", 0.8, 0.5), LOAD)
    with pytest.raises(InputError):
        simulate_chain(TWO_NODES, friction, 1.0, method="euler")


@pytest.mark.parametrize("law", ["stribeck", "tanh"])
def test_compiled_loop_takes_the_interpreted_loops_steps(law, monkeypatch):
    """The compiled slip loop (solvers/modal_steps.py) is the interpreted one of
    solvers/modal.py in numba: on the Table 1 string (20 elements, two stick-slip cycles)
    both take the same number of steps and find the same stops and break-aways to 1e-11 s
    (the same arithmetic but for the order of the modal sums: round-off, ~1e-14 s measured,
    amplified by nothing worse than the stop search's 1e-14 s tolerance)."""
    import stickslip.solvers.events as events

    case = load_case("tang2017", [f"friction.law={law}", "friction.reference_speed=2", "model.elements=20"])
    chain = build_model(case.replace(model="lumped")).chain()
    friction = bit_friction(case)
    y0 = release_state(chain, friction.break_away_torque)
    compiled = simulate_chain(chain, friction, 12.0, y0)
    assert any(isinstance(ph.dense, ModalSamples) and ph.dense.slip.law is not None for ph in compiled.phases)
    monkeypatch.setattr(events, "_compiled_law", lambda *args: None)
    interpreted = simulate_chain(chain, friction, 12.0, y0)
    assert [ph.outcome for ph in compiled.phases] == [ph.outcome for ph in interpreted.phases]
    assert [ph.dense.steps for ph in compiled.phases if ph.dense is not None] == [
        ph.dense.steps for ph in interpreted.phases if ph.dense is not None
    ]
    ends = np.array([[a.end, b.end] for a, b in zip(compiled.phases, interpreted.phases)])
    assert np.max(np.abs(ends[:, 0] - ends[:, 1])) < 1e-11
    t = np.linspace(0.0, 12.0, 601)
    assert np.allclose(compiled.sample(t)["bit_speed"], interpreted.sample(t)["bit_speed"], rtol=0, atol=1e-9)
