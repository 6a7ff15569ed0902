"""Friction laws (stickslip.physics.friction): the protocol, the registry, the built-in laws,
the Ritto-type law and user callables.

References: the formulas of the former ``FrictionLaw`` dataclass at commit 3078044 (copied
verbatim below, the same arithmetic: compared with ==); the published Ritto torque
(Ritto, Soize & Sampaio 2009) written out in the test; analytic derivatives for the
finite-difference slope of user laws.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.errors import InputError, UnitError
from stickslip.physics.friction import (
    CallableFriction,
    CoulombLaw,
    FrictionLaw,
    RittoFriction,
    StribeckLaw,
    TanhLaw,
    friction_law,
    friction_law_entry,
    friction_law_from_table,
    friction_laws,
    register_friction_law,
)
from stickslip.physics.friction import base as friction_base
from stickslip.units import KINDS

SPEEDS = np.array([-30.0, -2.5, -1e-3, -0.0, 0.0, 1e-9, 0.3, 1.0, 2.0, 7.5, 40.0])


def _old_coefficient(name, mu_s, mu_k, decay, v_f, speed):
    """FrictionLaw.coefficient at commit 3078044 (verbatim arithmetic)."""
    w = np.abs(np.asarray(speed, dtype=float))
    drop = mu_s - mu_k
    if name == "coulomb":
        return np.full_like(w, mu_k) if w.ndim else mu_k + 0.0 * w
    if name == "stribeck":
        return mu_k + drop * np.exp(-decay * w / v_f)
    return mu_k + drop * (1.0 - np.tanh(w / v_f))


def _old_slope(name, mu_s, mu_k, decay, v_f, speed):
    """FrictionLaw.slope at commit 3078044 (verbatim arithmetic)."""
    w = np.abs(np.asarray(speed, dtype=float))
    drop = mu_s - mu_k
    if name == "coulomb":
        return 0.0 * w
    if name == "stribeck":
        rate = decay / v_f
        return -drop * rate * np.exp(-rate * w)
    return -drop / v_f / np.cosh(w / v_f) ** 2


@pytest.fixture
def scratch_law():
    """Register a test law and remove it afterwards (the registry is module state)."""
    names = []

    def register(name, *args, **kwargs):
        names.append(name)
        return register_friction_law(name, *args, **kwargs)

    yield register
    for name in names:
        friction_base._REGISTRY.pop(name, None)


def test_builtin_laws_are_registered_and_satisfy_the_protocol():
    assert {"coulomb", "stribeck", "tanh", "ritto"} <= set(friction_laws())
    laws = [
        FrictionLaw("coulomb", 0.8, 0.5),
        FrictionLaw("stribeck", 0.8, 0.5, 0.9, 2.0),
        FrictionLaw("tanh", 0.8, 0.5, reference_speed=2.0),
        friction_law("ritto", equivalent_radius=0.072),
        CallableFriction(lambda w: 0.5 + 0.3 * np.exp(-w), mu_static=0.8),
        CallableFriction(lambda w: 0.4 * np.tanh(3.0 * w)),
    ]
    for law in laws:
        assert isinstance(law, FrictionLaw)
    assert [law.name for law in laws] == ["coulomb", "stribeck", "tanh", "ritto", "callable", "callable"]
    assert [law.sticks for law in laws] == [True, True, True, False, True, False]
    assert [law.piecewise_linear for law in laws] == [True, False, False, False, False, False]
    assert not isinstance(object(), FrictionLaw)


def test_named_constructor_keeps_the_former_signature_and_validation():
    law = FrictionLaw(" Stribeck ", 0.8, 0.5, decay=0.9, reference_speed=2.0, regularisation=0.1)
    assert isinstance(law, StribeckLaw) and law.name == "stribeck"
    assert (law.mu_static, law.mu_kinetic, law.decay, law.reference_speed, law.regularisation) == (
        0.8,
        0.5,
        0.9,
        2.0,
        0.1,
    )
    assert isinstance(FrictionLaw(), CoulombLaw) and FrictionLaw() == CoulombLaw(0.8, 0.5, 0.0)
    assert isinstance(FrictionLaw("tanh"), TanhLaw)
    # every classic argument is still validated, used by the law or not (as before)
    for kwargs, field in (
        ({"mu_static": -1.0}, "mu_static"),
        ({"mu_kinetic": math.nan}, "mu_kinetic"),
        ({"decay": 0.0}, "friction.decay"),
        ({"reference_speed": -2.0}, "friction.reference_speed"),
        ({"regularisation": -1e-3}, "friction.regularisation"),
    ):
        with pytest.raises(InputError, match=rf"^{field} = "):
            FrictionLaw("coulomb", **kwargs)


def test_unknown_law_names_the_registered_ones():
    with pytest.raises(InputError, match=r"^friction.law = 'magic' .*one of coulomb, ritto, stribeck, tanh"):
        FrictionLaw("magic", 0.8, 0.5)
    with pytest.raises(InputError, match=r"^friction.law = 'magic'"):
        friction_law("magic")


def test_registry_declares_keys_with_unit_kinds_and_defaults():
    ritto = friction_law_entry("ritto")
    assert [(p.name, p.kind, p.default) for p in ritto.parameters] == [
        ("torque_arm", "length", 0.024),
        ("alpha1", "inverse_bit_speed", 1.91),
        ("alpha2", "inverse_bit_speed", 8.5),
        ("alpha3", "inverse_bit_speed_squared", 5.47),
    ]
    assert ritto.context == ("equivalent_radius",)
    stribeck = friction_law_entry("stribeck")
    assert {p.name: p.kind for p in stribeck.parameters} == {
        "mu_static": None,
        "mu_kinetic": None,
        "decay": None,
        "reference_speed": "bit_speed",
        "regularisation": "bit_speed",
    }
    for name in friction_laws():
        for p in friction_law_entry(name).parameters:
            assert p.kind is None or p.kind in KINDS
    with pytest.raises(InputError, match=r"^friction.decay = 2 .*a key of the ritto law"):
        friction_law("ritto", equivalent_radius=0.072, decay=2.0)
    with pytest.raises(InputError, match=r"^friction.equivalent_radius = None"):
        friction_law("ritto")
    # the case's context values may be passed to any law; those that do not declare them ignore them
    assert friction_law("coulomb", equivalent_radius=0.072) == FrictionLaw("coulomb")
    assert FrictionLaw("ritto", 0.8, 0.5, equivalent_radius=0.072) == friction_law("ritto", equivalent_radius=0.072)
    with pytest.raises(InputError, match=r"^friction.alpha1 = -1"):
        friction_law("ritto", equivalent_radius=0.072, alpha1=-1.0)


def test_a_registered_law_is_built_by_name(scratch_law):
    """A new law: one class and one register call (the solver-level run is in
    tests/solvers/test_friction_laws.py)."""
    scratch_law("flat", lambda level: CoulombLaw(level, level), [("level", None, None, "mu")])
    assert "flat" in friction_laws()
    law = FrictionLaw("flat", 0.8, 0.5, level=0.3)  # classic args validated, not passed on
    assert law == CoulombLaw(0.3, 0.3)
    with pytest.raises(InputError, match=r"^friction.level = None .*required by the flat law"):
        friction_law("flat")
    with pytest.raises(InputError, match=r"^friction.level kind = 'speed'"):
        register_friction_law("bad", CoulombLaw, [("level", "speed", 1.0)])


@pytest.mark.parametrize("name", ["coulomb", "stribeck", "tanh"])
def test_classic_laws_use_the_former_arithmetic_bit_for_bit(name):
    """coefficient and slope equal the code at 3078044 exactly (same operations), scalar
    and array, and the regularised torque and its derivative keep the solver's formulas."""
    mu_s, mu_k, decay, v_f = 0.8, 0.55, 0.9, 2.0
    law = FrictionLaw(name, mu_s, mu_k, decay, v_f)
    assert np.array_equal(law.coefficient(SPEEDS), _old_coefficient(name, mu_s, mu_k, decay, v_f, SPEEDS))
    assert np.array_equal(law.slope(SPEEDS), _old_slope(name, mu_s, mu_k, decay, v_f, SPEEDS))
    for w in SPEEDS:
        assert law.coefficient(w) == _old_coefficient(name, mu_s, mu_k, decay, v_f, w)
        assert law.slope(w) == _old_slope(name, mu_s, mu_k, decay, v_f, w)
    eps, normal = 0.3, 1.2e4
    smooth = FrictionLaw(name, mu_s, mu_k, decay, v_f, eps)
    old_torque = normal * _old_coefficient(name, mu_s, mu_k, decay, v_f, SPEEDS) * np.tanh(SPEEDS / eps)
    assert np.array_equal(smooth.torque(SPEEDS, normal), old_torque)
    assert np.array_equal(smooth.regularised_torque(SPEEDS, normal), old_torque)
    mu = _old_coefficient(name, mu_s, mu_k, decay, v_f, SPEEDS)
    slope = _old_slope(name, mu_s, mu_k, decay, v_f, SPEEDS)
    old_dtorque = normal * (slope * np.sign(SPEEDS) * np.tanh(SPEEDS / eps) + mu / eps / np.cosh(SPEEDS / eps) ** 2)
    assert np.array_equal(smooth.torque_slope(SPEEDS, normal), old_dtorque)
    assert law.sticks and not smooth.sticks


