"""Progress reporting as a plain callback: ``progress(done, total)``.

Long computations (an event-driven chain run, a wave-string run, a bisection of the
critical WOB, a model comparison, a sweep) accept an optional ``progress`` callable and
call it now and then with the work done so far and the total, in the computation's own
units (simulated seconds, points, probes); ``done / total`` is the fraction done, which
never decreases within one computation and ends at 1. The engine knows nothing of how
progress is shown: the command line draws a bar from these calls
(:mod:`stickslip.cli.common`), a notebook may print, a service may log.

Models built by a registry factory do not all take a ``progress`` argument in their
``simulate``; :func:`reporting` lends a callback to every run started inside a ``with``
block (a context variable, so threads and asyncio tasks do not see each other's), and
:func:`current` is what the solvers fall back to when no explicit callback is passed.

Deadlines: inside ``with deadline(seconds):`` every progress report (and
:func:`check_deadline`, which the closed-form solver calls every few thousand phases) raises
:class:`~stickslip.errors.DeadlineError` once that much wall time has passed, so a long run
stops with one line instead of running on (the CLI's ``--max-time``). A sweep's worker
processes do not see the block; the sweep stops at its next report of finished points
(the finished chunks stay in its store).
"""

from __future__ import annotations

import contextlib
import contextvars
import time
from collections.abc import Callable, Iterator

#: ``progress(done, total)``: ``done / total`` is the fraction done, in [0, 1].
Progress = Callable[[float, float], None]

_CURRENT: contextvars.ContextVar[Progress | None] = contextvars.ContextVar("stickslip_progress", default=None)


_DEADLINE: contextvars.ContextVar[tuple[float, float] | None] = contextvars.ContextVar(
    "stickslip_deadline", default=None
)


def current(progress: Progress | None = None) -> Progress | None:
    """``progress`` if given, else the callback lent by an enclosing :func:`reporting`;
    inside a :func:`deadline` block, wrapped so that reporting past it raises."""
    chosen = progress if progress is not None else _CURRENT.get()
    if _DEADLINE.get() is None:
        return chosen

    def report(done: float, total: float) -> None:
        check_deadline()
        if chosen is not None:
            chosen(done, total)

    return report


def check_deadline() -> None:
    """Raise :class:`~stickslip.errors.DeadlineError` if an enclosing :func:`deadline` has passed."""
    limit = _DEADLINE.get()
    if limit is not None and time.monotonic() > limit[0]:
        from ..errors import DeadlineError

        raise DeadlineError(
            f"stopped after --max-time {limit[1]:g} s; allow more time, or make the problem smaller "
            "(a shorter duration, fewer elements, points or samples)"
        )


def deadline_left() -> tuple[float, float] | None:
    """(seconds left, the limit given) of an enclosing :func:`deadline`; None without one."""
    limit = _DEADLINE.get()
    return None if limit is None else (limit[0] - time.monotonic(), limit[1])


@contextlib.contextmanager
def deadline(seconds: float | None) -> Iterator[None]:
    """Computations inside the block stop with DeadlineError after ``seconds`` [s] of wall
    time (None: no deadline)."""
    if seconds is None:
        yield
        return
    token = _DEADLINE.set((time.monotonic() + float(seconds), float(seconds)))
    try:
        yield
    finally:
        _DEADLINE.reset(token)


@contextlib.contextmanager
def reporting(progress: Progress | None) -> Iterator[None]:
    """Runs started inside this block report to ``progress`` (``None``: to nobody)."""
    token = _CURRENT.set(progress)
    try:
        yield
    finally:
        _CURRENT.reset(token)


def part(progress: Progress | None, start: float, stop: float) -> Progress | None:
    """A callback for a sub-task that covers the fractions [start, stop] of ``progress``.

    The parent sees ``(start + (stop - start) * done / total, 1.0)``, clipped to the range
    and never below what it saw last, so nested tasks (probes of a bisection, models of a
    comparison) report one fraction that only increases.
    """
    if progress is None:
        return None
    seen = [start]

    def report(done: float, total: float) -> None:
        fraction = min(max(done / total, 0.0), 1.0) if total > 0 else 1.0
        value = start + (stop - start) * fraction
        if value >= seen[0]:
            seen[0] = value
            progress(value, 1.0)

    return report


class Monotone:
    """Wraps ``progress`` so the fractions it receives never decrease (estimated totals
    may grow as a computation learns more, e.g. a bisection still bracketing)."""

    def __init__(self, progress: Progress):
        self.progress, self.last = progress, 0.0

    def __call__(self, done: float, total: float) -> None:
        fraction = min(max(done / total, 0.0), 1.0) if total > 0 else 1.0
        if fraction >= self.last:
            self.last = fraction
            self.progress(fraction, 1.0)


class Steps:
    """Progress of a computation made of sequential steps (runs) whose number is estimated.

    ``with Steps(progress, estimate) as steps:`` then, around each step, ``with
    steps.next():`` -- the runs started inside report their own progress as that step's
    share; :meth:`expect` revises how many steps remain (a bisection knows its count once
    bracketed). The fraction never decreases and reaches 1 when the block ends normally.
    ``progress=None``: the callback lent by an enclosing :func:`reporting` (:func:`current`),
    so steps nested in a lent step (a bisection inside a refinement level, run by a model's
    ``critical_wob()``) report into its share instead of hiding it; none lent costs nothing.
    """

    def __init__(self, progress: Progress | None, estimate: int):
        progress = current(progress)
        self.report = Monotone(progress) if progress is not None else None
        self.done, self.total = 0, max(1, int(estimate))

    def __enter__(self) -> Steps:
        return self

    def __exit__(self, kind, *exc) -> None:
        if kind is None and self.report is not None:
            self.report(1.0, 1.0)

    def expect(self, remaining: int) -> None:
        """From now on, ``remaining`` more steps are expected."""
        self.total = self.done + max(1, int(remaining))

    @contextlib.contextmanager
    def next(self) -> Iterator[None]:
        """One step: its runs report into its share of the whole."""
        total = max(self.total, self.done + 1)
        with reporting(part(self.report, self.done / total, (self.done + 1) / total)):
            yield
        self.done += 1


def stderr_progress(label: str, delay: float = 1.0, every: float = 0.5) -> Progress:
    """A plain-text callback: ``label: 42 %`` on stderr (rewritten in place), once the work
    has run for ``delay`` seconds, at most every ``every`` seconds, and only when stderr is
    a terminal. For scripts and notebooks that ask for ``progress=True``; the command
    line draws its own bar (:mod:`stickslip.cli.common`).
    """
    import sys
    import time

    start = time.perf_counter()
    shown = [start + delay - every]

    def report(done: float, total: float) -> None:
        now = time.perf_counter()
        finished = total > 0 and done >= total
        if not sys.stderr.isatty() or now - start < delay or (now - shown[0] < every and not finished):
            return
        shown[0] = now
        fraction = min(max(done / total, 0.0), 1.0) if total > 0 else 1.0
        sys.stderr.write(f"\r{label}: {fraction:.0%}" + ("\n" if finished else ""))
        sys.stderr.flush()

    return report


def as_callback(progress, label: str) -> Progress | None:
    """A callback from a ``progress`` argument: a callable as it is, True the plain-text
    :func:`stderr_progress`, None or False none."""
    if progress is None or progress is False:
        return current(None)
    if progress is True:
        return current(stderr_progress(label))
    if not callable(progress):
        from ..errors import InputError

        raise InputError("progress", progress, "a callable progress(done, total), True or False")
    return current(progress)
