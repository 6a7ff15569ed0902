"""Event-driven chain solution under time-varying table speed phi(t) and WOB W(t).

The inputs are :class:`~stickslip.physics.inputs.Series` carried by an
:class:`~stickslip.physics.inputs.Inputs`. The state is taken relative to the reference
rotation Phi(t) = int_0^t phi ds (x_i = th_i - Phi(t), w_i = th_i'), so the chain
equations of :mod:`stickslip.systems.chain` keep their form with phi -> phi(t)::

    y' = A y + b_0 + phi(t) b_phi + T(t) b_T

with b_phi the unit-speed forcing (x_i' = w_i - phi, the relative damper to a kinematic
table, the PI drive's k_p phi) and b_T the bit's friction torque per N m (-s / J_N while
slipping in direction s; T(t) = mu_k W(t) R_bar for Coulomb friction). A PI drive's
controller's states z (:mod:`stickslip.physics.control`) follow the set-point phi(t) through
the same unit-speed forcing b_phi. A torque-limited drive is not supported here (refused).

Piecewise-linear inputs (knots)
    Between consecutive knots (of either input) phi and W are affine in time, so each
    phase is y' = A y + b + b1 tau, solved exactly by
    :meth:`~stickslip.solvers.linear.AffineFlow.forced` (one eigen-decomposition per
    phase kind and direction, shared by all segments). Every knot is a phase boundary
    (outcome ``knot``): the phase in progress ends there and the same kind goes on with
    the next segment's forcing; a stuck bit is re-tested against the new break-away limit
    (a WOB step down can release it at once). The event functionals stay exponential sums
    with a quadratic term: the bit speed (slip -> stop) and, while stuck, the reaction
    torque T_r(tau) against the break-away limit mu_b W(tau) R_bar, which now ramps in time
    (mu_b = max(mu_s, mu(0+))). Event times are located by
    :func:`~stickslip.solvers.linear.first_root` to ~1e-13 s as for constant inputs.
    Speed-dependent friction: slip phases are integrated by ``solve_ivp`` (the settings of
    :func:`~stickslip.solvers.events.simulate_chain`) with the time-varying forcing, and
    end at a knot too; stick phases stay exact.

Functions of time
    A function input is sampled into a piecewise-linear series at a knot spacing h
    (``function_step``, default T_1 / 64, T_1 the first natural period) and then solved
    as above; the input error is at most h^2 / 8 max|f''| (linear interpolation), the only
    approximation. A test compares this with ``solve_ivp`` on the function itself.

Constant inputs (every series constant) run :func:`~stickslip.solvers.events.simulate_chain`
on the chain with that speed and normal torque: today's arithmetic, bit for bit.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, SolverError, require_positive
from ..physics.inputs import Inputs
from ..systems.chain import Chain
from .events import (
    BREAK_AWAY_RTOL,
    BitFriction,
    ChainPhase,
    ChainSolution,
    _first_threshold,
    _scan_step,
    break_away_level,
    rest_direction,
    simulate_chain,
)
from .integrated import integrate_phase
from .linear import AffineFlow, first_root, first_root_of, one_blas_thread
from .phases import phase_index, sample_times


@dataclass
class DrivenSolution(ChainSolution):
    """A :class:`~stickslip.solvers.events.ChainSolution` under time-varying inputs;
    :meth:`sample` reports the true table speed, bit angle and WOB."""

    inputs: Inputs | None = None

    def sample(self, t) -> dict[str, np.ndarray]:
        """Series on the times t [s]: the keys of
        :meth:`~stickslip.solvers.events.ChainSolution.sample` with ``table_speed`` the
        true table speed (phi(t) for a prescribed speed) and ``bit_angle`` = x_N + Phi(t)
        [rad], plus ``reference_speed`` phi(t) [rad/s], ``normal_torque`` W(t) R_bar
        [N m] and, with a WOB series, ``wob`` W(t) [N]."""
        c, inputs = self.chain, self.inputs
        t = sample_times(t)
        index = phase_index(self.phases, t)
        y = self._states(t, index)
        phi = np.asarray(inputs.speed(t, c.rotary_speed), dtype=float)
        angle = np.asarray(inputs.angle(t, c.rotary_speed), dtype=float)
        normal = np.asarray(inputs.normal_torque(t, self.friction.normal_torque), dtype=float)
        bit_speed = y[:, c.size + c.bit]
        law = self.friction.law
        if law.sticks:
            slip_friction = np.sign(bit_speed) * normal * law.coefficient(bit_speed)
        else:  # a smooth law: its signed torque, proportional to the normal torque
            slip_friction = law.torque(bit_speed, 1.0) * normal
        out = self._series(t, index, y, phi, angle, slip_friction)
        out.update(reference_speed=phi, normal_torque=normal)
        if inputs.wob is not None:
            out["wob"] = normal / inputs.equivalent_radius
        return out


class _FlowPiece:
    """The exact flow of one phase, evaluated at absolute times (the phase's ``dense``)."""

    def __init__(self, flow: AffineFlow, y0, start: float):
        self.flow, self.y0, self.start = flow, np.array(y0, dtype=float), start

    def __call__(self, t):
        return self.flow.state(self.y0, np.asarray(t, dtype=float) - self.start).T


class _Forcing:
    """Per-unit pieces of y' = A y + b_0 + phi b_phi + T b_T for each phase kind and
    bit direction, and the shared eigen-decompositions (one per kind and direction)."""

    def __init__(self, chain: Chain):
        self.chain = chain
        self._parts: dict = {}
        self._flows: dict = {}
        row, unit = dataclasses.replace(chain, rotary_speed=1.0).reaction()
        self.row, self.unit = row, unit  # T_r = row . y + unit phi

    def parts(self, kind: str, direction: int):
        key = (kind, direction)
        if key not in self._parts:
            still = dataclasses.replace(self.chain, rotary_speed=0.0)
            moving = dataclasses.replace(self.chain, rotary_speed=1.0)
            A, b_0 = still.matrices(kind, direction, 0.0)
            b_phi = moving.matrices(kind, direction, 0.0)[1] - b_0
            b_T = still.matrices(kind, direction, 1.0)[1] - b_0
            self._parts[key] = (A, b_0, b_phi, b_T)
        return self._parts[key]

    def flow(self, kind: str, direction: int, speed: float, speed_rate: float, torque: float, torque_rate: float):
        """Exact flow of the phase with phi = speed + speed_rate tau and friction torque
        T = torque + torque_rate tau (tau from the phase start)."""
        A, b_0, b_phi, b_T = self.parts(kind, direction)
        offset = b_0 + speed * b_phi + torque * b_T
        drift = speed_rate * b_phi + torque_rate * b_T
        key = (kind, direction)
        if key not in self._flows:
            self._flows[key] = AffineFlow(A, offset)
        return self._flows[key].forced(offset, drift)


def simulate_driven(
    chain: Chain,
    friction: BitFriction,
    duration: float,
    initial_state=None,
    *,
    inputs: Inputs,
    function_step: float | None = None,
    rtol: float = 1e-9,
    atol: float | None = None,
    method: str = "auto",
    max_phases: int = 200_000,
) -> ChainSolution:
    """Solve a chain with bit friction under time-varying phi(t) and W(t) (module doc).

    Parameters
    ----------
    chain : Chain
        The chain; its ``rotary_speed`` [rad/s] is used where ``inputs.rotary_speed`` is None.
    friction : BitFriction
        Bit friction; its ``normal_torque`` [N m] is used where ``inputs.wob`` is None.
    duration : float
        Simulated time [s], > 0.
    initial_state : array, optional
        y(0) relative to Phi(0) = 0 (as :func:`~stickslip.solvers.events.simulate_chain`).
    inputs : Inputs
        phi(t) [rad/s] and/or W(t) [N] series.
    function_step : float, optional
        Knot spacing [s] for sampling function inputs (default T_1 / 64).
    rtol, atol, method, max_phases
        As :func:`~stickslip.solvers.events.simulate_chain`.

    Returns
    -------
    ChainSolution
        A :class:`DrivenSolution` (a plain ChainSolution for constant inputs).
    """
    duration = require_positive("duration", duration)
    if not isinstance(inputs, Inputs):
        raise InputError("inputs", inputs, "an Inputs(rotary_speed=..., wob=...)")
    if chain.top.is_dof and chain.controller.torque_limit is not None and not inputs.is_constant:
        raise InputError("top.torque_limit", chain.controller.torque_limit, "no torque limit under time-varying inputs")
    step = _scan_step(chain)
    if not inputs.piecewise_linear:
        inputs = inputs.sampled(function_step or step / 4.0, duration)
    if inputs.is_constant:  # today's solver, bit for bit
        if inputs.rotary_speed is not None:
            chain = dataclasses.replace(chain, rotary_speed=float(inputs.rotary_speed.values[0]))
        if inputs.wob is not None:
            friction = BitFriction(friction.law, float(inputs.wob.values[0]) * inputs.equivalent_radius)
        return simulate_chain(
            chain, friction, duration, initial_state, rtol=rtol, atol=atol, method=method, max_phases=max_phases
        )
    method = "auto" if method == "modal" else method  # time-varying inputs: solve_ivp slip phases
    with one_blas_thread(chain.state_size):
        return _Run(chain, friction, duration, initial_state, inputs, step, rtol, atol, method, max_phases).solve()


class _Run:
    """The phase loop of :func:`simulate_driven` (piecewise-linear inputs), one named
    step per phase kind."""

    def __init__(self, chain, friction, duration, initial_state, inputs, step, rtol, atol, method, max_phases):
        m = chain.size
        y = np.zeros(chain.state_size) if initial_state is None else chain.full_state(initial_state)
        self.chain, self.friction, self.duration, self.inputs = chain, friction, duration, inputs
        self.y, self.t, self.step = y, 0.0, step
        self.m, self.bitv = m, m + chain.bit
        self.max_phases = max_phases
        self.law = friction.law
        self.forcing = _Forcing(chain)
        self.knots = inputs.breakpoints(0.0, duration)
        self.solution = DrivenSolution(chain, friction, duration, inputs=inputs)
        self.speed_row = np.zeros(chain.state_size)
        self.speed_row[self.bitv] = 1.0
        self.mu_break = max(self.law.mu_static, float(self.law.coefficient(0.0)))
        scale = max(
            1.0, float(np.max(np.abs(inputs.speed(np.append(self.knots, [0.0, duration]), chain.rotary_speed))))
        )
        self.rtol, self.atol = rtol, (1e-9 * scale if atol is None else atol)
        self.record = max(step * 16.0 / 2000.0, duration * 2 * m / 4e6)
        if method == "auto":
            method = "DOP853"
            if not self.law.piecewise_linear:
                rates = np.linalg.eigvals(chain.matrices("slip", 0, 0.0)[0])
                if np.max(-rates.real) > 500.0 * (2.0 * math.pi / (16.0 * step)):
                    method = "Radau"
        self.method = method

    # -- the inputs at the current time ----------------------------------------------
    def _local(self):
        """(phi, phi', N, N', end of the segment) at the current time."""
        t, inputs, chain = self.t, self.inputs, self.chain
        speed, speed_rate = chain.rotary_speed, 0.0
        if inputs.rotary_speed is not None:
            speed, speed_rate, _ = inputs.rotary_speed.segment(t)
        normal, normal_rate = self.friction.normal_torque, 0.0
        if inputs.wob is not None:
            wob, wob_rate, _ = inputs.wob.segment(t)
            normal, normal_rate = wob * inputs.equivalent_radius, wob_rate * inputs.equivalent_radius
        i = np.searchsorted(self.knots, t, side="right")
        end = float(self.knots[i]) if i < len(self.knots) else self.duration
        return speed, speed_rate, normal, normal_rate, end

    def _rest_direction(self, speed, normal) -> int:
        chain = dataclasses.replace(self.chain, rotary_speed=speed)
        return rest_direction(chain, BitFriction(self.law, normal), self.y)

    def _add(self, kind, end, direction, outcome, dense):
        self.solution.phases.append(ChainPhase(kind, self.t, end, self.y.copy(), direction, outcome, dense))

    # -- the loop ----------------------------------------------------------------------
    def solve(self) -> DrivenSolution:
        if not self.law.sticks:
            while self.t < self.duration:
                self._smooth()
            return self.solution
        stuck = self.y[self.bitv] == 0.0
        pending = 0
        while self.t < self.duration:
            if len(self.solution.phases) >= self.max_phases:
                raise SolverError(f"more than max_phases = {self.max_phases} phases before t = {self.duration} s")
            if stuck:
                self.y[self.bitv] = 0.0
                speed, _, normal, _, _ = self._local()
                direction = self._rest_direction(speed, normal)
                if not direction:
                    direction = self._stick()
                    if direction is None:
                        continue  # still stuck: a knot, or the end of the run
                stuck = False
            else:
                direction = pending or (1 if self.y[self.bitv] > 0 else -1)
            stopped = self._slip(direction)
            if not stopped:
                pending = direction  # a knot (or the end): slip on
                continue
            self.y[self.bitv] = 0.0
            speed, _, normal, _, _ = self._local()
            pending = self._rest_direction(speed, normal)
            stuck = pending == 0
        return self.solution

    def _stick(self) -> int | None:
        """Stick phase from the current state to a break-away (its direction), a knot or
        the end of the run (None)."""
        speed, speed_rate, normal, normal_rate, end = self._local()
        t = self.t
        f = self.forcing
        flow = f.flow("stick", 0, speed, speed_rate, 0.0, 0.0)
        g = flow.functional(self.y, f.row, f.unit * speed, f.unit * speed_rate)
        horizon = end - t
        if normal_rate == 0.0:
            tau, proved = _first_threshold(g, self.mu_break * normal, horizon, self.step)
        else:
            tau, proved = _ramp_threshold(g, self.mu_break * normal, self.mu_break * normal_rate, horizon, self.step)
        if tau is None:
            last = end >= self.duration
            outcome = ("stuck" if proved else "horizon") if last else "knot"
            self._add("stick", end, 0, outcome, _FlowPiece(flow, self.y, t))
            if last:
                self.t = self.duration
                return None
            self.y = flow.state(self.y, horizon)
            self.y[self.bitv] = 0.0
            self.t = end
            return None
        self._add("stick", t + tau, 0, "break-away", _FlowPiece(flow, self.y, t))
        self.y = flow.state(self.y, tau)
        self.y[self.bitv] = 0.0
        self.t = t + tau
        torque = float(f.row @ self.y + f.unit * (speed + speed_rate * tau))
        return 1 if torque > 0 else -1

    def _slip(self, direction: int) -> bool:
        """Slip phase in ``direction`` to a stop (True), a knot or the end (False)."""
        if not self.law.piecewise_linear:
            return self._slip_integrated(direction)
        speed, speed_rate, normal, normal_rate, end = self._local()
        t = self.t
        mu = float(self.law.coefficient(1.0))
        flow = self.forcing.flow("slip", direction, speed, speed_rate, mu * normal, mu * normal_rate)
        g = flow.functional(self.y, self.speed_row)
        horizon = end - t
        last = end >= self.duration
        proved = False
        if last and g.a1 == 0.0 and g.a2 == 0.0:
            settle = g.envelope_time(abs(g.limit)) if g.limit * direction > 0 else math.inf
            if settle < horizon:
                horizon, proved = settle, True
        tau = first_root(g, horizon, self.step) if horizon > 0 else None
        if tau is None:
            outcome = ("settles" if proved else "horizon") if last else "knot"
            self._add("slip", self.duration if last else end, direction, outcome, _FlowPiece(flow, self.y, t))
            if not last:
                self.y = flow.state(self.y, end - t)
            self.t = self.duration if last else end
            return False
        self._add("slip", t + tau, direction, "stop", _FlowPiece(flow, self.y, t))
        self.y = flow.state(self.y, tau)
        self.t = t + tau
        return True

    def _slip_integrated(self, direction: int) -> bool:
        speed, speed_rate, normal, normal_rate, end = self._local()
        dense, stop = self._integrate(direction, speed, speed_rate, normal, normal_rate, end, True)
        last = end >= self.duration
        if stop is None:
            self._add("slip", end, direction, "horizon" if last else "knot", dense)
            self.y = np.array(dense(end), dtype=float)
            self.t = end
            return False
        self._add("slip", stop, direction, "stop", dense)
        self.y = np.array(dense(stop), dtype=float)
        self.t = stop
        return True

    def _smooth(self) -> None:
        """A regularised (non-sticking) law: one integrated phase per segment."""
        speed, speed_rate, normal, normal_rate, end = self._local()
        dense, _ = self._integrate(0, speed, speed_rate, normal, normal_rate, end, False)
        self._add("smooth", end, 0, "horizon" if end >= self.duration else "knot", dense)
        self.y = np.array(dense(end), dtype=float)
        self.t = end

    def _integrate(self, direction, speed, speed_rate, normal, normal_rate, end, terminal):
        """solve_ivp over [t, end] with phi = speed + speed_rate (s - t), N likewise (the
        settings and stop event of :func:`~stickslip.solvers.events.simulate_chain`)."""
        t0, bit, law = self.t, self.bitv, self.law
        A, b_0, b_phi, _ = self.forcing.parts("slip", 0)
        J_bit = self.chain.node_inertias()[self.chain.bit]
        eps = law.regularisation

        def normal_at(s):
            return normal + normal_rate * (s - t0)

        def torque(s, w):
            if eps > 0:
                return law.regularised_torque(w, normal_at(s))
            return direction * normal_at(s) * law.coefficient(w)

        def dtorque(s, w):
            n = normal_at(s)
            if eps > 0:
                mu = law.coefficient(w)
                return n * (law.slope(w) * np.sign(w) * np.tanh(w / eps) + mu / eps / np.cosh(w / eps) ** 2)
            return n * law.slope(w) * np.sign(w) * direction if w != 0 else n * law.slope(w)

        def rhs(s, y):
            dy = A @ y + b_0 + (speed + speed_rate * (s - t0)) * b_phi
            dy[bit] -= torque(s, y[bit]) / J_bit
            return dy

        def jac(s, y):
            jm = A.copy()
            jm[bit, bit] -= dtorque(s, y[bit]) / J_bit
            return jm

        return integrate_phase(
            rhs,
            jac,
            self.y,
            t0,
            end,
            bit=bit,
            direction=direction,
            terminal=terminal,
            speed=speed,
            rtol=self.rtol,
            atol=self.atol,
            method=self.method,
            record_step=self.record,
        )


def _ramp_threshold(g, limit: float, rate: float, horizon: float, step: float) -> tuple[float | None, bool]:
    """First tau where |g(tau)| exceeds the ramping limit L(tau) = limit + rate tau
    (beyond it by the break-away band of :func:`~stickslip.solvers.events.break_away_level`);
    (None, False) if not within horizon (no settling proof with a ramping limit)."""
    level = break_away_level(limit)
    slope = rate * (1 + BREAK_AWAY_RTOL)
    sides = (g.shifted(level, 1.0, slope), g.shifted(level, -1.0, slope))
    return first_root_of(sides, horizon, step, skip_start=False), False  # in lock step (linear.py)
