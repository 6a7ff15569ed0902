"""The step loop of the distributed wave model, compiled with numba (the method is that of
:mod:`stickslip.solvers.characteristics`, whose module doc it implements).

The string is held in space order on its node lattice: ``a[g]`` is the downward
characteristic d = T + Z W that has reached node g along the cell above it, ``b[g]`` the
upward u = T - Z W that has reached node g along the cell below it. One time step
dt = cell / c computes the nodes where something happens -- the top, the section
interfaces, the bit -- then moves every wave one cell (a[g + 1] <- a[g], b[g - 1] <- b[g]):
exact transport, the same arithmetic as the delay lines it replaces, so a lossless string
gives the former results to the last bit wherever the former code did not use BLAS.

Along-string damping (``damped``) is applied after the transport by operator splitting:
the nodal speeds W_g diffuse under the Kelvin-Voigt dashpots (conductance beta G I_p / h
per cell, mass rho I_p h / 2 per cell end plus the table and bit inertias) and the mud's
viscous drag (c_v h / 2 per cell end), the elastic torque T_g held, by the two-stage
L-stable SDIRK2 scheme (gamma = 1 - 1/sqrt(2); second order, overdamped grid modes decay
instead of ringing), each stage one tridiagonal solve. A prescribed table and the bit are
fixed (Dirichlet) nodes of that solve: the bit takes the last cell's dashpot
k (W_{N-1} - w_b) (k = beta G I_p / h) into its own equation, implicit in w_b with W_{N-1}
at the same time (from the waves that have just arrived), so its stick, break-away and slip see one torque
d + k (W_{N-1} - w_b) and its inertia (or massless balance) is solved with it.

String-wall contact (``walled``) routes every step through the nodal path: after the damping
step (if any) :func:`wall_step` applies each contact node's point friction (the junction
rule of :mod:`stickslip.solvers.characteristics`, "Wall contact") and the emitted waves
carry the torque jump F it holds (down-going T - F/2 + Z W, up-going T + F/2 - Z W); the
bit node's wall share is added to the bit's friction (:func:`bit_friction`).

The friction law of the bit is evaluated by :func:`mu`, :func:`mu_slope`, :func:`torque`
and :func:`torque_slope` from a law code and parameters (:data:`LAW_CODES`); a law without
a code (a user law) runs the same loop's Python source with the law's own methods
(:func:`interpreted_steps`), as does the correctness test of the compiled loop.
"""

from __future__ import annotations

import math
import types

import numpy as np
from numba import njit

#: Law codes of the compiled loop: registry name -> code.
LAW_CODES = {"coulomb": 0, "stribeck": 1, "tanh": 2, "ritto": 3}
GAMMA = 1.0 - 1.0 / math.sqrt(2.0)  # SDIRK2 (Alexander 1977), L-stable, second order
# parameter slots of ``p``: mu_s, mu_k, decay, reference speed, eps, alpha1, alpha2, alpha3, scale
P_MUS, P_MUK, P_DECAY, P_VREF, P_EPS, P_A1, P_A2, P_A3, P_SCALE = range(9)


@njit(cache=True)
def mu(code, p, w):
    """mu(|w|) [-] of the slip branch."""
    w = abs(w)
    if code == 0:
        return p[P_MUK]
    drop = p[P_MUS] - p[P_MUK]
    if code == 1:
        return p[P_MUK] + drop * math.exp(-p[P_DECAY] * w / p[P_VREF])
    if code == 2:
        return p[P_MUK] + drop * (1.0 - math.tanh(w / p[P_VREF]))
    return p[P_SCALE] * (math.tanh(p[P_A1] * w) + p[P_A2] * w / (1.0 + p[P_A3] * w**2))


@njit(cache=True)
def mu_slope(code, p, w):
    """d mu / d|w| [s/rad]."""
    w = abs(w)
    if code == 0:
        return 0.0
    drop = p[P_MUS] - p[P_MUK]
    if code == 1:
        rate = p[P_DECAY] / p[P_VREF]
        return -drop * rate * math.exp(-rate * w)
    if code == 2:
        return -drop / p[P_VREF] / math.cosh(w / p[P_VREF]) ** 2
    w2 = p[P_A3] * w**2
    return p[P_SCALE] * (p[P_A1] / math.cosh(p[P_A1] * w) ** 2 + p[P_A2] * (1.0 - w2) / (1.0 + w2) ** 2)


