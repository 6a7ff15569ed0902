"""Shooting on the break-away return map (stickslip.analysis.cycle.shoot_cycle)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import stickslip as ss
from stickslip.analysis.cycle import SHOOT_TOL, _Section, releases, shoot_cycle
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


# -- an unstable cycle: the period-1 orbit beyond a period doubling ------------------------
# The Table 1 string, 50 elements, rigid BHA, Coulomb bit, 160 kN, along-string damping 10 %
# at 100 rad/s. How the case was found (a scan of 300 s runs from release, string damping
# ratio 0.02 ... 1.0): the cycle is period-1 (one break-away interval, 5.214 s) at 0.5 and
# 0.7 and period-2 (alternating intervals) from 0.3 down; continuing the shot period-1 fixed
# point down from 0.5 (each shot started from the previous fixed point), its multiplier
# passes -1 near 0.40 -- a period doubling -- and is -3.45 at 0.1, then -5.55 / -9.14 /
# -42.1 / -70.5 at 0.08 / 0.07 / 0.06 / 0.059 (finite-difference Jacobians): it diverges,
# and from 0.058 down neither Broyden nor a finite-difference Newton converges, so at the
# default 5 % (where the stable cycle is the period-2 of the probe test above) no period-1
# fixed point was found and the test is made at 10 %.
PERIOD_DOUBLED = {"model": "lumped", "bha": "rigid", "wob": 160e3, "string_damping_ratio": 0.1}


@pytest.fixture(scope="module")
def period_doubled(tang):
    """(chain, friction, release times, release states) of a 240 s run from release of
    PERIOD_DOUBLED: ~22 cycles of a period-2 map contracting by |lambda| ~ 0.45 a cycle,
    settled to ~0.45^22 ~ 2e-8 of the start's distance."""
    case = tang.replace(**PERIOD_DOUBLED)
    model = build_model(case)
    chain, friction = model.chain(), bit_friction(case)
    run = _quiet(simulate_chain, chain, friction, 240.0, release_state(chain, friction.break_away_torque))
    found = releases(run)
    return chain, friction, np.array([t for t, _ in found]), [y for _, y in found]


@pytest.fixture(scope="module")
def period_one(period_doubled):
    """The period-1 cycle shot from the midpoint of two successive break-away states of the
    period-2 cycle."""
    chain, friction, times, states = period_doubled
    guess = 0.5 * (states[-1] + states[-2])
    return _quiet(shoot_cycle, chain, friction, guess, 1, 0.5 * (times[-1] - times[-3]))


def test_period_two_cycle_is_stable_and_is_the_long_run(period_doubled):
    # the run's last intervals alternate (period 2) and repeat every two; shot from the last
    # break-away with recurrence 2 it converges on that cycle, |lambda| < 1
    chain, friction, times, states = period_doubled
    gaps = np.diff(times)
    assert abs(gaps[-1] - gaps[-2]) > 0.5  # 5.57 / 4.94 s
    assert gaps[-1] == pytest.approx(gaps[-3], rel=1e-6)
    two = _quiet(shoot_cycle, chain, friction, states[-1], 2, times[-1] - times[-3])
    assert two.converged and two.stable and 0.0 < two.multiplier < 1.0 and two.recurrence == 2
    # the settled run has the shot's period (to its own settling, 1e-6)
    assert two.period == pytest.approx(times[-1] - times[-3], rel=1e-6)


def test_period_one_cycle_is_an_unstable_fixed_point(period_doubled, period_one):
    chain, friction, times, states = period_doubled
    one = period_one
    assert one.converged and one.residual <= SHOOT_TOL and one.recurrence == 1
    assert not one.stable and one.multiplier > 1.0
    # a distinct orbit: its period lies strictly between the period-2 cycle's two intervals
    gaps = np.diff(times)[-2:]
    assert gaps.min() + 0.1 < one.period < gaps.max() - 0.1
    # a genuine fixed point: one return of the event solver from it (an independent run, not
    # the shooting's) comes back to it, to the shooting's tolerance
    run = _quiet(simulate_chain, chain, friction, 1.5 * one.period, one.state)
    (t1, y1), *_ = releases(run)
    scale = max(float(np.max(np.abs(one.state))), abs(chain.rotary_speed), 1.0)
    assert t1 == pytest.approx(one.period, rel=1e-12)
    assert np.linalg.norm(y1 - one.state) <= SHOOT_TOL * scale
    # the multiplier's sign: the Jacobian of the return map by central differences on the
    # section's coordinates (h = 1e-7 of the scale; 1e-6 and 1e-8 give the same eigenvalue
    # to 5 digits) has a real dominant eigenvalue below -1 -- a flip: the period doubling
    # that made the stable period-2 cycle; its modulus agrees with the shot's estimate by
    # power iteration on the same map (measured 3.44792 vs 3.4479; 1e-3 allows for the
    # iteration's subdominant remainder, |lambda_2 / lambda| = 0.24 a return)
    section = _Section(chain, friction.break_away_torque)
    q = section.reduce(one.state)
    h = 1e-7 * scale

    def image(point):
        found = releases(_quiet(simulate_chain, chain, friction, 1.5 * one.period, section.lift(point)))
        return section.reduce(found[0][1])

    jacobian = np.empty((q.size, q.size))
    for j in range(q.size):
        e = np.zeros(q.size)
        e[j] = h
        jacobian[:, j] = (image(q + e) - image(q - e)) / (2.0 * h)
    eigenvalues = np.linalg.eigvals(jacobian)
    dominant = eigenvalues[np.argmax(np.abs(eigenvalues))]
    assert abs(dominant.imag) < 1e-9 and dominant.real < -1.0
    assert abs(dominant) == pytest.approx(one.multiplier, rel=1e-3)


