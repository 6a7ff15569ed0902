"""The step of :mod:`stickslip.solvers.contact_stribeck`, compiled with numba.

One trial step of length h of that module's scheme (its module doc), in the same arithmetic
as the interpreted step there (:func:`stickslip.solvers.contact_stribeck.interpreted_step`,
kept as the reference; tests/solvers/test_contact_stribeck.py compares the two): the
fixed-point solve of the end inputs on the slipping weakening nodes, the modal states at the
quarter points under the cubic Hermite input, the midpoint defect, and the event margins
with their slopes at 0 and the quarter points. The loops are O(n p) and O(n x events) with no
Python call: the interpreted step spent ~0.4 ms in numpy call overhead. :func:`advance` runs
the step loop of a phase (step control, first guesses, the screen for a possible zero of a
margin, the dense record) as that module's interpreted loop does, returning to Python only
for a step that may hold an event, new step constants, or a full record.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .modal_steps import phis

#: Status of :func:`compiled_step`.
ACCEPTED, NOT_CONVERGED, REJECTED = 0, 1, 2
#: Fixed-point iterations before a step is called unconverged (and halved).
ITERATIONS = 60


@njit(cache=True)
def _friction(w, sign, drops, rw, u, du):
    """u = s sum_j D_j exp(-r_j max(s w, 0)) and du/dw of each slipping weakening node."""
    for i in range(w.size):
        speed = sign[i] * w[i]
        if speed < 0.0:
            speed = 0.0
        total = 0.0
        slope = 0.0
        for j in range(drops.shape[1]):
            term = drops[i, j] * math.exp(-rw[i, j] * speed)
            total += term
            slope += term * rw[i, j]
        u[i] = sign[i] * total
        du[i] = -slope


@njit(cache=True)
def _apply(G, u, keep, out):
    """out[k] = (G u)[k] for the kept modes k."""
    p = G.shape[1]
    for kk in range(keep.size):
        k = keep[kk]
        acc = 0j
        for i in range(p):
            acc += G[k, i] * u[i]
        out[k] = acc


@njit(cache=True)
def compiled_step(
    h, q0, beta, rates, E, M0, W0, W1, W2, W3, G, Vs, u0, up0, J, sign, drops, rw, scale,
    tolerance, P, ev_row, ev_sign, ev_const, ev_level, points, keep, weight, partner, u1, up1, Q, values, slopes,
    Pk, PLk, Pb, PGr, Vsk, VsLk, Vsb,
):  # fmt: skip
    """One trial step (module doc); u1, up1 hold the first guess of the end inputs and are
    overwritten with the solution; fills Q (quarter points x modes), values and slopes (0
    and the quarter points x events); returns (status, defect). Only the modes ``keep`` are
    computed, each real quantity taking ``weight`` x its real part (2 for one of a complex
    conjugate pair, whose ``partner`` is filled with the conjugate in Q: the state is real).
    The rows that read the state come on the kept modes, weighted (:func:`kept_rows`): Pk,
    PLk = Pk rates of the event rows (Pb their beta term, PGr the real map of the inputs onto
    their rates), Vsk, VsLk, Vsb the same of the weakening nodes' speeds."""
    n = q0.size
    p = u0.size
    ne = ev_row.size
    nr = P.shape[0]
    nk = keep.size
    row_value = np.empty(nr)
    row_slope = np.empty(nr)
    g0 = np.zeros(n, dtype=np.complex128)
    gp0 = np.zeros(n, dtype=np.complex128)
    g1 = np.zeros(n, dtype=np.complex128)
    gp1 = np.zeros(n, dtype=np.complex128)
    _apply(G, u0, keep, g0)
    _apply(G, up0, keep, gp0)
    defect = 0.0
    if p > 0:
        qb = np.zeros(n, dtype=np.complex128)
        for kk in range(nk):
            k = keep[kk]
            qb[k] = E[3, k] * q0[k] + M0[3, k] * beta[k] + W0[3, k] * g0[k] + W1[3, k] * gp0[k]
        q1 = np.zeros(nk, dtype=np.complex128)  # kept modes; u1, up1 come in as the first guess
        w1 = np.empty(p)
        a1 = np.empty(p)
        nu = np.empty(p)
        dnu = np.empty(p)
        converged = False
        for _ in range(ITERATIONS):
            _apply(G, u1, keep, g1)
            _apply(G, up1, keep, gp1)
            for kk in range(nk):
                k = keep[kk]
                q1[kk] = qb[k] + W2[3, k] * g1[k] + W3[3, k] * gp1[k]
            for i in range(p):
                sw = 0.0
                sa = Vsb[i]
                for kk in range(nk):
                    b = q1[kk]
                    a = Vsk[i, kk]
                    c = VsLk[i, kk]
                    sw += a.real * b.real - a.imag * b.imag
                    sa += c.real * b.real - c.imag * b.imag
                w1[i] = sw
                a1[i] = sa - u1[i] / J[i]
            _friction(w1, sign, drops, rw, nu, dnu)
            change = 0.0
            for i in range(p):
                nup = dnu[i] * a1[i]
                c = max(abs(nu[i] - u1[i]), h * abs(nup - up1[i])) / scale[i]
                if c > change:
                    change = c
                u1[i] = nu[i]
                up1[i] = nup
            if change < 1e-3 * tolerance:
                converged = True
                break
        if not converged:
            return NOT_CONVERGED, 0.0
        _apply(G, u1, keep, g1)
        _apply(G, up1, keep, gp1)
    for r in range(4):
        for kk in range(nk):
            k = keep[kk]
            Q[r, k] = (
                E[r, k] * q0[k] + M0[r, k] * beta[k] + W0[r, k] * g0[k] + W1[r, k] * gp0[k] + W2[r, k] * g1[k]
                + W3[r, k] * gp1[k]
            )  # fmt: skip
            if partner[k] >= 0:
                Q[r, partner[k]] = np.conj(Q[r, k])
    if p > 0:
        wm = np.empty(p)
        for i in range(p):
            sw = 0.0
            for kk in range(nk):
                a = Vsk[i, kk]
                b = Q[1, keep[kk]]
                sw += a.real * b.real - a.imag * b.imag
            wm[i] = sw
        um = np.empty(p)
        dum = np.empty(p)
        _friction(wm, sign, drops, rw, um, dum)
        for i in range(p):
            cubic = 0.5 * (u0[i] + u1[i]) + h * (up0[i] - up1[i]) / 8.0
            d = abs(um[i] - cubic) / (tolerance * scale[i])
            if d > defect:
                defect = d
        if defect > 1.0:
            return REJECTED, defect
    ux = np.empty(p)
    qk = np.empty(nk, dtype=np.complex128)
    for r in range(5):
        x = 0.0 if r == 0 else points[r - 1]
        x2 = x * x
        x3 = x2 * x
        for i in range(p):
            ux[i] = (
                (2 * x3 - 3 * x2 + 1) * u0[i] + h * (x3 - 2 * x2 + x) * up0[i] + (-2 * x3 + 3 * x2) * u1[i]
                + h * (x3 - x2) * up1[i]
            )  # fmt: skip
        for kk in range(nk):
            k = keep[kk]
            qk[kk] = q0[k] if r == 0 else Q[r - 1, k]
        for j in range(nr):  # each friction node's quantity once (a stuck node has two margins)
            sv = 0.0
            sd = Pb[j]
            for kk in range(nk):
                b = qk[kk]
                a = Pk[j, kk]
                c = PLk[j, kk]
                sv += a.real * b.real - a.imag * b.imag
                sd += c.real * b.real - c.imag * b.imag
            for i in range(p):
                sd += PGr[j, i] * ux[i]
            row_value[j] = sv
            row_slope[j] = sd
        for e in range(ne):
            values[r, e] = ev_level[e] - ev_sign[e] * (row_value[ev_row[e]] + ev_const[e])
            slopes[r, e] = -ev_sign[e] * row_slope[ev_row[e]]
    return ACCEPTED, defect


