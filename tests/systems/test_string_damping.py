"""Along-string damping of the lumped chain: stiffness-proportional dashpots, viscous mud
drag per metre, and the modal damping ratios the damped chain reports."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.config.casefile import case_from_dict, case_to_dict, load_case
from stickslip.config.schema import case_schema
from stickslip.errors import InputError
from stickslip.models import build_model
from stickslip.models.base import bit_friction
from stickslip.physics.geometry import DrillString, Section
from stickslip.solvers.events import simulate_chain
from stickslip.systems.chain import Chain, Discretisation, chain_from_sections, release_state, viscous_node_damping


def _lumped(extra=(), elements=30):
    return load_case("tang2017", [f"model.elements={elements}", "model.kind=lumped", *extra])


@settings(max_examples=25, deadline=None)
@given(
    n=st.integers(1, 12),
    beta=st.floats(1e-5, 0.2),
    seed=st.integers(0, 2**31 - 1),
)
def test_stiffness_proportional_ratio_is_beta_omega_over_two(n, beta, seed):
    """C = beta K leaves the undamped modes as modes and damps mode n by beta omega_n / 2
    (classical Rayleigh damping, e.g. Chopra, Dynamics of Structures, sec. 11.4): the
    complex eigenvalues of the damped chain give that ratio to 1e-9 (eigenvalue round-off),
    for random chains, including overdamped modes (zeta >= 1 at high omega_n)."""
    rng = np.random.default_rng(seed)
    J = rng.uniform(1.0, 100.0, n)
    K = rng.uniform(10.0, 1e4, n)
    chain = Chain(tuple(J), tuple(K), tuple(beta * K))
    omega_0 = Chain(tuple(J), tuple(K)).natural_frequencies()[0]
    expected = beta * omega_0 / 2.0
    under = expected < 1.0 - 1e-6  # proportional damping: the underdamped modes are the lowest
    omega, zeta = chain.modal_damping()
    assert len(zeta) == n
    k = int(under.sum())
    assert np.allclose(zeta[:k], expected[:k], rtol=1e-7, atol=1e-12)
    assert np.allclose(omega[:k], omega_0[:k], rtol=1e-7)
    assert np.all(np.isinf(zeta[k:])) and np.all(np.isnan(omega[k:]))


def test_uniform_viscous_drag_is_mass_proportional():
    """A uniform section with mud drag c_v per metre: the lumped drag c_v l sits where the
    inertia rho I_p l sits, so C = (c_v / (rho I_p)) M and mode n has zeta = alpha / (2 omega_n)
    exactly, alpha = c_v / (rho I_p) (mass-proportional damping, Chopra sec. 11.4)."""
    c_v = 0.8
    pipe = Section("pipe", 3000.0, 0.127, 0.1086, viscous_damping=c_v)
    disc = Discretisation(elements=40)
    J, K, table_share = chain_from_sections([pipe], [False], disc)
    drag, table_drag = viscous_node_damping([pipe], [False], disc)
    assert math.isclose(sum(drag) + table_drag, c_v * pipe.length, rel_tol=1e-12)
    alpha = c_v / (pipe.density * pipe.polar_moment_of_area)
    assert np.allclose(np.array(drag) / np.array(J), alpha, rtol=1e-12)
    omega, zeta = Chain(tuple(J), tuple(K), (), tuple(drag)).modal_damping(6)
    assert np.allclose(zeta, alpha / (2.0 * omega), rtol=1e-8)


def test_rigid_bha_drag_goes_on_the_bit():
    """With a rigid BHA the BHA's whole drag c_v L is on the bit node."""
    pipe = Section("pipe", 1000.0, 0.127, 0.1086, viscous_damping=0.5)
    bha = Section("bha", 200.0, 0.2, 0.07, viscous_damping=2.0)
    drag, table = viscous_node_damping([pipe, bha], [False, True], Discretisation(elements=10, bha="rigid"))
    assert math.isclose(drag[-1], 2.0 * 200.0 + 0.5 * 100.0 / 2.0, rel_tol=1e-12)
    assert math.isclose(sum(drag) + table, 0.5 * 1000.0 + 2.0 * 200.0, rel_tol=1e-12)


