"""The outcome of a run: one definition for every model, friction law, top drive and start.

Works on any run that has ``phases`` (``kind`` stick/slip/smooth, ``start``, ``end``,
``outcome``), ``duration`` and ``sample(t)`` -- the exact pendulum, the chain solver and the
distributed model -- so that models can be compared on equal terms. Every summary, map,
sweep, Monte Carlo point and ``critical`` uses these rules (SI units):

* the **reference speed** phi_ref: the table speed |phi| under a prescribed speed or a
  speed controller; for a constant motor torque the drive's steady operating speed (the
  speed at which motor torque balances damping and bit friction,
  :func:`stickslip.analysis.cycle.operating_speed`).
* the **stick-slip criterion**: the bit is *stopped* where it is stuck -- a true stick
  phase of nonzero length when the run resolves sticking (a law with static friction:
  event solver, wave model) -- and, for a law that cannot hold the bit (regularised, smooth
  through zero), where its speed in the table's direction is at most
  ``STICK_SPEED_FRACTION`` x phi_ref (5 %). A *stick episode* is a stick phase, or a
  maximal interval below the threshold; it ends at a *release*: the exact break-away, or
  the (interpolated) up-crossing of the threshold. 5 % of table speed is the usual field threshold for "the bit is
  practically stopped" in downhole-rpm stick-slip detection (downhole rpm below a few rpm
  at 60-150 rpm surface speed); it labels a regularised (tanh) law that slows the bit to
  1.4 % of table speed as stick-slip. A law that can stick is judged by its stick phases
  only: a Coulomb bit that dips without sticking is on a decaying transient, not on a
  cycle, and the exact Coulomb onset is unchanged.
* the **window** is the second half of the run; the summary describes it.
* the **fundamental cycle** is found by recurrence, not by mean break-away spacing: the
  intervals between successive releases in the window are grouped in blocks of p
  releases (p = 1 .. ``MAX_RECURRENCE``); the smallest p whose last block repeats the one
  before (each interval, and the block's peak speed, to ``RECURRENCE_RTOL`` of the block's
  period plus twice the sampling step) is the number of releases per cycle (sub-sticks
  are inside the cycle, they do not shorten it). ``period`` is the length of the last
  block; ``stick_duration`` the held time in that same block (stick phases; for a law
  without sticking, the low time), ``slip_duration`` = period - stick: they add up.
* **regimes** (:data:`REGIMES`):

  - ``stuck``: the bit is held to the end of the run -- proved by the solver (a stick
    phase that can never break away), for the whole window, or without any release
    before (one slip, then stuck to the end, is ``stuck``).
  - ``stick-slip``: stick episodes in the window with a recurrent cycle (or fewer than
    two complete intervals between releases in the window, which cannot be tested:
    ``recurrence`` is then None; lengthen the run to test it), sticking up to the end.
  - ``transient``: stick-slip that is not a regime -- it stopped (the bit ran free for
    longer than twice the longest cycle seen, or the solver proved it settles) after
    ``lifetime`` seconds (the last release), or it never repeats (no recurrence with p up
    to MAX_RECURRENCE although the window holds enough releases: a chaotic transient still
    running at the end, lifetime > duration). A run whose stick-slip ended before the
    window is ``steady``/``oscillating`` with that ``lifetime`` reported.
  - ``undetermined``: sticking that has not yet repeated and too few releases to tell:
    lengthen the run.
  - ``steady``: no stick episode in the window and a bit-speed swing below
    ``STEADY_SWING`` phi_ref; ``oscillating``: torsional vibration without sticking.
  - ``bistable``: a stick-slip cycle that coexists with a linearly stable steady rotation.
    One run from one start cannot show it: it comes from the two-start probe of
    :mod:`stickslip.analysis.cycle` (from release and from steady rotation), which
    ``critical`` and the maps use.
* ``stick_fraction``: held time / window length; ``cycles``: releases in the window.
* ``max_bit_speed`` / ``min_bit_speed``: over the window, from samples at most T_1 / 400
  apart (T_1 the first natural period) -- relative error below ~3e-5 of the swing for a
  smooth peak; ``severity`` = (max - min) / (2 phi_ref) over the window;
  ``peak_bit_speed``: the highest speed in the table's direction over the window;
  ``speed_ratio`` = peak / phi_ref.
"""

from __future__ import annotations