@njit(cache=True)
def margin_at(e, tau, h, q0, beta, rates, g0, gp0, g1, gp1, P, ev_row, ev_sign, ev_const, ev_level):
    """Margin of event function e at time tau of a step of length h: the dense state under
    the step's cubic input (g: the inputs' modal forcings G u), as
    :func:`stickslip.solvers.contact_stribeck._dense_margin`."""
    x = tau / h
    acc = 0j
    for k in range(q0.size):
        z = rates[k] * tau
        p1, p2, p3, p4 = phis(z)
        m0 = tau * p1
        m1 = tau * p2 * x
        m2 = tau * 2.0 * p3 * x * x
        m3 = tau * 6.0 * p4 * x * x * x
        q = (
            np.exp(z) * q0[k] + m0 * beta[k] + (2 * m3 - 3 * m2 + m0) * g0[k] + h * (m3 - 2 * m2 + m1) * gp0[k]
            + (-2 * m3 + 3 * m2) * g1[k] + h * (m3 - m2) * gp1[k]
        )  # fmt: skip
        acc += P[ev_row[e], k] * q
    return ev_level[e] - ev_sign[e] * (acc.real + ev_const[e])


@njit(cache=True)
def step_weights(rates, h, tau, E, M0, W0, W1, W2, W3):
    """Fill (E, M0, W0..W3) at the times ``tau`` of a step of length h (rows) for every mode
    (columns), as :func:`stickslip.solvers.contact_stribeck._weights`."""
    for r in range(tau.size):
        t = tau[r]
        x = t / h
        for k in range(rates.size):
            z = rates[k] * t
            p1, p2, p3, p4 = phis(z)
            m0 = t * p1
            m1 = t * p2 * x
            m2 = t * 2.0 * p3 * x * x
            m3 = t * 6.0 * p4 * x * x * x
            E[r, k] = np.exp(z)
            M0[r, k] = m0
            W0[r, k] = 2 * m3 - 3 * m2 + m0
            W1[r, k] = h * (m3 - 2 * m2 + m1)
            W2[r, k] = -2 * m3 + 3 * m2
            W3[r, k] = h * (m3 - m2)


