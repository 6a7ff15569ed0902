"""Natural frequencies: distributed frequency equation vs closed forms; lumped convergence."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from stickslip.config.casefile import load_case
from stickslip.physics.geometry import Section
from stickslip.systems.chain import Chain, Discretisation, chain_from_sections
from stickslip.systems.modes import distributed_frequencies, distributed_mode_shape

PIPE = Section("pipe", 3000.0, 0.127, 0.1086)


def test_uniform_free_end_matches_closed_form():
    """Fixed-free uniform rod: omega_n = (2n - 1) pi c / (2 L) (textbook), to 1e-11."""
    c = math.sqrt(PIPE.shear_modulus / PIPE.density)
    expected = [(2 * n - 1) * math.pi * c / (2 * PIPE.length) for n in range(1, 7)]
    assert np.allclose(distributed_frequencies([PIPE], 6), expected, rtol=1e-11)


@pytest.mark.parametrize("ratio", [0.1, 1.0, 10.0])
def test_uniform_with_end_inertia_matches_frequency_equation(ratio):
    """With an end inertia J_b: kL tan(kL) = rho I_p L / J_b, solved here independently."""
    beta = ratio
    J_b = PIPE.mass_moment_of_inertia / beta
    c = math.sqrt(PIPE.shear_modulus / PIPE.density)
    roots = []
    for n in range(5):  # one root of x tan x = beta in each (n pi, n pi + pi/2)
        lo, hi = n * math.pi + 1e-12, n * math.pi + math.pi / 2 - 1e-12
        roots.append(brentq(lambda x: x * math.tan(x) - beta, lo, hi, xtol=1e-15) * c / PIPE.length)
    assert np.allclose(distributed_frequencies([PIPE], 5, J_b), roots, rtol=1e-10)


def test_two_identical_halves_equal_one_section():
    """Splitting a section changes nothing (transfer matrices compose exactly)."""
    half = Section("half", 1500.0, 0.127, 0.1086)
    assert np.allclose(distributed_frequencies([half, half], 5), distributed_frequencies([PIPE], 5), rtol=1e-12)


def test_lumped_frequencies_converge_at_second_order():
    """Lumped-mass chain of the Table 1 string: error ratio ~4 per halving (order 2)."""
    case = load_case("tang2017")
    exact = distributed_frequencies(case.string.sections, 3)
    errors = []
    for length in (100.0, 50.0, 25.0, 12.5):
        J, K, _ = chain_from_sections(case.string.sections, [False, True], Discretisation(element_length=length))
        errors.append(np.abs(Chain(tuple(J), tuple(K)).natural_frequencies(3)[0] - exact))
    errors = np.array(errors)
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(orders > 1.85) and np.all(orders < 2.15), orders


def test_rigid_bha_chain_converges_to_distributed_with_end_inertia():
    """Rigid BHA: lumped pipe + J_BHA at the bit -> the pipe's frequency equation with J_b."""
    case = load_case("tang2017")
    pipe, collars = case.string.sections
    exact = distributed_frequencies([pipe], 2, collars.mass_moment_of_inertia)
    J, K, _ = chain_from_sections(case.string.sections, [False, True], Discretisation(element_length=5.0, bha="rigid"))
    assert np.allclose(Chain(tuple(J), tuple(K)).natural_frequencies(2)[0], exact, rtol=2e-5)


def test_mode_shape_satisfies_the_boundaries():
    """Shape is 0 at the table, 1 at the bit, and mode n has n - 1 interior zeros."""
    case = load_case("tang2017")
    omegas = distributed_frequencies(case.string.sections, 3)
    for n, w in enumerate(omegas, start=1):
        depth, shape = distributed_mode_shape(case.string.sections, w, 2001)
        assert abs(shape[0]) < 1e-12 and abs(shape[-1] - 1.0) < 1e-12
        assert depth[-1] == pytest.approx(3000.0)
        crossings = np.count_nonzero(np.diff(np.sign(shape[1:])) != 0)
        assert crossings == n - 1