import bisect
import contextlib
import math
from dataclasses import asdict, dataclass

import numpy as np

from ..solvers.events import streaming

#: The regimes, one vocabulary for every summary, map and record (codes = positions, the
#: CF flag_values of map datasets; new names are appended so old codes keep their
#: meaning). Definitions: the module doc.
REGIMES = ("steady", "oscillating", "stick-slip", "stuck", "undetermined", "bistable", "transient")

#: Regimes in which a stick-slip cycle exists (``stick_slip`` True).
STICK_SLIP_REGIMES = ("stick-slip", "bistable")

#: The window: the last half of a run (after the transient).
WINDOW_FRACTION = 0.5
#: Largest bit-speed swing, as a fraction of phi_ref, of a ``steady`` regime.
STEADY_SWING = 0.05
#: Bit speed (in the table's direction) at or below which the bit counts as stopped,
#: as a fraction of the reference speed phi_ref (module doc).
STICK_SPEED_FRACTION = 0.05
#: Largest number of releases per fundamental cycle looked for.
MAX_RECURRENCE = 8
#: Relative tolerance (of the block's period) of a recurrence.
RECURRENCE_RTOL = 2e-3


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
    recurrence: int | None = None
    lifetime: float | None = None
    reference_speed: float | None = None

    def to_dict(self) -> dict:
        """Plain dict."""
        return asdict(self)


@dataclass(frozen=True)
class Episode:
    """A stick episode [start, end] [s]; ``release`` its end (None: held at the end of the run)."""

    start: float
    end: float
    release: float | None


def _merge(intervals: list[tuple[float, float, float | None]], gap: float) -> list[Episode]:
    intervals.sort(key=lambda iv: iv[0])
    out: list[list] = []
    for a, b, rel in intervals:
        if out and a <= out[-1][1] + gap:
            if b >= out[-1][1]:
                out[-1][1], out[-1][2] = b, rel
        else:
            out.append([a, b, rel])
    return [Episode(a, b, r) for a, b, r in out]


def stick_episodes(run, threshold: float, forward: bool, step: float) -> tuple[list[Episode], bool]:
    """The stick episodes of ``run`` (module doc) and whether its sticking is event-resolved.

    ``threshold`` [rad/s] >= 0 is STICK_SPEED_FRACTION phi_ref; ``step`` [s] the sampling
    step of the low-speed search.
    """
    duration = run.duration
    resolved = not any(ph.kind == "smooth" for ph in run.phases)
    intervals: list[tuple[float, float, float | None]] = []
    for ph in run.phases:
        if ph.kind == "stick" and ph.end > ph.start:
            release = ph.end if ph.outcome == "break-away" else None
            intervals.append((ph.start, ph.end, release))
    if threshold > 0.0 and not resolved:  # no true sticking: the low-speed threshold
        intervals.extend(_low_intervals(run, duration, int(math.ceil(duration / step)) + 1, threshold, forward))
    episodes = _merge(intervals, step)
    stick_phases = [ph for ph in run.phases if ph.kind == "stick"]  # in time order, disjoint
    stick_ends = [ph.end for ph in stick_phases]
    out = []
    for ep in episodes:
        release = ep.release
        if release is not None and release < 0.0:  # a threshold up-crossing ends it
            release = ep.end
        # with an exact stick phase inside, the release is its break-away: the last stick
        # phase ending by ep.end, if it starts inside the episode (a bisection, not a scan)
        last = bisect.bisect_right(stick_ends, ep.end) - 1
        inside = last >= 0 and stick_phases[last].start >= ep.start
        if ep.end >= duration - 1e-12 * max(duration, 1.0):
            release = None  # low (or stuck) at the end of the run
        if inside and stick_phases[last].outcome == "break-away":
            release = stick_phases[last].end  # broke away; still slow at the end is no hold
        out.append(Episode(ep.start, ep.end, release))
    return out, resolved


#: Samples requested from a run at once by the summary (longer grids go in chunks, so a
#: summary's memory does not grow with the run's duration).
CHUNK = 8192


def _chunk(start: float, stop: float, n: int, i0: int) -> np.ndarray:
    """Points i0 ... i0 + CHUNK - 1 (at most; up to n - 1) of ``np.linspace(start, stop, n)``."""
    if n == 1:
        return np.array([float(start)])
    delta = (stop - start) / (n - 1)
    t = np.arange(i0, min(i0 + CHUNK, n)) * delta + start
    if i0 + t.size == n:
        t[-1] = stop
    return t


