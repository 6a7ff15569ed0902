"""Reference numerical integration of the pendulum with scipy's ``solve_ivp`` and events.

An independent check of the closed-form solver (and the baseline of the benchmarks):
the slip dynamics are integrated numerically from the equation of motion (eq. 5 with the
damping variant), with terminal events on the bit speed crossing zero (slip -> stick)
and on the stuck-bit torque reaching the static limit (stick -> slip), plus
non-terminal events on zero bit acceleration to catch the speed peaks. The stick/slip
decision at a stop uses the same friction law (:meth:`Pendulum.release_direction`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ..errors import InputError, SolverError
from ..solvers.closed_form import InitialState
from ..systems.pendulum import Pendulum


@dataclass
class IvpResult:
    """Event times [s] and speed peaks [rad/s] found by numerical integration
    (``final_state``: (x, v) for the pendulum, the state vector for a chain)."""

    stop_times: list[float] = field(default_factory=list)
    break_times: list[float] = field(default_factory=list)
    peak_times: list[float] = field(default_factory=list)
    peak_speeds: list[float] = field(default_factory=list)
    final_state: tuple | np.ndarray = (0.0, 0.0)
    evaluations: int = 0
    max_bit_speed: float = float("-inf")


def integrate(
    pendulum: Pendulum,
    duration: float,
    initial_state: InitialState | None = None,
    *,
    method: str = "DOP853",
    rtol: float = 1e-10,
    atol: float = 1e-10,
    max_step: float = float("inf"),
    max_phases: int = 1_000_000,
) -> IvpResult:
    """Integrate the stick-slip pendulum over [0, duration] with solve_ivp + events.

    solve_ivp looks for events only by a sign change between steps, so a brief dip of
    the bit speed below zero inside one step is missed; ``max_step`` [s] bounds that.
    """
    p = pendulum
    phi, J, K, c = p.rotary_speed, p.inertia, p.stiffness, p.damping
    relative = p.damping_model.slip_relative
    if initial_state is None:
        initial_state = InitialState(p.break_away_angle(), 0.0)
    x, v = initial_state.relative_angle, initial_state.bit_speed
    released = v == 0.0 and x == p.break_away_angle()
    t = 0.0
    result = IvpResult()
    result.max_bit_speed = v

    def slip_rhs(_t, y, s):
        damper = y[1] - phi if relative else y[1]
        return [y[1] - phi, (-K * y[0] - c * damper - s * p.kinetic_torque) / J]

    for _ in range(max_phases):
        if t >= duration:
            break
        if v == 0.0:
            s = (1 if phi >= 0 else -1) if released else p.release_direction(x)
            released = False
            if s == 0:  # stick: x' = -phi until the stuck torque reaches the static limit
                if phi == 0.0:
                    break
                s = 1 if phi > 0 else -1

                def gap(_t, y, s=s):
                    return s * p.stuck_torque(y[0]) - p.static_torque

                gap.terminal, gap.direction = True, 1
                sol = solve_ivp(
                    lambda _t, y: [-phi],
                    (t, duration),
                    [x],
                    method=method,
                    rtol=rtol,
                    atol=atol,
                    max_step=max_step,
                    events=gap,
                )
                result.evaluations += sol.nfev
                if not sol.t_events[0].size:
                    x, t = float(sol.y[0, -1]), duration
                    break
                t, x = float(sol.t_events[0][0]), float(sol.y_events[0][0][0])
                result.break_times.append(t)
        else:
            s = 1 if v > 0 else -1
        if v == 0.0 and phi == 0.0 and slip_rhs(t, [x, v], s)[1] == 0.0:
            break  # at rest in equilibrium with a still table: nothing moves

        def stop(_t, y, s=s):
            return y[1]

        stop.terminal, stop.direction = True, -s

        def peak(_t, y, s=s):
            return slip_rhs(_t, y, s)[1]

        peak.terminal, peak.direction = False, 0
        sol = solve_ivp(
            slip_rhs,
            (t, duration),
            [x, v],
            method=method,
            rtol=rtol,
            atol=atol,
            max_step=max_step,
            events=[stop, peak],
            args=(s,),
        )
        result.evaluations += sol.nfev
        if sol.status < 0:
            raise SolverError(f"solve_ivp failed: {sol.message}")
        for tp, yp in zip(sol.t_events[1], sol.y_events[1]):
            result.peak_times.append(float(tp))
            result.peak_speeds.append(float(yp[1]))
        result.max_bit_speed = max(
            result.max_bit_speed, float(np.max(sol.y[1])), max((float(y[1]) for y in sol.y_events[1]), default=-np.inf)
        )
        if sol.t_events[0].size:
            t, x, v = float(sol.t_events[0][0]), float(sol.y_events[0][0][0]), 0.0
            result.stop_times.append(t)
        else:
            t, x, v = duration, float(sol.y[0, -1]), float(sol.y[1, -1])
    result.final_state = (x, v)
    return result


def integrate_chain(
    chain,
    friction,
    duration: float,
    initial_state=None,
    *,
    method: str = "LSODA",
    rtol: float = 1e-10,
    atol: float = 1e-10,
    max_step: float = float("inf"),
    max_phases: int = 100_000,
    inputs=None,
) -> IvpResult:
    """Integrate a chain with bit friction by solve_ivp + events (reference and baseline).

    ``inputs`` (:class:`~stickslip.physics.inputs.Inputs`, optional): time-varying table
    speed phi(t) and WOB W(t), knots or functions, evaluated directly in the right-hand
    sides and the break-away event (:func:`_integrate_chain_driven`).

    Slip: the full equations with the friction torque s T(|w_b|); terminal event on the
    bit speed reaching zero, non-terminal events on zero bit acceleration (the peaks).
    A dip of the speed through zero within one step (no sign change at the step ends) is
    caught by its minimum: a peak below zero, whose preceding zero is then found on a
    dense re-integration of that stretch.
    Stick: the bit held at rest; terminal event on |T_r| reaching the break-away limit.
    A torque-limited drive enters the right-hand side through its affine region
    (linear, or saturated at +-T_max with back-calculation; :mod:`stickslip.solvers.drive`),
    chosen at each evaluation from the drive command v (continuous, no events needed).
    The same stick/slip decisions as :func:`stickslip.solvers.events.simulate_chain`, but every
    phase is integrated numerically. A law without a static limit (``friction.law.sticks``
    False: smooth through zero) is one integration of the whole run with the law's signed
    torque, the peaks as non-terminal events.
    """
    from ..solvers.events import break_away_level, rest_direction

    if inputs is not None:
        return _integrate_chain_driven(
            chain, friction, duration, initial_state, inputs, method, rtol, atol, max_step, max_phases
        )
    m = chain.size
    bit = m + chain.bit
    regions = {0: (chain.matrices("slip", 0, 0.0), chain.matrices("stick"))}
    limit_T = chain.controller.torque_limit if chain.top.is_dof else None
    if limit_T is not None:  # a torque-limited drive: the affine region by the command v
        from ..solvers.drive import drive_functional

        v_row, v_const = drive_functional(chain)
        for r in (1, -1):
            regions[r] = (chain.matrices("slip", 0, 0.0, r), chain.matrices("stick", drive=r))

    def region(z) -> int:
        if limit_T is None:
            return 0
        v = float(v_row @ z + v_const)
        return 0 if abs(v) <= limit_T else (1 if v > 0 else -1)

    def slip_system(z):
        return regions[region(z)][0]

    def stick_rhs(_t, z):
        A_stick, b_stick = regions[region(z)][1]
        return A_stick @ z + b_stick

    row, const = chain.reaction()
    J_bit = chain.node_inertias()[chain.bit]
    limit = friction.break_away_torque
    y = np.zeros(chain.state_size) if initial_state is None else chain.full_state(initial_state)
    t = 0.0
    result = IvpResult()
    if not friction.law.sticks:
        if limit_T is not None:
            raise InputError("top.torque_limit", limit_T, "no limit with a smooth friction law in this reference")
        A_slip, b_slip = regions[0][0]
        return _integrate_smooth_chain(
            A_slip, b_slip, bit, J_bit, friction, y, duration, method, rtol, atol, max_step, result
        )
    stuck = y[bit] == 0.0
    pending = 0
    options = {"method": method, "rtol": rtol, "atol": atol, "max_step": max_step}
    for _ in range(max_phases):
        if t >= duration:
            break
        if stuck:
            y[bit] = 0.0
            start = rest_direction(chain, friction, y)
            if start:
                stuck, pending = False, start
                continue

            beyond = break_away_level(limit)  # the exact solver's event level

            def up(_t, z):
                return row @ z + const - beyond

            def down(_t, z):
                return -(row @ z + const) - beyond

            for event in (up, down):
                event.terminal, event.direction = True, 1
            sol = solve_ivp(stick_rhs, (t, duration), y, events=(up, down), **options)
            result.evaluations += sol.nfev
            if not sol.success:
                raise SolverError(sol.message)
            y, t = sol.y[:, -1].copy(), float(sol.t[-1])
            hits = [e[0] for e in sol.t_events if e.size]
            if not hits:
                break
            result.break_times.append(t)
            torque = row @ y + const
            stuck, pending = False, (1 if torque > 0 else -1)
            continue
        direction = pending or (1 if y[bit] > 0 else -1)
        pending = 0

        def rhs(_t, z, s=direction):
            A_slip, b_slip = slip_system(z)
            dz = A_slip @ z + b_slip
            dz[bit] -= s * friction.kinetic_torque(z[bit]) / J_bit
            return dz

        offset = 1e-12 * max(1.0, abs(chain.rotary_speed))  # a release starts at w_b = 0 exactly

        def stop(_t, z, s=direction):
            return s * z[bit] + offset

        def peak(_t, z, s=direction):
            return rhs(_t, z)[bit]

        t, y, stopped = _slip_phase(rhs, stop, peak, t, duration, y, bit, options, result)
        if not stopped:
            break
        result.stop_times.append(t)
        y[bit] = 0.0
        pending = rest_direction(chain, friction, y)
        stuck = pending == 0
    result.final_state = y
    return result


def _slip_phase(rhs, stop, peak, t, end, y, bit, options, result):
    """One slip phase from (t, y) by solve_ivp (``options``: method and tolerances) up to
    ``end`` at the latest: (t, y, stopped) at its end, its speed peaks appended to ``result``.

    ``stop`` (terminal, direction -1) is the bit speed in the slip direction reaching zero,
    ``peak`` (non-terminal) the bit acceleration. solve_ivp sees an event only as a sign
    change between its steps, so a dip of the speed through zero shorter than a step is
    missed; the speed minimum (a peak event) below zero gives it away: the stop is the
    speed's zero before that minimum, root-found on a dense re-integration of that stretch.
    """
    stop.terminal, stop.direction = True, -1
    sol = solve_ivp(rhs, (t, end), y, events=(stop, peak), **options)
    result.evaluations += sol.nfev
    if not sol.success:
        raise SolverError(sol.message)
    peak_times, peak_states = list(sol.t_events[1]), list(sol.y_events[1])
    t_slip, y_slip = t, y
    y, t = sol.y[:, -1].copy(), float(sol.t[-1])
    stopped = bool(sol.t_events[0].size)
    dip = next((i for i, z in enumerate(peak_states) if stop(0.0, z) < 0.0), None)
    if dip is not None:
        t_lo, y_lo = (peak_times[dip - 1], peak_states[dip - 1]) if dip else (t_slip, y_slip)
        fine = solve_ivp(rhs, (t_lo, peak_times[dip]), y_lo, dense_output=True, **options)
        result.evaluations += fine.nfev
        t = brentq(lambda time: stop(time, fine.sol(time)), t_lo, peak_times[dip], xtol=1e-14, rtol=1e-15)
        y = fine.sol(t)
        peak_times, peak_states = peak_times[:dip], peak_states[:dip]
        stopped = True
    result.peak_times += peak_times
    result.peak_speeds += [float(z[bit]) for z in peak_states]
    return t, y, stopped


def _integrate_smooth_chain(A, b, bit, J_bit, friction, y, duration, method, rtol, atol, max_step, result):
    """Whole run of a chain with a smooth friction law (no sticking) by one solve_ivp."""
    law, normal = friction.law, friction.normal_torque

    def rhs(_t, z):
        dz = A @ z + b
        dz[bit] -= float(law.torque(z[bit], normal)) / J_bit
        return dz

    def peak(_t, z):
        return rhs(_t, z)[bit]

    sol = solve_ivp(rhs, (0.0, duration), y, method=method, rtol=rtol, atol=atol, max_step=max_step, events=(peak,))
    result.evaluations += sol.nfev
    if not sol.success:
        raise SolverError(sol.message)
    result.peak_times = list(sol.t_events[0])
    result.peak_speeds = [float(z[bit]) for z in sol.y_events[0]]
    result.final_state = sol.y[:, -1].copy()
    return result


def _integrate_chain_driven(chain, friction, duration, initial_state, inputs, method, rtol, atol, max_step, max_phases):
    """:func:`integrate_chain` under time-varying inputs: y' = A y + b_0 + phi(t) b_phi with
    the state relative to Phi(t) (:mod:`stickslip.solvers.driven`), the friction torque
    s mu(|w_b|) W(t) R_bar and the break-away event |T_r(t)| = mu_b W(t) R_bar. Every
    solve_ivp call stops at the knots of piecewise-linear inputs (where the right-hand
    side has a kink or a step); a function input is integrated as it is."""
    import dataclasses

    from ..solvers.events import BitFriction, break_away_level, rest_direction

    m = chain.size
    bit = m + chain.bit
    still = dataclasses.replace(chain, rotary_speed=0.0)
    moving = dataclasses.replace(chain, rotary_speed=1.0)
    A_slip, b0_slip = still.matrices("slip", 0, 0.0)
    bphi_slip = moving.matrices("slip", 0, 0.0)[1] - b0_slip
    A_stick, b0_stick = still.matrices("stick")
    bphi_stick = moving.matrices("stick")[1] - b0_stick
    row, unit = moving.reaction()
    J_bit = chain.node_inertias()[chain.bit]
    law = friction.law
    mu_break = max(law.mu_static, float(law.coefficient(0.0)))

    def phi(s):
        return float(inputs.speed(s, chain.rotary_speed))

    def normal(s):
        return float(inputs.normal_torque(s, friction.normal_torque))

    def rest(s, z):
        return rest_direction(dataclasses.replace(chain, rotary_speed=phi(s)), BitFriction(law, normal(s)), z)

    knots = inputs.breakpoints(0.0, duration) if inputs.piecewise_linear else np.empty(0)
    y = np.zeros(chain.state_size) if initial_state is None else chain.full_state(initial_state)
    t = 0.0
    result = IvpResult()
    stuck = y[bit] == 0.0
    pending = 0
    options = {"method": method, "rtol": rtol, "atol": atol, "max_step": max_step}
    for _ in range(max_phases):
        if t >= duration:
            break
        i = np.searchsorted(knots, t, side="right")
        end = float(knots[i]) if i < len(knots) else duration
        if stuck:
            y[bit] = 0.0
            start = rest(t, y)
            if start:
                stuck, pending = False, start
                continue

            def up(s, z):
                return row @ z + unit * phi(s) - break_away_level(mu_break * normal(s))

            def down(s, z):
                return -(row @ z + unit * phi(s)) - break_away_level(mu_break * normal(s))

            for event in (up, down):
                event.terminal, event.direction = True, 1
            sol = solve_ivp(
                lambda s, z: A_stick @ z + b0_stick + phi(s) * bphi_stick, (t, end), y, events=(up, down), **options
            )
            result.evaluations += sol.nfev
            if not sol.success:
                raise SolverError(sol.message)
            y, t = sol.y[:, -1].copy(), float(sol.t[-1])
            if not any(e.size for e in sol.t_events):
                t = end  # a knot (or the end): still stuck, re-tested with the new inputs
                continue
            result.break_times.append(t)
            torque = row @ y + unit * phi(t)
            stuck, pending = False, (1 if torque > 0 else -1)
            continue
        direction = pending or (1 if y[bit] > 0 else -1)
        pending = 0

        def rhs(s, z, d=direction):
            dz = A_slip @ z + b0_slip + phi(s) * bphi_slip
            dz[bit] -= d * normal(s) * law.coefficient(z[bit]) / J_bit
            return dz

        offset = 1e-12 * max(1.0, abs(phi(t)))

        def stop(_s, z, d=direction):
            return d * z[bit] + offset

        def peak(s, z):
            return rhs(s, z)[bit]

        t, y, stopped = _slip_phase(rhs, stop, peak, t, end, y, bit, options, result)
        if not stopped:
            t = end
            pending = direction  # a knot: slip on with the next segment's inputs
            continue
        result.stop_times.append(t)
        y[bit] = 0.0
        pending = rest(t, y)
        stuck = pending == 0
    result.final_state = y
    return result
