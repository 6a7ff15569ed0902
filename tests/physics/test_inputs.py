"""Input series (stickslip.physics.inputs): values, steps, closed-form integral, validation.

References: hand-computed trapezoids for the integral of a piecewise-linear series
(exact in binary for the values chosen), and scipy's ``quad`` of the same series as an
independent method (tolerance 1e-9 relative: quad's own error on a piecewise-linear
integrand with its kinks given as break points).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from stickslip.errors import InputError
from stickslip.physics.inputs import Inputs, Series


def test_values_are_linear_between_knots_constant_outside_and_right_continuous_at_steps():
    s = Series([0.0, 10.0, 10.0, 20.0], [1.0, 1.0, 2.0, 3.0])
    assert s.value(-5.0) == 1.0  # before the first knot: the first value
    assert s.value(5.0) == 1.0
    assert s.value(10.0) == 2.0  # at a step: the value after it
    assert s.value(np.nextafter(10.0, 0.0)) == 1.0
    assert s.value(15.0) == 2.5
    assert s.value(25.0) == 3.0  # after the last knot: the last value
    assert s.piecewise_linear and not s.is_constant
    np.testing.assert_array_equal(s.breakpoints(0.0, 30.0), [10.0, 20.0])


def test_segment_reports_the_affine_piece():
    s = Series([0.0, 10.0, 10.0, 20.0], [1.0, 1.0, 2.0, 3.0])
    assert s.segment(12.0) == (2.2, pytest.approx(0.1), 20.0)
    assert s.segment(10.0) == (2.0, pytest.approx(0.1), 20.0)
    assert s.segment(3.0) == (1.0, 0.0, 10.0)
    assert s.segment(30.0) == (3.0, 0.0, math.inf)
    assert Series([5.0], [2.0]).segment(1.0) == (2.0, 0.0, 5.0)


def test_integral_in_closed_form():
    """Phi(t) by hand: 1 x 10 = 10 to the step; then 2 x 5 + 0.1 x 25 / 2 = 11.25 to
    t = 15; 35 at t = 20; + 3 x 10 = 65 at t = 30 (all exact in binary)."""
    s = Series([0.0, 10.0, 10.0, 20.0], [1.0, 1.0, 2.0, 3.0])
    np.testing.assert_allclose(s.integral([0.0, 10.0, 15.0, 20.0, 30.0]), [0.0, 10.0, 21.25, 35.0, 65.0], rtol=1e-15)
    # knots after t = 0: constant before the first knot, integral from 0 (not from t_0)
    late = Series([2.0, 4.0], [1.0, 3.0])
    assert late.integral(1.0) == 1.0
    assert late.integral(-1.0) == -1.0
    assert late.integral(4.0) == pytest.approx(2.0 + 4.0, rel=1e-15)


@settings(max_examples=25, deadline=None)
@given(
    values=st.lists(st.floats(-50.0, 50.0), min_size=2, max_size=6),
    gaps=st.lists(st.floats(0.0, 5.0), min_size=5, max_size=5),
    t=st.floats(-3.0, 30.0),
)
def test_integral_matches_quadrature(values, gaps, t):
    """The closed-form integral against scipy quad (kinks given as break points)."""
    times = np.cumsum([0.5] + gaps[: len(values) - 1])
    s = Series(times, values)
    points = [p for p in times if min(0.0, t) < p < max(0.0, t)]
    reference = quad(lambda u: s.value(u), 0.0, t, points=points or None, limit=200, epsabs=1e-12)[0]
    scale = max(1.0, float(np.max(np.abs(values)))) * max(1.0, abs(t))
    assert abs(s.integral(t) - reference) <= 1e-9 * scale


def test_function_series_and_its_sampling():
    """A function is not piecewise linear; sampling it at spacing h interpolates within
    h^2/8 max|f''| (the linear-interpolation bound; here f = sin, max|f''| = 1)."""
    f = Series(function=math.sin, name="phi")
    assert not f.piecewise_linear and not f.is_constant
    assert f.value(1.0) == math.sin(1.0)
    assert f.integral(math.pi) == pytest.approx(2.0, rel=1e-12)
    h = 0.01
    s = f.sampled(h, 0.0, 10.0)
    t = np.linspace(0.0, 10.0, 7777)
    assert np.max(np.abs(s.value(t) - np.sin(t))) <= h * h / 8 * (1 + 1e-6)
    with pytest.raises(InputError):
        _ = f.knots


@pytest.mark.parametrize(
    ("times", "values", "field"),
    [
        ([0.0, 2.0, 1.0], [1.0, 2.0, 3.0], "rpm.time"),  # not sorted
        ([0.0, 1.0], [1.0, 2.0, 3.0], "rpm.value"),  # lengths differ
        ([0.0, math.nan], [1.0, 2.0], "rpm.time"),
        ([0.0, 1.0], [1.0, math.inf], "rpm.value"),
        ([], [], "rpm.time"),
        ([[0.0, 1.0]], [[1.0, 2.0]], "rpm.time"),
        ("abc", [1.0], "rpm.time"),
    ],
)
def test_bad_knots_are_refused_naming_the_field(times, values, field):
    with pytest.raises(InputError) as info:
        Series(times, values, name="rpm")
    assert info.value.field == field


def test_inputs_validation_and_defaults():
    with pytest.raises(InputError) as info:
        Inputs(wob=Series([0.0], [1e5]))
    assert info.value.field == "inputs.equivalent_radius"
    with pytest.raises(InputError):
        Inputs(wob=Series([0.0, 1.0], [1e5, -1.0]), equivalent_radius=0.07)
    with pytest.raises(InputError):
        Inputs(rotary_speed=5.0)
    with pytest.raises(InputError):
        Series([0.0], [1.0], function=math.sin)
    inputs = Inputs(wob=Series([0.0, 10.0], [1e5, 2e5]), equivalent_radius=0.072)
    assert inputs.normal_torque(5.0, 0.0) == pytest.approx(1.5e5 * 0.072, rel=1e-15)
    assert inputs.speed(3.0, 2.0) == 2.0
    assert inputs.angle(3.0, 2.0) == 6.0
    assert not inputs.is_constant and inputs.piecewise_linear
    assert Inputs(rotary_speed=Series.constant(3.0)).is_constant
