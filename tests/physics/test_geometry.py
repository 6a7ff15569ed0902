"""Equivalent pendulum of a sectioned string: Tang et al. (2017) eqs. 1-4."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

import stickslip as ss

# Table 1 of the paper, written out here so the reference is independent of the case file.
RHO, G = 7850.0, 8.0e10
LP, LC, DP, DPI, DC, DCI = 2800.0, 200.0, 0.127, 0.1086, 0.1651, 0.0572


def test_table1_inertia_and_stiffness_match_eqs_1_to_4(tang):
    # eq. 1 and eqs. 2-4 evaluated directly, as printed (with L_c in K_c)
    j_ref = math.pi * RHO * (LP * (DP**4 - DPI**4) + LC * (DC**4 - DCI**4)) / 96
    kp = math.pi * G * (DP**4 - DPI**4) / (32 * LP)
    kc = math.pi * G * (DC**4 - DCI**4) / (32 * LC)
    k_ref = kp * kc / (kp + kc)
    # same formula, different operation order: agreement to a few ulps
    assert tang.equivalent_inertia == pytest.approx(j_ref, rel=1e-13)
    assert tang.equivalent_stiffness == pytest.approx(k_ref, rel=1e-13)
    # the paper's eqs. 10-14 print zeta*omega_n = 0.164 and omega_d = 1.63 (3 digits)
    p = tang.pendulum()
    assert p.decay_rate == pytest.approx(0.164, abs=5e-4)
    assert p.damped_frequency == pytest.approx(1.63, abs=5e-3)


def test_equivalent_bit_radius_is_two_thirds():
    # uniform pressure on a flat face: integral of r dA / integral dA * ... = 2R/3 (Sec. 2)
    assert ss.equivalent_bit_radius(0.108) == pytest.approx(0.072, rel=1e-15)


def test_solid_bar_polar_moment():
    assert ss.polar_moment_of_area(0.1, 0.0) == pytest.approx(math.pi * 0.1**4 / 32, rel=1e-15)


@given(
    length=st.floats(1.0, 5000.0),
    od=st.floats(0.05, 0.3),
    ratio=st.floats(0.0, 0.95),
    split=st.floats(0.05, 0.95),
)
def test_splitting_a_section_changes_nothing(length, od, ratio, split):
    # a uniform section cut in two is the same string: J adds, 1/K adds (eqs. 1-4 for n sections)
    whole = ss.DrillString((ss.Section("a", length, od, od * ratio),))
    parts = ss.DrillString(
        (ss.Section("a1", length * split, od, od * ratio), ss.Section("a2", length * (1 - split), od, od * ratio))
    )
    assert parts.equivalent_inertia == pytest.approx(whole.equivalent_inertia, rel=1e-12)
    assert parts.stiffness == pytest.approx(whole.stiffness, rel=1e-12)
    assert parts.length == pytest.approx(whole.length, rel=1e-12)