#: Status of :func:`advance`.
HORIZON, CANDIDATE, NEED_LEVEL, FULL, UNDERFLOW, TOO_MANY = 0, 1, 2, 3, 4, 5


@njit(cache=True)
def guess(u0, up0, h, ua, upa, ha, u1, up1):
    """First guess (u1, up1) of a step's end inputs, as
    :func:`stickslip.solvers.contact_stribeck._guess` (ha < 0: no previous step)."""
    p = u0.size
    if ha < 0.0 or ha * 2.0 < h or p == 0:
        for i in range(p):
            u1[i] = u0[i] + h * up0[i]
            up1[i] = up0[i]
        return
    x = 1.0 + h / ha
    x2, x3 = x * x, x * x * x
    for i in range(p):
        u1[i] = (
            (2 * x3 - 3 * x2 + 1) * ua[i]
            + ha * (x3 - 2 * x2 + x) * upa[i]
            + (-2 * x3 + 3 * x2) * u0[i]
            + ha * (x3 - x2) * up0[i]
        )
        du = (
            (6 * x2 - 6 * x) * ua[i]
            + ha * (3 * x2 - 4 * x + 1) * upa[i]
            + (-6 * x2 + 6 * x) * u0[i]
            + ha * (3 * x2 - 2 * x) * up0[i]
        )
        up1[i] = du / ha


@njit(cache=True)
def screen(values, slopes, h, points, start_zero, first):
    """Whether the step's margins (rows: 0 and the quarter points) may have a zero, by the
    test that opens :func:`stickslip.solvers.contact_stribeck._earliest` (a sign change, or
    a cubic Hermite of values and slopes that may dip to zero); ``start_zero`` marks the
    margins that start the phase at zero, used where ``first``."""
    ne = values.shape[1]
    for i in range(points.size):
        ta = 0.0 if i == 0 else h * points[i - 1]
        L = h * points[i] - ta
        for e in range(ne):
            fa = values[i, e]
            fb = values[i + 1, e]
            zero_start = first and i == 0 and start_zero[e]
            if not (fa > 0.0 or zero_start):
                continue
            if fb <= 0.0:
                return True
            da = slopes[i, e] * L
            db = slopes[i + 1, e] * L
            start = 0.0 if zero_start else fa
            if 4.0 / 27.0 * (max(-da, 0.0) + max(db, 0.0)) > min(start, fb):
                return True
    return False


