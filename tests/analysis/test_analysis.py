"""Analysis quantities: steady lag, severity, sampling, torques."""

import math

import numpy as np
import pytest

import stickslip as ss


def test_steady_lag_is_friction_over_stiffness(tang):
    # no stick-slip at 100 kN: the bit settles at th_Br = -T_k/K_D (paper, eq. 14 offset)
    case = tang.replace(wob=100e3)
    s = ss.analyse(ss.simulate(case.pendulum(), 200.0))
    assert s.regime == "steady" and s.period is None
    assert s.steady_lag == pytest.approx(case.kinetic_torque / case.equivalent_stiffness, rel=1e-14)
    # absolute damping adds the mud drag c*phi to the torque the string must transmit
    case_abs = case.replace(damping_model="absolute")
    s_abs = ss.analyse(ss.simulate(case_abs.pendulum(), 200.0))
    expected = (case.kinetic_torque + case.damping * case.rotary_speed) / case.equivalent_stiffness
    assert s_abs.steady_lag == pytest.approx(expected, rel=1e-14)


def test_severity_and_ratio(tang):
    s = ss.analyse(ss.simulate(tang.pendulum(), 60.0))
    # stick-slip: bit speed spans 0 .. w_max over the cycle
    assert s.severity == pytest.approx(s.max_bit_speed / (2 * tang.rotary_speed), rel=1e-12)
    assert s.speed_ratio == pytest.approx(s.max_bit_speed / tang.rotary_speed, rel=1e-12)
    assert s.limit_cycle_max_bit_speed == pytest.approx(s.max_bit_speed, rel=1e-12)
    steady = ss.analyse(ss.simulate(tang.replace(wob=100e3).pendulum(), 400.0))
    assert steady.severity < 1e-9  # decayed oscillation over the last period after 400 s


def test_sampled_series_match_the_equation_of_motion(tang):
    # independent check of the sampled closed form: finite differences obey eq. 5 in slip
    p = tang.pendulum()
    solution = ss.simulate(p, 20.0)
    t = np.linspace(0.0, 20.0, 200001)
    s = solution.sample(t)
    dt = t[1] - t[0]
    acc = np.gradient(s["bit_speed"], dt)
    slip = ~s["stuck"]
    interior = slip & np.roll(slip, 1) & np.roll(slip, -1)
    interior[[0, -1]] = False
    torque = s["driving_torque"] + s["damping_torque"] - s["friction_torque"]
    residual = p.inertia * acc[interior] - torque[interior]
    # central differences: O(dt^2 * J * d3v) ~ 1e-6 N m against torques of ~1e4 N m
    assert np.abs(residual).max() < 1e-3
    # and angle differentiates to speed (away from the acceleration jumps at events)
    same = (s["stuck"] == np.roll(s["stuck"], 1)) & (s["stuck"] == np.roll(s["stuck"], -1))
    same[[0, -1]] = False
    np.testing.assert_allclose(np.gradient(s["bit_angle"], dt)[same], s["bit_speed"][same], atol=1e-5)


def test_sampled_series_are_continuous(tang):
    solution = ss.simulate(tang.pendulum(), 30.0)
    for a, b in zip(solution.phases[:-1], solution.phases[1:]):
        xa, va = solution.phase_state(a, a.end)
        xb, vb = solution.phase_state(b, b.start)
        assert float(xa) == pytest.approx(float(xb), abs=1e-12)
        assert float(va) == pytest.approx(float(vb), abs=1e-9)


def test_friction_torque_in_stick_balances_spring(tang):
    # Fig. 9: while stuck, friction equals the driving torque and grows linearly to mu_s W R
    solution = ss.simulate(tang.pendulum(), 10.0)
    s = solution.sample(np.linspace(0, 10, 10001))
    stuck = s["stuck"]
    np.testing.assert_allclose(s["friction_torque"][stuck], s["driving_torque"][stuck], rtol=1e-14)
    assert s["friction_torque"][stuck].max() <= tang.static_torque * (1 + 1e-12)
    np.testing.assert_allclose(s["friction_torque"][~stuck], tang.kinetic_torque, rtol=1e-14)


