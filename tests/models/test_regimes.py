"""Regimes from the cycle and the steady rotation, and every WOB transition
(stickslip.models.regimes, stickslip.analysis.cycle).

Reference: a fine WOB sweep of plain runs of the shipped 4-DOF example
(examples/navarro_lopez_4dof.toml, its own 150 s from rest, 0.25 kN apart, summarised by
stickslip.analysis.outcome; the script is in the comment of the test): steady up to
57.25 kN, stick-slip 57.5 .. 62.25 kN, stuck from 62.75 kN. Those plain runs use neither
the scan, the bisection nor the steady-rotation analysis, so they check them."""

import math
from pathlib import Path

import numpy as np
import pytest

import stickslip as ss
from stickslip.analysis.cycle import operating_speed, steady_rotation
from stickslip.models import bit_friction, build_model
from stickslip.models.regimes import probe, wob_transitions
from stickslip.physics.friction import friction_law
from stickslip.physics.topdrive import PRESCRIBED
from stickslip.solvers.events import BitFriction, simulate_chain
from stickslip.systems.chain import Chain
from stickslip.testing.memory import traced

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "navarro_lopez_4dof.toml"


@pytest.fixture(scope="module")
def four_dof():
    return ss.load_case(str(EXAMPLE))


def test_motor_operating_speed_is_where_the_run_settles(four_dof):
    # independent: the exact event solution at 50 kN settles to a constant bit speed
    case = four_dof.replace(wob=50e3)
    model = build_model(case)
    speed = operating_speed(model.chain(), bit_friction(case))
    run = model.simulate(400.0)
    final = run.sample(np.linspace(390.0, 400.0, 101))["bit_speed"]
    assert speed == pytest.approx(float(np.mean(final)), rel=1e-6)
    # the torque balance it solves: T_m = (c_t + sum a_i) w + mu(w) W R
    c = model.chain()
    losses = float(np.sum(c.node_absolute_damping()))
    friction = bit_friction(case)
    assert case.top.torque == pytest.approx(
        losses * speed + float(friction.law.coefficient(speed)) * friction.normal_torque
    )


def test_steady_rotation_stability_against_the_closed_form_and_a_run():
    # 1-DOF under a prescribed speed phi = 1 rad/s: J w' = K (phi t - th) - a w - T(w); the
    # linearised damping is a + T'(phi), T' = -N (mu_s - mu_k) (decay / v) exp(-decay phi / v)
    # for the exponential Stribeck law, so the eigenvalues have real part -(a + T') / (2 J)
    # (closed form). With a = 0.2 it is stable, with a = 0.05 unstable; the exact solver
    # started 1e-6 rad/s off the steady rotation agrees (decays / grows).
    law = friction_law("stribeck", mu_static=0.8, mu_kinetic=0.5, decay=1.0, reference_speed=1.0)
    friction = BitFriction(law, 1.0)
    slope = -0.3 * math.exp(-1.0)
    for a, stable in ((0.2, True), (0.05, False)):
        chain = Chain((1.0,), (1.0,), (0.0,), (a,), PRESCRIBED, 1.0)
        steady = steady_rotation(chain, friction)
        assert steady.speed == 1.0 and steady.stable is stable
        assert steady.growth_rate == pytest.approx(-(a + slope) / 2.0, rel=1e-10)
        y0 = steady.state.copy()
        y0[1] += 1e-6
        run = simulate_chain(chain, friction, 60.0, y0)
        deviation = np.abs(run.sample(np.linspace(50.0, 60.0, 201))["bit_speed"] - 1.0).max()
        assert bool(deviation < 1e-6) is stable


def test_four_dof_transitions_match_the_fine_sweep(four_dof):
    found = wob_transitions(four_dof, wobs=[50e3, 60e3, 66e3], rtol=4e-3)
    kinds = [(t.below, t.above) for t in found.transitions]
    # onset of the cycle: between the sweep's last steady (57.25 kN) and first stick-slip (57.5)
    onset = found.transitions[0]
    assert onset.below == "steady" and onset.above in ("bistable", "stick-slip")
    assert 57.25e3 - onset.error <= onset.wob <= 57.5e3 + onset.error
    assert found.critical_wob == onset.wob
    # the end: stuck between the sweep's 62.25 kN (stick-slip) and 62.75 kN (stuck)
    assert kinds[-1][1] == "stuck"
    assert 62.25e3 - 300 <= found.transitions[-1].wob <= 62.75e3 + 300
    # and the steady rotation of the motor ceases (fold) inside the stick-slip band: above it
    # the torque balance T_m = losses w + T_f(w) has no root
    upper = found.transitions[-1].wob
    assert (
        operating_speed(
            build_model(four_dof.replace(wob=upper + 500)).chain(), bit_friction(four_dof.replace(wob=upper + 500))
        )
        is None
    )


