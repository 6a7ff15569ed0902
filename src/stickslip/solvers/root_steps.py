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
accurate near z = 0 where exp(z) - 1 is not. Modes with a zero amplitude are skipped (as
:meth:`~stickslip.solvers.linear.AffineFlow.functional` drops them), so many functions of
one flow can share its full ``rates`` (:func:`first_event`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

EPS = float(np.finfo(float).eps)


@njit(cache=True)
def value(g0, a1, a2, amp, rates, t):
    """g(t) (module doc)."""
    s = 0.0
    for j in range(rates.size):
        if amp[j] == 0:
            continue
        x = rates[j].real * t
        half = 0.5 * rates[j].imag * t
        em1 = math.expm1(x)
        sh, ch = math.sin(half), math.cos(half)
        s2 = 2.0 * sh * sh  # 1 - cos y
        er = em1 * (1.0 - s2) - s2  # expm1(x) cos y - (1 - cos y)
        ei = (em1 + 1.0) * (2.0 * sh * ch)  # e^x sin y
        s += amp[j].real * er - amp[j].imag * ei
    return g0 + a1 * t + a2 * t * t + s


@njit(cache=True)
def bound(limit, a1, a2, absamp, rates, a, b):
    """Upper bound of |g| on [a, b] (linear.ExpSum.bound)."""
    total = abs(limit) + abs(a1) * max(abs(a), abs(b))
    for j in range(rates.size):
        if absamp[j] == 0:
            continue
        growth = rates[j].real
        total += math.exp(growth * (b if growth > 0 else a)) * absamp[j]
    if a2 != 0.0:
        total += abs(a2) * max(a * a, b * b)
    return total


@njit(cache=True)
def cleared(a, b, ga, gb, da, db, s_par, s_amp, s_abs, c_par, c_amp, c_abs, rates):
    """True if [a, b] provably holds no root (linear._cleared, scalars)."""
    h = b - a
    if abs(ga) + abs(gb) > bound(s_par[3], s_par[1], s_par[2], s_abs, rates, a, b) * h:
        return True
    bend = 0.5 * bound(c_par[3], c_par[1], c_par[2], c_abs, rates, a, b) * h * h
    away_a = abs(ga) + (1.0 if da * ga > 0 else -1.0) * abs(da) * h
    away_b = abs(gb) + (1.0 if db * gb < 0 else -1.0) * abs(db) * h
    return (ga != 0 and away_a > bend) or (gb != 0 and away_b > bend)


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
def search(a, b, ga, gb, noise, xtol, g_par, g_amp, s_par, s_amp, s_abs, c_par, c_amp, c_abs, rates):
    """(found, root): the first root of g in (a, b] given g(a) = ga, g(b) = gb (linear._search).
    ``*_par`` = (g0, a1, a2, limit) of g, its slope and its curvature."""
    cap = 256
    stack = np.empty((cap, 4))
    stack[0, 0], stack[0, 1], stack[0, 2], stack[0, 3] = a, b, ga, gb
    top = 1
    evaluations = 0
    while top > 0:
        top -= 1
        a, b, ga, gb = stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3]
        if max(abs(ga), abs(gb)) <= noise:
            continue
        h = b - a
        da = value(s_par[0], s_par[1], s_par[2], s_amp, rates, a)
        db = value(s_par[0], s_par[1], s_par[2], s_amp, rates, b)
        if (gb == 0.0 and ga != 0.0) or ga * gb < 0.0:
            bend = bound(c_par[3], c_par[1], c_par[2], c_abs, rates, a, b)
            monotonic = da * db > 0.0 and abs(da) + abs(db) > bend * h
            if monotonic or h < xtol:
                if gb == 0.0:
                    return True, b
                return True, brent(g_par, g_amp, rates, a, b, xtol, 4 * EPS, 100)
        elif cleared(a, b, ga, gb, da, db, s_par, s_amp, s_abs, c_par, c_amp, c_abs, rates):
            continue
        else:
            if h < xtol or evaluations >= 100_000:
                evaluations += 1
                continue
        evaluations += 1
        m = 0.5 * (a + b)
        gm = value(g_par[0], g_par[1], g_par[2], g_amp, rates, m)
        if top + 2 > stack.shape[0]:
            bigger = np.empty((2 * stack.shape[0], 4))
            bigger[:top] = stack[:top]
            stack = bigger
        stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3] = m, b, gm, gb
        stack[top + 1, 0], stack[top + 1, 1], stack[top + 1, 2], stack[top + 1, 3] = a, m, ga, gm
        top += 2
    return False, 0.0