def test_overdamped_and_critical_slip_coefficients(tang):
    with pytest.warns(ss.PhysicsWarning):
        case = tang.replace(damping_ratio=1.0)
    c = ss.analyse(ss.simulate(case.pendulum(), 50.0)).slip_coefficients
    assert c.amplitude is None and c.damped_frequency is None
    assert c.offset == pytest.approx(-case.kinetic_torque / case.equivalent_stiffness)


def test_time_grid_rejects_huge_grids(tang):
    solution = ss.simulate(tang.pendulum(), 60.0)
    with pytest.raises(ss.InputError, match="dt"):
        solution.time_grid(1e-9)
    with pytest.raises(ss.InputError, match="t = "):
        solution.sample(np.array([-1.0, 2.0]))


def test_undetermined_when_run_is_too_short(tang):
    s = ss.analyse(ss.simulate(tang.pendulum(), 1.0))
    assert s.regime == "undetermined" and not s.stick_slip
    assert math.isfinite(s.max_bit_speed)


def test_limit_cycle_closes(tang):
    # Figs. 10-11: the stick-slip phase-plane loop is closed; a steady run has none
    loop = ss.limit_cycle(ss.simulate(tang.pendulum(), 60.0))
    assert loop["relative_angle"][0] == pytest.approx(loop["relative_angle"][-1], abs=1e-9)
    assert loop["relative_speed"][0] == pytest.approx(-tang.rotary_speed, abs=1e-12)
    assert loop["stuck"].any() and (~loop["stuck"]).any()
    assert ss.limit_cycle(ss.simulate(tang.replace(wob=100e3).pendulum(), 60.0)) is None


def test_overdamped_string_with_table_at_rest_comes_to_rest(tang):
    with pytest.warns(ss.PhysicsWarning):
        case = tang.replace(damping_ratio=2.0, rotary_speed=0.0)
    for start in (ss.InitialState(0.0, 5.0), ss.InitialState(-40.0, 0.0)):
        s = ss.analyse(ss.simulate(case.pendulum(), 100.0, start))
        assert s.regime == "stuck"


@pytest.mark.parametrize("model", ["absolute", "relative"])
def test_energy_balance_of_self_consistent_variants(tang, model):
    # work of the table - friction and damping losses = change of kinetic + spring energy,
    # integrated by Simpson's rule, phase by phase, from the sampled closed form (quadrature
    # error < 1e-9 of the energy throughput with 4001 points per phase)
    from scipy.integrate import simpson

    case = tang.replace(damping_model=model, wob=170e3)
    p = case.pendulum()
    solution = ss.simulate(p, 20.0, ss.InitialState(-5.0, 25.0))
    # integrate phase by phase: the integrands jump at the events
    table_work = losses = 0.0
    for ph in solution.phases:
        t = np.linspace(ph.start, ph.end, 4001)
        s = solution.sample(t)
        # the massless string passes its torque to the table: spring, plus the damper if it is in the string
        table_torque = s["driving_torque"] + (s["damping_torque"] if model == "relative" else 0.0)
        damper_speed = s["relative_speed"] if model == "relative" else s["bit_speed"]
        table_work += simpson(table_torque * p.rotary_speed, x=t)
        losses += simpson(p.damping * damper_speed**2 + s["friction_torque"] * s["bit_speed"], x=t)
    start = solution.sample(np.array([0.0]))
    end = solution.sample(np.array([20.0]))

    def energy(s):
        return 0.5 * p.inertia * s["bit_speed"][0] ** 2 + 0.5 * p.stiffness * s["relative_angle"][0] ** 2

    stored = energy(end) - energy(start)
    assert table_work - losses == pytest.approx(stored, rel=1e-9, abs=1e-9 * (abs(table_work) + losses))
