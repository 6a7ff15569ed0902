"""The slip-phase step loop of :mod:`stickslip.solvers.modal`, compiled with numba.

The method is that of :class:`~stickslip.solvers.modal.ModalSlip` (its module doc): the
same step constants (phi functions of every mode for each step size T_1/64 x 2^(k/4)),
the same Newton solve of the scalar bit equation, the same midpoint defect and step-size
rule, the same dip check and secant stop search, in the same order of operations, so the
two give the same steps and stops (to round-off; tests/solvers/test_modal.py compares
them). Compiled, a step costs a few O(n) loops over the modes and no Python call: the
interpreted loop spent ~100 us a step in numpy call overhead and in the friction law's
methods (issue #10).

The friction law enters as a code and a parameter vector (the codes of the wave model's
compiled loop, :data:`stickslip.solvers.wave_steps.LAW_CODES`, whose kernels
:func:`~stickslip.solvers.wave_steps.mu` ... evaluate it); a law without a code (a user
law) runs the interpreted loop of :mod:`stickslip.solvers.modal`.

Step constants are kept in a table of ``ROWS`` rows (one per step level in use, the last
two rows scratch rows for the off-grid last step and the stop search), filled on first
use of a level and reused by every later phase of the run; the table is reset when full.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .wave_steps import mu, mu_slope, torque_slope
from .wave_steps import torque as smooth_torque

#: Cached step levels (rows of the constant table) before it is reset.
ROWS = 48
#: Levels -LEVEL_OFFSET ... MAX_LEVEL have a slot (h = T_1/64 x 2^(level/4); below
#: -LEVEL_OFFSET the step is under 1e-30 T_1: refused as the interpreted loop refuses it).
LEVEL_OFFSET = 400
MAX_LEVEL = 8
_TAYLOR_TERMS = 18
# vector rows of the constant table
V_E, V_F, V_G, V_CE, V_CLE, V_EH, V_FH, V_GH = 0, 1, 2, 6, 7, 8, 9, 10
VECTORS = 14
# scalar columns: h, c.F, cl.F, c.gR[0..3], cl.gR[0..3]
S_H, S_CF, S_CLF, S_CG, S_LG = 0, 1, 2, 3, 7
SCALARS = 11
#: Status codes of :func:`slip_run`.
DONE, STOPPED, TOO_MANY_STEPS, NO_SOLUTION, NO_STOP = 0, 1, -1, -2, -3


@njit(cache=True)
def _factorial(k):
    out = 1.0
    for i in range(2, k + 1):
        out *= i
    return out


@njit(cache=True)
def phis(z):
    """(phi_1(z), ..., phi_4(z)) of one complex z, as :func:`stickslip.solvers.modal.phi_functions`."""
    e = np.exp(z)
    if abs(z) >= 1.0:
        p1 = (e - 1.0) / z
        p2 = (p1 - 1.0) / z
        p3 = (p2 - 0.5) / z
        p4 = (p3 - 1.0 / 6.0) / z
        return p1, p2, p3, p4
    top = complex(1.0 / _factorial(4 + _TAYLOR_TERMS - 1))
    for j in range(_TAYLOR_TERMS - 2, -1, -1):
        top = top * z + 1.0 / _factorial(j + 4)
    p4 = top
    p3 = z * p4 + 1.0 / 6.0
    p2 = z * p3 + 0.5
    p1 = z * p2 + 1.0
    return p1, p2, p3, p4


@njit(cache=True)
def _weights(z, h, scale):
    """Hermite weights of (u0, u0', u1, u1') in int_0^H e^{lambda(H - s)} u(s) ds, H = scale h,
    z = lambda H, and M0 = int_0^H e^{lambda(H-s)} ds (modal._duhamel, modal._hermite)."""
    p1, p2, p3, p4 = phis(z)
    H = scale * h
    M0 = H * p1
    M1 = H * p2 * scale
    M2 = H * 2.0 * p3 * scale**2
    M3 = H * 6.0 * p4 * scale**3
    return M0, 2 * M3 - 3 * M2 + M0, h * (M3 - 2 * M2 + M1), -2 * M3 + 3 * M2, h * (M3 - M2)


@njit(cache=True)
def fill(vt, st, row, h, midpoint, rates, beta, g, c, cl):
    """The constants of a step of length h into row ``row`` of the tables (modal._StepConstants)."""
    n = rates.size
    st[row, S_H] = h
    cF = 0.0
    clF = 0.0
    cg = np.zeros(4)
    lg = np.zeros(4)
    for j in range(n):
        z = rates[j] * h
        E = np.exp(z)
        M0, W0, W1, W2, W3 = _weights(z, h, 1.0)
        vt[V_E, row, j] = E
        F = M0 * beta[j]
        vt[V_F, row, j] = F
        gj = g[j]
        vt[V_G, row, j] = gj * W0
        vt[V_G + 1, row, j] = gj * W1
        vt[V_G + 2, row, j] = gj * W2
        vt[V_G + 3, row, j] = gj * W3
        vt[V_CE, row, j] = c[j] * E
        vt[V_CLE, row, j] = cl[j] * E
        cF += (c[j] * F).real
        clF += (cl[j] * F).real
        for i in range(4):
            cg[i] += (c[j] * vt[V_G + i, row, j]).real
            lg[i] += (cl[j] * vt[V_G + i, row, j]).real
        if midpoint:
            zh = rates[j] * (h / 2)
            M0h, X0, X1, X2, X3 = _weights(zh, h, 0.5)
            vt[V_EH, row, j] = np.exp(zh)
            vt[V_FH, row, j] = M0h * beta[j]
            vt[V_GH, row, j] = gj * X0
            vt[V_GH + 1, row, j] = gj * X1
            vt[V_GH + 2, row, j] = gj * X2
            vt[V_GH + 3, row, j] = gj * X3
    st[row, S_CF] = cF
    st[row, S_CLF] = clF
    for i in range(4):
        st[row, S_CG + i] = cg[i]
        st[row, S_LG + i] = lg[i]


@njit(cache=True)
def law_torque(code, p, normal, direction, smooth, rest, s0, w):
    """T(w) [N m] of the slip: a smooth law's signed torque, or direction x mu(|w|) W R,
    continued C^1-linearly past rest (rest + s0 w) in a terminal phase (``rest`` finite)."""
    if smooth:
        return smooth_torque(code, p, w, normal)
    if direction * w < 0.0 and not math.isnan(rest):
        return rest + s0 * w
    return direction * normal * mu(code, p, w)


@njit(cache=True)
def law_dtorque(code, p, normal, direction, smooth, rest, s0, w):
    """T'(w) [N m s/rad] of :func:`law_torque`."""
    if smooth:
        return torque_slope(code, p, w, normal)
    if direction * w < 0.0 and not math.isnan(rest):
        return s0
    slope = normal * mu_slope(code, p, w)
    if w > 0.0:
        return slope * direction
    if w < 0.0:
        return -slope * direction
    return slope