def test_ritto_law_is_the_published_torque():
    """mu(w) W R_bar = W a (tanh(a1 w) + a2 w / (1 + a3 w^2)) (Ritto et al. 2009, issue #9's
    values), to round-off (a / R_bar then x R_bar: 2 ulp); its slope against the analytic
    derivative written here; odd torque, 0 at rest, no static limit."""
    wob, radius = 160e3, 0.072
    law = friction_law("ritto", equivalent_radius=radius)
    assert isinstance(law, RittoFriction) and law.torque_arm == 0.024
    w = np.linspace(-20.0, 20.0, 4001)
    published = wob * 0.024 * (np.tanh(1.91 * w) + 8.5 * w / (1.0 + 5.47 * w**2))
    assert np.allclose(law.torque(w, wob * radius), published, rtol=1e-15, atol=1e-12)
    assert np.allclose(law.coefficient(w) * wob * radius, np.abs(published), rtol=1e-15, atol=1e-12)
    dpublished = wob * 0.024 * (1.91 / np.cosh(1.91 * w) ** 2 + 8.5 * (1.0 - 5.47 * w**2) / (1.0 + 5.47 * w**2) ** 2)
    assert np.allclose(law.torque_slope(w, wob * radius), dpublished, rtol=1e-14, atol=1e-9)
    assert np.allclose(law.slope(w), dpublished / (wob * radius), rtol=1e-14, atol=1e-15)  # mu' even
    assert law.torque(0.0, wob * radius) == 0.0
    assert not law.sticks and law.mu_static == 0.0
    assert law.mu_kinetic == pytest.approx(0.024 / radius, rel=1e-15)
    # the hump term peaks at 1/sqrt(a3) = 0.43 rad/s, the total torque a little above
    # (0.54 rad/s on this grid), then weakens towards W a
    peak = w[np.argmax(published)]
    assert 1.0 / math.sqrt(5.47) < peak < 2.0 / math.sqrt(5.47)
    assert published[-1] == pytest.approx(wob * 0.024, rel=0.1)


