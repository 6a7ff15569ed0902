"""The interval search of :func:`stickslip.solvers.linear.first_root`, compiled with numba.

The method is that of :mod:`stickslip.solvers.linear` (its module doc and ``_search``): an
interval [a, b] is cleared by the first- or second-order bound on an exponential sum
g(t) = g0 + a1 t + a2 t^2 + Re sum_j a_j (e^{lambda_j t} - 1), or halved, left first; a sign
change on a bracket where g is proved monotonic is polished by Brent's method (the
algorithm of scipy.optimize.brentq, R. P. Brent, Algorithms for Minimization without
Derivatives, 1973, ch. 4, as scipy's C code writes it), to ``ROOT_XTOL`` s. Compiled, a
bisection step is a few loops over the modes and no Python call (the interpreted search
made ~100 numpy calls per interval: the cost of ``critical`` on a real BHA, issue #10).

An exponential sum enters as (g0, a1, a2, limit, amplitudes, |amplitudes|) with the common
``rates``; e^z - 1 of a complex z = x + iy is computed as
expm1(x) cos y - 2 sin^2(y/2) + i e^x sin y (cos y and sin y from sin and cos of y/2),
accurate near z = 0 where exp(z) - 1 is not. Where a mode's rate is the exact conjugate of
the one before it (eig returns a real matrix's complex pairs so, adjacent), its e^z - 1 is
the conjugate of that mode's, exactly (sin is odd and cos even, bit for bit; every other
factor is the same), and is taken from it: one sin/cos/expm1 per pair in the evaluations
of one function (:func:`value`, :func:`_table`). Modes with a zero amplitude are skipped (as
:meth:`~stickslip.solvers.linear.AffineFlow.functional` drops them), so many functions of
one flow can share its full ``rates`` (:func:`first_event`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

EPS = float(np.finfo(float).eps)
#: first_event's grid starts at step / 2^GEOMETRIC and doubles up to step.
GEOMETRIC = 10


@njit(cache=True)
def value(g0, a1, a2, amp, rates, t):
    """g(t) (module doc)."""
    s = 0.0
    er = ei = 0.0
    last = -2  # the mode er, ei are of
    for j in range(rates.size):
        if amp[j] == 0:
            continue
        if last == j - 1 and rates[j].imag < 0.0 and rates[j] == rates[j - 1].conjugate():
            ei = -ei  # the conjugate of its pair's, exactly (module doc)
        else:
            x = rates[j].real * t
            half = 0.5 * rates[j].imag * t
            em1 = math.expm1(x)
            sh, ch = math.sin(half), math.cos(half)
            s2 = 2.0 * sh * sh  # 1 - cos y
            er = em1 * (1.0 - s2) - s2  # expm1(x) cos y - (1 - cos y)
            ei = (em1 + 1.0) * (2.0 * sh * ch)  # e^x sin y
        last = j
        s += amp[j].real * er - amp[j].imag * ei
    return g0 + a1 * t + a2 * t * t + s


@njit(cache=True)
def variation(a, b, a1, a2, g_abs, s_abs, modes, rates, ex_a, ex_b):
    """Upper bound of |g(t) - g(a)| and of |g(t) - g(b)| for t in [a, b] (0 <= a <= b), from
    each mode's |e^{lambda t} - e^{lambda e}| = e^{Re lambda t'} |e^{lambda s} - 1| <=
    e^{Re lambda t'} min(|lambda| s max(1, e^{Re lambda s}), 1 + e^{Re lambda s}), s <= h = b - a,
    t' the end where the mode is largest: |a_j| e^{Re lambda_j a} min(|a_j lambda_j| h, 2 |a_j|)
    for a decaying mode. Unlike the slope bound (|g'| h) a fast, strongly damped mode adds at
    most twice its amplitude however long the interval. ``ex_a``, ``ex_b``: e^{Re lambda} at
    a and b; ``g_abs``, ``s_abs``: |a_j| and |a_j lambda_j|, entry q on mode ``modes[q]``
    of ``rates``, ``ex_a``, ``ex_b``."""
    h = b - a
    total = abs(a1) * h + abs(a2) * h * 2.0 * b  # |t^2 - e^2| <= h (t + e) <= 2 b h
    for q in range(g_abs.size):
        if g_abs[q] == 0:
            continue
        j = modes[q]
        if rates[j].real <= 0.0:
            total += ex_a[j] * min(s_abs[q] * h, 2.0 * g_abs[q])
        else:
            grow = ex_b[j] / ex_a[j]
            total += ex_b[j] * min(s_abs[q] * h * grow, (1.0 + grow) * g_abs[q])
    return total


@njit(cache=True)
def brent(g_par, g_amp, rates, xa, xb, xtol, rtol, maxiter):
    """A root of g in [xa, xb] (a sign change) by Brent's method (module doc)."""
    g0, a1, a2 = g_par[0], g_par[1], g_par[2]
    xpre, xcur = xa, xb
    xblk = fblk = spre = scur = 0.0
    fpre = value(g0, a1, a2, g_amp, rates, xpre)
    fcur = value(g0, a1, a2, g_amp, rates, xcur)
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    for _ in range(maxiter):
        if fpre != 0.0 and fcur != 0.0 and (math.copysign(1.0, fpre) != math.copysign(1.0, fcur)):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):
                spre, scur = scur, stry
            else:
                spre, scur = sbis, sbis
        else:
            spre, scur = sbis, sbis
        xpre, fpre = xcur, fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta
        fcur = value(g0, a1, a2, g_amp, rates, xcur)
    return xcur


@njit(cache=True)
def _at(rates, live, t, er, ei, ex):
    """e^{lambda_j t} - 1 = er_j + i ei_j (as :func:`value` computes it) and e^{Re lambda_j t}
    = ex_j for every mode j in ``live`` (those some function has), once for all the
    functions that share ``rates``."""
    for j in live:
        x = rates[j].real * t
        half = 0.5 * rates[j].imag * t
        em1 = math.expm1(x)
        sh, ch = math.sin(half), math.cos(half)
        s2 = 2.0 * sh * sh
        er[j] = em1 * (1.0 - s2) - s2
        ei[j] = (em1 + 1.0) * (2.0 * sh * ch)
        ex[j] = em1 + 1.0


@njit(cache=True)
def _value_at(g0, a1, a2, amp, modes, er, ei, t):
    """g(t) (:func:`value`) from the modes' e^{lambda t} - 1 at t (:func:`_at`), the same sum;
    entry q of ``amp`` is mode ``modes[q]`` of ``er``, ``ei``."""
    s = 0.0
    for q in range(amp.size):
        if amp[q] == 0:
            continue
        j = modes[q]
        s += amp[q].real * er[j] - amp[q].imag * ei[j]
    return g0 + a1 * t + a2 * t * t + s


@njit(cache=True)
def _bound_on(limit, a1, a2, absamp, modes, rates, ex_a, ex_b, a, b):
    """Upper bound of |g| on [a, b] (linear.ExpSum.bound: |limit| + |a1| max(|a|, |b|) +
    |a2| max(a^2, b^2) + sum |a_j| e^{Re lambda_j t*}, t* the end where the mode is largest)
    from the modes' e^{Re lambda t} at the ends (:func:`_at` or :func:`_table`); entry q of
    ``absamp`` is mode ``modes[q]``."""
    total = abs(limit) + abs(a1) * max(abs(a), abs(b))
    for q in range(absamp.size):
        if absamp[q] == 0:
            continue
        j = modes[q]
        total += (ex_b[j] if rates[j].real > 0 else ex_a[j]) * absamp[q]
    if a2 != 0.0:
        total += abs(a2) * max(a * a, b * b)
    return total


@njit(cache=True)
def _cleared_on(a, b, ga, gb, da, db, s_par, s_abs, c_par, c_abs, modes, rates, ex_a, ex_b):
    """True if [a, b] provably holds no root (linear._cleared: the slope and the curvature
    bounds, :func:`_bound_on`), from the tabulated exponentials at its ends."""
    h = b - a
    if abs(ga) + abs(gb) > _bound_on(s_par[3], s_par[1], s_par[2], s_abs, modes, rates, ex_a, ex_b, a, b) * h:
        return True
    bend = 0.5 * _bound_on(c_par[3], c_par[1], c_par[2], c_abs, modes, rates, ex_a, ex_b, a, b) * h * h
    away_a = abs(ga) + (1.0 if da * ga > 0 else -1.0) * abs(da) * h
    away_b = abs(gb) + (1.0 if db * gb < 0 else -1.0) * abs(db) * h
    return (ga != 0 and away_a > bend) or (gb != 0 and away_b > bend)


@njit(cache=True)
def _table(rates, t, er, ei, ex):
    """At t, for every mode: e^{lambda_j t} - 1 = er_j + i ei_j (as :func:`value` computes
    it) and e^{Re lambda_j t} = ex_j (``math.exp``, for the bounds), once for a function, its
    slope and its curvature (:func:`search`)."""
    for j in range(rates.size):
        if j > 0 and rates[j].imag < 0.0 and rates[j] == rates[j - 1].conjugate():
            er[j], ei[j], ex[j] = er[j - 1], -ei[j - 1], ex[j - 1]  # its pair's conjugate (module doc)
            continue
        x = rates[j].real * t
        half = 0.5 * rates[j].imag * t
        em1 = math.expm1(x)
        sh, ch = math.sin(half), math.cos(half)
        s2 = 2.0 * sh * sh
        er[j] = em1 * (1.0 - s2) - s2
        ei[j] = (em1 + 1.0) * (2.0 * sh * ch)
        ex[j] = math.exp(x)


@njit(cache=True)
def _point(rates, t):
    """:func:`_table` at t into a new (3, modes) array."""
    out = np.empty((3, rates.size))
    _table(rates, t, out[0], out[1], out[2])
    return out


@njit(cache=True)
def _grid_point(rates, modes, t, er, ei):
    """:func:`_point` of the modes ``modes`` of ``rates`` at a grid point t from the grid's
    e^{lambda t} - 1 (``er``, ``ei``, :func:`_at`: the same arithmetic as _table's), with
    e^{Re lambda t} by math.exp as _table has it."""
    out = np.empty((3, modes.size))
    for q in range(modes.size):
        j = modes[q]
        out[0, q], out[1, q], out[2, q] = er[j], ei[j], math.exp(rates[j].real * t)
    return out


@njit(cache=True)
def _copy_point(source, target):
    """One point's tabulated exponentials (3 x modes) into another's."""
    for i in range(3):
        for j in range(source.shape[1]):
            target[i, j] = source[i, j]


@njit(cache=True)
def _search_compact(
    a, b, ga, gb, noise, xtol, g_par, s_par, c_par, tight, rates, g_amp, s_amp, g_abs, s_abs, c_abs, at_a, at_b
):
    """:func:`search` on the modes that carry the function (every array of the active modes
    only, in their order: the sums and bounds are those of the full arrays, term by term).

    The bisection is depth first, left first, so the intervals on the stack are contiguous:
    each entry's right end is the left end of the one below it. Each end is evaluated once:
    its exponentials (:func:`_table`, shared by g, its slope and the bounds' e^{Re lambda t})
    are kept with the entry it ends (``right``), the current leftmost end's in ``left``, and
    its g and g' values with the entry (``stack``); a bisection computes the midpoint's
    only. The values and bounds are bit for bit those of the per-interval evaluation
    (:func:`value` and math.exp of each end), so the path and the root are too. ``at_a``,
    ``at_b``: the ends' tables (3 x modes, :func:`_table`; the scan's grid values where an end
    is a grid point, :func:`_grid_point`)."""
    k = rates.size
    modes = np.arange(k)
    cap = 64
    stack = np.empty((cap, 6))
    right = np.empty((cap, 3, k))
    left = np.empty((3, k))
    _copy_point(at_a, left)
    _copy_point(at_b, right[0])
    stack[0, 0], stack[0, 1], stack[0, 2], stack[0, 3] = a, b, ga, gb
    stack[0, 4] = _value_at(s_par[0], s_par[1], s_par[2], s_amp, modes, left[0], left[1], a)
    stack[0, 5] = _value_at(s_par[0], s_par[1], s_par[2], s_amp, modes, right[0, 0], right[0, 1], b)
    top = 1
    evaluations = 0
    while top > 0:
        top -= 1
        a, b, ga, gb, da, db = stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3], stack[top, 4], stack[top, 5]
        ex_a, ex_b = left[2], right[top, 2]
        h = b - a
        done = False  # cleared: the next interval starts at b
        if max(abs(ga), abs(gb)) <= noise:
            done = True
        elif (gb == 0.0 and ga != 0.0) or ga * gb < 0.0:
            bend = _bound_on(c_par[3], c_par[1], c_par[2], c_abs, modes, rates, ex_a, ex_b, a, b)
            monotonic = da * db > 0.0 and abs(da) + abs(db) > bend * h
            if monotonic or h < xtol:
                if gb == 0.0:
                    return True, b
                return True, brent(g_par, g_amp, rates, a, b, xtol, 4 * EPS, 100)
        elif tight and max(abs(ga), abs(gb)) > variation(
            a, b, g_par[1], g_par[2], g_abs, s_abs, modes, rates, ex_a, ex_b
        ):
            done = True
        elif _cleared_on(a, b, ga, gb, da, db, s_par, s_abs, c_par, c_abs, modes, rates, ex_a, ex_b):
            done = True
        elif h < xtol or evaluations >= 100_000:
            evaluations += 1
            done = True
        if done:
            _copy_point(right[top], left)
            continue
        evaluations += 1
        m = 0.5 * (a + b)
        if top + 2 > stack.shape[0]:
            bigger = np.empty((2 * stack.shape[0], 6))
            bigger[: top + 1] = stack[: top + 1]
            stack = bigger
            wider = np.empty((2 * right.shape[0], 3, k))
            wider[: top + 1] = right[: top + 1]
            right = wider
        point = right[top + 1]
        _table(rates, m, point[0], point[1], point[2])
        gm = _value_at(g_par[0], g_par[1], g_par[2], g_amp, modes, point[0], point[1], m)
        dm = _value_at(s_par[0], s_par[1], s_par[2], s_amp, modes, point[0], point[1], m)
        stack[top, 0], stack[top, 2], stack[top, 4] = m, gm, dm  # [m, b]: its right end stays
        stack[top + 1, 0], stack[top + 1, 1], stack[top + 1, 2] = a, m, ga
        stack[top + 1, 3], stack[top + 1, 4], stack[top + 1, 5] = gm, da, dm
        top += 2
    return False, 0.0


