"""Soft-string torque and drag (stickslip.physics.torque_drag) and the case's T&D.

References, each with its tolerance's reason:
* closed forms: a straight inclined hole (exact in the element balance: rounding, 1e-12);
  the capstan exp(mu beta) on a weightless arc and mu r F beta for its torque, and the
  weighted planar build arc F(I) = C e^(-mu I) + A cos I + B sin I (derived in
  _weighted_arc below) -- the scheme is second order, so the error must fall 4x per
  halving and be below the stated bound at the finest grid;
* an independent integration of the continuous soft-string equations by solve_ivp
  (stickslip.testing.soft_string) on the real Volve 15/9-F-5 survey and string;
* welleng 0.30's TorqueDrag (test extra) where it and we use the same equations: a straight
  inclined hole and a constant-inclination turn (its explicit first-order step converges
  to ours: 1e-4 at 10 m stations, 2.7e-5 at 2 m). In build and drop sections welleng (like
  pro-well-plan/torque_drag) adds the tension term F dI and the weight term w sin I where
  the vector balance subtracts them in a build (tension pulls the pipe to the high side,
  weight to the low side): our sign is checked by the weighted-arc closed form and the ODE.
"""

import math

import numpy as np
import pytest

import stickslip as ss
from stickslip.config.well import torque_and_drag as case_torque_and_drag
from stickslip.errors import InputError
from stickslip.physics.survey import Survey
from stickslip.physics.torque_drag import (
    LOAD_CASES,
    StringLoads,
    buoyancy_factor,
    buoyed_weight_per_length,
    torque_and_drag,
)

MU, R = 0.3, 0.07


def test_straight_inclined_hole_closed_form():
    inc, length, w = math.radians(40.0), 3000.0, 250.0
    path = Survey((0.0, length), (inc, inc), (0.3, 0.3)).path()
    loads = StringLoads(np.linspace(0, length, 301), w, R, MU)
    wob, tob = 1e5, 5e3
    expect = {
        "pulling out": (w * length * (math.cos(inc) + MU * math.sin(inc)), 0.0),
        "running in": (w * length * (math.cos(inc) - MU * math.sin(inc)), 0.0),
        "rotating off bottom": (w * length * math.cos(inc), MU * w * length * math.sin(inc) * R),
        "rotating on bottom": (w * length * math.cos(inc) - wob, MU * w * length * math.sin(inc) * R + tob),
    }
    for case, (hookload, torque) in expect.items():
        result = torque_and_drag(path, loads, case, wob=wob, torque_on_bit=tob)
        assert result.hookload == pytest.approx(hookload, rel=1e-12)
        assert result.surface_torque == pytest.approx(torque, rel=1e-12, abs=1e-9)
        assert np.allclose(result.normal_force_per_length, w * math.sin(inc), rtol=1e-12)


def _arc(n, beta=math.pi / 2, radius=500.0):
    length = radius * beta
    return Survey((0.0, length), (0.0, beta), (0.0, 0.0)).path(), np.linspace(0, length, n + 1)


def test_capstan_on_a_weightless_arc_second_order():
    beta, tension = math.pi / 2, 1e5
    errors = []
    for n in (10, 20, 40, 80):
        path, md = _arc(n, beta)
        loads = StringLoads(md, 0.0, R, MU)
        out = torque_and_drag(path, loads, "pulling out", bit_force=tension)
        errors.append(out.hookload - tension * math.exp(MU * beta))
        turning = torque_and_drag(path, loads, "rotating off bottom", bit_force=tension)
        assert turning.hookload == tension  # no axial friction while rotating (Johancsik)
        assert turning.surface_torque == pytest.approx(MU * R * tension * beta, rel=2e-3)
    ratios = [a / b for a, b in zip(errors[:-1], errors[1:])]
    assert all(3.9 < r < 4.1 for r in ratios), ratios  # second order
    assert abs(errors[-1]) / (tension * math.exp(MU * beta)) < 2e-5


