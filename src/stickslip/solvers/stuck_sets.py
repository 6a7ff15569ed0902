"""Eigen-decomposition of a chain's phase matrix with some nodes held stuck, from its free blocks.

A phase of the many-contact solver (:mod:`stickslip.solvers.contact`) holds a set S of
nodes stuck: the rows of their angles and speeds in A are zero (x' = -phi, w' = 0 come
from the forcing b) and so are the columns of their speeds. Ordering the state as
(F, S angles, S speeds), F the free entries::

        | A_FF  A_FS  0 |          | V_F  U  0 |                       | V_F^-1  -V_F^-1 U  0 |
    A = |  0     0    0 |,     V = |  0   I  0 |,  U = -A_FF^-1 A_FS,  V^-1 = |   0        I      0 |
        |  0     0    0 |          |  0   0  I |                       |   0        0      I |

with A_FF = V_F diag(lambda_F) V_F^-1: A V = V diag(lambda_F, 0, 0), exactly. A_FF is the
free chain with the stuck nodes removed (A_FF = A0[F, F], A0 the matrix with every node
free), and a stuck node cuts the chain: A_FF is block diagonal, one block per stretch of
free nodes between stuck ones (its connected components). Each block is decomposed on its
own (``numpy.linalg.eig``, O(k^3) for a block of k entries instead of O(n^3) for the whole
state) and kept by (A0, block) in a cache shared by every run in the process
(:data:`KEPT_BYTES`): the same stretch recurs in many stuck sets, and a stuck set's matrix
does not depend on the WOB or the friction torques (only b does), so the runs of one
critical-WOB bisection or sweep share them; the assembled decompositions of whole stuck
sets are kept the same way (:data:`KEPT_SET_BYTES`).

The result is the decomposition of the whole A (its eigenvalues, a basis of eigenvectors
and its inverse), the same flow mathematically as ``numpy.linalg.eig`` of A gives (which
meets A's repeated zero eigenvalue 2|S| times and needs the SVD of its null space,
:func:`stickslip.solvers.linear._repeated_zero_basis`); only the basis of the null space
differs. Where a block is singular (a free stretch with a zero eigenvalue, U undefined)
or ill-conditioned, :func:`decompose_held` answers None and the caller decomposes A whole.
"""

from __future__ import annotations

import hashlib
import math
from collections import OrderedDict

import numpy as np

#: Bytes of block decompositions kept in the process (least recently used dropped first).
KEPT_BYTES = 64 * 2**20
#: A block whose eigenvector basis has a larger 1-norm condition number is not used.
MAX_CONDITION = 1e11

#: Bytes of whole stuck-set decompositions kept in the process (the sets a run meets recur
#: in the next runs of a bisection or sweep; least recently used dropped first).
KEPT_SET_BYTES = 48 * 2**20

_BLOCKS: OrderedDict = OrderedDict()
_SIZE = [0]
_SETS: OrderedDict = OrderedDict()
_SET_SIZE = [0]


def clear_blocks() -> None:
    """Forget the kept block and stuck-set decompositions (benchmarks time the cold cost)."""
    _BLOCKS.clear()
    _SIZE[0] = 0
    _SETS.clear()
    _SET_SIZE[0] = 0


def matrix_key(A0: np.ndarray) -> bytes:
    """A digest of the all-free matrix A0 (the blocks are kept by it)."""
    A0 = np.ascontiguousarray(A0, dtype=float)
    return hashlib.blake2b(A0.tobytes() + repr(A0.shape).encode(), digest_size=16).digest()


def _block(A0: np.ndarray, key: bytes, index: np.ndarray):
    """(rates, vectors, inverse, A^-1) of the block A0[index, index], kept (module doc);
    None if it is singular or its eigenvector basis is ill-conditioned."""
    cache_key = (key, index.tobytes())
    found = _BLOCKS.get(cache_key)
    if found is not None:
        _BLOCKS.move_to_end(cache_key)
        return found
    block = A0[np.ix_(index, index)]
    rates, vectors = np.linalg.eig(block)
    scale = max(1.0, float(np.max(np.abs(rates))))
    found = None
    if np.all(np.abs(rates) >= 1e-12 * scale):
        try:
            inverse = np.linalg.inv(vectors)
            solve = np.linalg.inv(block)
        except np.linalg.LinAlgError:
            inverse = None
        if inverse is not None:
            condition = float(np.linalg.norm(vectors, 1) * np.linalg.norm(inverse, 1))
            if math.isfinite(condition) and condition <= MAX_CONDITION:
                found = (rates, vectors, inverse, solve)
    _BLOCKS[cache_key] = found
    if found is not None:
        _SIZE[0] += sum(a.nbytes for a in found)
    while _SIZE[0] > KEPT_BYTES and len(_BLOCKS) > 1:
        old = _BLOCKS.popitem(last=False)[1]
        if old is not None:
            _SIZE[0] -= sum(a.nbytes for a in old)
    return found