@njit(cache=True)
def _from_zero_compact(a, b, noise, xtol, g_par, s_par, c_par, tight, rates, g_amp, s_amp, g_abs, s_abs, c_abs, at_b):
    """:func:`search_from_zero` on the modes that carry the function (:func:`_search_compact`;
    ``at_b``: the table at b)."""
    level = 16.0 * noise
    h = b - a
    for k in range(59, -1, -1):  # the lengths (b - a) 2^-k, shortest first
        h = (b - a) * 0.5**k
        if abs(value(g_par[0], g_par[1], g_par[2], g_amp, rates, a + h)) > level:
            break
    start = a + h
    g_start = value(g_par[0], g_par[1], g_par[2], g_amp, rates, start)
    g_b = value(g_par[0], g_par[1], g_par[2], g_amp, rates, b)
    if max(abs(g_start), abs(g_b)) <= noise:
        return False, 0.0
    at_start = _point(rates, start)
    return _search_compact(start, b, g_start, g_b, noise, xtol, g_par, s_par, c_par, tight, rates, g_amp, s_amp, g_abs,
                           s_abs, c_abs, at_start, at_b)  # fmt: skip


@njit(cache=True)
def _active(g_amp, s_amp, s_abs, c_abs, g_abs, rates):
    """The modes any of the function's arrays carries, and every array on them alone."""
    keep = np.flatnonzero((g_amp != 0) | (s_amp != 0) | (s_abs != 0) | (c_abs != 0) | (g_abs != 0))
    return rates[keep], g_amp[keep], s_amp[keep], g_abs[keep], s_abs[keep], c_abs[keep]


