"""Exact event-driven solution of the 1-DOF stick-slip pendulum.

Each slip phase is the closed-form damped oscillation of :mod:`stickslip.physics.oscillator`
(any damping ratio); each stick phase is linear in time. The slip->stick time (bit speed
reaches zero) is bracketed between consecutive extrema of the bit speed, which are
known exactly from the closed form, so each bracket holds at most one root; the root is
then polished by Brent's method to ~1e-14 s. The stick->slip time is the root of a linear
equation. The accuracy is therefore set by the root tolerance, never by a time step.

A stuck bit that breaks away always starts from the same state (eq. 9), so once the
motion is periodic the slip phases repeat exactly; the solver memoises slip phases by
their start state and re-uses them, which is exact, not an approximation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, SolverError, require_finite, require_positive
from ..systems.pendulum import Pendulum
from .phases import SampledRun, sample_times
from .progress import check_deadline

ROOT_XTOL = 1e-14  # absolute tolerance on event times within a phase [s]
_BATCH = 64  # bit-speed extrema examined per batch


def uniform_grid(duration: float, step: float, field: str = "dt") -> np.ndarray:
    """Uniform time grid over [0, duration] with spacing at most ``step`` [s] (at most
    2e7 samples; ``field`` names the input in the error)."""
    step = require_positive(field, step)
    count = int(math.ceil(duration / step)) + 1
    if count > 20_000_001:
        raise InputError(field, step, f"a step giving at most 2e7 samples over {duration} s")
    return np.linspace(0.0, duration, count)


@dataclass(frozen=True)
class InitialState:
    """State of the bit at t = 0 (table angle 0).

    Parameters
    ----------
    relative_angle : float
        th_Br(0) = th_B(0) [rad]; negative when the bit lags the table.
    bit_speed : float
        th_B'(0) [rad/s], any sign.
    """

    relative_angle: float
    bit_speed: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "relative_angle", require_finite("initial relative_angle", self.relative_angle))
        object.__setattr__(self, "bit_speed", require_finite("initial bit_speed", self.bit_speed))


@dataclass(frozen=True)
class Phase:
    """One stick or slip phase.

    ``kind`` is ``"slip"`` or ``"stick"``; ``direction`` the sign of the bit speed in
    slip (0 in stick); ``relative_angle``/``bit_speed`` the state at ``start`` [rad,
    rad/s]; ``outcome`` says how the phase ended: ``"stop"`` (bit speed reached 0),
    ``"break-away"`` (stick ended), ``"settles"`` (proved never to stop: slip to the end),
    ``"stuck"`` (proved never to break away) or ``"horizon"`` (run ended first).
    """

    kind: str
    start: float
    end: float
    relative_angle: float
    bit_speed: float
    direction: int
    outcome: str

    @property
    def duration(self) -> float:
        """end - start [s]."""
        return self.end - self.start


@dataclass
class Solution(SampledRun):
    """Piecewise exact solution: the phases plus evaluation on any time grid."""

    pendulum: Pendulum
    duration: float
    initial_state: InitialState
    phases: list[Phase] = field(default_factory=list)

    # -- evaluation ------------------------------------------------------------------
    def time_grid(self, step: float | None = None) -> np.ndarray:
        """Uniform grid over [0, duration]; default step min(5 ms, T_n / 200) [s]."""
        if step is None:
            step = min(0.005, 2.0 * math.pi / self.pendulum.natural_frequency / 200.0)
        return uniform_grid(self.duration, step)

    def phase_state(self, phase: Phase, t):
        """Exact (relative angle [rad], bit speed [rad/s]) at times t inside ``phase``."""
        p = self.pendulum
        tau = np.asarray(t, dtype=float) - phase.start
        if phase.kind == "stick":
            return phase.relative_angle - p.rotary_speed * tau, np.zeros_like(tau)
        x_eq = p.slip_equilibrium(phase.direction)
        z, dz = p.oscillator.response(phase.relative_angle - x_eq, phase.bit_speed - p.rotary_speed, tau)
        return x_eq + z, p.rotary_speed + dz

    def sample(self, t) -> dict[str, np.ndarray]:
        """Evaluate the closed form on the time grid ``t`` [s] (no interpolation).

        Returns the arrays of :data:`~stickslip.solvers.phases.SAMPLE_UNITS`: ``time`` [s],
        ``table_angle``, ``bit_angle``, ``relative_angle`` [rad], ``table_speed``,
        ``bit_speed``, ``relative_speed`` [rad/s], ``driving_torque`` (string spring torque
        on the bit, -K th_Br, positive forward), ``damping_torque``, ``friction_torque``
        (positive when it opposes forward rotation), ``top_torque`` (spring plus a damper
        that acts across the string, the same all along the massless spring) [N m], and
        ``stuck`` (bool).
        """
        p = self.pendulum
        t = sample_times(t)
        if t.ndim != 1:
            raise InputError("t", t.shape, "a one-dimensional time grid")
        if t.size and (t.min() < 0.0 or t.max() > self.duration * (1 + 1e-12)):
            raise InputError("t", (float(t.min()), float(t.max())), f"times within [0, {self.duration}] s")
        starts = np.array([ph.start for ph in self.phases])
        index = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self.phases) - 1)
        stuck = np.array([ph.kind == "stick" for ph in self.phases])[index]
        directions = np.array([ph.direction for ph in self.phases])[index]
        x_start = np.array([ph.relative_angle for ph in self.phases])[index]
        v_start = np.array([ph.bit_speed for ph in self.phases])[index]
        tau = t - starts[index]
        # all phases at once: stick is linear, slip the closed form about its centre
        x_eq = np.where(stuck, 0.0, p.slip_equilibrium(directions))
        z, dz = p.oscillator.response(x_start - x_eq, v_start - p.rotary_speed, tau)
        x = np.where(stuck, x_start - p.rotary_speed * tau, x_eq + z)
        v = np.where(stuck, 0.0, p.rotary_speed + dz)
        spring = -p.stiffness * x
        relative_speed = v - p.rotary_speed
        damper_speed = relative_speed if p.damping_model.slip_relative else v
        damping = np.where(stuck, p.stick_damping * p.rotary_speed, -p.damping * damper_speed)
        friction = np.where(stuck, spring + damping, directions * p.kinetic_torque)
        table = p.rotary_speed * t
        return {
            "time": t,
            "table_angle": table,
            "table_speed": np.full_like(t, p.rotary_speed),
            "bit_angle": table + x,
            "bit_speed": v,
            "relative_angle": x,
            "relative_speed": relative_speed,
            "driving_torque": spring,
            "damping_torque": damping,
            "friction_torque": friction,
            "top_torque": spring + damping if p.damping_model.slip_relative else spring,
            "stuck": stuck,
        }

    def bit_speed_extrema(self, phase: Phase, t_from: float | None = None) -> tuple[float, float]:
        """Exact (min, max) bit speed over ``phase`` (from ``t_from`` on, if given) [rad/s].

        Evaluated at the phase ends and at the zeros of the bit acceleration, which the
        closed form gives exactly.
        """
        if phase.kind == "stick":
            return 0.0, 0.0
        start = phase.start if t_from is None else max(phase.start, t_from)
        p = self.pendulum
        osc = p.oscillator
        x0, v0 = (float(q) for q in self.phase_state(phase, start))
        if start == phase.start:
            x0, v0 = phase.relative_angle, phase.bit_speed
        z0, dz0 = x0 - p.slip_equilibrium(phase.direction), v0 - p.rotary_speed
        span = phase.end - start
        count = int(span * osc.damped_frequency / math.pi) + 3
        times = np.concatenate(([0.0, span], osc.speed_extremum_times(z0, dz0, span, limit=count)))
        speeds = p.rotary_speed + osc.response(z0, dz0, times)[1]
        speeds[0] = v0
        if phase.outcome == "stop":
            speeds[1] = 0.0  # exact at a stop; the closed form gives it to ~1e-15
        return float(speeds.min()), float(speeds.max())

    def speed_range(self, t_from: float = 0.0) -> tuple[float, float]:
        """Exact (min, max) bit speed [rad/s] from ``t_from`` to the end of the run."""
        ranges = [self.bit_speed_extrema(ph, t_from) for ph in self.phases if ph.end >= t_from]
        return min(r[0] for r in ranges), max(r[1] for r in ranges)

    # -- events ------------------------------------------------------------------------
    def break_away_indices(self) -> list[int]:
        """Indices of the slip phases that start from rest: after a stick, or at t = 0."""
        phases = self.phases
        return [
            k
            for k, ph in enumerate(phases)
            if ph.kind == "slip" and ph.bit_speed == 0.0 and (k == 0 or phases[k - 1].kind == "stick")
        ]

    @property
    def break_away_times(self) -> np.ndarray:
        """Times [s] at which a bit at rest starts to slip (t = 0 if released then)."""
        return np.array([self.phases[k].start for k in self.break_away_indices()])

    @property
    def stop_times(self) -> np.ndarray:
        """Times [s] at which the slipping bit's speed reaches zero."""
        return np.array([ph.end for ph in self.phases if ph.kind == "slip" and ph.outcome == "stop"])