def _weighted_arc(theta, theta_bit, f_bit, a, mu):
    """Closed form of dF/dI = -a cos I - mu (F - a sin I) (pulling out of a planar build of
    curvature kappa, a = w / kappa, where F > a sin I): particular A cos I + B sin I with
    A = -2 mu a / (1 + mu^2), B = -a (1 - mu^2) / (1 + mu^2), plus C e^(-mu I)."""
    big_a = -2 * mu * a / (1 + mu**2)
    big_b = -a * (1 - mu**2) / (1 + mu**2)
    c = (f_bit - big_a * math.cos(theta_bit) - big_b * math.sin(theta_bit)) * math.exp(mu * theta_bit)
    return c * math.exp(-mu * theta) + big_a * math.cos(theta) + big_b * math.sin(theta)


def test_weighted_build_arc_closed_form():
    kappa, final, w, f_bit = math.radians(3.0) / 30.0, math.radians(60.0), 300.0, 3e5
    length = final / kappa
    path = Survey((0.0, length), (0.0, final), (0.0, 0.0)).path()
    exact = _weighted_arc(0.0, final, f_bit, w / kappa, MU)
    errors = []
    for n in (25, 50, 100, 200):
        loads = StringLoads(np.linspace(0, length, n + 1), w, R, MU)
        result = torque_and_drag(path, loads, "pulling out", bit_force=f_bit)
        errors.append(result.hookload - exact)
    ratios = [a / b for a, b in zip(errors[:-1], errors[1:])]
    assert all(3.8 < r < 4.2 for r in ratios), ratios
    assert abs(errors[-1]) / exact < 1e-6


def test_buoyancy():
    area = math.pi / 4 * (0.127**2 - 0.1086**2)
    assert buoyed_weight_per_length(7850, area, 1460) == pytest.approx((7850 - 1460) * area * 9.80665, rel=1e-15)
    assert buoyancy_factor(7850, 1460) == pytest.approx(1 - 1460 / 7850, rel=1e-15)
    # a vertical string in mud: hookload = buoyed weight, the same tripping in and out
    case = ss.load_case("volve-f5")
    result = case_torque_and_drag(case)
    expect = sum(
        buoyed_weight_per_length(s.density, math.pi / 4 * (s.outer_diameter**2 - s.inner_diameter**2), 1460.0)
        * s.length
        for s in case.string.sections
    )
    for name in ("pulling out", "running in", "rotating off bottom"):
        assert result.cases[name].hookload == pytest.approx(expect, rel=1e-12)
    assert result.cases["rotating on bottom"].hookload == pytest.approx(expect - case.wob, rel=1e-12)
    assert result.cases["rotating off bottom"].surface_torque == 0.0


def test_volve_against_the_continuous_soft_string_ode():
    """The real survey and string: our chord balance (halved 10 m grid) against the
    continuous equations integrated by solve_ivp (rtol 1e-10): agreement to the reported
    discretisation error estimate (times 2 for safety), and that estimate is small."""
    from stickslip.config.well import element_grid, hole, string_loads
    from stickslip.testing.soft_string import soft_string_ode

    case = ss.load_case("volve-f5-survey")
    ours = case_torque_and_drag(case)
    survey, _ = hole(case)
    path = survey.path()
    grid = element_grid(case, survey, 10.0)
    loads = string_loads(case, grid)
    for name in ("pulling out", "rotating on bottom"):
        sign, rotating, on_bottom = LOAD_CASES[name]
        hookload, torque = soft_string_ode(
            path,
            grid,
            loads.weight,
            loads.radius,
            case.contact_friction,
            sign=sign,
            rotating=rotating,
            bit_force=-case.wob if on_bottom else 0.0,
            bit_torque=case.kinetic_torque if on_bottom and rotating else 0.0,
            rtol=1e-10,
        )
        herr, terr = ours.errors[name]
        assert abs(ours.cases[name].hookload - hookload) <= 2 * herr + 1e-9 * abs(hookload)
        assert abs(ours.cases[name].surface_torque - torque) <= 2 * terr + 1e-9
        assert herr < 1e-5 * hookload and terr < 1e-5 * max(torque, 1.0)


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_against_welleng_where_the_equations_agree():
    welleng = pytest.importorskip("welleng")
    from welleng.architecture import BHA, WellBore
    from welleng.torque_drag import TorqueDrag

    length, w_air, od, mu, steel, mud = 3000.0, 300.0, 0.127, 0.25, 7.85, 1.2
    buoyed = w_air * (1 - mud / steel)
    md = np.arange(0.0, length + 1, 2.0)
    for inc, azi in ((np.full_like(md, 40.0), np.full_like(md, 30.0)), (np.full_like(md, 60.0), 30 + 60 * md / length)):
        survey = welleng.survey.Survey(md=md, inc=inc, azi=azi)
        hole = WellBore("hole", 0, length, method="top_down")
        hole.add_section(id=0.2159, bottom=length, coeff_friction_sliding=mu)
        string = BHA("string", 0, length, method="top_down")
        string.add_section(od=od, bottom=length, unit_weight=w_air, density=steel)
        theirs = TorqueDrag(survey, hole, string, mud)
        path = Survey.from_degrees(md, inc, azi).path()
        loads = StringLoads(np.linspace(0, length, 1501), buoyed, od / 2, mu)
        ours = {c: torque_and_drag(path, loads, c) for c in ("pulling out", "running in", "rotating off bottom")}
        # welleng's explicit step is first order: 2.7e-5 at 2 m stations on the turn
        assert theirs.tension["pickup"][0] == pytest.approx(ours["pulling out"].hookload, rel=5e-5)
        assert theirs.tension["slackoff"][0] == pytest.approx(ours["running in"].hookload, rel=5e-5)
        assert theirs.tension["rotating"][0] == pytest.approx(ours["rotating off bottom"].hookload, rel=5e-5)
        assert theirs.torque["rotating"][0] == pytest.approx(ours["rotating off bottom"].surface_torque, rel=1e-4)


