"""Mitigation study (studies/mitigation.py): settings from the tuning rules, the envelope
against the exact critical WOB where one exists, the tuner, the ranked actions, and the
soft-torque example explained. Small and on the 1-DOF pendulum (chain solver) to stay fast;
the distributed measurements are in the README (make target / slow marker)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import stickslip as ss
from stickslip.errors import InputError
from stickslip.physics.control import ImpedanceMatching, SoftSpeed, StiffSpeed
from stickslip.studies import mitigation as mt
from stickslip.testing.memory import traced


@pytest.fixture(scope="module")
def tang():
    return ss.load_case("tang2017").replace(duration=40.0)


def test_drive_and_string_quantities(tang):
    """Z = I_p sqrt(G rho) of the drill pipe (Table 1: 297.8 N m s/rad); w_1 the pendulum's
    sqrt(K/J) = 1.6405 rad/s (README table); the prescribed-speed case gets the default drive."""
    drive = mt.drive_of(tang)
    assert drive.inertia == mt.DEFAULT_DRIVE_INERTIA and drive.torque_limit is None
    sq = mt.string_quantities(tang)
    assert sq.impedance == pytest.approx(297.807, rel=1e-5)
    assert sq.first_frequency == pytest.approx(1.6405, rel=1e-4)
    assert sq.bit_load_damping == pytest.approx(tang.damping)  # Coulomb: no friction slope
    with pytest.raises(InputError, match="torque limit"):
        mt.drive_of(tang, torque_limit=-1.0)


def test_literature_settings_follow_the_rules(tang):
    drive = mt.drive_of(tang, delay=0.02, torque_limit=2e4)
    sq = mt.string_quantities(tang)
    names = [s.name for s in mt.literature_settings(tang, drive, sq)]
    assert names == ["as-given", "stiff", "soft-speed", "impedance"]
    settings = {s.name: s.top.control for s in mt.literature_settings(tang, drive, sq)}
    w_c = min(10 * sq.first_frequency, mt.DELAY_BANDWIDTH_FACTOR / 0.02)
    assert settings["stiff"] == StiffSpeed.tuned(2000.0, w_c, torque_limit=2e4, delay=0.02)
    assert settings["soft-speed"] == SoftSpeed.tuned(
        sq.impedance, sq.first_frequency, 2000.0, torque_limit=2e4, delay=0.02
    )
    assert isinstance(settings["impedance"], ImpedanceMatching) and settings["impedance"].torque_limit == 2e4


def test_the_soft_torque_example_lists_its_own_rule_once():
    case = ss.load_case(str(_example("tang2017_distributed.toml")))
    drive = mt.drive_of(case)
    sq = mt.string_quantities(case)
    names = [s.name for s in mt.literature_settings(case, drive, sq)]
    assert names == ["as-given", "stiff", "impedance"]


def _example(name):
    from pathlib import Path

    return Path(__file__).resolve().parents[2] / "examples" / name


def test_envelope_of_the_prescribed_speed_is_the_exact_critical_wob(tang):
    """The bisected boundary of the prescribed-speed pendulum brackets the closed-form onset
    (Tang et al. 2017 Table 1: 125.96 kN at 100 rpm, linear in rpm) within its rtol."""
    sq = mt.string_quantities(tang)
    own = mt.literature_settings(tang, mt.drive_of(tang), sq)[:1]
    speeds = np.array([60.0, 100.0]) * ss.units.RPM
    env = mt.envelope(tang, own, speeds, rtol=1e-2, workers=1)
    exact = [tang.replace(rotary_speed=v).critical_wob() for v in speeds]
    for got, want in zip(env.critical_wob[0], exact):
        assert want <= got <= want * (1 + 1e-2) + 1.0


def test_a_soft_top_raises_the_critical_wob_and_absorbs_what_the_stiff_one_reflects(tang):
    """On the Table 1 pendulum with a 2000 kg m^2 drive at 100 rpm, the soft-speed rule's
    boundary lies above the stiff PI's (measured 177 vs 148 kN at rtol 3e-2), and its
    reflection at w_1 is 0 where the stiff one's is 1."""
    drive, sq = mt.drive_of(tang), mt.string_quantities(tang)
    settings = {s.name: s for s in mt.literature_settings(tang, drive, sq)}
    picked = [settings["stiff"], settings["soft-speed"]]
    env = mt.envelope(tang, picked, [tang.rotary_speed], workers=1)
    stiff, soft = env.critical_wob[:, 0]
    assert soft > 1.1 * stiff
    r = [abs(mt.reflection(s, drive, sq, [sq.first_frequency])[0]) for s in picked]
    assert r[0] == pytest.approx(1.0, abs=1e-3) and r[1] == pytest.approx(0.0, abs=1e-9)


def test_the_tuner_finds_a_setting_without_stick_slip_and_respects_the_speed_limit(tang):
    drive, sq = mt.drive_of(tang), mt.string_quantities(tang)
    result = mt.optimise_soft_speed(tang, drive, sq, grid=2, polish=3, workers=1)
    assert not result.outcome.stick_slip and result.evaluations <= 7
    assert result.setting.top.control.kp == pytest.approx(result.ratio * sq.impedance)
    slow = mt.Drive(drive.inertia, speed_limit=1.0)  # below the set point: nothing is feasible
    bad = mt.optimise_soft_speed(tang, slow, sq, grid=2, polish=0, workers=1)
    assert bad.outcome.peak_table_speed > 1.0  # it reports the least bad, flagged by its speed