def test_lossless_option_reproduces_the_undamped_string_chain():
    """string_ratio = 0 is the chain before along-string damping existed: built here
    independently (bit damper c = 2 zeta sqrt(K_D J) on the bit, no spring dashpots; the
    discretised BHA's bit node carries the bit body, a steel cylinder of radius R_B and length
    2 R_B: pi rho R_B^5, physics.bit), it is equal field by field, and the run from the
    release state is the same bit for bit."""
    case = _lumped(["damping.string_ratio=0"])
    model = build_model(case)
    body = math.pi * 7850.0 * case.bit_radius**5
    J, K, _ = chain_from_sections(case.string.sections, case.string.bha_flags, Discretisation(elements=30), body)
    n = len(J)
    independent = Chain(
        tuple(J), tuple(K), (0.0,) * n, (0.0,) * (n - 1) + (case.damping,), rotary_speed=case.rotary_speed
    )
    assert model.chain() == independent
    friction = bit_friction(case)
    y0 = release_state(independent, friction.break_away_torque)
    times = np.linspace(0.0, 8.0, 401)
    ours = model.simulate(8.0).sample(times)["bit_speed"]
    theirs = simulate_chain(independent, friction, 8.0, y0).sample(times)["bit_speed"]
    assert np.array_equal(ours, theirs)


def test_default_string_damping_damps_higher_modes_and_leaves_mode_one():
    """Default 5 % at 100 rad/s on Table 1 (lumped 50): each mode gains beta omega_n / 2
    over the lossless chain to first order in the small added damping (modes 1-5 here are
    below 15 rad/s, so the gain is <= 0.0036 and the bit damper's share is unchanged to
    ~1e-4); mode 1 keeps the pendulum's order of damping."""
    lossless = build_model(_lumped(["damping.string_ratio=0"], 50)).modal_damping(5)
    damped_model = build_model(_lumped((), 50))
    omega = damped_model.natural_frequencies(5)
    damped = damped_model.modal_damping(5)
    beta = 2 * 0.05 / 100.0
    assert np.allclose(damped - lossless, beta * omega / 2.0, atol=2e-4)
    assert abs(damped[0] - lossless[0]) < 1e-3


def test_case_file_keys_read_write_and_refuse():
    data = {
        "bit": {"radius": 0.108},
        "friction": {"mu_static": 0.8, "mu_kinetic": 0.5},
        "operation": {"wob": 1.6e5, "rotary_speed": 100},
        "damping": {"ratio": 0.1, "string_ratio": 0.02, "string_frequency": "50 rad/s"},
        "sections": [{"length": 1000, "outer_diameter": 0.127, "inner_diameter": 0.1, "viscous_damping": 0.3}],
    }
    case = case_from_dict(data)
    assert case.string_damping_ratio == 0.02 and case.string_damping_frequency == 50.0
    assert case.string.sections[0].viscous_damping == 0.3
    back = case_to_dict(case)
    assert back["damping"]["string_ratio"] == 0.02
    assert back["sections"][0]["viscous_damping"] == 0.3
    assert case_from_dict(back) == case
    assert "string_ratio" not in case_to_dict(case.replace(string_damping_ratio=0.05)).get("damping", {})
    props = case_schema()["properties"]
    assert {"string_ratio", "string_frequency"} <= set(props["damping"]["properties"])
    with pytest.raises(InputError):
        case.replace(string_damping_ratio=-0.1)
    with pytest.raises(InputError):
        case.replace(string_damping_frequency=0.0)
    with pytest.raises(InputError):
        Section("p", 10.0, 0.1, 0.05, viscous_damping=-1.0)
    assert json.dumps(case_schema())  # still serialisable


def test_pendulum_ignores_string_damping():
    case = load_case("tang2017")
    a = build_model(case).simulate(10.0).sample(np.linspace(0, 10, 101))["bit_speed"]
    b = build_model(case.replace(string_damping_ratio=0.3)).simulate(10.0).sample(np.linspace(0, 10, 101))["bit_speed"]
    assert np.array_equal(a, b)


def test_drill_string_sections_keep_their_drag():
    s = DrillString((Section("a", 10.0, 0.1, 0.05, viscous_damping=1.5),))
    assert s.sections[0].viscous_damping == 1.5