@njit(cache=True)
def _solve(vt, st, row, q0, u0, up0, guess, q1, law, cbeta, inv_J, speed_scale):
    """The implicit step from (q0, u0, u0') (modal.ModalSlip._solve): (ok, w1, a1, u1, u1'),
    q1 written in place."""
    code, p, normal, direction, smooth, rest, s0 = law
    n = q0.size
    cq = 0.0
    lq = 0.0
    for j in range(n):
        cq += (vt[V_CE, row, j] * q0[j]).real
        lq += (vt[V_CLE, row, j] * q0[j]).real
    aw = cq + st[row, S_CF] - st[row, S_CG] * u0 - st[row, S_CG + 1] * up0
    aa = lq + st[row, S_CLF] + cbeta - st[row, S_LG] * u0 - st[row, S_LG + 1] * up0
    g1, g2 = st[row, S_CG + 2], st[row, S_CG + 3]
    d1, d2 = st[row, S_LG + 2] + inv_J, st[row, S_LG + 3]
    w = guess
    close = 1e-8 * (abs(aw) + speed_scale)
    for _ in range(40):
        u = law_torque(code, p, normal, direction, smooth, rest, s0, w)
        s = law_dtorque(code, p, normal, direction, smooth, rest, s0, w)
        den = 1.0 + d2 * s
        a = (aa - d1 * u) / den
        residual = w - aw + g1 * u + g2 * s * a
        slope = 1.0 + g1 * s - g2 * s * d1 * s / den
        if not slope > 0.0:
            return False, 0.0, 0.0, 0.0, 0.0
        dw = residual / slope
        w -= dw
        if abs(dw) <= close:
            u = law_torque(code, p, normal, direction, smooth, rest, s0, w)
            s = law_dtorque(code, p, normal, direction, smooth, rest, s0, w)
            a = (aa - d1 * u) / (1.0 + d2 * s)
            up = s * a
            for j in range(n):
                q1[j] = (
                    vt[V_E, row, j] * q0[j]
                    + vt[V_F, row, j]
                    - (
                        vt[V_G, row, j] * u0
                        + vt[V_G + 1, row, j] * up0
                        + vt[V_G + 2, row, j] * u
                        + vt[V_G + 3, row, j] * up
                    )
                )
            return True, w, a, u, up
    return False, 0.0, 0.0, 0.0, 0.0