@njit(cache=True)
def search(a, b, ga, gb, noise, xtol, g_par, g_amp, s_par, s_amp, s_abs, c_par, c_amp, c_abs, rates, g_abs, tight):
    """(found, root): the first root of g in (a, b] given g(a) = ga, g(b) = gb (linear._search).
    ``*_par`` = (g0, a1, a2, limit) of g, its slope and its curvature; with ``tight`` an
    interval is also cleared by :func:`variation` (``g_abs`` = |amplitudes|): the
    many-contact solver's search (the bit-only solvers keep the bounds of linear._cleared
    alone, and so their bisection path). Each interval end is evaluated once
    (:func:`_search_compact`), on the modes the function carries."""
    if max(abs(ga), abs(gb)) <= noise:
        return False, 0.0
    r, g, s, ga_, sa, ca = _active(g_amp, s_amp, s_abs, c_abs, g_abs, rates)
    return _search_compact(a, b, ga, gb, noise, xtol, g_par, s_par, c_par, tight, r, g, s, ga_, sa, ca, _point(r, a),
                           _point(r, b))  # fmt: skip


@njit(cache=True)
def search_from_zero(a, b, noise, xtol, g_par, g_amp, s_par, s_amp, s_abs, c_par, c_amp, c_abs, rates, g_abs, tight):
    """linear._search_from_zero: step away from g(a) = 0 until g clears 16 x noise, then search."""
    r, g, s, ga_, sa, ca = _active(g_amp, s_amp, s_abs, c_abs, g_abs, rates)
    return _from_zero_compact(a, b, noise, xtol, g_par, s_par, c_par, tight, r, g, s, ga_, sa, ca, _point(r, b))