@njit(cache=True)
def torque(code, p, w, normal):
    """Signed torque [N m] of a smooth law (no static limit)."""
    if code == 3:
        return normal * p[P_SCALE] * (math.tanh(p[P_A1] * w) + p[P_A2] * w / (1.0 + p[P_A3] * w**2))
    return normal * mu(code, p, w) * math.tanh(w / p[P_EPS])


@njit(cache=True)
def torque_slope(code, p, w, normal):
    """d torque / d w [N m s/rad] of a smooth law."""
    if code == 3:
        w2 = p[P_A3] * w**2
        return normal * p[P_SCALE] * (p[P_A1] / math.cosh(p[P_A1] * w) ** 2 + p[P_A2] * (1.0 - w2) / (1.0 + w2) ** 2)
    eps = p[P_EPS]
    sign = 1.0 if w > 0 else (-1.0 if w < 0 else 0.0)
    return normal * (mu_slope(code, p, w) * sign * math.tanh(w / eps) + mu(code, p, w) / eps / math.cosh(w / eps) ** 2)


@njit(cache=True)
def wall_mu(code, p, w):
    """mu(|w|) [-] of a wall law (code 0 Coulomb, 1 Stribeck; :func:`mu`'s formulas, kept
    apart so that a user bit law replacing :func:`mu` leaves the wall law alone)."""
    w = abs(w)
    if code == 0:
        return p[P_MUK]
    return p[P_MUK] + (p[P_MUS] - p[P_MUK]) * math.exp(-p[P_DECAY] * w / p[P_VREF])


@njit(cache=True)
def wall_mu_slope(code, p, w):
    """d mu / d|w| [s/rad] of a wall law."""
    if code == 0:
        return 0.0
    rate = p[P_DECAY] / p[P_VREF]
    return -(p[P_MUS] - p[P_MUK]) * rate * math.exp(-rate * abs(w))


@njit(cache=True)
def bit_friction(code, p, normal, wcode, wp, wall, w):
    """Slip friction magnitude at the bit [N m]: the bit law's normal mu(|w|) plus the wall
    contact lumped on the bit node, ``wall`` mu_wall(|w|) (0 without contact)."""
    out = normal * mu(code, p, w)
    if wall != 0.0:
        out += wall * wall_mu(wcode, wp, w)
    return out


@njit(cache=True)
def bit_friction_slope(code, p, normal, wcode, wp, wall, w):
    """d :func:`bit_friction` / d|w| [N m s/rad]."""
    out = normal * mu_slope(code, p, w)
    if wall != 0.0:
        out += wall * wall_mu_slope(wcode, wp, w)
    return out


@njit(cache=True)
def slip_speed(code, p, piecewise, normal, d, admittance, direction, guess, wcode, wp, wall):
    """Massless bit: solve d - W / admittance - s T(|W|) = 0 for s W > 0 (Newton); T the
    bit law plus the bit node's wall contact (:func:`bit_friction`)."""
    kinetic = normal * p[P_MUK] + wall * wp[P_MUK]
    if piecewise:
        return (d - direction * kinetic) * admittance
    w = guess if guess * direction > 0 else (d - direction * kinetic) * admittance
    for _ in range(50):
        residual = d - w / admittance - direction * bit_friction(code, p, normal, wcode, wp, wall, w)
        slope = -1.0 / admittance - bit_friction_slope(code, p, normal, wcode, wp, wall, w)
        if slope >= 0.0:  # steeper weakening than the impedance (refused before the run)
            w = (d - direction * kinetic) * admittance
            continue
        step = residual / slope
        w -= step
        if abs(step) <= 1e-13 * (abs(w) + 1e-9):
            break
    return w


@njit(cache=True)
def smooth_speed(code, p, normal, gain, share, target, guess):
    """Solve gain w + share T(w) = target for w with a smooth law (bracketed Newton)."""
    lo = min(0.0, target / gain)
    hi = max(0.0, target / gain)
    w = min(max(guess, lo), hi)
    for _ in range(200):
        residual = gain * w + share * torque(code, p, w, normal) - target
        if residual == 0.0:
            return w
        if residual > 0.0:
            hi = w
        else:
            lo = w
        slope = gain + share * torque_slope(code, p, w, normal)
        new = w - residual / slope if slope > 0.0 else math.nan
        if not lo <= new <= hi:
            new = 0.5 * (lo + hi)
        if abs(new - w) <= 1e-13 * (abs(new) + 1e-9) or hi - lo <= 1e-15 * (abs(hi) + 1e-9):
            return new
        w = new
    return w


