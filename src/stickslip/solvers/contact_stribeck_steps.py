"""The step of :mod:`stickslip.solvers.contact_stribeck`, compiled with numba.

One trial step of length h of that module's scheme (its module doc), in the same arithmetic
as the interpreted step there (:func:`stickslip.solvers.contact_stribeck.interpreted_step`,
kept as the reference; tests/solvers/test_contact_stribeck.py compares the two): the
fixed-point solve of the end inputs on the slipping weakening nodes, the modal states at the
quarter points under the cubic Hermite input, the midpoint defect, and the event margins
with their slopes at 0 and the quarter points. The loops are O(n p) and O(n x events) with no
Python call: the interpreted step spent ~0.4 ms in numpy call overhead.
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
):  # fmt: skip
    """One trial step (module doc); u1, up1 hold the first guess of the end inputs and are
    overwritten with the solution; fills Q (quarter points x modes), values and slopes (0
    and the quarter points x events); returns (status, defect). Only the modes ``keep`` are
    computed, each real quantity taking ``weight`` x its real part (2 for one of a complex
    conjugate pair, whose ``partner`` is filled with the conjugate in Q: the state is real)."""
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
        q1 = np.zeros(n, dtype=np.complex128)  # u1, up1 come in as the first guess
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
                q1[k] = qb[k] + W2[3, k] * g1[k] + W3[3, k] * gp1[k]
            for i in range(p):
                sw = 0.0
                sa = 0.0
                for kk in range(nk):
                    k = keep[kk]
                    sw += weight[k] * (Vs[i, k] * q1[k]).real
                    sa += weight[k] * (Vs[i, k] * (rates[k] * q1[k] + beta[k])).real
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
                k = keep[kk]
                sw += weight[k] * (Vs[i, k] * Q[1, k]).real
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
    gx = np.zeros(n, dtype=np.complex128)
    q = np.zeros(n, dtype=np.complex128)
    dq = np.zeros(n, dtype=np.complex128)
    for r in range(5):
        x = 0.0 if r == 0 else points[r - 1]
        x2 = x * x
        x3 = x2 * x
        for i in range(p):
            ux[i] = (
                (2 * x3 - 3 * x2 + 1) * u0[i] + h * (x3 - 2 * x2 + x) * up0[i] + (-2 * x3 + 3 * x2) * u1[i]
                + h * (x3 - x2) * up1[i]
            )  # fmt: skip
        _apply(G, ux, keep, gx)
        for kk in range(nk):
            k = keep[kk]
            q[k] = q0[k] if r == 0 else Q[r - 1, k]
            dq[k] = rates[k] * q[k] + beta[k] + gx[k]
        for j in range(nr):  # each friction node's quantity once (a stuck node has two margins)
            sv = 0.0
            sd = 0.0
            for kk in range(nk):
                k = keep[kk]
                sv += weight[k] * (P[j, k] * q[k]).real
                sd += weight[k] * (P[j, k] * dq[k]).real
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