@njit(cache=True)
def _sums_at(dense, live, er, ei, sums, slopes):
    """Every function's and its slope's mode sums (:func:`_value_at`'s s) at one point,
    mode by mode with the functions innermost (``dense``, :func:`_dense_entry`: contiguous
    over the functions, so the loop runs on vector lanes): each function's sum adds the
    same terms in the same order as :func:`_value_at` (a mode it lacks adds 0; one no
    function has, not in ``live``, is skipped)."""
    count_f = sums.size
    for f in range(count_f):
        sums[f] = 0.0
        slopes[f] = 0.0
    for j in live:
        erj, eij = er[j], ei[j]
        row = dense[j]
        for f in range(count_f):
            ar, ai, sr, si = row[0, f], row[1, f], row[2, f], row[3, f]
            sums[f] += (ar * erj - ai * eij) if (ar != 0 or ai != 0) else 0.0
            slopes[f] += (sr * erj - si * eij) if (sr != 0 or si != 0) else 0.0


@njit(cache=True)
def _variations(dense, live, rates, ex_a, ex_b, a, b, g_par, out):
    """:func:`variation` of every function on [a, b], mode by mode with the functions
    innermost (as :func:`_sums_at`): the same terms in the same order."""
    count_f = out.size
    h = b - a
    for f in range(count_f):
        out[f] = abs(g_par[f, 1]) * h + abs(g_par[f, 2]) * h * 2.0 * b
    for j in live:
        row = dense[j]
        if rates[j].real <= 0.0:
            e = ex_a[j]
            for f in range(count_f):
                g, sl = row[4, f], row[5, f]
                out[f] += e * min(sl * h, 2.0 * g) if g != 0 else 0.0
        else:
            e = ex_b[j]
            grow = ex_b[j] / ex_a[j]
            for f in range(count_f):
                g, sl = row[4, f], row[5, f]
                out[f] += e * min(sl * h * grow, (1.0 + grow) * g) if g != 0 else 0.0