def _grid(start: float, stop: float, n: int):
    """``np.linspace(start, stop, n)`` in chunks of at most CHUNK points (the same values)."""
    for i0 in range(0, n, CHUNK):
        yield _chunk(start, stop, n, i0)


def _window_grid(duration: float, first_period: float, window_fraction: float) -> tuple[float, float, int]:
    """(window start t_w [s], sampling step [s], points of the window's grid) of a summary."""
    t_w = duration * (1.0 - window_fraction)
    window = duration - t_w
    step = min(first_period / 400.0, window / 2000.0)
    return t_w, step, int(math.ceil(window / step)) + 1


def _bit_speeds(run, start: float, stop: float, n: int):
    """(t, bit speed) on ``np.linspace(start, stop, n)``, a chunk at a time."""
    for t in _grid(start, stop, n):
        yield t, np.asarray(run.sample(t)["bit_speed"], dtype=float)


def _low_intervals(run, duration: float, n: int, threshold: float, forward: bool):
    """The maximal intervals of the n-point grid over [0, duration] where the bit speed in
    the table's direction is <= threshold: (start, end, -1.0) ending at an up-crossing, or
    (start, duration, None) still low at the end; ends linearly interpolated. Streamed:
    the grid is sampled a chunk at a time, the last sample carried to the next chunk."""
    out = []
    sign = 1.0 if forward else -1.0
    prev_t = prev_u = None
    begin = None  # start time of the low interval in progress
    for t, u in _bit_speeds(run, 0.0, duration, n):
        u = u * sign
        if prev_t is None:
            if u[0] <= threshold:
                begin = float(t[0])
            tt, uu = t, u
        else:
            tt, uu = np.concatenate(([prev_t], t)), np.concatenate(([prev_u], u))
        low = uu <= threshold
        for k in np.flatnonzero(np.diff(low.astype(np.int8))):
            if low[k + 1]:  # down into the band between samples k and k + 1
                begin = _crossing(tt, uu, k, threshold)
            else:  # up out of it
                out.append((begin, _crossing(tt, uu, k, threshold), -1.0))
                begin = None
        prev_t, prev_u = float(tt[-1]), float(uu[-1])
    if begin is not None:
        out.append((begin, duration, None))
    return out


def _crossing(t: np.ndarray, u: np.ndarray, i: int, level: float) -> float:
    """Time where u crosses ``level`` between samples i and i + 1 (linear)."""
    du = u[i + 1] - u[i]
    if du == 0.0:
        return float(t[i])
    return float(t[i] + (level - u[i]) / du * (t[i + 1] - t[i]))


def held_time(run, episodes: list[Episode], resolved: bool, a: float, b: float) -> float:
    """Time [s] in [a, b] the bit is held: stick phases if sticking is resolved, else the
    stick episodes (low speed)."""
    if resolved:
        spans = [(ph.start, ph.end) for ph in run.phases if ph.kind == "stick"]
    else:
        spans = [(ep.start, ep.end) for ep in episodes]
    return float(sum(max(0.0, min(e, b) - max(s, a)) for s, e in spans))


