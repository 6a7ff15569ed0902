"""Awkward corners for every model: reversed rotation, zero WOB, zero rpm, overdamping."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from stickslip.config.casefile import load_case
from stickslip.errors import PhysicsWarning
from stickslip.models import build_model

KINDS = {
    "pendulum-chain": ["friction.law=stribeck", "friction.reference_speed=2"],
    "lumped": ["model.kind=lumped", "model.elements=12"],
    "distributed": ["model.kind=distributed", "model.element_length=50 m", "model.bha=rigid"],
}


def _case(kind, *extra):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        return load_case("tang2017", KINDS[kind] + list(extra))


@pytest.mark.parametrize("kind", list(KINDS))
def test_reversed_table_mirrors_the_motion(kind):
    """Friction and strings are odd in speed: phi -> -phi gives w_bit(t) -> -w_bit(t)."""
    forward = build_model(_case(kind))
    backward = build_model(_case(kind, "operation.rotary_speed=-100 rpm"))
    t = np.linspace(0.0, 30.0, 3001)
    a = forward.simulate(30.0).sample(t)["bit_speed"]
    b = backward.simulate(30.0).sample(t)["bit_speed"]
    assert np.allclose(a, -b, rtol=0, atol=1e-6 * np.max(np.abs(a)))


@pytest.mark.parametrize("kind", list(KINDS))
def test_zero_wob_never_sticks(kind):
    model = build_model(_case(kind, "operation.wob=0 N"))
    run = model.simulate(30.0)
    assert not any(ph.kind == "stick" and ph.end - ph.start > 0 for ph in run.phases)
    assert not model.summary(run).stick_slip


@pytest.mark.parametrize("kind", list(KINDS))
def test_zero_rpm_stays_stuck(kind):
    """Table at rest, bit released at the static limit: with a friction drop (Coulomb) the
    string unwinds once and the bit then rests for good; at T(0+) = T_s (Stribeck) it
    never moves. Nothing winds the string again, so the run ends stuck."""
    model = build_model(_case(kind, "operation.rotary_speed=0 rpm"))
    run = model.simulate(20.0)
    assert model.summary(run).regime == "stuck"
    assert np.all(run.sample(np.linspace(10.0, 20.0, 50))["bit_speed"] == 0.0)


def test_overdamped_lumped_string_never_sticks_again():
    """String damping at zeta = 1.2 on the first mode: after the release the bit slides."""
    model = build_model(_case("lumped", "damping.ratio=1.2", "damping.placement=string"))
    summary = model.summary(model.simulate(60.0))
    assert not summary.stick_slip and summary.regime == "steady"


def test_very_high_rpm_is_steady_in_every_model():
    for kind in KINDS:
        model = build_model(_case(kind, "operation.rotary_speed=400 rpm"))
        assert not model.summary(model.simulate(40.0)).stick_slip, kind
