"""Time-varying inputs in the case: [operation] series in the case file, the models'
routing (exact chain solver between knots, the wave model per step), and refusals."""

import tomllib

import numpy as np
import pytest

import stickslip as ss
from stickslip.config.casefile import case_from_dict, case_toml
from stickslip.errors import InputError
from stickslip.models import bisect_critical_wob, build_model
from stickslip.physics.inputs import Series

STEP = ["operation.rotary_speed_series={time=[0,20,20,60],value=[100,100,140,140]}"]
RAMP = ["operation.wob_series={time=[0,60],value=['160 kN','220 kN']}"]


def test_series_from_the_case_file_in_si():
    case = ss.load_case("tang2017", STEP + RAMP)
    speed, wob = case.operation.rotary_speed_series, case.operation.wob_series
    assert speed.value(30.0) == pytest.approx(140 * ss.units.RPM, rel=1e-15)  # bare numbers are rpm
    assert wob.value(30.0) == pytest.approx(190e3, rel=1e-15)
    assert case.rotary_speed == speed.value(0.0) and case.wob == 160e3
    assert case.inputs.equivalent_radius == case.equivalent_radius
    assert case_from_dict(tomllib.loads(case_toml(case))) == case  # written back exactly


def test_a_scalar_that_disagrees_with_its_series_is_refused():
    with pytest.raises(InputError, match="rotary_speed_series at t = 0"):
        ss.load_case("tang2017", ["operation.rotary_speed_series={time=[0,10],value=[60,80]}"])
    case = ss.load_case("tang2017", STEP)
    with pytest.raises(InputError, match="rotary_speed"):
        case.replace(rotary_speed=5.0)
    moved = case.replace(rotary_speed_series=Series([0.0, 5.0], [3.0, 4.0]))  # sets its start value
    assert moved.rotary_speed == 3.0


@pytest.mark.parametrize("model", ["pendulum", "lumped", "distributed"])
def test_every_model_runs_the_series(model):
    case = ss.load_case("tang2017", STEP + RAMP).replace(model=model, duration=40.0, elements=10)
    m = build_model(case)
    if model == "pendulum":
        assert not m.closed_form  # a varying input takes the chain path
    run = m.simulate()
    t = np.array([10.0, 30.0])
    s = run.sample(t)
    np.testing.assert_allclose(s["table_speed"], [100 * ss.units.RPM, 140 * ss.units.RPM], rtol=1e-12)
    summary = m.summary(run)  # severity and speed ratio against the window's mean table speed
    assert summary.speed_ratio == pytest.approx(summary.peak_bit_speed / (140 * ss.units.RPM), rel=1e-3)


@pytest.mark.parametrize("model", ["lumped", "distributed"])
def test_a_constant_series_is_the_scalar_run(model):
    base = ss.load_case("tang2017").replace(model=model, duration=20.0, elements=10)
    constant = base.replace(rotary_speed_series=Series([0.0, 20.0], [base.rotary_speed] * 2))
    a, b = build_model(base).simulate(), build_model(constant).simulate()
    assert [(p.kind, p.start, p.end) for p in a.phases] == [(p.kind, p.start, p.end) for p in b.phases]


def test_the_critical_wob_needs_a_constant_wob():
    case = ss.load_case("tang2017", RAMP).replace(model="lumped", elements=5)
    with pytest.raises(InputError, match="wob_series"):
        bisect_critical_wob(case)