@njit(cache=True)
def trapezoid_slip(code, p, piecewise, normal, lag, load, w0, d0, d1, s_dir, wcode, wp, wall):
    """Trapezoidal step of J_b w' = d - load w - s T(|w|) from w0 slipping in s_dir
    (lag = J_b / step; T the bit law plus the bit node's wall contact)."""
    rhs = w0 * (lag - 0.5 * load) + 0.5 * (d0 + d1) - 0.5 * s_dir * bit_friction(code, p, normal, wcode, wp, wall, w0)
    if piecewise:
        return (rhs - 0.5 * s_dir * (normal * p[P_MUK] + wall * wp[P_MUK])) / (lag + 0.5 * load)
    w1 = w0
    for _ in range(50):
        residual = w1 * (lag + 0.5 * load) + 0.5 * s_dir * bit_friction(code, p, normal, wcode, wp, wall, w1) - rhs
        slope_f = bit_friction_slope(code, p, normal, wcode, wp, wall, w1)
        slope = lag + 0.5 * load + 0.5 * slope_f * (1 if w1 * s_dir >= 0 else -1)
        step_w = residual / slope
        w1 -= step_w
        if abs(step_w) <= 1e-13 * (abs(w1) + 1e-9):
            break
    return w1


@njit(cache=True)
def wall_step(W, wall, gain, wcode, wp, wall_stuck, force):
    """The string-wall friction at every contact node, in place (module doc): node g with
    wall normal torque ``wall[g]`` (N r of its half cells [N m]) is a junction of the
    lattice carrying a point friction torque F: with the arriving waves a (from above) and
    b (from below), continuity of W and the torque jump F across the node give
    W = (a - b - F) / (Z_above + Z_below), so ``gain[g]`` = Z_above + Z_below [N m s/rad]
    and W[g] on entry is the speed without friction (a - b) / gain (after the damping
    step, if any). A stuck node stays at rest while the torque that holds it, |gain W|,
    is within its static limit wall mu_s; a slipping node stops when no positive speed
    solves gain w + wall mu(w) = |gain W| (Coulomb: |gain W| <= wall mu_k), else takes
    that speed (the massless bit's rule; Newton for Stribeck, the function being convex and
    increasing: the run checks gain > wall |mu'|). ``force[g]`` gets F [N m] (the emitted
    waves carry the jump). Exact on the lattice without damping (the junction solution).
    Returns the stuck count."""
    count = 0
    for g in range(W.shape[0]):
        tn = wall[g]
        if tn == 0.0:
            continue
        held = gain[g] * W[g]
        a = abs(held)
        if wall_stuck[g] != 0 and a <= tn * wp[P_MUS]:
            W[g] = 0.0
            force[g] = held
            count += 1
            continue
        w = (a - tn * wp[P_MUK]) / gain[g]  # Coulomb; for Stribeck an upper bound (mu >= mu_k)
        if wcode != 0 and w > 0.0:
            if a <= tn * wp[P_MUS]:
                w = 0.0
            else:
                for _ in range(60):
                    residual = gain[g] * w + tn * wall_mu(wcode, wp, w) - a
                    slope = gain[g] + tn * wall_mu_slope(wcode, wp, w)
                    step_w = residual / slope
                    w -= step_w
                    if abs(step_w) <= 1e-14 * (abs(w) + 1e-12):
                        break
        if w <= 0.0:
            W[g] = 0.0
            force[g] = held
            wall_stuck[g] = 1
            count += 1
        else:
            W[g] = w if held > 0.0 else -w
            force[g] = held - gain[g] * W[g]
            wall_stuck[g] = 0
    return count


@njit(cache=True)
def damping_factors(mass, cond, visc, dt, fix_top, fix_bit):
    """Thomas factors (lower, 1 / pivot, upper / pivot) of M + gamma dt A, the matrix of both
    SDIRK2 stages (A: conductances ``cond`` per cell, drags ``visc`` per node; a fixed node's
    row is the identity). Computed once per run: the matrix does not change."""
    n = mass.shape[0]
    lower, inv_pivot, ratio = np.zeros(n), np.zeros(n), np.zeros(n)
    gdt = GAMMA * dt
    previous = 0.0
    for g in range(n):
        left = cond[g - 1] if g > 0 else 0.0
        right = cond[g] if g < n - 1 else 0.0
        low, diag, up = -gdt * left, mass[g] + gdt * (left + right + visc[g]), -gdt * right
        if (g == 0 and fix_top) or (g == n - 1 and fix_bit):
            low, diag, up = 0.0, 1.0, 0.0
        pivot = diag - low * previous
        lower[g], inv_pivot[g], ratio[g] = low, 1.0 / pivot, up / pivot
        previous = ratio[g]
    return lower, inv_pivot, ratio


