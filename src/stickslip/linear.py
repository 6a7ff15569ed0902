"""Exact propagation of an affine linear system y' = A y + b and exact event location.

Between friction events every chain with Coulomb friction and a linear top boundary is
such a system. With the eigen-decomposition A = V diag(lambda) V^-1 the solution is, in
modal coordinates w = V^-1 y with beta = V^-1 b::

    w_j(t) = (w_j(0) + beta_j / lambda_j) exp(lambda_j t) - beta_j / lambda_j   (lambda_j != 0)
    w_j(t) = w_j(0) + beta_j t                                                   (lambda_j == 0)

so any linear functional g(t) = c . y(t) + c0 is an exponential sum
``a0 + a1 t + Re sum_j a_j exp(lambda_j t)`` (:class:`ExpSum`), evaluated at any time
with no time step. Event times are the first sign change of such a sum, found by
:func:`first_root`: on every interval a bound on |g'| either proves there is no root
(|g(a)| + |g(b)| > max|g'| (b - a)) or the interval is split; a sign change is then
polished by Brent's method. Accuracy is set by the root tolerance, not by a step.
Defective (non-diagonalisable) A is refused with a clear error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .errors import SolverError

ROOT_XTOL = 1e-13  # absolute tolerance on event times [s]
_MAX_SPLITS = 60


@dataclass(frozen=True)
class ExpSum:
    """g(t) = g0 + a1 t + Re(sum_j a_j (exp(lambda_j t) - 1)) for t >= 0.

    Written about the start value g0 (computed directly from the start state) with
    ``expm1``, so g(0) is exact and small-t values keep their relative accuracy.
    """

    g0: float
    a1: float
    amplitudes: np.ndarray
    rates: np.ndarray

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        terms = np.expm1(np.multiply.outer(t, self.rates)) @ self.amplitudes
        return self.g0 + self.a1 * t + terms.real

    @property
    def limit(self) -> float:
        """The constant part a0 = g0 - Re(sum a_j) (the value approached if all modes decay)."""
        return self.g0 - float(np.sum(self.amplitudes).real)

    def shifted(self, level: float, sign: float = 1.0) -> "ExpSum":
        """sign * g - level."""
        return ExpSum(sign * self.g0 - level, sign * self.a1, sign * self.amplitudes, self.rates)

    def derivative(self) -> "ExpSum":
        """g'(t) as an ExpSum."""
        weights = self.amplitudes * self.rates
        return ExpSum(self.a1 + float(np.sum(weights).real), 0.0, weights * self.rates, self.rates)

    def slope_bound(self, a, b):
        """Upper bound of |g'| on each interval [a, b] (arrays)."""
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        weights = np.abs(self.amplitudes * self.rates)
        growth = self.rates.real
        at = np.where(growth > 0, np.multiply.outer(b, growth), np.multiply.outer(a, growth))
        return abs(self.a1) + np.exp(at) @ weights

    def envelope_time(self, level: float) -> float:
        """A time after which |g - limit| < level for ever (inf if none is proved)."""
        if self.a1 != 0.0 or level <= 0.0:
            return math.inf
        weights = np.abs(self.amplitudes)
        if np.any((self.rates.real >= 0) & (weights > 0)):
            return math.inf
        if weights.sum() < level:
            return 0.0
        slowest = float(np.max(self.rates.real[weights > 0]))  # sum w e^{r t} <= W e^{r_max t}
        return math.log(weights.sum() / level) / -slowest


def first_root(g: ExpSum, horizon: float, step: float, skip_start: bool = True) -> float | None:
    """First t in (0, horizon] where g changes sign (or is exactly 0); None if none.

    ``step`` [s] is the initial scan spacing; intervals that the slope bound cannot
    clear are bisected, so no root is missed however small ``step``'s resolution.
    """
    if horizon <= 0.0:
        return None
    step = min(step, horizon)
    t0 = 0.0
    g_start = g.g0
    while t0 < horizon:
        count = min(256, int(math.ceil((horizon - t0) / step)))
        grid = np.minimum(t0 + step * np.arange(count + 1), horizon)
        values = g(grid)
        for i in range(count):
            a, b = grid[i], grid[i + 1]
            ga, gb = values[i], values[i + 1]
            if i == 0 and t0 == 0.0 and skip_start and g_start == 0.0:
                root = _search_from_zero(g, a, b)
            else:
                root = _search(g, a, b, ga, gb)
            if root is not None:
                return root
        t0 = float(grid[-1])
    return None