def test_user_callable_validation_names_the_field():
    with pytest.raises(InputError, match=r"^friction.mu = 'x'"):
        CallableFriction("x")
    with pytest.raises(InputError, match=r"^friction.slope = 3"):
        CallableFriction(lambda w: 0.5 + 0 * w, mu_static=0.8, slope=3)
    with pytest.raises(InputError, match=r"^friction.mu .*mu\(\|w\|\) >= 0"):
        CallableFriction(lambda w: w - 1.0, mu_static=0.8)
    with pytest.raises(InputError, match=r"^friction.mu .*finite values"):
        CallableFriction(lambda w: 1.0 / (w - 1.0) ** 2, mu_static=0.8)
    with pytest.raises(InputError, match=r"^friction.mu .*opposing the motion"):
        CallableFriction(lambda w: -0.3 * np.tanh(w))
    with pytest.raises(InputError, match=r"^friction.mu .*mu\(0\) = 0 for a smooth law"):
        CallableFriction(lambda w: np.where(w >= 0.0, 0.3, -0.3))  # a jump at rest: give mu_static
    with pytest.raises(InputError, match=r"^friction.mu .*evaluates.*ZeroDivisionError"):
        CallableFriction(lambda w: 1.0 / 0.0, mu_static=0.8)
    with pytest.raises(InputError, match=r"^friction.mu_static = -0.1"):
        CallableFriction(lambda w: 0.5 + 0 * w, mu_static=-0.1)