def test_probe_of_a_run_lingering_near_the_unstable_cycle_is_transient(tang, period_one, monkeypatch):
    """A lumped model started on the unstable period-1 fixed point (a registered model whose
    runs start from that state): a 40 s run stays near it (deviations from ~1e-9 grow by
    3.4 a cycle, ~2e-5 by the run's end), so its summary finds a recurring period-1 cycle;
    the probe's shooting confirms it as unstable and labels the run ``transient``. The same
    start run for 300 s leaves the unstable cycle for the stable period-2 cycle: stick-slip."""
    from stickslip.models import registry
    from stickslip.models.lumped import LumpedModel

    class FromFixedPoint(LumpedModel):
        def simulate(self, duration=None):
            return self._simulate_chain(self.chain(), self._run_time(duration), period_one.state)

    monkeypatch.setitem(registry._REGISTRY, "lumped-from-fixed-point", FromFixedPoint)
    case = tang.replace(**PERIOD_DOUBLED)
    near = _quiet(probe, case, "lumped-from-fixed-point", duration=40.0)
    assert near.summary.regime == "stick-slip" and near.summary.recurrence == 1
    assert near.regime == "transient" and not near.stick_slip
    assert near.cycle.method == "shooting" and near.cycle.converged and not near.cycle.stable
    assert near.cycle.period == pytest.approx(period_one.period, rel=1e-7)
    away = _quiet(probe, case, "lumped-from-fixed-point", duration=300.0)
    assert away.stick_slip and away.cycle.recurrence == 2 and away.cycle.stable


def test_weakly_contracting_cycle_of_a_real_string_is_stable():
    """volve-f5 (Volve 15/9-F-5; contains data from the Volve field, courtesy of Equinor and
    the Volve licence partners), rigid BHA, 100 elements, Coulomb, 140 kN: the run settles on
    a period-1 cycle (4.530 s). Its return map is far from normal: a perturbation of the
    fixed point first grows (x1.2 over the first return) and then contracts by |lambda|
    ~ 0.8 a cycle, so a 6-return fit of a perturbed run measured |lambda| = 1.05 and the
    probe called the run ``transient`` (the lumped ladder's critical WOB jumped to 143 kN
    from 129 kN). The power iteration gives a stable multiplier, checked against two
    independent measures of the same cycle's stability: (1) a 480 s run from release ends
    on the shot fixed point (last break-away interval = the shot period to 1e-6: an
    unstable orbit cannot be the end of a long run); (2) the geometric decay of the distance
    to the fixed point of an unrenormalised run started 1e-4 (of the state's scale) off it,
    fitted over returns 10-30 (after the start-up growth, above the shooting's residual
    floor 1e-8): measured 0.807 against the power iteration's 0.788; 10 % allows for the
    fits' finite lengths (a complex dominant pair: its norm oscillates)."""
    case = ss.load_case("volve-f5").replace(model="lumped", bha="rigid", elements=100, wob=140e3, duration=60.0)
    found = _quiet(probe, case)
    assert found.regime == "bistable" and found.stick_slip, found.regime
    shot = found.cycle
    assert shot.method == "shooting" and shot.converged and shot.stable and shot.recurrence == 1
    model = build_model(case)
    chain, friction = model.chain(), bit_friction(case)
    long = _quiet(simulate_chain, chain, friction, 480.0, release_state(chain, friction.break_away_torque))
    times = np.array([t for t, _ in releases(long)])
    assert times[-1] - times[-2] == pytest.approx(shot.period, rel=1e-6)
    scale = max(float(np.max(np.abs(shot.state))), abs(chain.rotary_speed), 1.0)
    direction = np.random.default_rng(1).standard_normal(shot.state.size)
    direction[chain.size + chain.bit] = 0.0  # the bit stays at rest: a state on the section
    start = shot.state + 1e-4 * scale * direction / np.linalg.norm(direction)
    run = _quiet(simulate_chain, chain, friction, 32.5 * shot.period, start)
    states = np.array([y for _, y in releases(run)])
    distance = np.linalg.norm(states - shot.state, axis=1) / scale
    k = np.arange(10, min(31, len(distance)))
    k = k[distance[k] > 1e-7]
    assert k.size >= 10
    decay = float(np.exp(np.polyfit(k, np.log(distance[k]), 1)[0]))
    assert decay < 1.0
    assert shot.multiplier == pytest.approx(decay, rel=0.1)