def _first_stop(pendulum: Pendulum, z0: float, dz0: float, horizon: float) -> tuple[float | None, bool]:
    """First tau in (0, horizon] where the bit speed phi + z'(tau) is zero.

    Returns (tau, proved): tau is None when there is no stop within the horizon;
    ``proved`` is True when the closed form shows there is none at any later time either.
    """
    osc = pendulum.oscillator
    phi = pendulum.rotary_speed

    def speed(tau: float) -> float:
        return phi + float(osc.response(z0, dz0, tau)[1])

    cap, proved = horizon, False
    if phi == 0.0 and osc.regime != "underdamped":
        # the stops are the zeros of z' itself: at most one, in closed form
        later = osc.zeros(dz0, osc.acceleration(z0, dz0), math.inf, limit=2)
        if later.size and later[0] <= horizon:
            return float(later[0]), False
        return None, later.size == 0
    if phi != 0.0:
        bound, rate = osc.amplitude_bound(dz0, osc.acceleration(z0, dz0))
        if bound < abs(phi):
            return None, True
        if rate > 0.0:
            envelope_time = math.log(bound / abs(phi)) / rate
            if envelope_time < horizon:
                cap, proved = envelope_time, True
    if phi != 0.0 and osc.regime == "underdamped":
        # the speed's deviation z' is a decaying sinusoid: its extrema come every pi/omega_d
        # with non-increasing magnitudes, so if neither of the first two extrema (one of
        # each sign) reaches -phi, no later one does. Three extrema bound the search: O(1)
        # work per slip phase however stiff and lightly damped the string (the extrema
        # scan once took omega_n * T / pi steps for a zeta ~ 1e-4 string)
        span = 3.0 * math.pi / osc.damped_frequency
        if span < cap:
            cap, proved = span, True
    origin, v_origin = 0.0, phi + dz0
    z_o, dz_o = z0, dz0
    # from rest, leave the starting zero first: skip intervals that start within round-off
    # of zero speed (a release with zero initial acceleration, e.g. friction rising with
    # speed, has its first extremum at t ~ 0, where the speed's sign is round-off)
    leaving = v_origin == 0.0
    noise = 64 * np.finfo(float).eps * (abs(phi) + abs(dz0) + abs(z0) * pendulum.natural_frequency)
    while True:
        extrema = osc.speed_extremum_times(z_o, dz_o, cap - origin, limit=_BATCH) + origin
        last_batch = len(extrema) < _BATCH
        points = np.concatenate(([origin], extrema, [cap] if last_batch else []))
        _, dz = osc.response(z0, dz0, points)
        speeds = phi + dz
        speeds[0] = v_origin
        for i in range(len(points) - 1):
            a, b = speeds[i], speeds[i + 1]
            if leaving:
                if abs(a) <= noise:
                    continue
                leaving = False
            if b == 0.0:
                return float(points[i + 1]), False
            if a * b < 0.0:
                from scipy.optimize import brentq  # here, not at import: a fast start for the CLI

                return brentq(speed, points[i], points[i + 1], xtol=ROOT_XTOL, rtol=4 * np.finfo(float).eps), False
        if last_batch:
            return None, proved
        origin, v_origin = float(points[-1]), float(speeds[-1])
        z_o, dz_o = (float(q) for q in osc.response(z0, dz0, origin))


