"""Model-independent outcome of a run: regime, cycle durations, peaks, severity.

Works on any run that has ``phases`` (with ``kind``, ``start``, ``end``, ``outcome``)
and ``sample(t)`` -- the exact pendulum, the chain solver and the distributed model --
so that models can be compared on equal terms. Definitions (SI):

* the *window* is the second half of the run (after the transient);
* ``stick_slip``: the bit sticks at least once in the window and slips again (or the run
  ends stuck after a cycle); ``regime`` is ``stick-slip``, ``stuck`` (never slips in the
  window), ``steady`` (no sticking and bit-speed swing below 5 % of |phi|) or
  ``oscillating`` (torsional vibration without sticking);
* ``period``: mean time between break-aways in the window; ``slip_duration`` /
  ``stick_duration``: of the last complete break-away-to-break-away cycle;
* ``stick_fraction``: time stuck / window length;
* ``max_bit_speed`` / ``min_bit_speed``: over the window, from samples at most
  T_1 / 400 apart (T_1 the first natural period) -- relative error below ~3e-5 of the
  swing for a smooth peak; ``severity`` = (max - min) / (2 |phi|) over the window;
* ``peak_bit_speed``: the highest speed in the table's direction over the window
  (= ``max_bit_speed`` for forward rotation, ``-min_bit_speed`` in reverse);
  ``speed_ratio`` = peak / |phi|.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

#: The regimes, one vocabulary for every summary, map and record (codes = positions, the
#: CF flag_values of map datasets): ``steady`` (no sticking, bit-speed swing below
#: STEADY_SWING |phi|), ``oscillating`` (torsional vibration without sticking),
#: ``stick-slip`` (the bit sticks and slips again), ``stuck`` (it never slips in the
#: window), ``undetermined`` (the exact pendulum's run ended before the motion settled or
#: repeated: lengthen the run).
REGIMES = ("steady", "oscillating", "stick-slip", "stuck", "undetermined")

#: The window: the last half of a run (after the transient).
WINDOW_FRACTION = 0.5
#: Largest bit-speed swing, as a fraction of |phi|, of a ``steady`` regime.
STEADY_SWING = 0.05


@dataclass(frozen=True)
class RunSummary:
    """Outcome of one run of any model (module doc)."""

    regime: str
    stick_slip: bool
    period: float | None
    slip_duration: float | None
    stick_duration: float | None
    stick_fraction: float
    cycles: int
    max_bit_speed: float
    min_bit_speed: float
    peak_bit_speed: float
    speed_ratio: float | None
    severity: float | None
    window_start: float

    def to_dict(self) -> dict:
        """Plain dict."""
        return asdict(self)


def summarise(run, rotary_speed: float, first_period: float, window_fraction: float = WINDOW_FRACTION) -> RunSummary:
    """Summarise ``run`` (module doc); ``first_period`` [s] sets the sampling density."""
    duration = run.duration
    t_w = duration * (1.0 - window_fraction)
    phases = run.phases
    in_window = [ph for ph in phases if ph.end > t_w]
    sticks = [ph for ph in in_window if ph.kind == "stick" and ph.end - ph.start > 0]
    breaks = [ph.end for ph in phases if ph.kind == "stick" and ph.outcome == "break-away" and ph.end >= t_w]
    stuck_time = sum(min(ph.end, duration) - max(ph.start, t_w) for ph in sticks)
    window = duration - t_w
    if sticks and (breaks or any(ph.kind == "slip" for ph in in_window)) and stuck_time < window:
        regime = "stick-slip"
    elif sticks and stuck_time >= window * (1 - 1e-12):
        regime = "stuck"
    else:
        regime = "unknown"
    step = min(first_period / 400.0, window / 2000.0)
    t = np.linspace(t_w, duration, int(math.ceil(window / step)) + 1)
    speed = np.asarray(run.sample(t)["bit_speed"], dtype=float)
    high, low = float(speed.max()), float(speed.min())
    phi = abs(rotary_speed)
    forward = rotary_speed >= 0.0
    if phi == 0.0:  # no prescribed speed (motor drive): scale by the mean bit speed
        mean = float(np.mean(speed))
        phi, forward = abs(mean), mean >= 0.0
    peak = high if forward else -low
    if regime == "unknown":
        regime = "steady" if phi > 0 and (high - low) < STEADY_SWING * phi else "oscillating"
        if phi == 0 and high - low == 0:
            regime = "steady"
    period = slip_d = stick_d = None
    if len(breaks) >= 2:
        period = (breaks[-1] - breaks[0]) / (len(breaks) - 1)
        i0 = next(k for k, ph in enumerate(phases) if ph.kind == "stick" and ph.end == breaks[-2])
        i1 = next(k for k, ph in enumerate(phases) if ph.kind == "stick" and ph.end == breaks[-1])
        cycle = phases[i0 + 1 : i1 + 1]
        slip_d = sum(ph.end - ph.start for ph in cycle if ph.kind != "stick")
        stick_d = sum(ph.end - ph.start for ph in cycle if ph.kind == "stick")
    return RunSummary(
        regime=regime,
        stick_slip=regime == "stick-slip",
        period=period,
        slip_duration=slip_d,
        stick_duration=stick_d,
        stick_fraction=stuck_time / window if window > 0 else 0.0,
        cycles=len(breaks),
        max_bit_speed=high,
        min_bit_speed=low,
        peak_bit_speed=peak,
        speed_ratio=peak / phi if phi > 0 else None,
        severity=(high - low) / (2.0 * phi) if phi > 0 else None,
        window_start=t_w,
    )