@njit(cache=True)
def _dense_entry(dense, j, f, z, zs, z_abs, zs_abs):
    """Mode j of function f in the mode-major table of :func:`_scan`: its amplitude, its
    slope's (real and imaginary parts) and their moduli."""
    dense[j, 0, f], dense[j, 1, f], dense[j, 2, f] = z.real, z.imag, zs.real
    dense[j, 3, f], dense[j, 4, f], dense[j, 5, f] = zs.imag, z_abs, zs_abs


@njit(cache=True)
def _live(count, modes, n):
    """The modes (increasing) that some function has (a non-zero amplitude)."""
    used = np.zeros(n, dtype=np.bool_)
    for f in range(count.size):
        for q in range(count[f]):
            used[modes[f, q]] = True
    return np.flatnonzero(used)


@njit(cache=True)
def _curvature_moduli(f, count, modes, s_amp, rates, c_abs):
    """|a_j lambda_j^2| of function f into ``c_abs`` (row f), where not yet there (c_abs[f, 0]
    < 0): only the functions the variation does not clear need them (:func:`_scan`)."""
    if count[f] == 0 or c_abs[f, 0] >= 0.0:
        return
    for q in range(count[f]):
        c_abs[f, q] = abs(s_amp[f, q] * rates[modes[f, q]])


@njit(cache=True)
def _silent(dense, live, rates, ex_0, end, g_par):
    """Which functions provably have no root on [0, ``end``], nor a computed sign change:
    |g(0)| above their :func:`variation` on [0, end] (its round-off inside the factor
    1 + 1e-6) plus a bound of an evaluation's round-off (:func:`value`),
    8 (n + 8) eps (|g0| + |a1| end + |a2| end^2 + 3 sum |a_j| max(1, e^{Re lambda_j end}))
    (n modes; each |e^{lambda t} - 1| part below 3 max(1, e^{Re lambda t})). ``ex_0``:
    e^{Re lambda 0} = 1 (:func:`_at` at 0); ``dense`` as :func:`_scan` has it."""
    count_f = g_par.shape[0]
    ex_end = np.empty(rates.size)
    for j in live:
        ex_end[j] = math.exp(rates[j].real * end)
    varies = np.empty(count_f)
    _variations(dense, live, rates, ex_0, ex_end, 0.0, end, g_par, varies)
    size = np.zeros(count_f)
    for j in live:
        grow = max(1.0, ex_end[j])
        for f in range(count_f):
            size[f] += dense[j, 4, f] * grow
    silent = np.zeros(count_f, dtype=np.bool_)
    factor = 8.0 * (rates.size + 8) * EPS
    for f in range(count_f):
        g0, a1, a2 = abs(g_par[f, 0]), abs(g_par[f, 1]), abs(g_par[f, 2])
        rounding = factor * (g0 + a1 * end + a2 * end * end + 3.0 * size[f])
        silent[f] = g0 > varies[f] * (1.0 + 1e-6) + rounding
    return silent


