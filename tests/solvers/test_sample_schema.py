"""One result schema: every model's samples have the same keys and units, and they are
consistent with each other (angles integrate speeds, the bit's torques balance)."""

import numpy as np
import pytest

import stickslip as ss
from stickslip.io.records import OUTCOME_KEYS, TIMESERIES_COLUMNS, run_record, timeseries_columns
from stickslip.models import build_model
from stickslip.solvers.phases import SAMPLE_UNITS

CASES = {
    "pendulum (closed form)": ("tang2017", {}),
    "pendulum (chain, Stribeck)": ("tang2017", {"friction_law": "stribeck", "friction_reference_speed": 2.0}),
    "lumped": ("tang2017", {"model": "lumped", "elements": 12}),
    "lumped, motor": ("examples/navarro_lopez_4dof.toml", {}),
    "distributed": ("tang2017", {"model": "distributed", "element_length": 50.0}),
}


@pytest.fixture(scope="module", params=list(CASES), ids=list(CASES))
def run(request):
    source, changes = CASES[request.param]
    case = ss.load_case(source).replace(duration=12.0, **changes)
    model = build_model(case)
    return model, model.simulate()


def test_same_keys_for_every_model(run):
    model, result = run
    t = np.linspace(0.0, result.duration, 1201)
    samples = result.sample(t)
    assert set(samples) == set(SAMPLE_UNITS)
    assert all(np.shape(samples[k]) == t.shape for k in samples)
    assert set(timeseries_columns(samples)) == set(TIMESERIES_COLUMNS.values())
    frame = result.to_pandas(t[:5])
    assert list(frame.columns) == [k for k in SAMPLE_UNITS if k != "time"]
    assert result.to_xarray(t[:5]).bit_speed.attrs["units"] == "rad/s"


def test_record_keys_are_the_same_for_every_model(run):
    model, result = run
    record = run_record(model, result)
    assert set(OUTCOME_KEYS) <= set(record)
    assert record["regime"] in ss.analysis.outcome.REGIMES
    baseline = build_model(ss.load_case("tang2017"))
    reference = run_record(baseline, baseline.simulate(12.0))
    extra = {"sections", "string_length_m"}
    assert set(record) - extra == set(reference) - extra


def test_angles_integrate_the_speeds(run):
    """bit_angle and table_angle are the time integrals of the speeds (Simpson on a fine
    grid: error ~ (dt)^4 f'''' for smooth stretches, and the stick/slip kinks cost O(dt^2))."""
    model, result = run
    from scipy.integrate import cumulative_simpson, cumulative_trapezoid

    if model.name == "distributed":  # angles are trapezoidal integrals of the recorded speeds
        s = result.sample()
        for angle, speed in (("bit_angle", "bit_speed"), ("table_angle", "table_speed")):
            integral = cumulative_trapezoid(s[speed], x=s["time"], initial=0.0)
            assert np.allclose(s[angle], integral, rtol=1e-12, atol=1e-9)
        assert np.allclose(s["relative_angle"], s["bit_angle"] - model.case.rotary_speed * s["time"])
        return
    t = np.linspace(0.0, result.duration, 24001)
    s = result.sample(t)

    for angle, speed in (("bit_angle", "bit_speed"), ("table_angle", "table_speed")):
        integral = s[angle][0] + cumulative_simpson(s[speed], x=t, initial=0.0)
        scale = np.max(np.abs(s[angle])) + 1.0
        assert np.max(np.abs(integral - s[angle])) < 2e-4 * scale, angle
    assert np.allclose(s["relative_speed"], s["bit_speed"] - s["table_speed"], rtol=0, atol=1e-12)


def test_bit_torques_balance(run):
    """J_bit dw/dt = driving + damping - friction (central differences inside slip phases:
    O(dt^2) error relative to the torque scale); a massless distributed bit balances exactly."""
    model, result = run
    t = np.linspace(0.0, result.duration, 60001)
    s = result.sample(t)
    net = s["driving_torque"] + s["damping_torque"] - s["friction_torque"]
    scale = np.max(np.abs(s["driving_torque"])) + 1.0
    if model.name == "distributed":  # on its record grid (interpolation mixes a stop's two sides)
        s = result.sample()
        net = s["driving_torque"] + s["damping_torque"] - s["friction_torque"]
        assert np.max(np.abs(net)) < 1e-9 * scale
        return
    inertia = model.chain().node_inertias()[-1] if model.name == "lumped" else model.case.equivalent_inertia
    if model.name == "pendulum" and not model.closed_form:
        inertia = model.chain().node_inertias()[-1]
    accel = np.gradient(s["bit_speed"], t)
    smooth = np.convolve(~s["stuck"], np.ones(41), "same") == 41  # well inside slip phases
    assert smooth.sum() > 1000
    assert np.max(np.abs(inertia * accel - net)[smooth]) < 2e-3 * scale
    assert np.all(s["bit_speed"][s["stuck"]] == 0.0)