@njit(cache=True)
def advance(
    t, duration, level, base, max_level, min_level, steps, max_steps, q0, u0, up0, prev, table, slot_of,
    beta, rates, G, Vs, J, sign, drops, rw, scale, tolerance, P, ev_row, ev_sign, ev_const, ev_level, points,
    keep, weight, partner, start_zero, first, starts, lengths, states, inputs, Q, values, slopes, u1, up1,
    Pk, PLk, Pb, PGr, Vsk, VsLk, Vsb,
):  # fmt: skip
    """The step loop of one phase of :func:`stickslip.solvers.contact_stribeck.simulate_stribeck_contact_chain`
    (its interpreted loop, the same steps in the same arithmetic), from time t at step level
    ``level`` with modal state q0 and start inputs (u0, up0) (``prev``: the last accepted
    step's u0, up0 and length in rows 0, 1 and [2, 0], length < 0 if none): steps until
    a step whose margins may have a zero (:func:`screen`; that step is recorded but not
    taken: t, q0, u0, up0 stay at its start, its end in Q[-1], u1, up1), the horizon, a level
    without step constants (``slot_of[level - min_level]`` < 0: the caller adds them to
    ``table``), ``starts`` full, or too many steps. Each accepted step is recorded in
    starts, lengths, states (modal start state on the kept modes), inputs (u0, up0, u1, up1 rows).

    Returns (status, t, level, steps, count, defect, last): ``count`` steps recorded."""
    n = q0.size
    p = u0.size
    cap = starts.size
    count = 0
    last = False
    defect = 0.0
    nt = points.size
    E1 = np.empty((nt, n), dtype=np.complex128)
    M1 = np.empty((nt, n), dtype=np.complex128)
    W0 = np.empty((nt, n), dtype=np.complex128)
    W1 = np.empty((nt, n), dtype=np.complex128)
    W2 = np.empty((nt, n), dtype=np.complex128)
    W3 = np.empty((nt, n), dtype=np.complex128)
    tau = np.empty(nt)
    while True:
        if count >= cap:
            return FULL, t, level, steps, count, defect, last
        steps += 1
        if steps > max_steps:
            return TOO_MANY, t, level, steps, count, defect, last
        remaining = duration - t
        h = base * 2.0 ** (level / 2.0)
        last = h >= remaining
        if last:
            h = remaining
            for r in range(nt):
                tau[r] = h * points[r]
            step_weights(rates, h, tau, E1, M1, W0, W1, W2, W3)
            status, defect = compiled_step(
                h, q0, beta, rates, E1, M1, W0, W1, W2, W3, G, Vs, u0, up0, J, sign, drops, rw, scale,
                tolerance, P, ev_row, ev_sign, ev_const, ev_level, points, keep, weight, partner,
                _guessed(u0, up0, h, prev, u1, up1), up1, Q, values, slopes, Pk, PLk, Pb, PGr, Vsk, VsLk, Vsb,
            )  # fmt: skip
        else:
            slot = slot_of[level - min_level]
            if slot < 0:
                steps -= 1
                return NEED_LEVEL, t, level, steps, count, defect, last
            status, defect = compiled_step(
                h, q0, beta, rates, table[slot, 0], table[slot, 1], table[slot, 2], table[slot, 3],
                table[slot, 4], table[slot, 5], G, Vs, u0, up0, J, sign, drops, rw, scale, tolerance, P,
                ev_row, ev_sign, ev_const, ev_level, points, keep, weight, partner,
                _guessed(u0, up0, h, prev, u1, up1), up1, Q, values, slopes, Pk, PLk, Pb, PGr, Vsk, VsLk, Vsb,
            )  # fmt: skip
        if status != ACCEPTED:
            if last:
                level = min(level, int(math.floor(2 * math.log2(h / base))))
            if status == NOT_CONVERGED:
                level -= 2
            else:
                level -= 1 + int(math.log(defect) / math.log(4.0))
            if level < min_level:
                return UNDERFLOW, t, level, steps, count, defect, last
            continue
        starts[count] = t
        lengths[count] = h
        for kk in range(keep.size):  # the kept modes (a partner is its mode's conjugate)
            states[count, kk] = q0[keep[kk]]
        for i in range(p):
            inputs[count, 0, i] = u0[i]
            inputs[count, 1, i] = up0[i]
            inputs[count, 2, i] = u1[i]
            inputs[count, 3, i] = up1[i]
        count += 1
        if screen(values, slopes, h, points, start_zero, first):
            return CANDIDATE, t, level, steps, count, defect, last
        first = False
        for k in range(n):
            q0[k] = Q[nt - 1, k]
        for i in range(p):
            prev[0, i] = u0[i]
            prev[1, i] = up0[i]
            u0[i] = u1[i]
            up0[i] = up1[i]
        prev[2, 0] = h
        t = t + h
        if defect < 1.0 / 8.0 and level < max_level and not last:
            level += 1
        if last:
            return HORIZON, duration, level, steps, count, defect, last