@njit(cache=True)
def _scan(
    horizon, step, skip, noise, xtol, g_par, s_par, c_par, count, modes, g_amp, s_amp, g_abs, s_abs, c_abs, rates,
    dense,
):  # fmt: skip
    """:func:`first_event` on the functions' modes: function f's arrays are rows f of
    ``g_amp``, ``s_amp``, ``g_abs``, ``s_abs``, ``c_abs``, their first ``count[f]`` entries
    on the modes ``modes[f, :count[f]]`` of ``rates`` (the modes with a non-zero amplitude:
    the sums and bounds of the full rows, term by term; a row of ``c_abs`` that starts with
    -1 is computed when first needed, :func:`_curvature_moduli`); ``dense`` (modes x 6 x functions,
    :func:`_dense_entry`, zeros where a function lacks the mode) the same amplitudes mode
    by mode, for the grid's values and variations of every function at once."""
    count_f = g_par.shape[0]
    if horizon <= 0.0 or count_f == 0:
        return -1, horizon
    n = rates.size
    step = min(step, horizon)
    er_a, ei_a, ex_a = np.empty(n), np.empty(n), np.empty(n)
    er_b, ei_b, ex_b = np.empty(n), np.empty(n), np.empty(n)
    ga = np.empty(count_f)
    da = np.empty(count_f)
    gb_all = np.empty(count_f)
    db_all = np.empty(count_f)
    varies = np.empty(count_f)
    state = np.zeros(count_f, dtype=np.int64)  # 0 cleared, 1 crossing, 2 to be searched
    live = _live(count, modes, n)
    _at(rates, live, 0.0, er_a, ei_a, ex_a)
    for f in range(count_f):
        c, ix = count[f], modes[f]
        ga[f] = _value_at(g_par[f, 0], g_par[f, 1], g_par[f, 2], g_amp[f, :c], ix, er_a, ei_a, 0.0)
        da[f] = _value_at(s_par[f, 0], s_par[f, 1], s_par[f, 2], s_amp[f, :c], ix, er_a, ei_a, 0.0)
    a = 0.0
    k = 0
    spacing = step
    # the functions provably without a root up to the grid point of k_quiet (_silent) are
    # not evaluated until then: each such interval's decision for them would be "no root",
    # so the scan's outcome is the same, bit for bit
    k_quiet = GEOMETRIC - 3
    quiet_end = min(spacing * 0.5 ** (GEOMETRIC + 1 - k_quiet), horizon)  # the grid's b at k_quiet
    silent = _silent(dense, live, rates, ex_a, quiet_end, g_par)
    others = np.flatnonzero(~silent)
    everyone = np.arange(count_f)
    restricted = others.size < count_f
    d_others = np.ascontiguousarray(dense[:, :, others]) if restricted else dense
    p_others = g_par[others]
    s_o, d_o, v_o = np.empty(others.size), np.empty(others.size), np.empty(others.size)
    while a < horizon:
        k += 1
        if k <= GEOMETRIC + 1:
            b = min(spacing * 0.5 ** (GEOMETRIC + 1 - k), horizon)
        else:
            b = min(spacing * (k - GEOMETRIC), horizon)
        _at(rates, live, b, er_b, ei_b, ex_b)
        event = -1
        best = b
        # pass 1: every function's end values; which cross zero, which the bounds do not clear
        if restricted and k <= k_quiet:
            functions = others
            _sums_at(d_others, live, er_b, ei_b, s_o, d_o)
            _variations(d_others, live, rates, ex_a, ex_b, a, b, p_others, v_o)
            for i in range(others.size):
                f = others[i]
                gb_all[f], db_all[f], varies[f] = s_o[i], d_o[i], v_o[i]
        else:
            functions = everyone
            if restricted and k == k_quiet + 1:  # the silent ones' values at a, as the grid's
                _sums_at(dense, live, er_a, ei_a, gb_all, db_all)
                for f in range(count_f):
                    if silent[f]:
                        gp, sp = g_par[f], s_par[f]
                        ga[f] = gp[0] + gp[1] * a + gp[2] * a * a + gb_all[f]
                        da[f] = sp[0] + sp[1] * a + sp[2] * a * a + db_all[f]
            _sums_at(dense, live, er_b, ei_b, gb_all, db_all)
            _variations(dense, live, rates, ex_a, ex_b, a, b, g_par, varies)
        for f in functions:
            gp, sp, cp = g_par[f], s_par[f], c_par[f]
            c, ix = count[f], modes[f]
            gb = gp[0] + gp[1] * b + gp[2] * b * b + gb_all[f]  # as _value_at
            db = sp[0] + sp[1] * b + sp[2] * b * b + db_all[f]
            gb_all[f], db_all[f] = gb, db
            if a == 0.0 and skip[f] and gp[0] == 0.0:
                state[f] = 2  # starts on its zero: searched from it
                continue
            quiet = max(abs(ga[f]), abs(gb)) <= noise[f]
            crossing = ga[f] * gb < 0 or (gb == 0 and ga[f] != 0)
            if crossing:
                state[f] = 1
            elif quiet:
                state[f] = 0
            elif max(abs(ga[f]), abs(gb)) > varies[f]:
                state[f] = 0
            else:
                _curvature_moduli(f, count, modes, s_amp, rates, c_abs)
                cleared = _cleared_on(
                    a, b, ga[f], gb, da[f], db, sp, s_abs[f, :c], cp, c_abs[f, :c], ix, rates, ex_a, ex_b
                )
                state[f] = 0 if cleared else 2
        # pass 2: the crossing functions first (each has a root in the interval), in order,
        # then the uncleared ones, each only up to the earliest root found so far
        for sweep in (1, 2):
            for f in range(count_f):
                if state[f] != sweep:
                    continue
                gp, sp, cp = g_par[f], s_par[f], c_par[f]
                c = count[f]
                _curvature_moduli(f, count, modes, s_amp, rates, c_abs)
                r = rates[modes[f, :c]]
                g, s, g_a, s_a, c_a = g_amp[f, :c], s_amp[f, :c], g_abs[f, :c], s_abs[f, :c], c_abs[f, :c]
                if best < b:  # only up to the root found in this interval
                    end = best
                    gb = value(gp[0], gp[1], gp[2], g, r, end)
                else:
                    end = b
                    gb = gb_all[f]
                ix = modes[f, :c]
                at_end = _grid_point(rates, ix, b, er_b, ei_b) if end == b else _point(r, end)
                if a == 0.0 and skip[f] and gp[0] == 0.0:
                    found, root = _from_zero_compact(
                        a, end, noise[f], xtol, gp, sp, cp, True, r, g, s, g_a, s_a, c_a, at_end
                    )
                elif max(abs(ga[f]), abs(gb)) <= noise[f]:
                    found, root = False, 0.0
                else:
                    at_a = _grid_point(rates, ix, a, er_a, ei_a)
                    found, root = _search_compact(
                        a, end, ga[f], gb, noise[f], xtol, gp, sp, cp, True, r, g, s, g_a, s_a, c_a, at_a, at_end
                    )
                if found and (root < best or (root == best and f > event)):
                    best, event = root, f
        for f in functions:
            ga[f], da[f] = gb_all[f], db_all[f]
        if event >= 0:
            return event, best
        a = b
        er_a, er_b = er_b, er_a
        ei_a, ei_b = ei_b, ei_a
        ex_a, ex_b = ex_b, ex_a
    return -1, horizon