def test_user_callable_scalar_and_vectorised_agree():
    """A scalar-only mu (math.exp, called per element) and its numpy twin give the same
    values and finite-difference slopes, exactly (same arithmetic per point)."""
    vec = CallableFriction(lambda w: 0.5 + 0.3 * np.exp(-w / 2.0), mu_static=0.8)
    sca = CallableFriction(lambda w: 0.5 + 0.3 * math.exp(-w / 2.0), mu_static=0.8)
    assert vec._vectorised and not sca._vectorised
    assert np.array_equal(vec.coefficient(SPEEDS), sca.coefficient(SPEEDS))
    assert np.allclose(vec.slope(SPEEDS), sca.slope(SPEEDS), rtol=1e-12, atol=0)
    assert isinstance(sca.coefficient(1.0), float) and sca.coefficient(1.0) == vec.coefficient(1.0)


@settings(max_examples=30, deadline=None)
@given(speed=st.floats(-50.0, 50.0), v_f=st.floats(0.2, 10.0), drop=st.floats(0.0, 0.6))
def test_finite_difference_slope_error_is_as_documented(speed, v_f, drop):
    """The default slope of a user law (central difference, h = eps^(1/3) max(1, |w|);
    second-order one-sided within h of zero) against the analytic Stribeck slope: error
    below 1e-8 of the coefficient scale over the speed scale (documented ~1e-10 for a
    1 rad/s scale; the bound allows v_f down to 0.2 rad/s, where h^2 mu''' grows)."""
    user = CallableFriction(lambda w: 0.3 + drop * np.exp(-w / v_f), mu_static=0.3 + drop)
    exact = StribeckLaw(0.3 + drop, 0.3, 1.0, v_f).slope(speed)
    assert abs(float(user.slope(speed)) - float(exact)) <= 1e-8 * (0.3 + drop) / v_f
    smooth = CallableFriction(lambda w: drop * np.tanh(w / v_f))
    exact_smooth = drop / v_f / np.cosh(speed / v_f) ** 2
    assert abs(float(smooth.torque_slope(speed, 1.0)) - exact_smooth) <= 1e-8 * max(drop, 1e-3) / v_f


def test_a_case_file_friction_table_builds_the_ritto_law():
    """The README's case-file snippet, read generically: each key parsed with its declared
    unit kind (24 mm -> 0.024 m exactly as a length), R_bar from the case (context), the
    pendulum's mu_static / mu_kinetic allowed alongside (``shared``)."""
    import tomllib

    table = tomllib.loads(
        """
        [friction]
        law = "ritto"
        mu_static = 0.8                 # still read by the pendulum analysis
        mu_kinetic = 0.5
        torque_arm = "24 mm"            # a: torque per unit WOB
        alpha1 = "1.91 s/rad"
        alpha2 = 8.5                    # bare numbers are SI (s/rad)
        alpha3 = "5.47 s^2/rad^2"
        """
    )["friction"]
    law = friction_law_from_table(table, shared=("mu_static", "mu_kinetic"), equivalent_radius=0.072)
    assert law == friction_law("ritto", equivalent_radius=0.072)
    with pytest.raises(InputError, match=r"^friction.mu_static = 0.8 .*a key of the ritto law"):
        friction_law_from_table(table, equivalent_radius=0.072)
    with pytest.raises(UnitError, match=r"^friction.alpha1 = '1.91 s'"):
        friction_law_from_table({**table, "alpha1": "1.91 s"}, shared=("mu_static", "mu_kinetic"), equivalent_radius=1)
    classic = friction_law_from_table({"law": "stribeck", "decay": 0.9, "reference_speed": "2 rad/s"})
    assert classic == FrictionLaw("stribeck", 0.8, 0.5, 0.9, 2.0)