def _search(g: ExpSum, a: float, b: float, ga: float, gb: float, depth: int = 0) -> float | None:
    """First root of g in (a, b] given g(a) = ga, g(b) = gb; None if provably none."""
    if gb == 0.0:
        return b
    if ga * gb < 0.0:
        return brentq(g, a, b, xtol=ROOT_XTOL, rtol=4 * np.finfo(float).eps)
    if abs(ga) + abs(gb) > float(g.slope_bound(a, b)) * (b - a):
        return None
    if depth >= _MAX_SPLITS or b - a < ROOT_XTOL:
        return None  # a tangential touch below the root tolerance: not a crossing
    m = 0.5 * (a + b)
    gm = float(g(m))
    left = _search(g, a, m, ga, gm, depth + 1)
    if left is not None:
        return left
    return _search(g, m, b, gm, gb, depth + 1)


def _search_from_zero(g: ExpSum, a: float, b: float) -> float | None:
    """Like :func:`_search` on (a, b] when g(a) = 0 exactly (a phase that starts on its event)."""
    lengths = (b - a) * 0.5 ** np.arange(1, 50)
    # move away from the starting zero until g is non-zero, then search normally
    for h in lengths[::-1]:
        if float(g(a + h)) != 0.0:
            break
    start = a + h
    found = _search(g, start, b, float(g(start)), float(g(b)))
    return found


class AffineFlow:
    """Exact flow of y' = A y + b (module doc).

    Parameters
    ----------
    matrix : (n, n) array
    offset : (n,) array
    """

    def __init__(self, matrix, offset):
        A = np.asarray(matrix, dtype=float)
        self.matrix = A
        self.offset = np.asarray(offset, dtype=float)
        rates, vectors = np.linalg.eig(A)
        condition = np.linalg.cond(vectors)
        if not np.isfinite(condition) or condition > 1e11:
            raise SolverError("the phase matrix is (nearly) defective, e.g. a mode exactly at critical "
                              "damping or a free string without any damping; perturb a damping value slightly")
        self.rates = rates
        self.vectors = vectors
        self.inverse = np.linalg.inv(vectors)
        scale = max(1.0, float(np.max(np.abs(rates)))) if rates.size else 1.0
        self.zero = np.abs(rates) < 1e-12 * scale
        self.beta = self.inverse @ self.offset
        safe = np.where(self.zero, 1.0, rates)
        self.fixed = np.where(self.zero, 0.0, -self.beta / safe)

    def modal(self, y0):
        """(constant, linear, oscillating) modal coefficients of the solution from y0."""
        w0 = self.inverse @ np.asarray(y0, dtype=float)
        constant = np.where(self.zero, w0, self.fixed)
        linear = np.where(self.zero, self.beta, 0.0)
        moving = np.where(self.zero, 0.0, w0 - self.fixed)
        return constant, linear, moving

    def state(self, y0, t):
        """y(t) for t (scalar or 1-D array) from y(0) = y0; shape (len(t), n) or (n,)."""
        constant, linear, moving = self.modal(y0)
        t = np.asarray(t, dtype=float)
        w = constant + np.multiply.outer(t, linear) + np.exp(np.multiply.outer(t, self.rates)) * moving
        return (w @ self.vectors.T).real

    def functional(self, y0, row, const: float = 0.0) -> ExpSum:
        """g(t) = row . y(t) + const as an :class:`ExpSum`."""
        row = np.asarray(row, dtype=float)
        _constant, linear, moving = self.modal(y0)
        weights = row @ self.vectors
        g0 = const + float(row @ np.asarray(y0, dtype=float))
        a1 = float((weights @ linear).real)
        amplitudes = weights * moving
        keep = amplitudes != 0
        return ExpSum(g0, a1, amplitudes[keep], self.rates[keep])