@njit(cache=True)
def first_event(horizon, step, skip, noise, xtol, g_par, g_amp, s_par, s_amp, s_abs, c_par, c_amp, c_abs, rates):
    """(index, time): of functions i = 0, 1, ... (row i of each ``*_par`` / ``*_amp`` array,
    all on the common ``rates``), the one whose first root in (0, horizon] comes first and
    that root; (-1, horizon) if none (ties: the later function).

    Every function is scanned in lock step, interval by interval, in time order: each
    interval is cleared for each function by :func:`variation` or :func:`_cleared_on`'s
    bounds, or searched (:func:`search`, :func:`search_from_zero` for a function that starts
    on its zero with ``skip``); so the scan stops at the interval of the first event whatever
    the horizon, and the exponentials of the modes at each grid point (:func:`_at`) are
    computed once for all the functions. The grid starts fine and doubles, 0, h0, 2 h0,
    4 h0, ..., ``step`` (h0 = step / 2^GEOMETRIC), then goes on in steps of ``step``: a
    phase's event is typically a small fraction of the first period (many contact nodes),
    where one ``step`` interval would be bisected for every function. In each interval the
    functions that change sign are searched first, then those the bounds do not clear, each
    only up to the earliest root found so far (of equal roots the later function's wins). No
    root is missed whatever the grid (the bounds decide). Each function is summed over its
    modes with a non-zero amplitude only (:func:`_scan`), and one whose variation bound
    clears it from 0 to step / 16 at once is not evaluated on the grid until then
    (:func:`_silent`)."""
    count_f, n = g_amp.shape
    count = np.zeros(count_f, dtype=np.int64)
    modes = np.zeros((count_f, n), dtype=np.int64)
    g_c = np.zeros((count_f, n), dtype=np.complex128)
    s_c = np.zeros((count_f, n), dtype=np.complex128)
    g_a, s_a, c_a = np.zeros((count_f, n)), np.zeros((count_f, n)), np.zeros((count_f, n))
    dense = np.zeros((n, 6, count_f))
    for f in range(count_f):
        q = 0
        for j in range(n):
            if g_amp[f, j] != 0 or s_amp[f, j] != 0 or s_abs[f, j] != 0 or c_abs[f, j] != 0:
                modes[f, q] = j
                g_c[f, q], s_c[f, q] = g_amp[f, j], s_amp[f, j]
                g_a[f, q], s_a[f, q], c_a[f, q] = abs(g_amp[f, j]), s_abs[f, j], c_abs[f, j]
                _dense_entry(dense, j, f, g_amp[f, j], s_amp[f, j], g_a[f, q], s_abs[f, j])
                q += 1
        count[f] = q
    return _scan(
        horizon, step, skip, noise, xtol, g_par, s_par, c_par, count, modes, g_c, s_c, g_a, s_a, c_a, rates, dense
    )