@njit(cache=True)
def _kept(Vk, Vkl, bk, gk, q, u, values, slopes):
    nk, n = Vk.shape
    for i in range(nk):
        v = 0.0
        s = 0.0
        for j in range(n):
            v += (Vk[i, j] * q[j]).real
            s += (Vkl[i, j] * q[j]).real
        values[i] = v
        slopes[i] = s + bk[i] - gk[i] * u


@njit(cache=True)
def _defect(vt, st, row, q0, u0, up0, u1, up1, y0, dy0, y1, dy1, c, Vk, law, tolerance, column_tolerance, qm):
    """The step's error measure (modal.ModalSlip._defect; <= 1: accept)."""
    code, p, normal, direction, smooth, rest, s0 = law
    n = q0.size
    wm = 0.0
    for j in range(n):
        qm[j] = (
            vt[V_EH, row, j] * q0[j]
            + vt[V_FH, row, j]
            - (
                vt[V_GH, row, j] * u0
                + vt[V_GH + 1, row, j] * up0
                + vt[V_GH + 2, row, j] * u1
                + vt[V_GH + 3, row, j] * up1
            )
        )
        wm += (c[j] * qm[j]).real
    h = st[row, S_H]
    cubic = 0.5 * (u0 + u1) + h * (up0 - up1) / 8.0
    columns = 0.0
    for i in range(Vk.shape[0]):
        v = 0.0
        for j in range(n):
            v += (Vk[i, j] * qm[j]).real
        hermite = 0.5 * (y0[i] + y1[i]) + h * (dy0[i] - dy1[i]) / 8.0
        columns = max(columns, abs(v - hermite))
    torque_error = abs(law_torque(code, p, normal, direction, smooth, rest, s0, wm) - cubic) / tolerance
    return max(torque_error, columns / column_tolerance)


@njit(cache=True)
def _cubic_crossing(f0, d0, f1, d1, h):
    lo, hi = 0.0, 1.0
    for _ in range(50):
        s = 0.5 * (lo + hi)
        value = (
            (1 + 2 * s) * (1 - s) ** 2 * f0
            + s * (1 - s) ** 2 * h * d0
            + s * s * (3 - 2 * s) * f1
            + s * s * (s - 1) * h * d1
        )
        if value > 0:
            lo = s
        else:
            hi = s
    return 0.5 * (lo + hi) * h


@njit(cache=True)
def _grow(a, count):
    out = np.empty((2 * a.shape[0],) + a.shape[1:], dtype=a.dtype)
    out[:count] = a[:count]
    return out


