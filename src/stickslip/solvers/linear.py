"""Exact propagation of an affine linear system y' = A y + b and exact event location.

Between friction events every chain with Coulomb friction and a linear top boundary is
such a system. With the eigen-decomposition A = V diag(lambda) V^-1 the solution is, in
modal coordinates w = V^-1 y with beta = V^-1 b::

    w_j(t) = (w_j(0) + beta_j / lambda_j) exp(lambda_j t) - beta_j / lambda_j   (lambda_j != 0)
    w_j(t) = w_j(0) + beta_j t                                                   (lambda_j == 0)

so any linear functional g(t) = c . y(t) + c0 is an exponential sum
``a0 + a1 t + Re sum_j a_j exp(lambda_j t)`` (:class:`ExpSum`), evaluated at any time
with no time step.

An affine-in-time forcing y' = A y + b + b1 t (an input ramp between knots,
:mod:`stickslip.solvers.driven`) stays exact: with beta1 = V^-1 b1 the particular
solution is affine in t for lambda_j != 0 and quadratic for lambda_j == 0::

    w_j(t) = c0_j + c1_j t + (w_j(0) - c0_j) exp(lambda_j t),
             c1_j = -beta1_j / lambda_j,  c0_j = (c1_j - beta_j) / lambda_j   (lambda_j != 0)
    w_j(t) = w_j(0) + beta_j t + beta1_j t^2 / 2                              (lambda_j == 0)

so the functionals gain a quadratic term a2 t^2 (kept in the bounds of first_root).

Event times are the first sign change of such a sum, found by
:func:`first_root`: on every interval a bound on |g'| either proves there is no root
(|g(a)| + |g(b)| > max|g'| (b - a)) or the interval is split; a sign change is then
polished by Brent's method. Accuracy is set by the root tolerance, not by a step.
Defective (non-diagonalisable) A is refused with a clear error.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import SolverError

ROOT_XTOL = 1e-13  # absolute tolerance on event times [s]

#: State size from which a solver pins BLAS to one thread (below it BLAS does not thread).
BLAS_PIN_SIZE = 24


def one_blas_thread(size: int):
    """A context that keeps BLAS/OpenMP to one thread while a solver of a ``size``-state
    system runs: its algebra is small and dense (a few hundred entries), where threads
    only add start-up and contention (2.4x the CPU time on a busy 2-core machine, issue
    #10); a no-op for small systems (threadpoolctl's inspection costs ~1 ms)."""
    if size < BLAS_PIN_SIZE:
        import contextlib

        return contextlib.nullcontext()
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1)


