"""first_root_of (solvers/linear.py): the lock-step scan of several exponential sums."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.solvers.linear import ExpSum, first_root, first_root_of


def _sum(seed: int, level: float) -> ExpSum:
    rng = np.random.default_rng(seed)
    k = 3
    rates = -rng.uniform(0.01, 2.0, k) + 1j * rng.uniform(0.5, 6.0, k)
    rates = np.concatenate([rates, rates.conj()])
    amplitudes = rng.normal(size=k) + 1j * rng.normal(size=k)
    amplitudes = np.concatenate([amplitudes, amplitudes.conj()]) / 2
    return ExpSum(-level, 0.0, amplitudes, rates)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 10_000), st.floats(0.05, 1.5), st.floats(0.05, 1.5))
def test_lock_step_root_is_the_earliest_of_the_separate_scans(seed_a, seed_b, level_a, level_b):
    """The earliest root of two random damped exponential sums (some with no root: a level
    above their amplitude) equals the minimum of the two separate first_root scans, which
    the lock-step scan replaces (the same windows and searches: equal to the last bit)."""
    g, h = _sum(seed_a, level_a), _sum(seed_b, level_b)
    separate = [r for r in (first_root(g, 40.0, 0.3, False), first_root(h, 40.0, 0.3, False)) if r is not None]
    together = first_root_of((g, h), 40.0, 0.3, False)
    if not separate:
        assert together is None
    else:
        assert together == min(separate)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.floats(1e-12, 30.0))
def test_compiled_value_and_brent_match_numpy_and_scipy(seed, t):
    """root_steps.value (real arithmetic, expm1 x cos y - 2 sin^2(y/2)) equals ExpSum's
    complex expm1 to round-off of the terms (1e-14 of sum |a_j| + |g0|), also at t -> 0
    where exp(z) - 1 would lose it; root_steps.brent equals scipy's brentq (the same
    algorithm) to the root tolerance."""
    from scipy.optimize import brentq

    from stickslip.solvers import root_steps

    g = _sum(seed, 0.3)
    par, amp, _abs, rates = g.packed
    scale = abs(g.g0) + float(np.sum(np.abs(g.amplitudes)))
    assert abs(root_steps.value(par[0], par[1], par[2], amp, rates, t) - float(g(t))) <= 1e-14 * scale
    tiny = 1e-9 * t / 30.0  # each term ~ a_j lambda_j tiny: its relative accuracy is what expm1 keeps
    exact = float((np.expm1(rates * tiny) @ amp).real)
    terms = float(np.sum(np.abs(amp * rates))) * tiny
    assert abs(root_steps.value(0.0, par[1], par[2], amp, rates, tiny) - exact) <= 1e-14 * terms
    root = first_root(g, 40.0, 0.3, False)
    if root is not None:
        a, b = max(0.0, root - 0.05), root + 0.05
        if g(a) * g(b) < 0:
            ours = root_steps.brent(par, amp, rates, a, b, 1e-13, 4 * np.finfo(float).eps, 100)
            assert abs(ours - brentq(g, a, b, xtol=1e-13, rtol=4 * np.finfo(float).eps)) <= 2e-13


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 10_000), st.floats(0.05, 1.5)), min_size=1, max_size=4), st.booleans())
def test_compiled_first_event_matches_the_numpy_scans(sums, from_zero):
    """root_steps.first_event (the compiled scan of many sums on one shared rate set, used by
    the many-contact solver) finds the earliest first_root of the sums (first_root's numpy
    scan, an independent evaluation of the same windows), which sum, and that root to 1e-12 s
    (the grid values differ in the last bits: complex expm1 vs real arithmetic, so Brent
    starts from the same brackets and ends within its 1e-13 s tolerance of the same root).
    Zero amplitudes padded in (a mode another sum has) change nothing; with ``from_zero`` a
    sum starts on its zero and its start is skipped."""
    from stickslip.solvers import root_steps
    from stickslip.solvers.linear import ROOT_XTOL

    gs = [_sum(seed, level) for seed, level in sums]
    if from_zero:
        g = gs[0]
        gs[0] = ExpSum(0.0, g.a1, g.amplitudes, g.rates)
    rates = np.concatenate([g.rates for g in gs])
    amp = np.zeros((len(gs), rates.size), dtype=complex)
    for i, g in enumerate(gs):
        amp[i, 6 * i : 6 * i + 6] = g.amplitudes
    parts = [(g, g.derivative()) for g in gs]
    parts = [(g.packed[0], s.packed[0], s.derivative().packed[0]) for g, s in parts]
    g_par, s_par, c_par = (np.array([p[j] for p in parts]) for j in range(3))
    s_amp = amp * rates
    c_amp = s_amp * rates
    noise = np.array([g.noise for g in gs])
    skip = np.full(len(gs), True)
    index, root = root_steps.first_event(
        40.0, 0.3, skip, noise, ROOT_XTOL, g_par, amp, s_par, s_amp, np.abs(s_amp), c_par, c_amp, np.abs(c_amp), rates
    )
    separate = [first_root(g, 40.0, 0.3, True) for g in gs]
    found = [(r, i) for i, r in enumerate(separate) if r is not None]
    if not found:
        assert index == -1 and root == 40.0
    else:
        best, which = min(found)
        assert abs(root - best) <= 1e-12
        assert index == which or abs(separate[index] - best) <= 1e-12  # a tie within the tolerance


@settings(max_examples=60, deadline=None)
@given(
    st.integers(0, 10_000),
    st.floats(0.0, 5.0),
    st.floats(1e-4, 3.0),
    st.floats(-2.0, 2.0),
    st.floats(-0.5, 0.5),
    st.booleans(),
)
def test_variation_bounds_the_change_of_a_sum_over_an_interval(seed, a, h, a1, a2, stiff):
    """root_steps.variation (the bound that clears the many-contact solver's intervals)
    bounds |g(t) - g(a)| and |g(t) - g(b)| on [a, b]: checked against g itself (ExpSum, an
    independent evaluation) on 2001 points of the interval, over random sums with slow and,
    with ``stiff``, fast strongly damped modes (rates to -3e4, where the bound is two
    amplitudes rather than |a lambda| h) and a slowly growing one. Tolerance: round-off
    (1e-12 of the sum's scale)."""
    from stickslip.solvers import root_steps

    rng = np.random.default_rng(seed)
    k = 4
    rates = -rng.uniform(0.0, 3.0, k) + 1j * rng.uniform(0.0, 8.0, k)
    if stiff:
        rates[:2] = -rng.uniform(1e3, 3e4, 2) + 1j * rng.uniform(0.0, 100.0, 2)
    rates[-1] = rng.uniform(0.0, 0.2) + 1j * rng.uniform(0.0, 3.0)
    rates = np.concatenate([rates, rates.conj()])
    amp = rng.normal(size=k) + 1j * rng.normal(size=k)
    amp = np.concatenate([amp, amp.conj()]) / 2
    g = ExpSum(rng.normal(), a1, amp, rates, 1.0, a2)
    b = a + h
    t = np.linspace(a, b, 2001)
    values = g(t)
    bound = root_steps.variation(
        a, b, a1, a2, np.abs(amp), np.abs(amp * rates), np.arange(rates.size), rates, np.exp(rates.real * a),
        np.exp(rates.real * b),
    )  # fmt: skip
    scale = 1e-12 * (1.0 + np.abs(values).max() + np.abs(amp).sum())
    assert np.abs(values - values[0]).max() <= bound + scale
    assert np.abs(values - values[-1]).max() <= bound + scale


def test_variation_of_one_fast_damped_mode_is_its_amplitude():
    """g = A (e^{lambda t} - 1), lambda = -1e4 (+ a 50 rad/s oscillation): over [0, 1] it
    moves by |A| (1 + e^{-1e4 t} ...) ~ |A|, up to about 1.0 |A| (it decays within 1e-3 s);
    the bound is 2 |A| (where |g'| h would be 1e4 |A|), and it is not below the change."""
    from stickslip.solvers import root_steps

    rates = np.array([-1e4 + 50j, -1e4 - 50j])
    amp = np.array([0.5 + 0.2j, 0.5 - 0.2j])
    g = ExpSum(1.0, 0.0, amp, rates)
    t = np.linspace(0.0, 1.0, 200_001)
    change = np.abs(g(t) - 1.0).max()
    bound = root_steps.variation(
        0.0, 1.0, 0.0, 0.0, np.abs(amp), np.abs(amp * rates), np.arange(2), rates, np.ones(2), np.exp(rates.real)
    )
    assert change <= bound <= 2.0 * np.abs(amp).sum() * (1 + 1e-15)
    assert change > 0.45 * bound  # the bound is within ~2x of the true change (not the 1e4 of |g'| h)


@settings(max_examples=200, deadline=None)
@given(
    st.floats(-3e4, 0.0),
    st.floats(1e-3, 3e4),
    st.floats(0.0, 40.0),
    st.complex_numbers(max_magnitude=1e3, allow_nan=False, allow_infinity=False),
    st.complex_numbers(max_magnitude=1e3, allow_nan=False, allow_infinity=False),
)
def test_conjugate_pair_reuse_is_exact(decay, frequency, t, first, second):
    """root_steps.value and root_steps._table take the second mode of an exact conjugate
    pair of rates from the first (sin odd and cos even, bit for bit): the pair's value is
    exactly the sum of the two modes evaluated alone (each then computed directly, a zero
    amplitude breaking the reuse), and the table's entries are exactly those of the second
    rate tabulated on its own. Exact equality: the reuse must change no bit (the many-contact
    solver's event times are pinned bit for bit against the direct evaluation)."""
    from stickslip.solvers import root_steps

    rate = complex(decay, frequency)
    rates = np.array([rate, rate.conjugate()])
    both = root_steps.value(0.0, 0.0, 0.0, np.array([first, second]), rates, t)
    alone = root_steps.value(0.0, 0.0, 0.0, np.array([first, 0j]), rates, t)
    other = root_steps.value(0.0, 0.0, 0.0, np.array([0j, second]), rates, t)
    assert both == alone + other or (both == 0.0 and alone + other == 0.0)
    pair = np.empty((3, 2))
    single = np.empty((3, 1))
    root_steps._table(rates, t, pair[0], pair[1], pair[2])
    root_steps._table(rates[1:], t, single[0], single[1], single[2])
    assert np.array_equal(pair[:, 1], single[:, 0])