@njit(cache=True)
def slip_run(
    q_start,
    t0,
    end,
    terminal,
    offset,
    max_steps,
    level,
    rates,
    beta,
    g,
    c,
    cl,
    cbeta,
    inv_J,
    Vk,
    Vkl,
    bk,
    gk,
    law,
    tolerance,
    column_tolerance,
    speed_scale,
    base,
    vt,
    st,
    slots,
    used,
):
    """One slip phase from (t0, q_start) to ``end`` or, with ``terminal``, to the stop where
    direction * w_b reaches -offset (modal.ModalSlip.run). ``level``: the start level;
    ``vt``, ``st``, ``slots``, ``used``: the constant table (module doc), updated in place.

    Returns (status, stop time, final q, start level of the first accepted step, count,
    times, u, u', kept values, kept slopes) -- the sample arrays hold ``count`` rows."""
    code, p, normal, direction, smooth, rest, s0 = law
    n = rates.size
    nk = Vk.shape[0]
    scratch = vt.shape[1] - 2  # the off-grid step's row; scratch + 1: the stop search's row
    q = q_start.copy()
    q1 = np.empty(n, dtype=np.complex128)
    qm = np.empty(n, dtype=np.complex128)
    q_try = np.empty(n, dtype=np.complex128)
    q_best = np.empty(n, dtype=np.complex128)
    w = 0.0
    for j in range(n):
        w += (c[j] * q[j]).real
    u = law_torque(code, p, normal, direction, smooth, rest, s0, w)
    a = 0.0
    for j in range(n):
        a += (cl[j] * q[j]).real
    a = a + cbeta - u * inv_J
    up = law_dtorque(code, p, normal, direction, smooth, rest, s0, w) * a
    cap = 64
    ts = np.empty(cap)
    us = np.empty(cap)
    ups = np.empty(cap)
    ys = np.empty((cap, nk))
    dys = np.empty((cap, nk))
    y0 = np.empty(nk)
    dy0 = np.empty(nk)
    y1 = np.empty(nk)
    dy1 = np.empty(nk)
    _kept(Vk, Vkl, bk, gk, q, u, y0, dy0)
    ts[0], us[0], ups[0] = t0, u, up
    ys[0, :] = y0
    dys[0, :] = dy0
    count = 1
    t = t0
    start_level = level
    first = True
    steps = 0
    while t < end:
        steps += 1
        if steps > max_steps:
            return TOO_MANY_STEPS, t, q, start_level, count, ts, us, ups, ys, dys
        if level < -LEVEL_OFFSET:
            return NO_SOLUTION, t, q, start_level, count, ts, us, ups, ys, dys
        slot = level + LEVEL_OFFSET
        row = slots[slot]
        if row < 0:
            if used[0] >= scratch:  # the table is full: start it afresh
                slots[:] = -1
                used[0] = 0
            row = used[0]
            used[0] += 1
            slots[slot] = row
            fill(vt, st, row, base * 2.0 ** (level / 4.0), True, rates, beta, g, c, cl)
        h = st[row, S_H]
        last = t + h >= end
        if last:
            row = scratch
            h = end - t
            fill(vt, st, row, h, True, rates, beta, g, c, cl)
        ok, w1, a1, u1, up1 = _solve(vt, st, row, q, u, up, w + h * a, q1, law, cbeta, inv_J, speed_scale)
        if not ok:
            level -= 4
            if level < -160:
                return NO_SOLUTION, t, q, start_level, count, ts, us, ups, ys, dys
            continue
        _kept(Vk, Vkl, bk, gk, q1, u1, y1, dy1)
        error = _defect(vt, st, row, q, u, up, u1, up1, y0, dy0, y1, dy1, c, Vk, law, tolerance, column_tolerance, qm)
        if not error <= 1.0:  # the defect scales as h^4: log2(error) quarter octaves
            if math.isfinite(error):
                level -= 2 * (1 + int(math.ceil(math.log2(error))) // 2)
            else:
                level -= 4
            continue
        if first:
            start_level = level
            first = False
        if terminal:
            hi = h if direction * w1 + offset < 0.0 else -1.0
            if hi < 0.0:
                status, hi = _dip(
                    vt,
                    st,
                    scratch + 1,
                    q,
                    u,
                    up,
                    w,
                    a,
                    h,
                    w1,
                    a1,
                    direction,
                    offset,
                    q_try,
                    law,
                    cbeta,
                    inv_J,
                    speed_scale,
                    rates,
                    beta,
                    g,
                    c,
                    cl,
                )
                if status != 0:
                    return status, t, q, start_level, count, ts, us, ups, ys, dys
            if hi >= 0.0:
                w_hi, a_hi = w1, a1
                if hi != h:
                    fill(vt, st, scratch + 1, hi, False, rates, beta, g, c, cl)
                    ok, w_hi, a_hi, _u, _up = _solve(
                        vt, st, scratch + 1, q, u, up, w + hi * a, q_try, law, cbeta, inv_J, speed_scale
                    )
                    if not ok:
                        return NO_STOP, t, q, start_level, count, ts, us, ups, ys, dys
                status, tau, w1, a1, u1, up1 = _stop(
                    vt,
                    st,
                    scratch + 1,
                    q,
                    u,
                    up,
                    w,
                    a,
                    hi,
                    w_hi,
                    a_hi,
                    direction,
                    offset,
                    q_try,
                    q_best,
                    law,
                    cbeta,
                    inv_J,
                    speed_scale,
                    rates,
                    beta,
                    g,
                    c,
                    cl,
                )
                if status != 0:
                    return status, t, q, start_level, count, ts, us, ups, ys, dys
                _kept(Vk, Vkl, bk, gk, q_best, u1, y1, dy1)
                if count == ts.size:
                    ts, us, ups, ys, dys = (
                        _grow(ts, count),
                        _grow(us, count),
                        _grow(ups, count),
                        _grow(ys, count),
                        _grow(dys, count),
                    )
                ts[count], us[count], ups[count] = t + tau, u1, up1
                ys[count, :] = y1
                dys[count, :] = dy1
                count += 1
                return STOPPED, t + tau, q_best, start_level, count, ts, us, ups, ys, dys
        t = end if last else t + h
        q[:] = q1
        w, a, u, up = w1, a1, u1, up1
        y0[:] = y1
        dy0[:] = dy1
        if count == ts.size:
            ts, us, ups, ys, dys = (
                _grow(ts, count),
                _grow(us, count),
                _grow(ups, count),
                _grow(ys, count),
                _grow(dys, count),
            )
        ts[count], us[count], ups[count] = t, u, up
        ys[count, :] = y0
        dys[count, :] = dy0
        count += 1
        if not last and level < MAX_LEVEL:
            room = -math.log2(error) if error > 0 else 8.0
            level += 2 * max(0, min(2, (int(room) - 1) // 2))
    return DONE, math.nan, q, start_level, count, ts, us, ups, ys, dys


@njit(cache=True)
def _land(vt, st, row, q, u, up, w, a, tau, q_out, law, cbeta, inv_J, speed_scale, rates, beta, g, c, cl):
    """The implicit step of length tau from (q, u, u') (no midpoint constants)."""
    fill(vt, st, row, tau, False, rates, beta, g, c, cl)
    return _solve(vt, st, row, q, u, up, w + tau * a, q_out, law, cbeta, inv_J, speed_scale)


@njit(cache=True)
def _dip(
    vt,
    st,
    row,
    q,
    u,
    up,
    w,
    a,
    h,
    w1,
    a1,
    direction,
    offset,
    q_try,
    law,
    cbeta,
    inv_J,
    speed_scale,
    rates,
    beta,
    g,
    c,
    cl,
):
    """(status, step length at which the bit speed dips past the stop level inside the step,
    or -1) (modal.ModalSlip._dip)."""
    f0, f1 = direction * w + offset, direction * w1 + offset
    d0, d1 = direction * a * h, direction * a1 * h
    A, B, C = 2 * f0 + d0 - 2 * f1 + d1, -3 * f0 - 2 * d0 + 3 * f1 - d1, d0
    roots = np.empty(2)
    nroots = 0
    if A == 0.0:
        if B != 0.0:
            roots[0] = -C / (2 * B)
            nroots = 1
    else:
        disc = B * B - 3 * A * C
        if disc >= 0.0:
            roots[0] = (-B - math.sqrt(disc)) / (3 * A)
            roots[1] = (-B + math.sqrt(disc)) / (3 * A)
            nroots = 2
            if roots[1] < roots[0]:
                roots[0], roots[1] = roots[1], roots[0]
    for i in range(nroots):
        s = roots[i]
        if not 0.0 < s < 1.0:
            continue
        if ((A * s + B) * s + C) * s + f0 < 0.0:
            tau = s * h
            ok, w_tau, _a, _u, _up = _land(
                vt, st, row, q, u, up, w, a, tau, q_try, law, cbeta, inv_J, speed_scale, rates, beta, g, c, cl
            )
            if not ok:
                return NO_STOP, -1.0
            if direction * w_tau + offset < 0.0:
                return 0, tau
    return 0, -1.0


@njit(cache=True)
def _stop(
    vt,
    st,
    row,
    q,
    u,
    up,
    w,
    a,
    h,
    w1,
    a1,
    direction,
    offset,
    q_try,
    q_best,
    law,
    cbeta,
    inv_J,
    speed_scale,
    rates,
    beta,
    g,
    c,
    cl,
):
    """(status, tau, w, a, u, u') of the step that lands on the stop level, its state in
    q_best (modal.ModalSlip._stop: secant on tau, bracketed, to 1e-14 s)."""
    value_lo = direction * w + offset
    if value_lo <= 0.0:
        q_best[:] = q
        return 0, 0.0, w, a, u, up
    lo, hi = 0.0, h
    prev, f_prev = hi, direction * w1 + offset
    tau = _cubic_crossing(value_lo, direction * a, f_prev, direction * a1, h)
    best = (0.0, 0.0, 0.0, 0.0, 0.0)
    for _ in range(100):
        ok, wt, at, ut, upt = _land(
            vt, st, row, q, u, up, w, a, tau, q_try, law, cbeta, inv_J, speed_scale, rates, beta, g, c, cl
        )
        if not ok:
            return NO_STOP, 0.0, 0.0, 0.0, 0.0, 0.0
        f = direction * wt + offset
        best = (tau, wt, at, ut, upt)
        q_best[:] = q_try
        if f == 0.0:
            break
        if f > 0.0:
            lo = tau
        else:
            hi = tau
        new = tau - f * (tau - prev) / (f - f_prev) if f != f_prev else 0.5 * (lo + hi)
        if not lo < new < hi:
            new = 0.5 * (lo + hi)
        prev, f_prev = tau, f
        if abs(new - tau) <= 1e-14 or hi - lo <= 1e-14:
            if new != tau and f > 0.0:
                target = min(new, hi)
                ok, wn, an, un, upn = _land(
                    vt, st, row, q, u, up, w, a, target, q_try, law, cbeta, inv_J, speed_scale, rates, beta, g, c, cl
                )
                if not ok:
                    return NO_STOP, 0.0, 0.0, 0.0, 0.0, 0.0
                if direction * wn + offset <= 0.0:
                    best = (target, wn, an, un, upn)
                    q_best[:] = q_try
            break
        tau = new
    return 0, best[0], best[1], best[2], best[3], best[4]


def new_table(n: int):
    """An empty constant table for n modes: (vectors, scalars, slots, used)."""
    vt = np.zeros((VECTORS, ROWS + 2, n), dtype=np.complex128)
    st = np.zeros((ROWS + 2, SCALARS))
    slots = np.full(LEVEL_OFFSET + MAX_LEVEL + 16, -1, dtype=np.int64)
    return vt, st, slots, np.zeros(1, dtype=np.int64)
