"""Lumped chains against an independent ODE reference with its own stick/slip logic
(stickslip.testing.chain_reference; issue #15 item 5). The reference assembles Newton's
law from plain numbers (not the package's Chain matrices) and decides stick and slip
itself, so agreement checks the physics, not only event finding."""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, given, settings
from hypothesis import strategies as st

import stickslip as ss
from stickslip import Section
from stickslip.models import build_model
from stickslip.physics.friction import FrictionLaw
from stickslip.physics.topdrive import TopDrive
from stickslip.solvers.events import BitFriction, simulate_chain
from stickslip.systems.chain import Chain, Discretisation, chain_from_sections, release_state
from stickslip.testing.chain_reference import ChainReference, lumped_from_sections, tang_pendulum_from_sections

ROOT = Path(__file__).resolve().parents[2]
# Table 1 of Tang et al. (2017): (length, D, d, density, G) from the table down
TABLE1 = [(2800.0, 0.127, 0.1086, 7850.0, 8e10), (200.0, 0.1651, 0.0572, 7850.0, 8e10)]


def test_navarro_lopez_4dof_against_the_reference():
    # Navarro-Lopez & Cortes (2007) Table 1 as in examples/navarro_lopez_4dof.toml, typed
    # here from the paper's parameters (motor table, three springs with parallel dampers,
    # bit damper, exponential Stribeck friction; R_bar = 0.155575 m), started at rest
    reference = ChainReference(
        [2782.25, 750.0, 471.9698],
        [698.063, 1080.0, 907.48],
        [139.6126, 190.0, 181.49],
        [0.0, 0.0, 50.0],
        59.5e3 * 0.155575,
        0.8,
        0.5,
        decay=0.9,
        reference_speed=1.0,
        motor_torque=6500.0,
        table_inertia=930.0,
        table_damping=425.0,
    )
    t, y = reference.simulate(150.0, np.zeros(8), mode=0, max_step=0.01)
    model = build_model(ss.load_case(str(ROOT / "examples" / "navarro_lopez_4dof.toml")))
    run = model.simulate(150.0)
    ours = np.array([p.start for p in run.phases if p.kind != "stick" and p.start > 0.0])
    theirs = reference.break_aways()
    # measured: the break-away times agree to 1e-8 s, the peak bit speed to 3e-6
    assert len(ours) == len(theirs) >= 15
    assert np.max(np.abs(ours - theirs)) < 1e-5
    period = float(np.mean(np.diff(theirs[-5:])))  # ~7.097 s: the paper's "about 7 s"
    assert model.summary(run).period == pytest.approx(period, rel=1e-4)  # a 1 % error fails
    window = t > 75.0
    assert model.summary(run).max_bit_speed == pytest.approx(y[-1][window].max(), rel=1e-4)


def _sustained(wob, duration=30.0):
    reference = tang_pendulum_from_sections(TABLE1, 0.108, wob, 0.8, 0.5, 0.1, 100.0)
    x0 = -reference.normal_torque * 0.8 / reference.stiffnesses[0]  # eq. (9): released at the static limit
    # max_step 4 ms (T_n / 1000): a slip that barely touches zero speed is not stepped over
    reference.simulate(duration, [x0, 0.0], mode=1, max_step=0.004)
    return any(s > duration / 2 for s in reference.stops())


def test_absolute_damping_critical_wob_by_an_independent_ode():
    # The package's exact onset (closed form) for absolute damping c*th': 145.79 kN. The
    # reference, bisected on "still sticking in the second half of a 30 s run", put it at
    # 145 795.4-145 796.9 N (this measurement); here: sustained stick-slip 1e-4
    # above the package's value and none 1e-4 below it (a 1 % error fails)
    critical = ss.load_case("tang2017").replace(damping_model="absolute").critical_wob()
    assert not _sustained(critical * (1.0 - 1e-4))
    assert _sustained(critical * (1.0 + 1e-4))


def test_reference_pendulum_from_sections_is_eqs_1_to_4():
    reference = tang_pendulum_from_sections(TABLE1, 0.108, 160e3, 0.8, 0.5, 0.1, 100.0)
    case = ss.load_case("tang2017")
    assert reference.inertias[0] == pytest.approx(case.equivalent_inertia, rel=1e-12)
    assert reference.stiffnesses[0] == pytest.approx(case.equivalent_stiffness, rel=1e-12)
    assert reference.normal_torque == pytest.approx(160e3 * 0.072, rel=1e-12)
    assert math.isclose(reference.rotary_speed, 100 * math.pi / 30)


EVENTS: list[int] = []  # stops per example (the draws are not all trivial: checked below)
NO_SHRINK = (Phase.explicit, Phase.reuse, Phase.generate)  # a failing draw is reported as drawn