def test_probe_does_not_move_with_run_length(four_dof):
    a = probe(four_dof.replace(wob=60e3))
    b = probe(four_dof.replace(wob=60e3), duration=2 * a.duration)
    assert a.regime == b.regime == "bistable"
    # the returns converge geometrically: after the case's 150 s the period is settled to a
    # few 1e-6 (measured 3e-6) -- far inside the recurrence tolerance 2e-3
    assert a.cycle.period == pytest.approx(b.cycle.period, rel=2e-5)
    assert a.cycle.slip + a.cycle.stick == pytest.approx(a.cycle.period, rel=1e-12)
    assert a.cycle.stable and a.cycle.multiplier < 1.0


def test_coulomb_pendulum_cycle_is_superstable_and_bistable(tang):
    # every break-away of the released Coulomb pendulum is the same state (Tang et al. 2017
    # eq. 9): the return map's multiplier is 0; steady rotation with zero friction slope and
    # damping is linearly stable, so above the onset (125.96 kN, physics.critical) the
    # string is bistable, below it steady
    p = probe(tang.replace(wob=160e3))
    assert p.regime == "bistable" and p.stick_slip
    assert p.cycle.multiplier == pytest.approx(0.0, abs=1e-6)
    assert p.cycle.period == pytest.approx(4.3164, abs=1e-4)  # README / Fig. 10 cycle
    assert probe(tang.replace(wob=120e3)).regime == "steady"
    assert math.isfinite(p.cycle.peak_speed)


def test_tang2017_with_string_damping_has_a_sustained_cycle_that_ignores_run_length(tang):
    # Table 1 string, 50 elements, along-string stiffness-proportional damping 5 % at
    # 100 rad/s (the lumped default), mode 1 at the paper's zeta at the bit: a sustained
    # cycle at 160 kN. Reference: issue #10, an independent lumped chain gave a mean
    # break-away spacing of ~5.27 s and a stick fraction of ~0.27; the cycle is period-2
    # (alternate intervals 5.59 / 4.95 s), so its fundamental period is twice that.
    case = tang.replace(model="lumped")
    short, long = probe(case, duration=120.0), probe(case, duration=240.0)
    for found in (short, long):
        assert found.stick_slip and found.cycle.recurrence == 2
        assert found.cycle.period == pytest.approx(2 * 5.27, rel=0.01)
        assert found.cycle.stick_fraction == pytest.approx(0.27, abs=0.01)
        assert found.cycle.stable
    # doubling the run moves the period by less than the recurrence tolerance (0.2 %)
    assert long.cycle.period == pytest.approx(short.cycle.period, rel=2e-3)


STRIBECK_10 = {
    "model": "lumped",
    "bha": "rigid",
    "elements": 10,
    "friction_law": "stribeck",
    "friction_reference_speed": 2.0,
}


def test_probe_solved_for_its_summary_only_is_the_full_records(tang):
    """tang2017 lumped, 10 elements, rigid BHA, Stribeck bit (v_f = 2 rad/s), 600 s: the
    probe's run solved for its summary only (the default: its slip steps released as it
    goes, stickslip.analysis.outcome.streamed) gives the full record's probe field for field
    -- the summary, the regime and the cycle shot from the run's last break-away (the run
    keeps its phases' states) -- while its peak memory stays below half the full record's:
    the full record keeps ~14 kB of slip steps per simulated second (8 MB here;
    tests/analysis/test_outcome_stream.py), the streamed probe only its phases and the
    shooting's short runs (measured 4.2 vs 10.6 MB; at 6000 s 5.2 vs 82 MB)."""
    case = tang.replace(**STRIBECK_10, duration=600.0)
    probe(case.replace(duration=20.0))  # caches (eigen-decompositions, compiled loop) filled before tracing
    only, peak_only = traced(probe, case)
    full, peak_full = traced(probe, case, summary_only=False)
    assert full.cycle is not None and full.cycle.method == "shooting"
    assert only.summary == full.summary and only.regime == full.regime and only.duration == full.duration
    assert only.cycle == full.cycle
    assert np.array_equal(only.cycle.state, full.cycle.state)
    assert (only.steady.speed, only.steady.growth_rate) == (full.steady.speed, full.steady.growth_rate)
    assert peak_only < 0.5 * peak_full


# --- the lossless string: the singular limit (models.regimes.lossless_string) ---------------


def _tang(model, **changes):
    return ss.load_case("tang2017").replace(model=model, **changes)