def _stick_duration(pendulum: Pendulum, relative_angle: float) -> tuple[float, float]:
    """(duration [s], relative angle at break-away [rad]) of a stick phase; inf if never."""
    phi = pendulum.rotary_speed
    if phi == 0.0:
        return math.inf, relative_angle
    x_break = pendulum.break_away_angle()
    tau = (relative_angle - x_break) / phi
    if tau <= 0.0:
        return 0.0, relative_angle
    return tau, x_break


def simulate(
    pendulum: Pendulum,
    duration: float,
    initial_state: InitialState | None = None,
    *,
    max_phases: int = 2_000_000,
) -> Solution:
    """Solve the stick-slip pendulum exactly over [0, duration].

    Parameters
    ----------
    pendulum : Pendulum
        The system (J, K, c, table speed, friction torques, damping variant).
    duration : float
        Simulated time [s], > 0.
    initial_state : InitialState, optional
        Default: the paper's release from break-away at t = 0 (eq. 9), bit at rest
        wound up to the static limit.
    max_phases : int
        Safety limit on the number of stick/slip phases.

    Returns
    -------
    Solution
    """
    duration = require_positive("duration", duration)
    if initial_state is None:
        initial_state = InitialState(pendulum.break_away_angle(), 0.0)
    solution = Solution(pendulum, duration, initial_state)
    phases = solution.phases
    phi = pendulum.rotary_speed
    t, x, v = 0.0, initial_state.relative_angle, initial_state.bit_speed
    released = initial_state.bit_speed == 0.0 and initial_state.relative_angle == pendulum.break_away_angle()
    memo: dict[tuple[float, float, int], tuple[float | None, bool, float]] = {}  # slip phases from rest
    seen: dict[tuple[float, float, int], tuple[float, int]] = {}  # (t, phases) where each began
    zero_run = 0
    while t < duration:
        if len(phases) & 4095 == 4095:
            check_deadline()
        if len(phases) >= max_phases:
            raise SolverError(
                f"more than max_phases = {max_phases} phases before t = {duration} s; "
                "increase max_phases or shorten the duration"
            )
        if v == 0.0:
            direction = 1 if released and phi >= 0 else (-1 if released else pendulum.release_direction(x))
            released = False
            if direction == 0:
                tau, x_break = _stick_duration(pendulum, x)
                end = min(t + tau, duration)
                if end >= duration:
                    outcome = "stuck" if math.isinf(tau) else "horizon"
                    phases.append(Phase("stick", t, duration, x, 0.0, 0, outcome))
                    break
                if tau > 0.0:
                    phases.append(Phase("stick", t, end, x, 0.0, 0, "break-away"))
                    zero_run = 0
                else:
                    zero_run += 1
                    if zero_run > 1000:
                        raise SolverError(
                            f"zero-length stick/slip phases repeat at t = {t} s "
                            "(degenerate parameters: check friction and damping)"
                        )
                t, x = end, x_break
                direction = 1 if phi > 0 else -1
        else:
            direction = 1 if v > 0 else -1
        # slip phase from (t, x, v) in `direction`
        x_eq = pendulum.slip_equilibrium(direction)
        z0, dz0 = x - x_eq, v - phi
        key = (x, v, direction)
        cached = memo.get(key)
        if cached is not None and (cached[0] is not None and cached[0] <= duration - t):
            tau, proved, x_stop = cached
            if key in seen:  # the cycle repeats exactly: the phases the run needs are known now
                t0, n0 = seen.pop(key)
                needed = len(phases) + (duration - t) / (t - t0) * (len(phases) - n0)
                if needed > max_phases:
                    raise SolverError(
                        f"more than max_phases = {max_phases} phases before t = {duration} s "
                        f"(the cycle repeats every {t - t0:.6g} s in {len(phases) - n0} phases: "
                        f"about {needed:.3g} phases); increase max_phases or shorten the duration"
                    )
        else:
            tau, proved = _first_stop(pendulum, z0, dz0, duration - t)
            x_stop = x_eq + float(pendulum.oscillator.response(z0, dz0, tau)[0]) if tau is not None else math.nan
            if v == 0.0 and tau is not None:
                memo[key] = (tau, proved, x_stop)
                seen[key] = (t, len(phases))
        if tau is None:
            phases.append(Phase("slip", t, duration, x, v, direction, "settles" if proved else "horizon"))
            break
        phases.append(Phase("slip", t, t + tau, x, v, direction, "stop"))
        t, x, v = t + tau, x_stop, 0.0
    return solution