def test_bad_inputs_refused():
    path = Survey((0.0, 100.0), (0.0, 0.0), (0.0, 0.0)).path()
    with pytest.raises(InputError, match="survey TD"):
        torque_and_drag(path, StringLoads(np.linspace(0, 200, 3), 100.0, R, MU))
    with pytest.raises(InputError, match="load case"):
        torque_and_drag(path, StringLoads(np.linspace(0, 100, 3), 100.0, R, MU), "drilling sideways")
    with pytest.raises(InputError, match="contact radii"):
        StringLoads(np.linspace(0, 100, 3), 100.0, 0.0, MU)
    with pytest.raises(InputError, match="friction factors"):
        StringLoads(np.linspace(0, 100, 3), 100.0, R, -0.1)


def test_volve_case_summary_reports_the_depth_and_the_numbers():
    summary = case_torque_and_drag(ss.load_case("volve-f5-survey")).summary()
    assert summary["survey_td_m"] == 3790.0 and summary["bit_depth_m"] == pytest.approx(3126.19)
    assert "663.81 m shorter" in summary["depth_note"]
    assert summary["max_inclination_deg"] == pytest.approx(55.13)
    # with the survey the string rests on the wall: a surface torque off bottom, drag
    assert summary["surface_torque_rotating_off_bottom_Nm"] > 10e3
    assert summary["hookload_pulling_out_N"] > summary["hookload_rotating_off_bottom_N"]
    assert summary["hookload_running_in_N"] < summary["hookload_rotating_off_bottom_N"]
    vertical = case_torque_and_drag(ss.load_case("volve-f5")).summary()
    assert vertical["survey_td_m"] is None and vertical["surface_torque_rotating_off_bottom_Nm"] == 0.0


def test_refined_grid_is_the_gap_by_gap_linspace():
    """refine_grid (vectorised) against the gap-by-gap np.linspace it replaced (an independent
    evaluation of the same definition): equal to the last bit on random depth sets, with
    gaps shorter and longer than the element length."""
    from stickslip.physics.torque_drag import refine_grid

    rng = np.random.default_rng(7)
    for _ in range(50):
        sets = [np.sort(rng.uniform(0.0, 3000.0, rng.integers(1, 40))) for _ in range(rng.integers(1, 4))]
        length = float(rng.uniform(0.5, 200.0))
        points = np.unique(np.concatenate(sets))
        expected = [points[:1]]
        for a, b in zip(points[:-1], points[1:]):
            parts = max(1, math.ceil((b - a) / length - 1e-9))
            expected.append(np.linspace(a, b, parts + 1)[1:])
        assert np.array_equal(refine_grid(*sets, max_length=length), np.concatenate(expected))
    assert np.array_equal(refine_grid(np.array([5.0]), max_length=1.0), np.array([5.0]))