@dataclass(frozen=True)
class ExpSum:
    """g(t) = g0 + a1 t + a2 t^2 + Re(sum_j a_j (exp(lambda_j t) - 1)) for t >= 0.

    Written about the start value g0 (computed directly from the start state) with
    ``expm1``, so g(0) is exact and small-t values keep their relative accuracy. The
    quadratic term a2 (default 0) comes from a forcing ramp on a zero eigenvalue; with
    a2 == 0 every evaluation is the arithmetic of the sum without it.
    """

    g0: float
    a1: float
    amplitudes: np.ndarray
    rates: np.ndarray
    error_scale: float = 1.0  # condition number of the modal basis the amplitudes came from
    a2: float = 0.0  # quadratic coefficient (input ramps on zero eigenvalues)

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        terms = np.expm1(np.multiply.outer(t, self.rates)) @ self.amplitudes
        if self.a2:
            return self.g0 + self.a1 * t + self.a2 * t * t + terms.real
        return self.g0 + self.a1 * t + terms.real

    @functools.cached_property
    def noise(self) -> float:
        """Round-off level of an evaluation, 64 eps kappa (|g0| + |a1| + sum |a_j|), kappa the
        condition number of the modal basis (the amplitudes carry its error): sign changes
        below it (an asymptotic approach to zero) are not events."""
        scale = abs(self.g0) + abs(self.a1) + abs(self.a2) + float(np.sum(np.abs(self.amplitudes)))
        return 64 * np.finfo(float).eps * max(1.0, self.error_scale) * scale

    @functools.cached_property
    def limit(self) -> float:
        """The constant part a0 = g0 - Re(sum a_j) (the value approached if all modes decay)."""
        return self.g0 - float(np.sum(self.amplitudes).real)

    @functools.cached_property
    def packed(self):
        """((g0, a1, a2, limit), amplitudes, |amplitudes|, rates) as the compiled search takes
        them (:mod:`stickslip.solvers.root_steps`; complex arrays)."""
        par = np.array([self.g0, self.a1, self.a2, self.limit], dtype=float)
        amplitudes = np.ascontiguousarray(self.amplitudes, dtype=np.complex128)
        rates = np.ascontiguousarray(self.rates, dtype=np.complex128)
        return par, amplitudes, np.abs(amplitudes), rates

    def shifted(self, level: float, sign: float = 1.0, slope: float = 0.0) -> ExpSum:
        """sign * g - level - slope t (``slope`` [1/s]: a level that ramps in time)."""
        a1 = sign * self.a1 - slope if slope else sign * self.a1
        return ExpSum(sign * self.g0 - level, a1, sign * self.amplitudes, self.rates, self.error_scale, sign * self.a2)

    def derivative(self) -> ExpSum:
        """g'(t) as an ExpSum."""
        weights = self.amplitudes * self.rates
        return ExpSum(self.a1 + float(np.sum(weights).real), 2.0 * self.a2, weights, self.rates, self.error_scale)

    def bound(self, a, b):
        """Upper bound of |g| on each interval [a, b] (scalars or arrays):
        |limit| + |a1| max(|a|, |b|) + |a2| max(a^2, b^2) + sum |a_j| exp(Re lambda_j t*),
        t* the end where the mode is largest."""
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        growth = self.rates.real
        at = np.where(growth > 0, np.multiply.outer(b, growth), np.multiply.outer(a, growth))
        total = abs(self.limit) + abs(self.a1) * np.maximum(np.abs(a), np.abs(b)) + np.exp(at) @ np.abs(self.amplitudes)
        if self.a2:
            total = total + abs(self.a2) * np.maximum(a * a, b * b)
        return total

    def envelope_time(self, level: float) -> float:
        """A time after which |g - limit| < level for ever (inf if none is proved)."""
        if self.a1 != 0.0 or self.a2 != 0.0 or level <= 0.0:
            return math.inf
        weights = np.abs(self.amplitudes)
        if np.any((self.rates.real >= 0) & (weights > 0)):
            return math.inf
        if weights.sum() < level:
            return 0.0
        slowest = np.max(self.rates.real[weights > 0])  # sum w e^{r t} <= W e^{r_max t}
        with np.errstate(over="ignore"):  # a decay rate near 0: no finite time, inf
            return float(math.log(weights.sum() / level) / -slowest)


def first_root(g: ExpSum, horizon: float, step: float, skip_start: bool = True) -> float | None:
    """First t in (0, horizon] where g changes sign (or is exactly 0); None if none.

    ``step`` [s] is the scan spacing. Intervals are first cleared in bulk (vectorised
    bounds, over windows of 8, 16, ... 512 intervals, so the work follows the root's
    distance, not the horizon); the first interval that is not cleared is searched by
    :func:`_search`, which bisects until the bounds decide, so no root is missed whatever
    ``step``.
    """
    return first_root_of((g,), horizon, step, skip_start)


def first_root_of(functions, horizon: float, step: float, skip_start: bool = True) -> float | None:
    """The earliest root in (0, horizon] of any of ``functions`` (ExpSums; :func:`first_root`
    of each), scanned in lock step: the windows stop at the first that holds a root of
    one of them, so a function without a root (the other side of a break-away band, say)
    costs no more than the one that has it -- not a scan to the horizon."""
    if horizon <= 0.0:
        return None
    step = min(step, horizon)
    parts = [(g, g.derivative()) for g in functions]
    parts = [(g, slope, slope.derivative()) for g, slope in parts]
    t0 = 0.0
    window = 8  # scan points at a time: doubled up to 512, so a root soon after the
    # start costs a few evaluations rather than a fixed 512-point look-ahead
    while t0 < horizon:
        count = min(window, int(math.ceil((horizon - t0) / step)))
        window = min(2 * window, 512)
        grid = np.minimum(t0 + step * np.arange(count + 1), horizon)
        a, b = grid[:-1], grid[1:]
        found = None
        for g, slope, curvature in parts:
            values = g(grid)
            ga, gb = values[:-1], values[1:]
            d = slope(grid)
            quiet = np.maximum(np.abs(ga), np.abs(gb)) <= g.noise
            crossing = (ga * gb < 0) | ((gb == 0) & (ga != 0))
            open_ = crossing | ~(quiet | _cleared(a, b, ga, gb, d[:-1], d[1:], slope, curvature))
            from_zero = t0 == 0.0 and skip_start and g.g0 == 0.0
            if from_zero:
                open_[0] = True
            for i in np.flatnonzero(open_):
                if found is not None and a[i] >= found:
                    break  # another function's root comes first
                if i == 0 and from_zero:
                    root = _search_from_zero(g, a[0], b[0], slope, curvature)
                else:
                    root = _search(g, a[i], b[i], ga[i], gb[i], slope, curvature)
                if root is not None:
                    found = float(root) if found is None else min(found, float(root))
                    break
        if found is not None:
            return found
        t0 = float(grid[-1])
    return None