@njit(cache=True)
def search_from_zero(a, b, noise, xtol, g_par, g_amp, s_par, s_amp, s_abs, c_par, c_amp, c_abs, rates):
    """linear._search_from_zero: step away from g(a) = 0 until g clears 16 x noise, then search."""
    level = 16.0 * noise
    h = b - a
    for k in range(59, -1, -1):  # the lengths (b - a) 2^-k, shortest first
        h = (b - a) * 0.5**k
        if abs(value(g_par[0], g_par[1], g_par[2], g_amp, rates, a + h)) > level:
            break
    start = a + h
    g_start = value(g_par[0], g_par[1], g_par[2], g_amp, rates, start)
    g_b = value(g_par[0], g_par[1], g_par[2], g_amp, rates, b)
    return search(start, b, g_start, g_b, noise, xtol, g_par, g_amp, s_par, s_amp, s_abs, c_par, c_amp, c_abs, rates)


@njit(cache=True)
def scan(horizon, step, skip_start, noise, xtol, g_par, g_amp, s_par, s_amp, s_abs, c_par, c_amp, c_abs, rates):
    """(found, root): the first root of g in (0, horizon] (linear.first_root_of for one function,
    compiled): windows of 8, 16, ... 512 scan intervals of ``step``, each cleared by
    :func:`cleared` or searched by :func:`search` (:func:`search_from_zero` for the first
    interval of a function that starts on its zero, with ``skip_start``)."""
    if horizon <= 0.0:
        return False, 0.0
    step = min(step, horizon)
    t0 = 0.0
    window = 8
    while t0 < horizon:
        count = min(window, int(math.ceil((horizon - t0) / step)))
        window = min(2 * window, 512)
        from_zero = t0 == 0.0 and skip_start and g_par[0] == 0.0
        a = min(t0, horizon)
        ga = value(g_par[0], g_par[1], g_par[2], g_amp, rates, a)
        da = value(s_par[0], s_par[1], s_par[2], s_amp, rates, a)
        for i in range(count):
            b = min(t0 + step * (i + 1), horizon)
            gb = value(g_par[0], g_par[1], g_par[2], g_amp, rates, b)
            db = value(s_par[0], s_par[1], s_par[2], s_amp, rates, b)
            if i == 0 and from_zero:
                found, root = search_from_zero(
                    a, b, noise, xtol, g_par, g_amp, s_par, s_amp, s_abs, c_par, c_amp, c_abs, rates
                )
                if found:
                    return True, root
            else:
                quiet = max(abs(ga), abs(gb)) <= noise
                crossing = ga * gb < 0 or (gb == 0 and ga != 0)
                if crossing or not (
                    quiet or cleared(a, b, ga, gb, da, db, s_par, s_amp, s_abs, c_par, c_amp, c_abs, rates)
                ):
                    found, root = search(
                        a, b, ga, gb, noise, xtol, g_par, g_amp, s_par, s_amp, s_abs, c_par, c_amp, c_abs, rates
                    )
                    if found:
                        return True, root
            a, ga, da = b, gb, db
        t0 = min(t0 + step * count, horizon)
    return False, 0.0


@njit(cache=True)
def first_event(horizon, step, skip, noise, xtol, g_par, g_amp, s_par, s_amp, s_abs, c_par, c_amp, c_abs, rates):
    """(index, time): of functions i = 0, 1, ... (row i of each ``*_par`` / ``*_amp`` array,
    all on the common ``rates``), the one whose first root in (0, horizon] comes first and
    that root; (-1, horizon) if none. Each is scanned (:func:`scan`) up to the earliest root
    found so far, so a later function wins only with a root at or before it."""
    event = -1
    for i in range(g_par.shape[0]):
        found, tau = scan(
            horizon, step, skip[i], noise[i], xtol, g_par[i], g_amp[i], s_par[i], s_amp[i], s_abs[i],
            c_par[i], c_amp[i], c_abs[i], rates,
        )  # fmt: skip
        if found and tau <= horizon:
            horizon, event = tau, i
    return event, horizon
