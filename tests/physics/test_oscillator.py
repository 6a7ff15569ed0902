"""Closed-form free oscillator against the matrix exponential (an independent method)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import expm

from stickslip.physics.oscillator import FreeOscillator

zetas = st.one_of(st.sampled_from([0.0, 0.999999, 1.0, 1.000001, 3.0]), st.floats(0.0, 5.0))


@given(zeta=zetas, wn=st.floats(0.1, 50.0), z0=st.floats(-10, 10), dz0=st.floats(-10, 10), t=st.floats(0.0, 20.0))
def test_response_equals_matrix_exponential(zeta, wn, z0, dz0, t):
    osc = FreeOscillator(zeta * wn, wn)
    z, dz = osc.response(z0, dz0, t)
    a = np.array([[0.0, 1.0], [-(wn**2), -2 * zeta * wn]])
    ref = expm(a * t) @ np.array([z0, dz0])
    scale = max(1.0, abs(z0) + abs(dz0) * (1 + t)) * max(1.0, wn)
    # both exact; expm's own error is ~1e-13 relative on this 2x2 problem
    assert z == pytest.approx(ref[0], abs=1e-10 * scale)
    assert dz == pytest.approx(ref[1], abs=1e-10 * scale * wn)


@settings(max_examples=200)
@given(zeta=zetas, wn=st.floats(0.2, 5.0), w0=st.floats(-5, 5), dw0=st.floats(-5, 5))
def test_zeros_are_zeros_and_none_are_missed(zeta, wn, w0, dw0):
    osc = FreeOscillator(zeta * wn, wn)
    horizon = 30.0
    found = osc.zeros(w0, dw0, horizon, limit=1000)
    grid = np.linspace(0.0, horizon, 30001)
    w = osc.response(w0, dw0, grid)[0]
    amp = np.abs(w).max() + 1e-300
    # every returned time is a zero of w (relative to its size over the window)
    for t in found:
        assert abs(osc.response(w0, dw0, t)[0]) <= 1e-9 * amp
    # every sign change seen on a fine grid has a returned zero inside its cell, except
    # where w is already zero to rounding at a cell end (a zero within ~1e-16 s of t = 0
    # may be rounded onto t = 0 and dropped: zeros are sought in (0, t_max])
    tiny = 1e-12 * amp
    flips = np.nonzero((np.sign(w[:-1]) * np.sign(w[1:]) < 0) & (np.abs(w[:-1]) > tiny) & (np.abs(w[1:]) > tiny))[0]
    for i in flips:
        assert np.any((found >= grid[i] - 1e-9) & (found <= grid[i + 1] + 1e-9))


def test_regimes():
    assert FreeOscillator(0.5, 1.0).regime == "underdamped"
    assert FreeOscillator(1.0, 1.0).regime == "critical"
    assert FreeOscillator(2.0, 1.0).regime == "overdamped"


def test_overdamped_far_future_does_not_overflow():
    osc = FreeOscillator(50.0, 1.0)
    z, dz = osc.response(1.0, 0.0, 1e4)
    assert np.isfinite(z) and np.isfinite(dz) and abs(z) < 1.0