def _cleared(a, b, ga, gb, da, db, slope: ExpSum, curvature: ExpSum):
    """True where [a, b] provably holds no root of g (scalars or arrays), from g and its
    exact slope at the ends: first order, |g(a)| + |g(b)| > max|g'| (b - a); or second
    order from an end e, |g(e)| + s |g'(e)| h > max|g''| h^2 / 2 (s = +1 if g moves away
    from zero there, -1 towards it)."""
    h = b - a
    first = abs(ga) + abs(gb) > slope.bound(a, b) * h
    if first.all():
        return first  # no second-order bound needed (the common case inside a bisection)
    bend = 0.5 * curvature.bound(a, b) * h * h
    # +|g'| where g moves away from zero at that end, -|g'| where it moves towards it
    away_a = abs(ga) + (2 * (da * ga > 0) - 1) * abs(da) * h
    away_b = abs(gb) + (2 * (db * gb < 0) - 1) * abs(db) * h
    return first | ((ga != 0) & (away_a > bend)) | ((gb != 0) & (away_b > bend))


def _search(g: ExpSum, a: float, b: float, ga: float, gb: float, slope: ExpSum, curvature: ExpSum) -> float | None:
    """First root of g in (a, b] given g(a) = ga, g(b) = gb; None if provably none.

    An interval is cleared by either bound of :func:`_cleared` (the same rule as the bulk
    scan of :func:`first_root`); otherwise it is halved, left first.
    A sign change is polished by Brent's method only once g is proved monotonic on the
    bracket (|g'(a)| + |g'(b)| > max|g''| h, same signs), so the root found is the first.
    Compiled (:func:`stickslip.solvers.root_steps.search`).
    """
    from . import root_steps

    par, amp, absolute, rates = g.packed
    found, root = root_steps.search(
        float(a), float(b), float(ga), float(gb), float(g.noise), ROOT_XTOL, par, amp, *slope.packed[:3],
        *curvature.packed[:3], rates, absolute, False,
    )  # fmt: skip
    return float(root) if found else None


def _search_from_zero(g: ExpSum, a: float, b: float, slope: ExpSum, curvature: ExpSum) -> float | None:
    """Like :func:`_search` on (a, b] when g(a) = 0 exactly (a phase that starts on its event):
    move away from the starting zero until g is clear of round-off, then search normally."""
    from . import root_steps

    par, amp, absolute, rates = g.packed
    found, root = root_steps.search_from_zero(
        float(a), float(b), float(g.noise), ROOT_XTOL, par, amp, *slope.packed[:3], *curvature.packed[:3], rates,
        absolute, False,
    )  # fmt: skip
    return float(root) if found else None


#: Block length of :func:`_exp_outer` on a uniform grid.
EXP_BLOCK = 64


def _exp_outer(t: np.ndarray, rates: np.ndarray) -> np.ndarray:
    """exp(outer(t, rates)); on a uniform grid t_k = t_0 + k d (a sampled phase) as the
    product exp(lambda t_{iB}) exp(lambda j d), k = iB + j, B = EXP_BLOCK: two exact
    exponentials and one product, corrected to first order for the grid's own rounding of
    t_k (within a few ulp of the direct value), B times fewer complex exponentials."""
    n = t.size
    if t.ndim != 1 or n < 4 * EXP_BLOCK or rates.size == 0:
        return np.exp(np.multiply.outer(t, rates))
    d = (t[-1] - t[0]) / (n - 1)
    if not (d > 0.0 and np.all(np.abs(np.diff(t) - d) <= 1e-9 * d)):
        return np.exp(np.multiply.outer(t, rates))
    base = np.exp(np.multiply.outer(t[::EXP_BLOCK], rates))  # at the grid's own block starts
    offsets = d * np.arange(EXP_BLOCK)
    inner = np.exp(np.multiply.outer(offsets, rates))
    out = (base[:, None, :] * inner[None, :, :]).reshape(-1, rates.size)[:n]
    # the grid's rounding: t_k = t_{iB} + j d + delta_k, |delta_k| ~ ulp(t); exp(lambda delta_k)
    # to first order (the second is below 1e-17 for |lambda delta| < 1e-8)
    starts = np.repeat(t[::EXP_BLOCK], EXP_BLOCK)[:n]
    delta = t - starts - np.tile(offsets, base.shape[0])[:n]
    out *= 1.0 + np.multiply.outer(delta, rates)
    return out


