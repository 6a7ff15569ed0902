"""Analysis of an exact solution: regime, phase durations, peak speed, severity, eqs. 10-14.

Definitions (all SI):

* ``regime``: ``"stick-slip"`` (the bit stops again after its last break-away: the cycle
  repeats, since every break-away starts from the same state), ``"steady"`` (the last slip
  phase is proved never to stop: the bit settles to the table speed), ``"stuck"`` (the
  bit is proved never to break away: phi = 0), ``"undetermined"`` (the run ended first;
  lengthen ``duration``).
* slip/stick durations and period: of the last complete cycle (break-away to break-away).
* ``max_bit_speed``: highest bit speed over the whole run (exact, from the closed form).
* ``severity``: (w_max - w_min) / (2 |phi|) over the last complete cycle under stick-slip,
  otherwise over the last 2 pi / omega_d (2 pi / omega_n if not underdamped) of the run.
* ``steady_lag``: phi t - th_B in steady rotation, T_k/K_D (+ c phi/K_D for absolute
  damping) [rad]; None under stick-slip.
* slip coefficients: th_Br = A e^{-sigma t} sin(omega_d t + psi) + offset over the
  slip phase after a break-away, t from the break-away (eqs. 6-8, 10-14), psi from the
  arctan of eq. 8 (principal value), which is the paper's convention (A < 0).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..solvers.closed_form import Phase, Solution


@dataclass(frozen=True)
class SlipCoefficients:
    """th_Br = amplitude e^{-decay_rate t} sin(damped_frequency t + phase) + offset.

    amplitude [rad], phase [rad], decay_rate [1/s], damped_frequency [rad/s],
    offset [rad]. For a critically/over-damped string amplitude, phase and
    damped_frequency are None (the slip phase is not oscillatory).
    """

    amplitude: float | None
    phase: float | None
    decay_rate: float
    damped_frequency: float | None
    offset: float


def slip_coefficients(solution: Solution, phase: Phase) -> SlipCoefficients:
    """Closed-form coefficients of a slip phase (eqs. 6-8; eqs. 10-14 for Table 1)."""
    p = solution.pendulum
    offset = p.slip_equilibrium(phase.direction)
    z0 = phase.relative_angle - offset
    dz0 = phase.bit_speed - p.rotary_speed
    sigma, wd = p.decay_rate, p.damped_frequency
    if wd == 0.0:
        return SlipCoefficients(None, None, sigma, None, offset)
    cos_part = (dz0 + sigma * z0) / wd  # A cos(psi)
    if cos_part == 0.0:
        psi = math.copysign(math.pi / 2, z0)
    else:
        psi = math.atan(z0 / cos_part)  # eq. 8, principal value
    amplitude = z0 / math.sin(psi) if psi != 0.0 else cos_part
    return SlipCoefficients(amplitude, psi, sigma, wd, offset)


@dataclass(frozen=True)
class Summary:
    """Outcome of one simulation; see the module docstring for the definitions."""

    regime: str
    stick_slip: bool
    slip_duration: float | None
    stick_duration: float | None
    period: float | None
    first_stop_time: float | None
    first_stop_relative_angle: float | None
    max_bit_speed: float
    min_bit_speed: float
    limit_cycle_max_bit_speed: float | None
    speed_ratio: float | None
    severity: float | None
    steady_lag: float | None
    steady_relative_angle: float | None
    cycles: int
    slip_coefficients: SlipCoefficients | None

    def to_dict(self) -> dict:
        """Plain dict (SI values), nested slip coefficients as a dict."""
        return asdict(self)


def limit_cycle(solution: Solution, points: int = 2001) -> dict[str, np.ndarray] | None:
    """Sampled last complete stick-slip cycle (phase-plane loop of Figs. 10-11), or None.

    Returns :meth:`Solution.sample` series on ``points`` times from the next-to-last to
    the last break-away.
    """
    starts = solution.break_away_indices()
    if len(starts) < 2:
        return None
    t0, t1 = solution.phases[starts[-2]].start, solution.phases[starts[-1]].start
    return solution.sample(np.linspace(t0, t1, points))


def analyse(solution: Solution) -> Summary:
    """Summarise a :class:`~stickslip.solvers.closed_form.Solution` (exact event data, no sampling)."""
    p = solution.pendulum
    phases = solution.phases
    phi = abs(p.rotary_speed)
    last = phases[-1]
    starts = solution.break_away_indices()
    if last.kind == "stick" and last.outcome == "stuck":
        regime = "stuck"
    elif last.kind == "slip" and last.outcome == "settles":
        # with the table at rest the bit creeps to rest at |torque| = T_k <= T_s: stuck
        regime = "steady" if p.rotary_speed != 0.0 else "stuck"
    elif any(phases[k].outcome == "stop" for k in starts):
        regime = "stick-slip"  # break-away always starts from one state: it repeats
    else:
        regime = "undetermined"
    memo: dict = {}  # periodic motion repeats identical phases: evaluate each shape once
    extrema = []
    for ph in phases:
        key = (ph.kind, ph.relative_angle, ph.bit_speed, ph.direction, ph.end - ph.start, ph.outcome)
        if key not in memo:
            memo[key] = solution.bit_speed_extrema(ph)
        extrema.append(memo[key])
    min_speed, max_speed = min(e[0] for e in extrema), max(e[1] for e in extrema)

    slip_d = stick_d = period = cycle_max = None
    severity = None
    if regime == "stick-slip" and len(starts) >= 2:
        i, j = starts[-2], starts[-1]  # the last complete break-away-to-break-away cycle
        slip_d = sum(ph.duration for ph in phases[i:j] if ph.kind == "slip")
        stick_d = sum(ph.duration for ph in phases[i:j] if ph.kind == "stick")
        period = phases[j].start - phases[i].start
        cycle_max = max(e[1] for e in extrema[i:j])
        cycle_min = min(e[0] for e in extrema[i:j])
        if phi > 0:
            severity = (cycle_max - cycle_min) / (2.0 * phi)
    elif phi > 0:
        frequency = p.damped_frequency or p.natural_frequency
        window_start = max(0.0, solution.duration - 2.0 * math.pi / frequency)
        low, high = solution.speed_range(window_start)
        severity = (high - low) / (2.0 * phi)

    stops = [ph for ph in phases if ph.kind == "slip" and ph.outcome == "stop"]
    first_stop_time = stops[0].end if stops else None
    first_stop_angle = None
    if stops:
        first_stop_angle = float(solution.phase_state(stops[0], stops[0].end)[0])
    steady_angle = p.steady_relative_angle() if regime == "steady" else None
    steady_lag = None if steady_angle is None else -math.copysign(1.0, p.rotary_speed) * steady_angle
    coefficients = None
    if starts:
        coefficients = slip_coefficients(solution, phases[starts[-1]])
    elif phases[0].kind == "slip":
        coefficients = slip_coefficients(solution, phases[0])
    return Summary(
        regime=regime,
        stick_slip=regime == "stick-slip",
        slip_duration=slip_d,
        stick_duration=stick_d,
        period=period,
        first_stop_time=first_stop_time,
        first_stop_relative_angle=first_stop_angle,
        max_bit_speed=max_speed,
        min_bit_speed=min_speed,
        limit_cycle_max_bit_speed=cycle_max,
        speed_ratio=max_speed / phi if phi > 0 else None,
        severity=severity,
        steady_lag=steady_lag,
        steady_relative_angle=steady_angle,
        cycles=max(0, len(starts) - 1),
        slip_coefficients=coefficients,
    )