def recurrence(intervals: list[float], peaks: list[float], tolerance: float) -> int | None:
    """Smallest p such that the last p intervals [s] (and block peaks) repeat the p before.

    ``tolerance`` [s] is added to RECURRENCE_RTOL x the block period; peaks compare to
    RECURRENCE_RTOL of the largest peak (plus 1e-9 of it).
    """
    n = len(intervals)
    scale = max((abs(p) for p in peaks), default=0.0)
    for p in range(1, min(MAX_RECURRENCE, n // 2) + 1):
        last, before = intervals[n - p :], intervals[n - 2 * p : n - p]
        block = sum(last)
        tol = RECURRENCE_RTOL * block + tolerance
        if (
            all(abs(x - y) <= tol for x, y in zip(last, before))
            and abs(max(peaks[n - p :]) - max(peaks[n - 2 * p : n - p])) <= (RECURRENCE_RTOL + 1e-9) * scale + 1e-300
        ):
            return p
    return None


def summarise(
    run,
    rotary_speed: float,
    first_period: float,
    window_fraction: float = WINDOW_FRACTION,
    reference_speed: float | None = None,
) -> RunSummary:
    """Summarise ``run`` (module doc).

    Parameters
    ----------
    run : run with ``phases``, ``duration``, ``sample``
    rotary_speed : float
        Table speed phi [rad/s] (its sign gives the table's direction).
    first_period : float
        T_1 [s], sets the sampling density.
    window_fraction : float
        Fraction of the run summarised (the end).
    reference_speed : float, optional
        phi_ref [rad/s] when the table speed is not prescribed (motor drive: the operating
        speed; its sign the direction). Default |rotary_speed|, or the window's mean bit
        speed if that is 0.
    """
    duration = run.duration
    t_w, step, n = _window_grid(duration, first_period, window_fraction)
    window = duration - t_w
    stream = getattr(run, "stream", None)
    if not (isinstance(stream, SummaryStream) and stream.grid == (t_w, step, n)):
        stream = SummaryStream(run, first_period, window_fraction)  # sampled here, a chunk at a time
    high, low, total, count = stream.window_stats(run)
    signed = reference_speed if reference_speed else rotary_speed
    phi, forward = abs(signed), signed >= 0.0
    if phi == 0.0:  # no reference speed: scale by the mean bit speed
        mean = total / count
        phi, forward = abs(mean), mean >= 0.0
    peak = high if forward else -low
    episodes, resolved = stick_episodes(run, STICK_SPEED_FRACTION * phi, forward, step)
    last_phase = run.phases[-1] if run.phases else None
    proved_stuck = last_phase is not None and last_phase.kind == "stick" and last_phase.outcome == "stuck"
    proved_settles = last_phase is not None and last_phase.kind == "slip" and last_phase.outcome == "settles"
    in_window = [ep for ep in episodes if ep.end > t_w]
    # releases after a stop (the start state's own hold, e.g. release from break-away, is none)
    releases = [ep.release for ep in episodes if ep.release is not None and ep.start > 0.0]
    window_releases = [r for r in releases if r >= t_w]
    held_end = bool(episodes) and episodes[-1].release is None
    stuck_time = held_time(run, episodes, resolved, t_w, duration)

    period = slip_d = stick_d = lifetime = None
    rec = None
    intervals = list(np.diff(window_releases))
    if held_end and (proved_stuck or not releases or episodes[-1].start <= t_w + 1e-12 * duration):
        regime = "stuck"
    elif in_window:
        peaks = [stream.peak(run, a, b, forward) for a, b in zip(window_releases[:-1], window_releases[1:])]
        rec = recurrence(intervals, peaks, 2.0 * step)
        gaps = np.diff(releases)
        longest = float(gaps.max()) if gaps.size else first_period
        free_tail = duration - releases[-1] if releases and not held_end else 0.0
        if releases and not held_end and (proved_settles or free_tail > 2.0 * longest):
            regime, lifetime = "transient", releases[-1]
        elif rec is not None:
            regime = "stick-slip"
        elif len(intervals) < 2:
            regime = "stick-slip"  # too few releases in the window to test: taken as the cycle
        elif len(intervals) // 2 >= MAX_RECURRENCE:
            regime = "transient"  # aperiodic sticking to the end: lifetime > duration
        else:
            regime = "undetermined"
        p = rec if rec is not None else (1 if len(intervals) == 1 else None)
        if p is not None and len(window_releases) > p:
            a, b = window_releases[-1 - p], window_releases[-1]
            period = b - a
            stick_d = held_time(run, episodes, resolved, a, b)
            slip_d = period - stick_d
    else:
        regime = "steady" if phi > 0 and (high - low) < STEADY_SWING * phi else "oscillating"
        if phi == 0 and high - low == 0:
            regime = "steady"
        if releases:
            lifetime = releases[-1]
    return RunSummary(
        regime=regime,
        stick_slip=regime in STICK_SLIP_REGIMES,
        period=period,
        slip_duration=slip_d,
        stick_duration=stick_d,
        stick_fraction=stuck_time / window if window > 0 else 0.0,
        cycles=len(window_releases),
        max_bit_speed=high,
        min_bit_speed=low,
        peak_bit_speed=peak,
        speed_ratio=peak / phi if phi > 0 else None,
        severity=(high - low) / (2.0 * phi) if phi > 0 else None,
        window_start=t_w,
        recurrence=rec,
        lifetime=lifetime,
        reference_speed=phi if phi > 0 else None,
    )


def _peak(run, a: float, b: float, forward: bool, points: int = 400) -> float:
    """Highest bit speed in the table's direction over [a, b] [rad/s] (sampled)."""
    u = np.asarray(run.sample(np.linspace(a, b, points))["bit_speed"], dtype=float)
    return float(u.max() if forward else -u.min())


class SummaryStream:
    """What :func:`summarise` samples from a run, gathered while the run is solved, so that
    a run solved for its summary only (:func:`streamed`) can release its step data as it
    goes: memory bounded independently of the duration.

    :func:`summarise` samples the bit speed on the window's grid (chunks of CHUNK points)
    and on 400 points between each two successive releases in the window (``_peak``).
    After each phase of the run, :meth:`consume` samples the chunks of the grid that lie
    before the end of the phases solved so far (later phases cannot change them:
    ``phase_index`` gives a time to the last phase starting at or before it), follows the
    stick episodes as :func:`stick_episodes` merges them (stick phases of nonzero length
    less than ``step`` apart) and, when a release is confirmed (the next stick phase starts
    more than ``step`` after it) and it and the release before are in the window, samples
    that interval's peak. It returns the earliest time still needed: the next unsampled
    chunk's start, or the last release in the window (its interval to the next release is
    sampled later). The same calls on the same phases give the same numbers, so the
    summary equals the full record's (tests/analysis/test_outcome_stream.py).
    """

    def __init__(self, run, first_period: float, window_fraction: float = WINDOW_FRACTION):
        self.duration = float(run.duration)
        self.grid = _window_grid(self.duration, first_period, window_fraction)
        self.high, self.low, self.total, self.count = -math.inf, math.inf, 0.0, 0
        self._next = 0  # first point of the window grid not yet sampled
        self._seen = 0  # phases followed so far
        self._group = None  # the stick episode in progress: [start, end, release]
        self._last = None  # the last confirmed release [s]
        self.peaks: dict[tuple[float, float], tuple[float, float]] = {}

    def _sample_chunks(self, run, before: float) -> None:
        t_w, _step, n = self.grid
        while self._next < n:
            t = _chunk(t_w, self.duration, n, self._next)
            if t[-1] >= before:
                return
            speed = np.asarray(run.sample(t)["bit_speed"], dtype=float)
            self.high, self.low = max(self.high, float(speed.max())), min(self.low, float(speed.min()))
            self.total, self.count = self.total + float(np.sum(speed)), self.count + speed.size
            self._next += t.size

    def _confirm(self, run) -> None:
        start, _end, release = self._group
        if start > 0.0 and release is not None:  # a release after a stop (summarise's rule)
            t_w = self.grid[0]
            if self._last is not None and self._last >= t_w and release >= t_w:
                u = np.asarray(run.sample(np.linspace(self._last, release, 400))["bit_speed"], dtype=float)
                self.peaks[(self._last, release)] = (float(u.max()), float(u.min()))
            self._last = release

    def consume(self, run) -> float:
        """Sample what the phases solved so far settle; return the earliest time [s] whose
        samples are still needed (class doc)."""
        phases = run.phases
        self._sample_chunks(run, phases[-1].end)
        step = self.grid[1]
        for ph in phases[self._seen :]:
            if ph.kind != "stick" or not ph.end > ph.start:
                continue
            release = ph.end if ph.outcome == "break-away" else None
            if self._group is not None and ph.start <= self._group[1] + step:
                self._group[1], self._group[2] = ph.end, release
            else:
                if self._group is not None:
                    self._confirm(run)
                self._group = [ph.start, ph.end, release]
        self._seen = len(phases)
        t_w, _step, n = self.grid
        needed = [_chunk(t_w, self.duration, n, self._next)[0]] if self._next < n else []
        if self._last is not None and self._last >= t_w:
            needed.append(self._last)
        elif self._group is not None and self._group[2] is not None and self._group[2] >= t_w:
            needed.append(self._group[2])
        return min(needed, default=math.inf)

    def window_stats(self, run) -> tuple[float, float, float, int]:
        """(max, min, sum, count) of the bit speed on the window's grid (the rest sampled now)."""
        self._sample_chunks(run, math.inf)
        return self.high, self.low, self.total, self.count

    def peak(self, run, a: float, b: float, forward: bool) -> float:
        """``_peak(run, a, b, forward)``, from the stream where it sampled it."""
        hit = self.peaks.get((a, b))
        if hit is None:
            return _peak(run, a, b, forward)
        return hit[0] if forward else -hit[1]


#: Times a :class:`WindowSamples` samples at once (its chunks, the same in a run solved for
#: its summary only and in a full record: the same calls give the same numbers).
KEEP_CHUNK = 512


class WindowSamples(SummaryStream):
    """A :class:`SummaryStream` that also keeps series ``fields`` of the run (keys of its
    ``sample``) at ``points`` evenly spaced times over the summary's window
    (``np.linspace(window_start, duration, points)``): for studies that need a few series of
    the window besides the summary (the peak motor torque and table speed of
    :func:`stickslip.studies.mitigation.run_outcome`). Like the summary's own grid, a chunk
    of KEEP_CHUNK times is sampled once the phases solved so far settle it, so a run solved
    for its summary only (:func:`streamed` with ``keep``) keeps these samples while it
    releases its step data; :func:`window_samples` takes them from the run's stream, or
    samples a full record in the same chunks (the same numbers)."""

    def __init__(self, run, first_period: float, fields, points: int, window_fraction: float = WINDOW_FRACTION):
        super().__init__(run, first_period, window_fraction)
        self.fields = tuple(fields)
        self.times = np.linspace(self.grid[0], self.duration, int(points))
        self._kept = 0  # first of ``times`` not yet sampled
        self._values: dict[str, list[np.ndarray]] = {name: [] for name in self.fields}

    def _keep(self, run, before: float) -> None:
        while self._kept < self.times.size:
            t = self.times[self._kept : self._kept + KEEP_CHUNK]
            if t[-1] >= before:
                return
            values = run.sample(t)
            for name in self.fields:
                self._values[name].append(np.asarray(values[name], dtype=float))
            self._kept += t.size

    def consume(self, run) -> float:
        """:meth:`SummaryStream.consume`, and the kept series' chunks the phases so far settle."""
        needed = super().consume(run)
        self._keep(run, run.phases[-1].end)
        return min(needed, float(self.times[self._kept])) if self._kept < self.times.size else needed

    def samples(self, run) -> dict[str, np.ndarray]:
        """``{"time": times, field: values, ...}`` (the rest sampled now)."""
        self._keep(run, math.inf)
        return {"time": self.times, **{name: np.concatenate(self._values[name]) for name in self.fields}}

    def matches(self, first_period: float, fields, points: int, window_fraction: float) -> bool:
        """Whether this stream keeps ``fields`` at ``points`` times of that window."""
        grid = _window_grid(self.duration, first_period, window_fraction)
        return self.grid == grid and self.fields == tuple(fields) and self.times.size == int(points)


def window_samples(
    run, first_period: float, fields, points: int, window_fraction: float = WINDOW_FRACTION
) -> dict[str, np.ndarray]:
    """Series ``fields`` of ``run`` at ``points`` evenly spaced times over its summary's
    window (:class:`WindowSamples`): those its stream kept as it was solved (:func:`streamed`
    with ``keep=(fields, points)``), else sampled now from the full record, in the same chunks."""
    stream = getattr(run, "stream", None)
    if not (isinstance(stream, WindowSamples) and stream.matches(first_period, fields, points, window_fraction)):
        stream = WindowSamples(run, first_period, fields, points, window_fraction)
    return stream.samples(run)


@contextlib.contextmanager
def streamed(first_period: float, window_fraction: float = WINDOW_FRACTION, keep: tuple | None = None):
    """Solve the chain runs inside the block for their summary only (``summarise`` with
    this ``first_period`` and ``window_fraction``): each run gets a :class:`SummaryStream`
    and releases its step data as it goes (:func:`stickslip.solvers.events.streaming`);
    its summary equals the full record's, but sampling a released phase is refused. For
    studies that need only summaries (maps, critical probes, risk) and long runs.
    ``keep=(fields, points)``: also keep those series at that many times of the window
    (a :class:`WindowSamples`; read them with :func:`window_samples`)."""
    if keep is None:
        factory = lambda run: SummaryStream(run, first_period, window_fraction)  # noqa: E731
    else:
        factory = lambda run: WindowSamples(run, first_period, *keep, window_fraction)  # noqa: E731
    with streaming(factory):
        yield