def _inverse_and_condition(vectors):
    """(inverse, 1-norm condition number) of an eigenvector matrix (inf if singular)."""
    try:
        inverse = np.linalg.inv(vectors)
    except np.linalg.LinAlgError:
        return None, math.inf
    # cheap: the inverse is needed anyway
    return inverse, float(np.linalg.norm(vectors, 1) * np.linalg.norm(inverse, 1))


def _repeated_zero_basis(A, rates, vectors, condition):
    """A diagonalisable A with a repeated zero eigenvalue (e.g. a stuck bit's two zero rows
    and a controller integrator that is a conserved combination of the table angle):
    ``eig`` may return nearly parallel vectors for it. If the null space of A has the full
    dimension of that eigenvalue, an orthonormal basis of it (SVD) replaces them; the
    modal solution is then exact as for any other basis. Otherwise nothing changes."""
    scale = max(1.0, float(np.max(np.abs(rates)))) if rates.size else 1.0
    zero = np.abs(rates) < 1e-12 * scale
    if zero.sum() < 2:
        return rates, vectors, None, condition
    from scipy.linalg import null_space

    basis = null_space(A, rcond=1e-13)
    if basis.shape[1] != zero.sum():
        return rates, vectors, None, condition  # truly defective: refused by the caller
    vectors = vectors.astype(complex)
    vectors[:, zero] = basis
    rates = np.where(zero, 0.0, rates)
    inverse, condition = _inverse_and_condition(vectors)
    return rates, vectors, inverse, condition


#: How many eigen-decompositions :meth:`AffineFlow.cached` keeps (a chain's stick and
#: slip matrices, and a second chain's).
DECOMPOSITIONS = 4
_DECOMPOSED: dict = {}


def clear_decompositions() -> None:
    """Forget the cached eigen-decompositions (benchmarks time the cold cost)."""
    _DECOMPOSED.clear()


