"""Honest verdicts in the corners (issue #15 item 5): the regime rules of the outcome
definitions applied to runs that once got them wrong.

Rules checked (the README's regimes): ``stick-slip`` needs a stick phase of nonzero length
inside the window and at least one break-away cycle; a bit that slips once and then stays
stuck to the end is ``stuck``; the critical WOB agrees with the runs at its corners (rpm 0:
every run ends stuck, so no WOB gives stick-slip), and no input overflows into a verdict.
"""

import math

import numpy as np
import pytest

import stickslip as ss
from stickslip.analysis.outcome import WINDOW_FRACTION, summarise
from stickslip.models import build_model
from stickslip.solvers.closed_form import simulate

TANG = ss.load_case("tang2017")


def _summary(pendulum, duration=60.0):
    run = simulate(pendulum, duration)
    return run, summarise(run, pendulum.rotary_speed, 2 * math.pi / pendulum.natural_frequency)


def _stick_time_in_window(run, duration):
    start = duration * (1.0 - WINDOW_FRACTION)
    return sum(max(0.0, min(ph.end, duration) - max(ph.start, start)) for ph in run.phases if ph.kind == "stick")


# the pendulum: one slip, then stuck to the end (summarised as stick-slip, cycles 0,
# period None, severity 1 477 142 on the main of issue #15)
ONE_SLIP = ss.Pendulum(0.66, 0.00426, 0.0, 1.0, 243241.0, 86552.0, ss.ABSOLUTE)


def test_one_slip_then_stuck_is_stuck():
    run, summary = _summary(ONE_SLIP)
    assert [ph.kind for ph in run.phases] == ["slip", "stick"]  # the run itself is right
    assert summary.regime == "stuck" and not summary.stick_slip


CORNERS = {
    "wob 0, zeta 0": TANG.replace(wob=0.0, damping_ratio=0.0, damping_model="absolute"),
    "zeta 1, rpm 0": TANG.replace(damping_ratio=1.0, rotary_speed=0.0),
    "mu_k > mu_s": TANG.replace(mu_kinetic=0.9),
    "rpm 0": TANG.replace(rotary_speed=0.0),
    "zeta 0": TANG.replace(damping_ratio=0.0, damping_model="absolute"),
}


@pytest.mark.parametrize("name", CORNERS)
def test_stick_slip_needs_a_stick_phase_of_nonzero_length(name):
    with ss.errors.quiet_physics():
        pendulum = CORNERS[name].pendulum()
    run, summary = _summary(pendulum)
    if summary.stick_slip:
        assert _stick_time_in_window(run, 60.0) > 0.0
        assert summary.cycles >= 1


def test_rpm_0_critical_agrees_with_the_runs():
    # `critical --rpm 0` said "0 kN; stick-slip above it" while `run --rpm 0` said stuck
    case = TANG.replace(rotary_speed=0.0)
    for wob in (50e3, 160e3, 400e3):
        model = build_model(case.replace(wob=wob))
        assert model.summary(model.simulate(30.0)).regime == "stuck"
    assert math.isinf(case.critical_wob())
    assert math.isinf(build_model(case.replace(model="lumped", elements=10)).critical_wob())


@pytest.mark.parametrize("changes", [{"rotary_speed": 1e308}, {"wob": 1e308}, {"rotary_speed": -1e308}])
def test_overflowing_inputs_are_refused_not_misread(changes):
    # rpm 1e308: "no WOB gives stick-slip" (an overflow); WOB 1e308: bit speed 9.1e303 rad/s
    with pytest.raises(ss.InputError, match="at most"):
        TANG.replace(**changes)


def test_largest_allowed_inputs_give_finite_verdicts():
    from stickslip.config.parts import MAX_ROTARY_SPEED, MAX_WOB

    fast = TANG.replace(rotary_speed=MAX_ROTARY_SPEED)
    assert math.isfinite(fast.critical_wob()) and fast.critical_wob() > 0
    heavy = TANG.replace(wob=MAX_WOB, duration=10.0)
    run, summary = _summary(heavy.pendulum(), 10.0)
    samples = run.sample(np.linspace(0.0, 10.0, 1001))
    assert all(np.isfinite(v).all() for k, v in samples.items() if k != "stuck")


def _cli(*args):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "stickslip", *args], capture_output=True, text=True, timeout=300)


def test_cli_critical_and_run_corners():
    # `critical --rpm 0` said "0 kN; stick-slip above it", later "none ...; stick-slip above it"
    done = _cli("critical", "--rpm", "0")
    assert done.returncode == 0 and done.stdout.strip() == "critical WOB at 0 rpm: none — no WOB gives stick-slip"
    # `--wob 1e308` ran (max speed 9.1e303 rad/s); `critical --rpm 1e308` said "no WOB gives stick-slip"
    for args in (("run", "--wob", "1e308"), ("critical", "--rpm", "1e308")):
        done = _cli(*args)
        assert done.returncode == 2 and "at most" in done.stderr and done.stderr.count("\n") == 1
        assert "Traceback" not in done.stderr