@njit(cache=True)
def solve_factored(lower, inv_pivot, ratio, rhs, out):
    """Solve the factored tridiagonal system for ``rhs`` into ``out``."""
    n = rhs.shape[0]
    out[0] = rhs[0] * inv_pivot[0]
    for g in range(1, n):
        out[g] = (rhs[g] - lower[g] * out[g - 1]) * inv_pivot[g]
    for g in range(n - 2, -1, -1):
        out[g] -= ratio[g] * out[g + 1]


@njit(cache=True)
def damp(W, mass, cond, visc, dt, fix_top, fix_bit, factors, work):
    """One SDIRK2 step of M W' = -A W over dt, in place (module doc): stage 1
    (M + gamma dt A) Y1 = M W, stage 2 (M + gamma dt A) W_new = M W - (1 - gamma) dt A Y1;
    fixed nodes keep their value."""
    n = W.shape[0]
    lower, inv_pivot, ratio = factors[0], factors[1], factors[2]
    rhs, y1 = work[0], work[1]
    for g in range(n):
        rhs[g] = mass[g] * W[g]
    if fix_top:
        rhs[0] = W[0]
    if fix_bit:
        rhs[n - 1] = W[n - 1]
    solve_factored(lower, inv_pivot, ratio, rhs, y1)
    c2 = (1.0 - GAMMA) * dt
    for g in range(n):
        flux = visc[g] * y1[g]
        if g > 0:
            flux += cond[g - 1] * (y1[g] - y1[g - 1])
        if g < n - 1:
            flux += cond[g] * (y1[g] - y1[g + 1])
        rhs[g] = mass[g] * W[g] - c2 * flux
    if fix_top:
        rhs[0] = W[0]
    if fix_bit:
        rhs[n - 1] = W[n - 1]
    solve_factored(lower, inv_pivot, ratio, rhs, W)


@njit(cache=True)
def top_step(tbl, u_old, u_new, drive, left, right, hvec, G, dt, out):
    """out = left[drive] @ (right[drive] @ s + dt/2 G[drive] (u_old + u_new) + dt h)."""
    size = tbl.shape[0]
    tmp = np.empty(size)
    for i in range(size):
        acc = 0.0
        for j in range(size):
            acc += right[drive, i, j] * tbl[j]
        tmp[i] = acc + 0.5 * dt * G[drive, i] * (u_old + u_new) + dt * hvec[i]
    for i in range(size):
        acc = 0.0
        for j in range(size):
            acc += left[drive, i, j] * tmp[j]
        out[i] = acc