class AffineFlow:
    """Exact flow of y' = A y + b (+ b1 t with a ``drift``) (module doc).

    Parameters
    ----------
    matrix : (n, n) array
    offset : (n,) array
        b, the forcing at t = 0.
    drift : (n,) array, optional
        b1, the forcing's rate [1/s] (an input ramp); None or zeros: constant forcing.
    """

    def __init__(self, matrix, offset, drift=None):
        A = np.asarray(matrix, dtype=float)
        self.matrix = A
        self.offset = np.asarray(offset, dtype=float)
        rates, vectors = np.linalg.eig(A)
        inverse, condition = _inverse_and_condition(vectors)
        if not np.isfinite(condition) or condition > 1e11:
            rates, vectors, inverse, condition = _repeated_zero_basis(A, rates, vectors, condition)
        if not np.isfinite(condition) or condition > 1e11:
            raise SolverError(
                "the phase matrix is (nearly) defective, e.g. a mode exactly at critical "
                "damping or a free string without any damping; perturb a damping value slightly"
            )
        self.rates = rates
        self.vectors = vectors
        self.inverse = inverse
        self.condition = float(condition)
        scale = max(1.0, float(np.max(np.abs(rates)))) if rates.size else 1.0
        self.zero = np.abs(rates) < 1e-12 * scale
        self._force(offset, drift)

    def _force(self, offset, drift) -> None:
        self.offset = np.asarray(offset, dtype=float)
        self.beta = self.inverse @ self.offset
        safe = np.where(self.zero, 1.0, self.rates)
        self.fixed = np.where(self.zero, 0.0, -self.beta / safe)
        self.drift = None
        if drift is not None and np.any(np.asarray(drift, dtype=float) != 0.0):
            self.drift = np.asarray(drift, dtype=float)
            beta1 = self.inverse @ self.drift
            self.ramp = np.where(self.zero, 0.0, -beta1 / safe)  # c1 (module doc)
            self.fixed = np.where(self.zero, 0.0, (self.ramp - self.beta) / safe)  # c0
            self.quadratic = np.where(self.zero, 0.5 * beta1, 0.0)

    @classmethod
    def from_modes(cls, matrix, offset, rates, vectors, inverse, condition: float) -> AffineFlow:
        """The flow of y' = A y + b from an eigen-decomposition of A computed elsewhere
        (``rates``, ``vectors``, their ``inverse`` and its 1-norm ``condition`` number;
        :mod:`stickslip.solvers.stuck_sets` builds it from the free blocks of a chain)."""
        flow = object.__new__(cls)
        flow.matrix = np.asarray(matrix, dtype=float)
        flow.rates = rates
        flow.vectors = vectors
        flow.inverse = inverse
        flow.condition = float(condition)
        scale = max(1.0, float(np.max(np.abs(rates)))) if rates.size else 1.0
        flow.zero = np.abs(rates) < 1e-12 * scale
        flow._force(offset, None)
        return flow

    @classmethod
    def cached(cls, matrix, offset) -> AffineFlow:
        """The flow of y' = A y + b, its eigen-decomposition (the O(n^3) part) reused when the
        same A was decomposed recently (:data:`DECOMPOSITIONS`): runs of one chain at other
        WOBs or friction laws (a sweep, a critical-WOB bisection) share it exactly."""
        A = np.ascontiguousarray(matrix, dtype=float)
        key = (A.shape, A.tobytes())
        base = _DECOMPOSED.pop(key, None)
        if base is None:
            base = cls(A, np.zeros(A.shape[0]))
        _DECOMPOSED[key] = base  # most recent last
        while len(_DECOMPOSED) > DECOMPOSITIONS:
            _DECOMPOSED.pop(next(iter(_DECOMPOSED)))
        return base.forced(offset)

    def forced(self, offset, drift=None) -> AffineFlow:
        """The same A with another forcing b + b1 t (the eigen-decomposition is shared)."""
        flow = object.__new__(AffineFlow)
        for name in ("matrix", "rates", "vectors", "inverse", "condition", "zero"):
            setattr(flow, name, getattr(self, name))
        flow._force(offset, drift)
        return flow

    def modal(self, y0):
        """(constant, linear, oscillating) modal coefficients of the solution from y0
        (plus the quadratic ones, :attr:`quadratic`, with a drift)."""
        w0 = self.inverse @ np.asarray(y0, dtype=float)
        constant = np.where(self.zero, w0, self.fixed)
        if self.drift is None:
            linear = np.where(self.zero, self.beta, 0.0)
        else:
            linear = np.where(self.zero, self.beta, self.ramp)
        moving = np.where(self.zero, 0.0, w0 - self.fixed)
        return constant, linear, moving

    def state(self, y0, t, columns=None, coefficients=None):
        """y(t) for t (scalar or 1-D array) from y(0) = y0; shape (len(t), n) or (n,);
        with ``columns`` (indices) only those entries of y; ``coefficients``: :meth:`modal`
        of y0 where the caller has it already."""
        constant, linear, moving = self.modal(y0) if coefficients is None else coefficients
        t = np.asarray(t, dtype=float)
        w = constant + np.multiply.outer(t, linear) + _exp_outer(t, self.rates) * moving
        if self.drift is not None:
            w = w + np.multiply.outer(t * t, self.quadratic)
        vectors = self.vectors if columns is None else self.vectors[columns]
        return (w @ vectors.T).real

    def functional(self, y0, row, const: float = 0.0, const_rate: float = 0.0) -> ExpSum:
        """g(t) = row . y(t) + const + const_rate t as an :class:`ExpSum`."""
        row = np.asarray(row, dtype=float)
        _constant, linear, moving = self.modal(y0)
        nonzero = np.flatnonzero(row)
        if nonzero.size * 4 < row.size:  # a few entries (a node's speed, a spring torque): O(n)
            weights = row[nonzero] @ self.vectors[nonzero]
        else:
            weights = row @ self.vectors
        g0 = const + float(row @ np.asarray(y0, dtype=float))
        a1 = float((weights @ linear).real)
        if const_rate:
            a1 += const_rate
        a2 = 0.0 if self.drift is None else float((weights @ self.quadratic).real)
        amplitudes = weights * moving
        keep = amplitudes != 0
        return ExpSum(g0, a1, amplitudes[keep], self.rates[keep], self.condition, a2)
