"""The decomposition of a chain's phase matrix with stuck nodes from its free blocks
(stickslip.solvers.stuck_sets).

References: the eigen-relation A V = V diag(lambda) and V V^-1 = I checked directly on the
phase matrix the many-contact solver builds (round-off tolerance: 1e-10 relative to |A|,
the bases' condition numbers are ~1e4 on these chains); the flow against the matrix
exponential of the augmented system [[A, b], [0, 0]] (scipy.linalg.expm, an independent
method), to 1e-9 relative over a few periods.
"""

import numpy as np
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.solvers.contact import _Modes
from stickslip.solvers.linear import AffineFlow
from stickslip.solvers.stuck_sets import clear_blocks, components, decompose_held, matrix_key
from stickslip.systems.chain import Chain


def _chain(n, inertias, stiffness, damping, speed):
    return Chain(
        tuple(inertias), tuple(stiffness), (damping,) * n, (0.0,) * (n - 1) + (2 * damping,), rotary_speed=speed
    )


@settings(max_examples=25, deadline=None)
@given(
    n=st.integers(2, 9),
    data=st.data(),
    speed=st.floats(0.5, 10.0),
    damping=st.floats(0.2, 30.0),
)
def test_held_decomposition_is_an_eigen_decomposition_of_the_phase_matrix(n, data, speed, damping):
    inertias = data.draw(st.lists(st.floats(5.0, 100.0), min_size=n, max_size=n))
    stiffness = data.draw(st.lists(st.floats(100.0, 2000.0), min_size=n, max_size=n))
    chain = _chain(n, inertias, stiffness, damping, speed)
    nodes = tuple(range(n))
    mode = tuple(data.draw(st.lists(st.sampled_from((-1, 0, 1)), min_size=n, max_size=n)))
    modes = _Modes(chain, nodes, np.full(n, 10.0))
    A, b = modes.matrices(mode)
    held = [k for k, s in zip(nodes, mode) if s == 0]
    parts = decompose_held(modes.A0, modes.key, held, [n + k for k in held])
    assert parts is not None
    rates, V, W, condition = parts
    scale = np.abs(A).max()
    assert np.allclose(A @ V, V * rates, rtol=0, atol=1e-10 * scale)
    assert np.allclose(V @ W, np.eye(A.shape[0]), rtol=0, atol=1e-10)
    assert np.count_nonzero(rates == 0) == 2 * len(held)
    assert condition < 1e11
    flow = AffineFlow.from_modes(A, b, *parts)
    y0 = np.array(data.draw(st.lists(st.floats(-1.0, 1.0), min_size=2 * n, max_size=2 * n)))
    for k in held:
        y0[n + k] = 0.0
    big = np.zeros((2 * n + 1, 2 * n + 1))
    big[: 2 * n, : 2 * n], big[: 2 * n, -1] = A, b
    period = 2 * np.pi / chain.natural_frequencies(1)[0][0]
    for t in (0.0, 0.1 * period, period, 3 * period):
        expected = (scipy.linalg.expm(big * t) @ np.append(y0, 1.0))[:-1]
        assert np.allclose(flow.state(y0, t), expected, rtol=1e-9, atol=1e-9 * (1 + np.abs(expected).max()))


def test_a_stuck_node_cuts_the_chain_into_blocks():
    """Nodes 2 and 5 of a 7-node chain stuck: the free entries fall into three stretches
    (nodes 0-1, 3-4, 6), each its angles and speeds; the blocks are kept and reused by
    another stuck set that has the same stretch (the cache hit returns the same arrays)."""
    chain = _chain(7, [10.0] * 7, [500.0] * 7, 2.0, 3.0)
    modes = _Modes(chain, tuple(range(7)), np.zeros(7))
    m = 7
    held = [2, 5]
    free = np.array([i for i in range(2 * m) if i not in (2, 5, m + 2, m + 5)])
    found = [sorted(c.tolist()) for c in components(modes.A0, free)]
    assert sorted(found) == sorted([[0, 1, m, m + 1], [3, 4, m + 3, m + 4], [6, m + 6]])
    clear_blocks()
    first = decompose_held(modes.A0, modes.key, held, [m + k for k in held])
    again = decompose_held(modes.A0, modes.key, [2, 4], [m + 2, m + 4])  # the top stretch again
    assert np.array_equal(
        first[1][np.ix_([0, 1, m, m + 1], [0, 1, m, m + 1])], again[1][np.ix_([0, 1, m, m + 1], [0, 1, m, m + 1])]
    )
    assert matrix_key(modes.A0) == modes.key


def test_no_stuck_node_is_the_whole_matrix_decomposed():
    """With every node slipping the one block is the whole matrix: the same eigenvalues as
    numpy.linalg.eig of A (the bit-for-bit path of a run whose nodes never stop)."""
    chain = _chain(5, [20.0, 10.0, 30.0, 10.0, 40.0], [800.0, 300.0, 900.0, 400.0, 600.0], 3.0, 5.0)
    modes = _Modes(chain, tuple(range(5)), np.ones(5))
    A, _b = modes.matrices((1,) * 5)
    rates = decompose_held(modes.A0, modes.key, [], [])[0]
    assert np.array_equal(rates, np.linalg.eig(A)[0])