@njit(cache=True)
def _guessed(u0, up0, h, prev, u1, up1):
    """:func:`guess` from the previous step's rows in ``prev``; returns u1 (filled)."""
    guess(u0, up0, h, prev[0], prev[1], prev[2, 0], u1, up1)
    return u1


def kept_rows(rows, rates, beta, G, keep, weight):
    """(Rk, RLk, Rb, RGr) of real-valued rows ``rows`` (in the modal basis) of the state for
    :func:`compiled_step`: Rk = rows on the kept modes times their weight, RLk = Rk rates,
    Rb = Re(Rk beta) and RGr = Re(Rk G) (the rows' rate is Re(RLk q) + Rb + RGr u)."""
    Rk = np.ascontiguousarray(rows[:, keep] * weight[keep], dtype=np.complex128)
    RLk = np.ascontiguousarray(Rk * rates[keep])
    Rb = np.ascontiguousarray((Rk @ beta[keep]).real)
    RGr = np.ascontiguousarray((Rk @ G[keep, :]).real) if G.shape[1] else np.zeros((rows.shape[0], 0))
    return Rk, RLk, Rb, RGr


@njit(cache=True)
def dense_states(t, starts, lengths, states, inputs, rates, beta, G, V, keep, weight, out):
    """Fill out[:, j] with the state at t[j] of a phase's dense output (its steps: starts,
    lengths, kept modal start states, inputs (u0, u0', u1, u1')): the exact modal state
    under each step's cubic input, as :func:`margin_at`, mapped by V on the kept modes."""
    nk = keep.size
    p = G.shape[1]
    g = np.zeros((4, nk), dtype=np.complex128)
    qk = np.empty(nk, dtype=np.complex128)
    current = -1
    for j in range(t.size):
        i = np.searchsorted(starts, t[j], side="right") - 1
        i = min(max(i, 0), starts.size - 1)
        if i != current:
            for r in range(4):
                for kk in range(nk):
                    acc = 0j
                    for c in range(p):
                        acc += G[keep[kk], c] * inputs[i, r, c]
                    g[r, kk] = acc
            current = i
        tau = t[j] - starts[i]
        h = lengths[i]
        x = tau / h
        for kk in range(nk):
            k = keep[kk]
            z = rates[k] * tau
            p1, p2, p3, p4 = phis(z)
            m0 = tau * p1
            m1 = tau * p2 * x
            m2 = tau * 2.0 * p3 * x * x
            m3 = tau * 6.0 * p4 * x * x * x
            qk[kk] = (
                np.exp(z) * states[i, kk] + m0 * beta[k] + (2 * m3 - 3 * m2 + m0) * g[0, kk]
                + h * (m3 - 2 * m2 + m1) * g[1, kk] + (-2 * m3 + 3 * m2) * g[2, kk] + h * (m3 - m2) * g[3, kk]
            )  # fmt: skip
        for r in range(V.shape[0]):
            acc = 0.0
            for kk in range(nk):
                k = keep[kk]
                v = V[r, k]
                b = qk[kk]
                acc += weight[k] * (v.real * b.real - v.imag * b.imag)
            out[r, j] = acc


@njit(cache=True)
def margin_root(e, xa, xb, xtol, rtol, h, q0, beta, rates, g0, gp0, g1, gp1, P, ev_row, ev_sign, ev_const, ev_level):
    """The zero of :func:`margin_at` (event e) in [xa, xb], whose ends differ in sign, by
    Brent's method: scipy.optimize.brentq's algorithm (scipy/optimize/Zeros/brentq.c) step
    for step, on the compiled margin (no Python call per evaluation)."""
    args = (h, q0, beta, rates, g0, gp0, g1, gp1, P, ev_row, ev_sign, ev_const, ev_level)
    xpre, xcur = xa, xb
    xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
    fpre = margin_at(e, xpre, *args)
    fcur = margin_at(e, xcur, *args)
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    for _ in range(100):
        if fpre != 0.0 and fcur != 0.0 and (np.signbit(fpre) != np.signbit(fcur)):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2.0
        sbis = (xblk - xcur) / 2.0
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)  # interpolate
            else:
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))  # extrapolate
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
                spre, scur = scur, stry
            else:
                spre, scur = sbis, sbis
        else:
            spre, scur = sbis, sbis
        xpre, fpre = xcur, fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0.0 else -delta
        fcur = margin_at(e, xcur, *args)
    return xcur