@njit(cache=True)
def steps(
    k0,
    k1,
    dt,
    a,
    b,
    zcell,
    jnode,
    jz1,
    jz2,
    law_code,
    p,
    piecewise,
    smooth,
    state,
    istate,
    tbl,
    top_kind,
    top_torque0,
    top_c,
    left,
    right,
    hconst,
    h0,
    h1,
    G,
    limit_T,
    ssD,
    ssoff,
    ssC,
    ssDT,
    nz,
    phi_arr,
    normal_arr,
    limit_arr,
    speed_varies,
    wob_varies,
    release,
    J_b,
    load,
    fast_speed,
    substeps,
    fine_substeps,
    damped,
    mass,
    cond,
    visc,
    W,
    T,
    factors,
    work,
    every,
    rec_time,
    rec_bit,
    rec_top,
    rec_top_torque,
    rec_bit_torque,
    rec_stuck,
    ev_kind,
    ev_start,
    ev_end,
    ev_dir,
    walled,
    wall,
    wall_gain,
    wall_code,
    wall_p,
    wall_stuck,
    bit_wall,
    rec_wall,
):
    """Steps k0 <= k < k1 of the run (module doc). ``state`` = [w_bit, d_old, u_top_old,
    phase_start, speed_old, q_bit, normal, limit, w_top_last, T_top_last]; ``istate`` =
    [stuck, direction, record index, events]; events are written to the ``ev_*`` buffers
    (their index restarts in every call). With ``walled`` the string nodes carry the wall
    contact (:func:`wall_step`; ``rec_wall`` the stuck share of the contact nodes) and the
    bit the wall contact ``bit_wall`` [N m] of its node."""
    N = a.shape[0] - 1
    Z0 = zcell[0]
    Zl = zcell[N - 1]
    qc = cond[N - 1] if damped else 0.0
    loadk = load + qc if damped else load
    admk = 1.0 / loadk
    phi = phi_arr[0]
    speed_now = phi
    w_bit, d_old, u_top_old, phase_start, speed_old, q_bit = state[0], state[1], state[2], state[3], state[4], state[5]
    normal, limit = state[6], state[7]
    stuck, direction, r = istate[0] != 0, istate[1], istate[2]
    nev = 0
    nj = jnode.shape[0]
    jdown = np.empty(max(nj, 1))
    jup = np.empty(max(nj, 1))
    jw = np.empty(max(nj, 1))
    jt = np.empty(max(nj, 1))
    new = np.empty(tbl.shape[0])
    lag = J_b / dt
    w_top = state[8]
    T_top = state[9]
    walls = 0
    for g in range(wall.shape[0]):
        if wall[g] != 0.0:
            walls += 1
    walls = max(walls, 1)
    stuck_walls = state[10]
    wall_force = np.zeros(wall.shape[0])
    for k in range(k0, k1):
        i = k - k0
        if speed_varies:
            speed_now = phi_arr[i]
        if wob_varies:
            normal = normal_arr[i]
            limit = limit_arr[i]
        # the top
        u_top = b[0]
        if top_kind == 0:
            w_top = speed_now
        elif top_kind == 1:  # massless motor: algebraic
            tbl[0] = (top_torque0 - u_top) / (top_c + Z0)
            tbl[1] = 0.0
            w_top = tbl[0]
        else:
            if k > 0:
                if speed_varies:
                    setpoint = 0.5 * (speed_old + speed_now)
                    speed_old = speed_now
                    hv = h0[0] + setpoint * h1[0]
                else:
                    setpoint = phi
                    hv = hconst[0]
                top_step(tbl, u_top_old, u_top, 0, left, right, hv, G, dt, new)
                if limit_T >= 0.0:
                    v = ssD * (setpoint - new[0]) + ssoff
                    for j in range(nz):
                        v += ssC[j] * new[1 + j]
                    if ssDT != 0.0:
                        v += ssDT * (u_top + Z0 * new[0])
                    if abs(v) > limit_T:
                        drive = 1 if v > 0 else 2
                        hv = (h0[drive] + setpoint * h1[drive]) if speed_varies else hconst[drive]
                        top_step(tbl, u_top_old, u_top, drive, left, right, hv, G, dt, new)
                for j in range(tbl.shape[0]):
                    tbl[j] = new[j]
            w_top = tbl[0]
        u_top_old = u_top
        T_top = u_top + Z0 * w_top
        down_top = T_top + Z0 * w_top
        # section interfaces
        for j in range(nj):
            g = jnode[j]
            d1 = a[g]
            u2 = b[g]
            w = (d1 - u2) / (jz1[j] + jz2[j])
            Tj = d1 - jz1[j] * w
            jdown[j] = Tj + jz2[j] * w
            jup[j] = Tj - jz1[j] * w
            jw[j] = w
            jt[j] = Tj
        # the bit
        raw = a[N]
        if k == 0 and not release:
            raw = 0.0
        if damped:  # the last cell's dashpot k (W[N - 1] - w) with the node's speed now
            if N == 1:
                above = w_top
            elif nj > 0 and jnode[nj - 1] == N - 1:
                above = jw[nj - 1]
            else:
                above = (a[N - 1] - b[N - 1]) / (2.0 * zcell[N - 1])
            d = raw + qc * above
        else:
            d = raw
        reaction = d
        was_stuck = stuck
        event_time = k * dt
        if smooth:
            if J_b == 0.0:
                w_bit = smooth_speed(law_code, p, normal, loadk, 1.0, d, w_bit)
            elif k > 0:
                m = fine_substeps if abs(w_bit) <= fast_speed else substeps
                lag_m = lag * m
                for j in range(m):
                    da = d_old if j == 0 else d_old + (d - d_old) * j / m
                    db = d if j == m - 1 else d_old + (d - d_old) * (j + 1) / m
                    rhs = w_bit * (lag_m - 0.5 * loadk) + 0.5 * (da + db) - 0.5 * torque(law_code, p, w_bit, normal)
                    w_bit = smooth_speed(law_code, p, normal, lag_m + 0.5 * loadk, 0.5, rhs, w_bit)
            d_old = d
        elif J_b > 0.0:
            if k == 0:
                if release:
                    stuck = False
                    direction = 1 if d > 0 else -1
            else:
                m = fine_substeps if abs(w_bit) <= fast_speed else substeps
                lag_m = lag * m
                if stuck:
                    if abs(reaction) > limit:  # break-away inside the step: no stop check
                        stuck = False
                        direction = 1 if reaction > 0 else -1
                        frac = (abs(reaction) - limit) / max(abs(reaction) - abs(d_old), 1e-300)
                        frac = min(1.0, frac)
                        event_time = (k - frac) * dt
                        w_bit = 0.0
                        for j in range(min(m - 1, int((1.0 - frac) * m)), m):
                            da = d_old if j == 0 else d_old + (d - d_old) * j / m
                            db = d if j == m - 1 else d_old + (d - d_old) * (j + 1) / m
                            w_bit = trapezoid_slip(
                                law_code, p, piecewise, normal, lag_m, loadk, w_bit, da, db, direction,
                                wall_code, wall_p, bit_wall,
                            )  # fmt: skip
                else:
                    for j in range(m):
                        da = d_old if j == 0 else d_old + (d - d_old) * j / m
                        db = d if j == m - 1 else d_old + (d - d_old) * (j + 1) / m
                        w_new = trapezoid_slip(
                            law_code, p, piecewise, normal, lag_m, loadk, w_bit, da, db, direction,
                            wall_code, wall_p, bit_wall,
                        )  # fmt: skip
                        if w_new * direction <= 0.0:  # a stop inside substep j
                            x = w_bit / (w_bit - w_new) if w_bit != w_new else 1.0
                            event_time = (k - 1 + (j + x) / m) * dt if w_bit != w_new else (k - 1 + (j + 1) / m) * dt
                            w_bit = 0.0
                            if abs(db) > limit:
                                direction = 1 if db > 0 else -1
                            else:
                                stuck = True
                                break
                        else:
                            w_bit = w_new
            d_old = d
        elif stuck:
            if abs(reaction) > limit or (k == 0 and release and abs(d) >= limit * (1 - 1e-12) and d != 0.0):
                stuck = False
                direction = 1 if reaction > 0 else -1
                w_bit = slip_speed(law_code, p, piecewise, normal, d, admk, direction, 0.0, wall_code, wall_p, bit_wall)
            else:
                w_bit = 0.0
        else:
            w_bit = slip_speed(law_code, p, piecewise, normal, d, admk, direction, w_bit, wall_code, wall_p, bit_wall)
            if w_bit * direction <= 0.0:
                w_bit = 0.0
                if abs(reaction) > limit:
                    direction = 1 if reaction > 0 else -1
                    w_bit = slip_speed(
                        law_code, p, piecewise, normal, d, admk, direction, 0.0, wall_code, wall_p, bit_wall
                    )
                else:
                    stuck = True
        bit_up = raw - 2.0 * Zl * w_bit
        if stuck != was_stuck:
            ev_kind[nev] = 1 if was_stuck else 0
            ev_start[nev] = phase_start
            ev_end[nev] = event_time
            ev_dir[nev] = 0 if was_stuck else direction
            nev += 1
            phase_start = event_time
        if k % every == 0:
            rec_time[r] = k * dt
            rec_bit[r] = w_bit
            rec_top[r] = w_top
            rec_top_torque[r] = T_top + (cond[0] * (W[0] - W[1]) if damped else 0.0)
            rec_bit_torque[r] = d - (Zl + qc) * w_bit if damped else d - Zl * w_bit
            rec_stuck[r] = stuck
            rec_wall[r] = stuck_walls
            r += 1
        if not damped and not walled:  # move every wave one cell; the computed nodes emit theirs
            for g in range(N, 1, -1):
                a[g] = a[g - 1]
            a[1] = down_top
            for g in range(0, N - 1):
                b[g] = b[g + 1]
            b[N - 1] = bit_up
            for j in range(nj):
                g = jnode[j]
                a[g + 1] = jdown[j]
                b[g - 1] = jup[j]
            continue
        # damped or walled: the nodal field at t_k, one damping step, the wall contact step,
        # then the waves they emit
        W[0], T[0] = w_top, T_top
        W[N], T[N] = w_bit, raw - Zl * w_bit
        for g in range(1, N):
            z = zcell[g]
            W[g] = (a[g] - b[g]) / (2.0 * z)
            T[g] = 0.5 * (a[g] + b[g])
        for j in range(nj):
            W[jnode[j]] = jw[j]
            T[jnode[j]] = jt[j]
        if damped:
            damp(W, mass, cond, visc, dt, top_kind == 0, True, factors, work)
        if walled:
            stuck_walls = wall_step(W, wall, wall_gain, wall_code, wall_p, wall_stuck, wall_force) / walls
            for g in range(N, 0, -1):  # down-going from node g - 1: the torque below its wall
                a[g] = T[g - 1] - 0.5 * wall_force[g - 1] + zcell[g - 1] * W[g - 1]
            for g in range(0, N):  # up-going from node g + 1: the torque above its wall
                b[g] = T[g + 1] + 0.5 * wall_force[g + 1] - zcell[g] * W[g + 1]
        else:
            for g in range(N, 0, -1):  # down-going from node g - 1 into cell g - 1
                a[g] = T[g - 1] + zcell[g - 1] * W[g - 1]
            for g in range(0, N):  # up-going from node g + 1 into cell g
                b[g] = T[g + 1] - zcell[g] * W[g + 1]
        if top_kind == 2:
            tbl[0] = W[0]
    state[0], state[1], state[2], state[3], state[4], state[5] = w_bit, d_old, u_top_old, phase_start, speed_old, q_bit
    state[6], state[7], state[8], state[9], state[10] = normal, limit, w_top, T_top, stuck_walls
    istate[0], istate[1], istate[2], istate[3] = 1 if stuck else 0, direction, r, nev


