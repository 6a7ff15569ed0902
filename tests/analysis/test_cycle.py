"""Shooting on the break-away return map (stickslip.analysis.cycle.shoot_cycle)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import stickslip as ss
from stickslip.analysis.cycle import shoot_cycle
from stickslip.analysis.pendulum import analyse
from stickslip.models import bit_friction, build_model
from stickslip.models.regimes import probe
from stickslip.solvers.closed_form import simulate
from stickslip.solvers.events import simulate_chain
from stickslip.systems.chain import release_state
from stickslip.units import RPM


def _quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ss.PhysicsWarning)
        return fn(*args, **kwargs)


@pytest.mark.parametrize("wob, damping", [(160e3, "absolute"), (200e3, "absolute"), (160e3, "relative")])
def test_shot_pendulum_cycle_is_the_closed_form_cycle(tang, wob, damping):
    """The tang2017 pendulum run by the chain event solver and shot from its release
    state: period, slip, stick and peak speed equal the closed-form cycle of
    stickslip.solvers.closed_form (Tang et al. 2017 eqs. 5-9, solved in closed form),
    to the event solvers' root-finding (both ~1e-12 s; 1e-9 relative allows for the sampled
    peak: the shot samples the peak every T_1/400, (pi/400)^2/2 ~ 3e-5 of the swing, so
    its peak is compared to that). The section of a one-node chain under a prescribed
    speed has no free coordinate: every break-away is the same state, multiplier 0. The
    chain holds absolute and relative dampers; the paper's own damping convention
    (damping_model "paper", the 4.3164 s cycle at 160 kN) exists only in the closed form,
    so the comparison is made with the other two (same string, same zeta)."""
    case = tang.replace(wob=wob, damping_model=damping)
    model = build_model(case)
    chain, friction = model.chain(), bit_friction(case)
    shot = _quiet(shoot_cycle, chain, friction, release_state(chain, friction.break_away_torque))
    exact = analyse(simulate(case.pendulum(), case.duration))
    assert shot.converged and shot.stable and shot.multiplier == 0.0 and shot.method == "shooting"
    assert shot.period == pytest.approx(exact.period, rel=1e-9)
    assert shot.slip == pytest.approx(exact.slip_duration, rel=1e-9)
    assert shot.stick == pytest.approx(exact.stick_duration, rel=1e-9)
    assert shot.slip + shot.stick == pytest.approx(shot.period, rel=1e-12)
    swing = exact.limit_cycle_max_bit_speed
    assert shot.peak_speed == pytest.approx(exact.limit_cycle_max_bit_speed, abs=4e-5 * swing)


def test_shooting_on_a_lumped_chain_agrees_with_a_long_run(tang):
    """A 4-element tang2017 chain (damper along the string) with a Stribeck bit at 60 rpm,
    200 kN: shot from the release state -- far from the cycle -- Broyden converges to the
    fixed point; an independent long run (300 s, ~45 cycles of a map contracting by
    |lambda| ~ 0.05 a cycle, so converged to round-off) ends on the same cycle: its last
    break-away interval, held time and peak speed (run summary, sampled every T_1/400:
    the peak to 4e-5 of the swing) agree with the shot's, and the multiplier estimated
    from the run's own returns agrees with the shot's perturbation estimate (two fits of
    a geometric decay: 10 %)."""
    case = tang.replace(
        model="lumped",
        elements=4,
        damping_placement="string",
        friction_law="stribeck",
        friction_reference_speed=2.0,
        wob=200e3,
        rotary_speed=60 * RPM,
    )
    model = build_model(case)
    chain, friction = model.chain(), bit_friction(case)
    shot = _quiet(shoot_cycle, chain, friction, release_state(chain, friction.break_away_torque))
    assert shot.converged and shot.stable and shot.residual <= 1e-8 and shot.iterations >= 1
    run = _quiet(simulate_chain, chain, friction, 300.0, release_state(chain, friction.break_away_torque))
    summary = model.summary(run)
    assert summary.recurrence == 1
    assert shot.period == pytest.approx(summary.period, rel=1e-8)
    assert shot.stick == pytest.approx(summary.stick_duration, rel=1e-8)
    assert shot.peak_speed == pytest.approx(
        summary.peak_bit_speed, abs=4e-5 * (summary.max_bit_speed - summary.min_bit_speed)
    )
    from stickslip.analysis.cycle import cycle_from_run

    assert cycle_from_run(run, summary).multiplier == pytest.approx(shot.multiplier, rel=0.1)


def test_probe_reports_the_shot_cycle_independent_of_the_run_length(tang):
    """The Table 1 string, 50 elements, 5 % along-string damping at 100 rad/s (the lumped
    default), 160 kN: the probe confirms the period-2 cycle by shooting; runs of 120 and
    240 s give the same fixed point to the shooting's tolerance (1e-8 of the state's
    scale: the period to ~1e-8), where the runs' own last cycles agree only to the
    convergence of a finite run (measured 2e-5 before shooting)."""
    case = tang.replace(model="lumped")
    a, b = _quiet(probe, case, duration=120.0), _quiet(probe, case, duration=240.0)
    for found in (a, b):
        assert found.cycle.method == "shooting" and found.cycle.converged and found.cycle.stable
        assert found.cycle.recurrence == 2
    assert a.cycle.period == pytest.approx(b.cycle.period, rel=1e-7)
    assert a.cycle.stick == pytest.approx(b.cycle.stick, rel=1e-6)
    assert np.isfinite(a.cycle.multiplier) and 0.0 < a.cycle.multiplier < 1.0