_PATTERNS: OrderedDict = OrderedDict()


def _pattern(A0: np.ndarray, key: bytes):
    """The symmetric coupling pattern of A0 as a sparse matrix, kept for the last few matrices."""
    from scipy.sparse import csr_matrix

    found = _PATTERNS.get(key)
    if found is None:
        found = csr_matrix((A0 != 0.0) | (A0 != 0.0).T)
        _PATTERNS[key] = found
        while len(_PATTERNS) > 8:
            _PATTERNS.popitem(last=False)
    return found


def components(A0: np.ndarray, free: np.ndarray, key: bytes | None = None) -> list[np.ndarray]:
    """The connected components (sorted state indices) of the coupling graph of
    A0[free, free] (entries i, j coupled where A0[i, j] or A0[j, i] is non-zero);
    ``key``: :func:`matrix_key` of A0."""
    from scipy.sparse.csgraph import connected_components

    sub = _pattern(A0, matrix_key(A0) if key is None else key)[free][:, free]
    count, labels = connected_components(sub, directed=False)
    order = np.argsort(labels, kind="stable")
    bounds = np.searchsorted(labels[order], np.arange(count + 1))
    return [free[order[bounds[c] : bounds[c + 1]]] for c in range(count)]


def decompose_held(A0: np.ndarray, key: bytes, angles, speeds):
    """(rates, vectors, inverse, condition) of the phase matrix A0 with the state entries
    ``angles`` and ``speeds`` (of the stuck nodes) held (module doc), or None where a block
    does not allow it (the caller then decomposes the whole matrix). ``key``:
    :func:`matrix_key` of A0."""
    angles = np.asarray(angles, dtype=int)
    speeds = np.asarray(speeds, dtype=int)
    set_key = (key, angles.tobytes(), speeds.tobytes())
    if set_key in _SETS:
        _SETS.move_to_end(set_key)
        return _SETS[set_key]
    found = _assemble(A0, key, angles, speeds)
    _SETS[set_key] = found
    _SET_SIZE[0] += 0 if found is None else found[1].nbytes + found[2].nbytes
    while _SET_SIZE[0] > KEPT_SET_BYTES and len(_SETS) > 1:
        old = _SETS.popitem(last=False)[1]
        _SET_SIZE[0] -= 0 if old is None else old[1].nbytes + old[2].nbytes
    return found


def _assemble(A0: np.ndarray, key: bytes, angles: np.ndarray, speeds: np.ndarray):
    """:func:`decompose_held`'s decomposition, computed (module doc)."""
    n = A0.shape[0]
    held = np.zeros(n, dtype=bool)
    held[angles] = True
    held[speeds] = True
    free = np.flatnonzero(~held)
    rates = np.zeros(n, dtype=complex)
    vectors = np.zeros((n, n), dtype=complex)
    inverse = np.zeros((n, n), dtype=complex)
    vectors[angles, angles] = inverse[angles, angles] = 1.0
    vectors[speeds, speeds] = inverse[speeds, speeds] = 1.0
    for index in components(A0, free, key) if free.size else []:
        found = _block(A0, key, index)
        if found is None:
            return None
        lam, V, W, solve = found
        rates[index] = lam
        vectors[np.ix_(index, index)] = V
        inverse[np.ix_(index, index)] = W
        if angles.size:
            coupling = A0[np.ix_(index, angles)]  # A_FS of this block
            touched = np.flatnonzero(np.any(coupling != 0.0, axis=0))
            if touched.size:
                U = -(solve @ coupling[:, touched])
                vectors[np.ix_(index, angles[touched])] = U
                inverse[np.ix_(index, angles[touched])] = -(W @ U)
    if angles.size:  # the held angles' vectors to unit length, as eig's are (V D, D^-1 V^-1)
        norms = np.linalg.norm(vectors[:, angles], axis=0)
        vectors[:, angles] /= norms
        inverse[angles, :] *= norms[:, None]
    condition = float(np.linalg.norm(vectors, 1) * np.linalg.norm(inverse, 1))
    if not math.isfinite(condition) or condition > MAX_CONDITION:
        return None
    return rates, vectors, inverse, condition