@pytest.mark.parametrize("model", ["lumped", "distributed"])
def test_lossless_string_critical_wob_is_undefined_with_its_modal_evidence(model):
    """tang2017 with ``string_ratio = 0`` (the damper at the bit only): the critical WOB is
    undefined (NaN, transient only), nothing is scanned, and the evidence is the continuous
    string's modal damping. References: issue #10 measured modes 2-4 at zeta
    0.0097 / 0.0024 / 0.0009 (quoted to two figures: rel 5 %); independently, the lumped
    chain's own damped modes at 64 elements (complex eigenvalues of the chain,
    systems.chain, not the Rayleigh estimate on the exact mode shapes the rule uses) agree
    to 2 % (its discretisation error at mode 5 is ~0.5 % in frequency). On main before the
    rule the same calls gave numbers: lumped 1219 / 2359 / 2504 / 2737 kN at 4 / 8 / 16 / 50
    elements, distributed 2468 kN (module doc) -- a regression here falls back to that scan."""
    from stickslip.models.lumped import LumpedModel
    from stickslip.models.regimes import LOSSLESS_FIX, lossless_string

    case = _tang(model, string_damping_ratio=0.0)
    found = wob_transitions(case)
    assert math.isnan(found.critical_wob)
    assert found.transitions == () and found.scan == ()
    assert math.isnan(build_model(case).critical_wob())  # the API the ladders and compare use
    evidence = found.lossless
    assert evidence is not None and found.to_dict()["lossless"]["reason"] == evidence.reason
    assert evidence.damping_ratios[1:4] == pytest.approx([0.0097, 0.0024, 0.0009], rel=0.05)
    chain_modes = LumpedModel(case.replace(model="lumped", elements=64, element_length=None)).modal_damping(5)
    assert evidence.damping_ratios == pytest.approx(list(chain_modes), rel=0.02)
    # the singular limit: the higher modes live longer and longer (decay time 1 / zeta omega)
    assert list(evidence.decay_times[1:]) == sorted(evidence.decay_times[1:])
    assert "singular limit" in evidence.reason and LOSSLESS_FIX in evidence.reason
    if model == "lumped":  # the verdict is the continuous string's, the same at any N
        assert lossless_string(case.replace(elements=4, element_length=None)) == evidence


def test_default_damping_keeps_its_critical_wob():
    """The same string with the default along-string damping (0.05 at 100 rad/s) is not the
    singular limit and keeps its number, on coarse grids for speed (the verdict does not
    depend on the grid; the converged value is pinned in tests/studies/test_model_agreement:
    rigid BHA 153.9 kN, lumped and distributed). Distributed, rigid BHA, 100 m cells:
    measured 159.7 kN, within 8 % of 153.9 (the coarse grid's own error, ~4 %, doubled);
    lumped, discretised BHA, 8 elements: a finite onset in 100-250 kN (measured 152.0 kN)."""
    from stickslip.models.regimes import lossless_string

    distributed = _tang("distributed", bha="rigid", elements=28, element_length=None)
    assert lossless_string(distributed) is None
    assert build_model(distributed).critical_wob() == pytest.approx(153.9e3, rel=0.08)
    lumped = _tang("lumped", elements=8, element_length=None)
    assert lossless_string(lumped) is None
    assert 100e3 < build_model(lumped).critical_wob() < 250e3


def test_lossless_rule_needs_a_lossless_string_whose_higher_modes_lose_the_damping():
    """Not the singular limit: mud drag on the sections (every mode keeps a decay rate of
    about c_v / (2 rho I_p)); the damper spread along the string (placement 'string': a
    stiffness-proportional dashpot); the pendulum (its own mode-1 damping); and a uniform
    lossless string with a massless bit, whose damper loses the same fraction of every wave
    it reflects: every mode decays at sigma = -ln r c / (2 L), r = (Z - c_b) / (Z + c_b)
    (closed form of the reflection, round trip 2 L / c), which the modes' decay rates match
    to 1 % (the rule's first-order estimate differs from the exact reflection by
    (c_b / Z)^2 / 3 ~ 0.4 % here)."""
    import dataclasses

    from stickslip.models.distributed import DistributedModel
    from stickslip.models.regimes import lossless_string

    mud = ss.load_case("tang2017", ["damping.string_ratio=0", "well.mud_viscosity=0.02 Pa*s"])
    assert lossless_string(mud.replace(model="lumped")) is None
    assert lossless_string(_tang("lumped", string_damping_ratio=0.0, damping_placement="string")) is None
    assert lossless_string(_tang("pendulum", string_damping_ratio=0.0)) is None
    base = _tang("distributed", string_damping_ratio=0.0, bit_inertia=0.0, bit_body_inertia=0.0)
    pipe = dataclasses.replace(base.string.sections[0], length=3000.0)
    uniform = base.replace(string=dataclasses.replace(base.string, sections=(pipe,)))
    assert lossless_string(uniform) is None
    model = DistributedModel(uniform)
    c_b, impedance = model.wave_string().bit_damping, pipe.impedance
    speed = math.sqrt(pipe.shear_modulus / pipe.density)
    sigma = -math.log((impedance - c_b) / (impedance + c_b)) * speed / (2.0 * pipe.length)
    rates = model.modal_damping(5) * model.natural_frequencies(5)
    assert rates == pytest.approx(np.full(5, sigma), rel=0.01)