def law_code(law) -> tuple[int | None, np.ndarray]:
    """(code of the compiled loops or None for a law they do not know, parameters ``p``): the
    wave loop here and the lumped modal loop (:mod:`stickslip.solvers.modal_steps`)."""
    from ..physics.friction.coulomb import CoulombLaw
    from ..physics.friction.ritto import RittoFriction
    from ..physics.friction.stribeck import StribeckLaw
    from ..physics.friction.tanh import TanhLaw

    p = np.zeros(9)
    p[0], p[1] = law.mu_static, law.mu_kinetic
    if type(law) is CoulombLaw:
        p[4] = law.regularisation
        return 0, p
    if type(law) is StribeckLaw:
        p[2], p[3], p[4] = law.decay, law.reference_speed, law.regularisation
        return 1, p
    if type(law) is TanhLaw:
        p[3], p[4] = law.reference_speed, law.regularisation
        return 2, p
    if type(law) is RittoFriction:
        p[5], p[6], p[7], p[8] = law.alpha1, law.alpha2, law.alpha3, law.scale
        return 3, p
    return None, p


_KERNELS = ("mu", "mu_slope", "torque", "torque_slope", "slip_speed", "smooth_speed", "trapezoid_slip")
_PLAIN = (
    "wall_mu",
    "wall_mu_slope",
    "bit_friction",
    "bit_friction_slope",
    "wall_step",
    "damping_factors",
    "solve_factored",
    "damp",
    "top_step",
    "steps",
)


def interpreted_steps(law=None):
    """The Python source of :func:`steps`, run by the interpreter: with ``law`` (a
    :class:`~stickslip.physics.friction.FrictionLaw`) its own methods replace the coded
    formulas (a user law); without, the coded formulas are interpreted too."""
    namespace = dict(globals())
    if law is not None:
        namespace["mu"] = lambda code, p, w: float(law.coefficient(w))
        namespace["mu_slope"] = lambda code, p, w: float(law.slope(w))
        namespace["torque"] = lambda code, p, w, normal: float(law.torque(w, normal))
        namespace["torque_slope"] = lambda code, p, w, normal: float(law.torque_slope(w, normal))
        names = _KERNELS[4:] + _PLAIN
    else:
        names = _KERNELS + _PLAIN
    for name in names:
        source = globals()[name].py_func
        namespace[name] = types.FunctionType(source.__code__, namespace, name)
    return namespace["steps"]
