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
