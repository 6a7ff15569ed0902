"""Slip phases with speed-dependent bit friction, integrated in the chain's modes.

While the bit slips the chain is linear except for one scalar input, the friction torque
u(t) = T(w_b(t)) at the bit node::

    y' = A y + b - e_b u / J_b

In the modal coordinates q = V^-1 y of the friction-free slip matrix (A = V diag(lambda) V^-1,
:class:`~stickslip.solvers.linear.AffineFlow`) each mode is a scalar linear equation
q_j' = lambda_j q_j + beta_j - g_j u, g = V^-1 e_b / J_b, solved exactly for an input that is
a polynomial in time (variation of constants, Duhamel's integral)::

    q(t0 + h) = e^{Lambda h} q(t0) + h phi_1(Lambda h) beta - g * int_0^h e^{Lambda (h - s)} u(t0 + s) ds

with the exponential-integrator functions phi_0(z) = e^z, phi_{k+1}(z) = (phi_k(z) - 1/k!) / z
(Taylor series for |z| < 1) and int_0^h e^{lambda (h - s)} (s/h)^k ds = h k! phi_{k+1}(lambda h)
(Hochbruck & Ostermann, Exponential integrators, Acta Numerica 19 (2010), sec. 2). Over
each step u is the cubic Hermite interpolant of its values and slopes at the two ends,
u' = T'(w_b) w_b'. The end values come from the only nonlinear equation, the scalar one
at the bit, w_1 = alpha - gamma_1 T(w_1) - gamma_2 T'(w_1) a_1(w_1) (a_1 the bit
acceleration, itself linear in u_1 and u_1'), solved by Newton's method. A step costs
O(n) (n modes): no dense matrix work, and the stiff high modes are exact, so they set no
step limit.

Error control. The interpolated input is the only approximation. At each step's
midpoint the exact modal state under the cubic input gives the bit speed, hence the true
friction T(w_b(mid)); the step is accepted when it differs from the cubic by at most
``rtol`` x the normal torque W_B R_B_bar (the Hermite cubic's error is h^4 u''''/384, so
the step grows as rtol^(1/4)). Step sizes are powers of sqrt(2) times T_1/64, so their
constants (the phi functions of every mode) are computed once per size and reused; a
phase starts with the step its predecessor in the same direction started with.

A slip ends where the bit speed reaches zero (-1e-12 of the speed scale, as
:mod:`stickslip.solvers.integrated`): the stop time is the step length tau at which the
implicit step lands on that level (Brent's method on tau), so the last step is an exact
step of the same scheme, and the bit's friction never crosses its kink at w_b = 0.

Samples. Each accepted step keeps (t, u, u') and, for the columns ``keep`` the run's
sample series need, the state and its derivative (cubic Hermite between steps, fourth
order); any full state is rebuilt exactly by replaying the steps from the phase start.
The step is also limited so that these columns' Hermite midpoint is within
``column_tolerance`` of the exact midpoint state (high modes at the table, say, must not
be aliased by long steps that the bit's torque alone would allow).

Compiled loop. For the registered laws (Coulomb, Stribeck, tanh, Ritto) the phase loop
runs compiled (:mod:`stickslip.solvers.modal_steps`, numba: the same steps in the same
arithmetic, ~1 us a step instead of ~100 us); a user law runs the interpreted
:meth:`ModalSlip.run` below with its own methods.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import SolverError

_FACTORIAL = (1.0, 1.0, 2.0, 6.0, 24.0)
#: Longest step: T_1/64 x 2^(MAX_LEVEL/4) = T_1/16, so a bit-speed zero is not stepped over
#: (each step is also checked for a dip through zero between its ends).
MAX_LEVEL = 8
_TAYLOR_TERMS = 18  # |z| < 1: the remainder of phi_4's series is below 1/22! ~ 9e-22


def phi_functions(z, order: int = 4) -> list[np.ndarray]:
    """[phi_0(z), ..., phi_order(z)] (module doc), elementwise for complex ``z``; accurate
    to round-off for every z: for |z| >= 1 the forward recurrence from e^z, for |z| < 1
    phi_order by its Taylor series (Horner) and the others by the backward recurrence
    phi_k = z phi_{k+1} + 1/k!, which is stable there."""
    z = np.asarray(z, dtype=complex)
    out = [np.exp(z)]
    small = np.abs(z) < 1.0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        safe = np.where(small, 1.0, z)
        for k in range(order):
            out.append((out[-1] - 1.0 / _FACTORIAL[k]) / safe)
    if small.any():
        zs = z[small]
        top = np.full(zs.shape, 1.0 / math.factorial(order + _TAYLOR_TERMS - 1), dtype=complex)
        for j in range(_TAYLOR_TERMS - 2, -1, -1):  # sum_j z^j / (j + order)!
            top = top * zs + 1.0 / math.factorial(j + order)
        out[order][small] = top
        for k in range(order - 1, 0, -1):
            out[k][small] = zs * out[k + 1][small] + 1.0 / math.factorial(k)
    return out


def _duhamel(z, h: float, scale: float = 1.0) -> list[np.ndarray]:
    """[int_0^H e^{lambda (H - s)} (s/h)^k ds for k = 0..3] with H = ``scale`` h and z = lambda H."""
    phis = phi_functions(z)
    H = scale * h
    return [H * _FACTORIAL[k] * phis[k + 1] * scale**k for k in range(4)]


def _hermite(M, h: float):
    """Weights of (u0, u0', u1, u1') in int e^{lambda(h-s)} u(s) ds for the cubic Hermite u."""
    M0, M1, M2, M3 = M
    return (2 * M3 - 3 * M2 + M0, h * (M3 - 2 * M2 + M1), -2 * M3 + 3 * M2, h * (M3 - M2))


class _StepConstants:
    """Everything a step of length h needs, O(n) vectors and scalars (module doc)."""

    def __init__(self, slip: ModalSlip, h: float, midpoint: bool = True):
        rates = slip.rates
        self.h = h
        self.E = np.exp(rates * h)
        M = _duhamel(rates * h, h)
        self.F = M[0] * slip.beta
        self.gR = [slip.g * w for w in _hermite(M, h)]
        c, cl = slip.c, slip.cl
        self.cE, self.clE = c * self.E, cl * self.E
        self.cF, self.clF = float((c @ self.F).real), float((cl @ self.F).real)
        self.cg = [float((c @ v).real) for v in self.gR]
        self.lg = [float((cl @ v).real) for v in self.gR]
        if not midpoint:
            return
        Mh = _duhamel(rates * (h / 2), h, 0.5)  # the midpoint under the same cubic
        self.Eh = np.exp(rates * (h / 2))
        self.Fh = Mh[0] * slip.beta
        self.gRh = [slip.g * w for w in _hermite(Mh, h)]


class ModalSlip:
    """The slip-phase integrator of one chain and bit law (module doc).

    Parameters
    ----------
    flow : AffineFlow
        The friction-free slip flow (its modes).
    bit : int
        State index of the bit speed.
    inertia : float
        J_b, the bit node's inertia [kg m^2].
    torque, dtorque : callables
        T(w) [N m] and T'(w) [N m s/rad] of the slip's friction (signed for the direction).
    tolerance : float
        Largest accepted midpoint defect of the friction torque [N m].
    first_period : float
        T_1 [s]: the step sizes are T_1/64 x 2^(k/4).
    keep : sequence of int
        State columns whose values and slopes are kept at every step (fast sampling).
    """

    def __init__(self, flow, bit: int, inertia: float, torque, dtorque, tolerance: float, first_period: float, keep):
        self.rates = flow.rates
        self.V = flow.vectors
        self.inverse = flow.inverse
        self.beta = flow.inverse @ flow.offset
        self.c = flow.vectors[bit, :]
        self.cl = self.c * self.rates
        self.g = flow.inverse[:, bit] / inertia
        self.cbeta = float(flow.offset[bit])
        self.inv_J = 1.0 / inertia
        self.torque, self.dtorque = torque, dtorque
        self.tolerance = tolerance
        self.base = first_period / 64.0
        self.keep = np.asarray(keep, dtype=int)
        self.Vk = flow.vectors[self.keep, :]
        self.Vkl = self.Vk * self.rates
        self.bk = flow.offset[self.keep]
        self.gk = (self.Vk @ self.g).real  # column rows of V g: the input's direct effect on y'
        self.speed_scale = 1.0  # [rad/s], set by the solver (the table speed)
        self.column_tolerance = 1e-6  # [rad, rad/s] of the kept columns, set by the solver
        self._cache: dict[int, _StepConstants] = {}
        self._start_level: dict[int, int] = {}
        #: (code, parameters, normal torque, direction, smooth, rest torque, rest slope) of a
        #: law the compiled loop knows (:mod:`stickslip.solvers.modal_steps`; set by the
        #: solver per phase), or None: the interpreted loop with ``torque``, ``dtorque``
        self.law = None
        self._table = None

    # -- one step ----------------------------------------------------------------------
    def constants(self, level: int) -> _StepConstants:
        k = self._cache.get(level)
        if k is None:
            if len(self._cache) > 96:
                self._cache.clear()
            k = self._cache[level] = _StepConstants(self, self.base * 2.0 ** (level / 4.0))
        return k

    def _solve(self, k: _StepConstants, q0, u0: float, up0: float, guess: float):
        """(q1, w1, a1, u1, u1') of the step, or None if Newton does not converge."""
        cq = float((k.cE @ q0).real)
        lq = float((k.clE @ q0).real)
        aw = cq + k.cF - k.cg[0] * u0 - k.cg[1] * up0
        aa = lq + k.clF + self.cbeta - k.lg[0] * u0 - k.lg[1] * up0
        g1, g2, d1, d2 = k.cg[2], k.cg[3], k.lg[2] + self.inv_J, k.lg[3]
        torque, dtorque = self.torque, self.dtorque
        w = guess
        # Newton converges quadratically (the neglected T'' terms carry gamma_2 ~ h^2 / J):
        # once a correction is below ``close``, the next one is below round-off
        close = 1e-8 * (abs(aw) + self.speed_scale)
        for _ in range(40):
            u = float(torque(w))
            s = float(dtorque(w))
            den = 1.0 + d2 * s
            a = (aa - d1 * u) / den
            residual = w - aw + g1 * u + g2 * s * a
            slope = 1.0 + g1 * s - g2 * s * d1 * s / den
            if slope <= 0.0:
                return None  # the step is longer than the bit's negative-damping time
            dw = residual / slope
            w -= dw
            if abs(dw) <= close:
                u = float(torque(w))
                s = float(dtorque(w))
                a = (aa - d1 * u) / (1.0 + d2 * s)
                up = s * a
                q1 = k.E * q0 + k.F - (k.gR[0] * u0 + k.gR[1] * up0 + k.gR[2] * u + k.gR[3] * up)
                return q1, w, a, u, up
        return None

    def _defect(self, k: _StepConstants, q0, u0, up0, u1, up1, ends) -> float:
        """The step's error measure (<= 1: accept): the friction torque's interpolation
        defect at the midpoint over ``tolerance``, and the kept columns' cubic Hermite
        (from their end values and slopes ``ends``) against the exact midpoint state over
        ``column_tolerance`` -- so the stored samples, not only the events, are accurate."""
        qm = k.Eh * q0 + k.Fh - (k.gRh[0] * u0 + k.gRh[1] * up0 + k.gRh[2] * u1 + k.gRh[3] * up1)
        wm = float((self.c @ qm).real)
        cubic = 0.5 * (u0 + u1) + k.h * (up0 - up1) / 8.0
        y0, dy0, y1, dy1 = ends
        hermite = 0.5 * (y0 + y1) + k.h * (dy0 - dy1) / 8.0
        columns = float(np.max(np.abs((self.Vk @ qm).real - hermite)))
        return max(abs(float(self.torque(wm)) - cubic) / self.tolerance, columns / self.column_tolerance)

    def start(self, y0):
        """(q0, w0, a0, u0, u0') at a phase start from the state y0."""
        q0 = self.inverse @ np.asarray(y0, dtype=float)
        w0 = float((self.c @ q0).real)
        u0 = float(self.torque(w0))
        a0 = float((self.cl @ q0).real) + self.cbeta - u0 * self.inv_J
        return q0, w0, a0, u0, float(self.dtorque(w0)) * a0

    def state(self, q) -> np.ndarray:
        return (self.V @ q).real

    def kept(self, q, u: float):
        """(values, slopes) of the kept columns at modal state q with input u."""
        return (self.Vk @ q).real, (self.Vkl @ q).real + self.bk - self.gk * u

    # -- a phase -----------------------------------------------------------------------
    def run(self, y0, t0: float, end: float, direction: int, terminal: bool, offset: float, max_steps: int):
        """Integrate from (t0, y0) to ``end`` or, with ``terminal``, to the stop where
        direction * w_b reaches -offset. Returns (samples, stop time or None, end state)."""
        if self.law is not None:
            return self._run_compiled(y0, t0, end, direction, terminal, offset, max_steps)
        q, w, a, u, up = self.start(y0)
        samples = ModalSamples(self, t0, q)
        ends = self.kept(q, u)
        samples.add(t0, ends, u, up)
        t = t0
        level = self._start_level.get(direction, 0)  # where the last phase like this began
        first = True
        steps = 0
        while t < end:
            steps += 1
            if steps > max_steps:
                raise SolverError(f"more than {max_steps} modal steps in one slip phase from t = {t0:.6g} s")
            k = self.constants(level)
            last = t + k.h >= end
            if last:
                k = _StepConstants(self, end - t)
            result = self._solve(k, q, u, up, w + k.h * a)
            if result is None:
                level -= 4
                if level < -160:
                    raise SolverError(f"the bit equation has no solution at t = {t:.9g} s (ill-posed bit)")
                continue
            q1, w1, a1, u1, up1 = result
            kept1 = self.kept(q1, u1)
            error = self._defect(k, q, u, up, u1, up1, (*ends, *kept1))
            if error > 1.0:  # the defect scales as h^4: log2(error) quarter octaves
                level -= 2 * (1 + int(math.ceil(math.log2(error))) // 2) or 2
                continue
            if first:
                self._start_level[direction] = level
                first = False
            if terminal:
                hi = k.h if direction * w1 + offset < 0.0 else self._dip(q, u, up, w, a, k.h, w1, a1, direction, offset)
                if hi is not None:
                    w_hi, a_hi = (w1, a1) if hi == k.h else self._land(q, u, up, w, a, hi)[1:3]
                    tau, q1, w1, a1, u1, up1 = self._stop(q, u, up, w, a, hi, w_hi, a_hi, direction, offset)
                    samples.add(t + tau, self.kept(q1, u1), u1, up1)
                    return samples, t + tau, self.state(q1)
            t = end if last else t + k.h
            q, w, a, u, up = q1, w1, a1, u1, up1
            ends = kept1
            samples.add(t, ends, u, up)
            if not last and level < MAX_LEVEL:
                room = -math.log2(error) if error > 0 else 8.0
                level += 2 * max(0, min(2, (int(room) - 1) // 2))  # grow (half octaves) while there is room
        return samples, None, self.state(q)

    def _run_compiled(self, y0, t0, end, direction, terminal, offset, max_steps):
        """:meth:`run` by the compiled loop (:func:`stickslip.solvers.modal_steps.slip_run`)."""
        from . import modal_steps

        if self._table is None:
            self._table = modal_steps.new_table(len(self.rates))
        vt, st, slots, used = self._table
        q0 = (self.inverse @ np.asarray(y0, dtype=float)).astype(complex)
        status, t_end, q, level, count, ts, us, ups, ys, dys = modal_steps.slip_run(
            q0, float(t0), float(end), bool(terminal), float(offset), int(max_steps),
            int(self._start_level.get(direction, 0)), self.rates, self.beta, self.g, self.c, self.cl,
            self.cbeta, self.inv_J, self.Vk, self.Vkl, self.bk, self.gk, self.law, float(self.tolerance),
            float(self.column_tolerance), float(self.speed_scale), float(self.base), vt, st, slots, used,
        )  # fmt: skip
        if status == modal_steps.TOO_MANY_STEPS:
            raise SolverError(f"more than {max_steps} modal steps in one slip phase from t = {t0:.6g} s")
        if status == modal_steps.NO_SOLUTION:
            raise SolverError(f"the bit equation has no solution at t = {t_end:.9g} s (ill-posed bit)")
        if status == modal_steps.NO_STOP:
            raise SolverError("the bit stop could not be located (the bit equation has no solution)")
        if count > 1:
            self._start_level[direction] = int(level)
        samples = ModalSamples(self, t0, q0)
        samples._t, samples._u, samples._up = ts[:count].copy(), us[:count].copy(), ups[:count].copy()
        samples._y, samples._dy = ys[:count].copy(), dys[:count].copy()
        stop = float(t_end) if status == modal_steps.STOPPED else None
        return samples, stop, self.state(q)

    def _land(self, q, u, up, w, a, tau):
        """The implicit step of length tau from (q, u, u') (no midpoint constants)."""
        result = self._solve(_StepConstants(self, tau, midpoint=False), q, u, up, w + tau * a)
        if result is None:
            raise SolverError("the bit stop could not be located (the bit equation has no solution)")
        return result

    def _dip(self, q, u, up, w, a, h, w1, a1, direction, offset):
        """A step length at which the bit speed is past the stop level although both ends
        are not (it dips through zero and back inside the step), or None: the cubic
        Hermite of w_b through the ends is checked at 15 interior points, and a dip it
        shows is confirmed by an exact step to that point."""
        f0, f1 = direction * w + offset, direction * w1 + offset
        d0, d1 = direction * a * h, direction * a1 * h
        # p(s) = A s^3 + B s^2 + C s + D on [0, 1]; its interior minimum from p'(s) = 0
        A, B, C = 2 * f0 + d0 - 2 * f1 + d1, -3 * f0 - 2 * d0 + 3 * f1 - d1, d0
        if A == 0.0:
            roots = [-C / (2 * B)] if B != 0.0 else []
        else:
            disc = B * B - 3 * A * C
            roots = [] if disc < 0.0 else [(-B + sign * math.sqrt(disc)) / (3 * A) for sign in (-1.0, 1.0)]
        for s in sorted(r for r in roots if 0.0 < r < 1.0):
            if ((A * s + B) * s + C) * s + f0 < 0.0:
                tau = s * h
                if direction * self._land(q, u, up, w, a, tau)[1] + offset < 0.0:
                    return tau
        return None

    def _stop(self, q, u, up, w, a, h, w1, a1, direction, offset):
        """The step length tau in (0, h] at which the implicit step lands on the stop level
        direction * w_b = -offset: a first guess from the cubic through (w, a) and
        (w1, a1), then the secant method on tau (bracketed; each try is one step of the
        scheme), to 1e-14 s."""
        value_lo = direction * w + offset
        if value_lo <= 0.0:
            return 0.0, q, w, a, u, up

        def land(tau):
            result = self._land(q, u, up, w, a, tau)
            return direction * result[1] + offset, result

        lo, hi = 0.0, h
        prev, f_prev = hi, direction * w1 + offset
        tau = _cubic_crossing(value_lo, direction * a, f_prev, direction * a1, h)
        best = None
        for _ in range(100):
            f, result = land(tau)
            best = (tau, result)
            if f == 0.0:
                break
            if f > 0.0:
                lo = tau
            else:
                hi = tau
            new = tau - f * (tau - prev) / (f - f_prev) if f != f_prev else 0.5 * (lo + hi)
            if not lo < new < hi:
                new = 0.5 * (lo + hi)  # the secant left the bracket: bisect
            prev, f_prev = tau, f
            if abs(new - tau) <= 1e-14 or hi - lo <= 1e-14:
                if new != tau and f > 0.0:  # end on the stopped side of the level
                    f_new, result_new = land(min(new, hi))
                    if f_new <= 0.0:
                        best = (min(new, hi), result_new)
                break
            tau = new
        tau, (q1, w1, a1, u1, up1) = best
        return tau, q1, w1, a1, u1, up1


def _cubic_crossing(f0: float, d0: float, f1: float, d1: float, h: float) -> float:
    """First zero in (0, h) of the cubic Hermite through (0, f0, f0') and (h, f1, f1'),
    f0 > 0 >= f1 (bisection on the cubic: a first guess only)."""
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


class ModalSamples:
    """An integrated slip phase: (t, u, u') at every step, the kept columns' values and
    slopes (cubic Hermite between steps), and exact full states by replaying the steps."""

    def __init__(self, slip: ModalSlip, t0: float, q0):
        self.slip = slip
        self.keep = slip.keep
        self.q0 = q0
        self.final = None  # the state at the phase's end (set by the solver)
        self._t, self._u, self._up, self._y, self._dy = [], [], [], [], []

    def add(self, t, kept, u, up) -> None:
        values, slopes = kept
        self._t.append(t)
        self._u.append(u)
        self._up.append(up)
        self._y.append(values)
        self._dy.append(slopes)

    @property
    def times(self) -> np.ndarray:
        return np.asarray(self._t)

    @property
    def steps(self) -> int:
        return len(self._t) - 1

    def columns(self, t) -> np.ndarray:
        """The kept columns at times t (rows: len(t) x len(keep)), cubic Hermite."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        times = np.asarray(self._t)
        y = np.asarray(self._y)
        if len(times) < 2:
            return np.repeat(y[:1], t.size, axis=0)
        dy = np.asarray(self._dy)
        i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
        h = times[i + 1] - times[i]
        s = ((t - times[i]) / np.where(h > 0, h, 1.0))[:, None]
        h = h[:, None]
        h00 = (1 + 2 * s) * (1 - s) ** 2
        h10 = s * (1 - s) ** 2
        h01 = s * s * (3 - 2 * s)
        h11 = s * s * (s - 1)
        return h00 * y[i] + h10 * h * dy[i] + h01 * y[i + 1] + h11 * h * dy[i + 1]

    def __call__(self, t):
        """Full states (n x len(t)) at times t, exact for the steps' cubic inputs (replay)."""
        scalar = np.ndim(t) == 0
        t = np.atleast_1d(np.asarray(t, dtype=float))
        slip = self.slip
        times = np.asarray(self._t)
        out = np.empty((len(slip.rates), t.size))
        order = np.argsort(t)
        step_of = np.clip(np.searchsorted(times, t[order], side="right") - 1, 0, max(len(times) - 2, 0))
        q = self.q0
        current = 0
        for j, idx in zip(step_of, order):
            while current < j:  # replay to the start of step j
                k = _StepConstants(slip, times[current + 1] - times[current])
                u0, up0, u1, up1 = self._u[current], self._up[current], self._u[current + 1], self._up[current + 1]
                q = k.E * q + k.F - (k.gR[0] * u0 + k.gR[1] * up0 + k.gR[2] * u1 + k.gR[3] * up1)
                current += 1
            out[:, idx] = self._partial(q, current, t[idx] - times[current])
        return out[:, 0] if scalar else out

    def _partial(self, q, step: int, tau: float) -> np.ndarray:
        slip = self.slip
        if len(self._t) < 2 or tau <= 0.0:
            return slip.state(q)
        h = self._t[step + 1] - self._t[step]
        u0, up0, u1, up1 = self._u[step], self._up[step], self._u[step + 1], self._up[step + 1]
        M = _duhamel(slip.rates * tau, h, tau / h)  # int_0^tau e^{lambda(tau-s)} (s/h)^k ds
        weights = _hermite(M, h)
        q_tau = (
            np.exp(slip.rates * tau) * q
            + M[0] * slip.beta
            - slip.g * (weights[0] * u0 + weights[1] * up0 + weights[2] * u1 + weights[3] * up1)
        )
        return slip.state(q_tau)