# -- random sectioned chains: the package's discretisation and exact solver against the
# reference's own ODE, assembled from the plain section data -------------------------------
@st.composite
def sectioned_chains(draw):
    """1-3 sections of random length, diameters, density and shear modulus, each cut into
    1-3 elements of a common length l0 (lengths are multiples of l0, so the element counts
    are whole: ceil(L / l0) = n), random along-string and node dampers, a prescribed table
    or a motor table with its own damper, Coulomb friction at the bit."""
    l0 = draw(st.floats(150.0, 800.0))
    data, counts = [], []
    for _ in range(draw(st.integers(1, 3))):
        n = draw(st.integers(1, 3))
        outer = draw(st.floats(0.1, 0.22))
        data.append(
            (
                n * l0,
                outer,
                outer * draw(st.floats(0.3, 0.9)),
                draw(st.floats(7000, 8500)),
                draw(st.floats(7e10, 8.5e10)),
            )
        )
        counts.append(n)
    bit = draw(st.sampled_from([0.0, 5.0, 40.0]))
    beta = draw(st.sampled_from([0.0, 1e-3, 1e-2]))  # spring damper d_i = beta k_i [s]
    mus = draw(st.floats(0.5, 1.0))
    mu_k = mus * (1.0 - draw(st.floats(0.2, 0.6)))
    load = draw(st.floats(2e3, 2e4))
    phi = draw(st.floats(2.0, 12.0))
    motor = draw(st.booleans())
    table = (draw(st.floats(200.0, 2000.0)), draw(st.floats(50.0, 600.0)), draw(st.floats(0.2, 0.8))) if motor else None
    return data, counts, bit, beta, draw(st.floats(0.0, 30.0)), (mus, mu_k, load), phi, table


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow], phases=NO_SHRINK)
@given(sectioned_chains())
def test_random_sectioned_chains_agree_with_the_reference(drawn):
    """Random chains from sections (hypothesis): the stop and break-away times of the exact
    event solver (stickslip.solvers.events on stickslip.systems.chain's discretisation)
    agree with the reference ODE (DOP853 at rtol 1e-10, its own matrices-free Newton
    equations and stick/slip logic) to 1e-6 s: the reference's own error is ~1e-8 s. A 5 %
    stiffness or break-away error, or a flipped table-damper sign, moves them by far more."""
    data, counts, bit, beta, bit_damping, (mus, mu_k, load), phi, table = drawn
    sections = [Section(f"s{i}", L, D, d, rho, G) for i, (L, D, d, rho, G) in enumerate(data)]
    l0 = data[0][0] / counts[0]
    J, K, share = chain_from_sections(sections, [False] * len(sections), Discretisation(element_length=l0), bit)
    J_ref, K_ref, share_ref = lumped_from_sections(data, counts, bit)
    spring = [beta * k for k in K]
    node = [0.0] * (len(J) - 1) + [bit_damping]
    friction = BitFriction(FrictionLaw("coulomb", mus, mu_k), load)
    if table is None:
        top, motor_torque, table_inertia, table_damping = TopDrive(), None, 0.0, 0.0
    else:
        table_inertia, table_damping, fraction = table
        motor_torque = table_damping * phi + load * (mu_k + fraction * (mus - mu_k))
        top = TopDrive("motor", table_inertia + share, table_damping, motor_torque)
        table_inertia += share_ref
    chain = Chain(tuple(J), tuple(K), tuple(spring), tuple(node), top, phi)
    reference = ChainReference(
        J_ref,
        K_ref,
        [beta * k for k in K_ref],
        [0.0] * (len(J_ref) - 1) + [bit_damping],
        load,
        mus,
        mu_k,
        rotary_speed=phi,
        motor_torque=motor_torque,
        table_inertia=table_inertia,
        table_damping=table_damping,
    )
    period = 2 * math.pi / chain.natural_frequencies(1)[0][0]
    duration = 6 * period
    y0 = release_state(chain, friction.break_away_torque)
    exact = simulate_chain(chain, friction, duration, y0)
    reference.simulate(duration, y0, mode=1, max_step=period / 400)  # released: slipping forwards
    stops = np.array([ph.end for ph in exact.phases if ph.kind == "slip" and ph.outcome == "stop"])
    breaks = np.array([ph.end for ph in exact.phases if ph.kind == "stick" and ph.outcome == "break-away"])
    # grazing contacts (the bit speed touching zero for < 1 ms) are seen by one method only
    assume(all(b - a > 1e-3 for a, b in zip(stops, breaks)))
    theirs_stops, theirs_breaks = reference.stops(), reference.break_aways()
    for ours, theirs in ((stops, theirs_stops), (breaks, theirs_breaks)):
        ours, theirs = ours[ours < duration - 1e-6], theirs[theirs < duration - 1e-6]
        n = min(6, len(ours), len(theirs))
        assert (len(ours) == 0) == (len(theirs) == 0)
        if n < 6:
            assert abs(len(ours) - len(theirs)) <= 1  # one may fall at the horizon
        np.testing.assert_allclose(ours[:n], theirs[:n], rtol=0, atol=1e-6)
    EVENTS.append(len(stops))


def test_the_random_sectioned_chains_stick_and_slip():
    # runs after the test above (file order): most drawn chains stop the bit several times
    if not EVENTS:
        pytest.skip("the random-chain test did not run in this session")
    assert sum(n >= 2 for n in EVENTS) >= len(EVENTS) // 2