@njit(cache=True)
def event_weights(columns, values, vectors, linear, quadratic, sign):
    """(weights, a1, a2) of functions given as sparse rows of the state, g_i(t) =
    sign_i (values_i . y(t)[columns_i]) - level_i with y(t) = vectors w(t): the rows of
    ``vectors`` they combine (weights_ij, complex) and the coefficients of t and t^2 (from
    the modal solution's ``linear`` and ``quadratic`` coefficients, :meth:`AffineFlow.modal`,
    which do not depend on the start state). They depend on the flow and the functions
    only: computed once per mode (:func:`first_event_rows` takes them)."""
    count_f, width = columns.shape
    n = vectors.shape[1]
    weights = np.zeros((count_f, n), dtype=np.complex128)
    a1 = np.empty(count_f)
    a2 = np.empty(count_f)
    for f in range(count_f):
        for k in range(width):
            v = values[f, k]
            if v == 0.0:
                continue
            row = columns[f, k]
            for j in range(n):
                weights[f, j] += v * vectors[row, j]
        s1 = 0.0
        s2 = 0.0
        for j in range(n):
            s1 += (weights[f, j] * linear[j]).real
            s2 += (weights[f, j] * quadratic[j]).real
        a1[f] = sign[f] * s1
        a2[f] = sign[f] * s2
    return weights, a1, a2


@njit(cache=True)
def first_event_rows(horizon, step, skip, condition, xtol, g0, weights, a1, a2, moving, rates, sign):
    """:func:`first_event` of the functions g_i(t) = sign_i (weights_i . w(t)) - level_i of a
    flow's modal solution w(t) (:meth:`~stickslip.solvers.linear.AffineFlow.functional` and
    :meth:`~stickslip.solvers.linear.ExpSum.shifted` for many rows at once): ``weights``,
    ``a1``, ``a2`` from :func:`event_weights`, ``g0`` the start values with the levels taken
    off, the amplitudes sign_i weights_ij moving_j (``moving``: the start state's modal
    coefficients) on the modes' ``rates``, each function's kept on its modes with a non-zero
    amplitude (:func:`_scan`); the noise level of each is ExpSum.noise
    (64 eps max(1, ``condition``) (|g0| + |a1| + |a2| + sum |a_j|))."""
    count_f, n = weights.shape
    count = np.zeros(count_f, dtype=np.int64)
    modes = np.empty((count_f, n), dtype=np.int64)
    amp = np.empty((count_f, n), dtype=np.complex128)
    s_amp = np.empty((count_f, n), dtype=np.complex128)
    g_abs = np.empty((count_f, n))
    s_abs = np.empty((count_f, n))
    c_abs = np.empty((count_f, n))
    g_par = np.empty((count_f, 4))
    s_par = np.empty((count_f, 4))
    c_par = np.empty((count_f, 4))
    noise = np.empty(count_f)
    dense = np.empty((n, 6, count_f))
    level = 64 * EPS * max(1.0, condition)
    for f in range(count_f):
        total = s_total = c_total = 0.0
        size = 0.0
        q = 0
        for j in range(n):
            z = sign[f] * (weights[f, j] * moving[j])
            if z == 0:
                _dense_entry(dense, j, f, 0j, 0j, 0.0, 0.0)
                continue  # adds nothing to any sum or bound
            zs = z * rates[j]
            zc = zs * rates[j]
            modes[f, q], amp[f, q], s_amp[f, q] = j, z, zs
            g_abs[f, q], s_abs[f, q] = abs(z), abs(zs)
            _dense_entry(dense, j, f, z, zs, g_abs[f, q], s_abs[f, q])
            q += 1
            total += z.real
            s_total += zs.real
            c_total += zc.real
            size += g_abs[f, q - 1]
        count[f] = q
        c_abs[f, 0] = -1.0  # |zc|: when needed (_curvature_moduli)
        noise[f] = level * (abs(g0[f]) + abs(a1[f]) + abs(a2[f]) + size)
        s_g0 = a1[f] + s_total
        c_g0 = 2.0 * a2[f] + c_total
        g_par[f, 0], g_par[f, 1], g_par[f, 2], g_par[f, 3] = g0[f], a1[f], a2[f], g0[f] - total
        s_par[f, 0], s_par[f, 1], s_par[f, 2], s_par[f, 3] = s_g0, 2.0 * a2[f], 0.0, s_g0 - s_total
        c_par[f, 0], c_par[f, 1], c_par[f, 2], c_par[f, 3] = c_g0, 0.0, 0.0, c_g0 - c_total
    return _scan(horizon, step, skip, noise, xtol, g_par, s_par, c_par, count, modes, amp, s_amp, g_abs, s_abs, c_abs,
                 rates, dense)  # fmt: skip