def test_speed_to_clear_interpolates_the_boundary():
    env = mt.Envelope(("a",), np.array([5.0, 10.0, 15.0]), np.array([[50e3, 100e3, math.inf]]), 0.02)
    assert mt.speed_to_clear(env, 0, 75e3) == pytest.approx(7.5)
    assert mt.speed_to_clear(env, 0, 150e3) == 15.0
    assert mt.speed_to_clear(env, 0, 40e3) == 5.0


def test_mitigate_ranks_actions_that_cure_first(tang):
    """The full study on the pendulum at 160 kN (stick-slip under the prescribed speed):
    every action predicted; those without stick-slip come first; reducing the WOB goes to
    0.95 of the boundary."""
    report = mt.mitigate(tang, speeds=[80 * ss.units.RPM, tang.rotary_speed], tune=False, workers=1)
    assert report.outcomes[report.current].stick_slip
    kinds = [a.kind for a in report.actions]
    assert "reduce WOB" in kinds and "controller" in kinds
    cured = [not a.outcome.stick_slip for a in report.actions]
    assert cured == sorted(cured, reverse=True)
    reduce = next(a for a in report.actions if a.kind == "reduce WOB")
    assert reduce.wob == pytest.approx(mt.WOB_MARGIN * report.critical_at_operating(report.current))
    assert report.gain(report.current) == 1.0
    assert len(report.reflections) == len(report.settings) == len(report.margins)


def test_explain_limit_names_the_inertia_and_the_band(tang):
    """The printed absorption band of the soft-speed rule is the closed form's: |r| = 1/2 where
    the reactance X = J_t (w^2 - w_1^2) / w reaches 2 Z / sqrt(3) (k_p = Z, c_t = 0), i.e.
    J_t w^2 -+ (2 Z / sqrt 3) w - J_t w_1^2 = 0; to the 3 digits printed (grid 0.2 %)."""
    import re

    drive, sq = mt.drive_of(tang), mt.string_quantities(tang)
    soft = next(s for s in mt.literature_settings(tang, drive, sq) if s.name == "soft-speed")
    lines = mt.explain_limit(soft, drive, sq, mt.Outcome("stick-slip", True, 1.3, 1.4e4, 12.0, 10.0, 4.0))
    text = "\n".join(lines)
    J, Z, w1 = drive.inertia, sq.impedance, sq.first_frequency
    x = 2 * Z / math.sqrt(3)
    low = (-x + math.sqrt(x * x + 4 * J * J * w1 * w1)) / (2 * J)
    high = (x + math.sqrt(x * x + 4 * J * J * w1 * w1)) / (2 * J)
    found = re.search(r"absorption band \(\|r\| <= 0.5\): ([0-9.]+) to ([0-9.]+) rad/s", text)
    assert float(found.group(1)) == pytest.approx(low, rel=5e-3)
    assert float(found.group(2)) == pytest.approx(high, rel=5e-3)
    assert f"J_t w_1 = {J * w1:.4g}" in text and "stick-slip cycle runs at 1.571 rad/s" in text


def _stiff(case):
    """The stiff speed PI the literature settings give ``case`` (its top drive)."""
    stiff = next(
        s for s in mt.literature_settings(case, mt.drive_of(case), mt.string_quantities(case)) if s.name == "stiff"
    )
    assert isinstance(stiff.top.control, StiffSpeed)
    return stiff.top


def test_run_outcome_solved_for_its_outcome_only_is_the_full_records():
    """A stiff-PI top (the tuner's baseline) on tang2017 lumped, 10 elements, rigid BHA,
    Stribeck bit (v_f = 2 rad/s), 1200 s: the run solved for its summary and the window's
    motor torque and table speed only (the default; its slip steps released as it goes,
    stickslip.analysis.outcome.streamed with keep) gives the full record's outcome field for
    field (the same samples of the same phases: no tolerance), while its peak memory stays
    below half the full record's: the full record keeps ~16 kB of slip steps per simulated
    second, the streamed run its phases and 2 x 4001 samples (measured 4.8 vs 21.7 MB here;
    4.5 vs 7.4 MB at 300 s, 6.3 vs 50 MB at 3000 s). The distributed string (50 m cells, 600 s; its
    records in a rolling buffer) too."""
    lumped = ss.load_case("tang2017").replace(
        model="lumped", elements=10, bha="rigid", friction_law="stribeck", friction_reference_speed=2.0
    )
    case = lumped.replace(top=_stiff(lumped))
    mt.run_outcome(case, duration=20.0)  # caches (eigen-decompositions, compiled loop) filled before tracing
    only, peak_only = traced(mt.run_outcome, case, duration=1200.0)
    full, peak_full = traced(mt.run_outcome, case, duration=1200.0, summary_only=False)
    assert full.stick_slip and full.peak_torque is not None and full.period is not None
    assert only == full
    assert peak_only < 0.5 * peak_full

    wave = ss.load_case("tang2017", ["model.kind=distributed", "model.element_length=50 m"])
    case = wave.replace(top=_stiff(wave))
    full = mt.run_outcome(case, duration=600.0, summary_only=False)
    assert full.stick_slip and full.peak_torque is not None
    assert mt.run_outcome(case, duration=600.0) == full
