"""Resource estimates before a run, a map or a risk study: refuse what cannot finish.

Every run of a string model is estimated from its problem size before anything large is
allocated (:func:`run_estimate`), and refused with one line naming the limit and how to
lower it when it passes the limits (:func:`check`): a :class:`ResourceError`, an
:class:`~stickslip.errors.InputError`, so the command line prints it and exits 2 instead
of raising ``MemoryError`` or running for days. Sweeps and Monte Carlo studies add the
grid product and the number of runs (:func:`study_estimate`); a critical WOB search (its
probes, each of a probe's average length: :func:`search_estimate`) is announced when long.

The estimates are orders of magnitude, deliberately on the high side, from the sizes that
drive the cost:

* **pendulum** (closed form): the exact solver takes one stick and one slip phase per
  stick-slip cycle, and a cycle lasts at least about half a natural period, so a run of
  duration T needs up to ``omega_n T / pi`` phases (measured: an undamped omega_n =
  2e4 rad/s string over 60 s takes 381 971 phases, omega_n T / pi = 381 972). Where the
  closed-form onset says the WOB is below critical (no sustained stick-slip) the phase
  count is a few whatever T is.
* **lumped** (exact chain solver): a state of m = 2 n (+ the table and controller states)
  for n nodes; the modal decomposition is a dense eigenproblem, memory ~ 64 m^2 bytes
  (the state matrix, complex eigenvectors and their inverse, LAPACK work space) and work
  ~ 30 m^3 floating-point operations; then up to 4 T / T_1 phases (T_1 the pendulum's
  natural period) at ~ (1 ms + m^2 x 0.2 us) each and ~ 64 m bytes of stored state.
  With wall contact (many contacts, :mod:`stickslip.solvers.contact`) the two errors
  cancel: measured over ``critical volve-f5-survey --model lumped``'s 41 runs (51 nodes,
  at d99bc9f), a run takes 20-35 phases per simulated second (not 4 / T_1 ~ 1), each
  0.13-0.43 ms (0.204 ms on average: 61 963 phases, 12.6 s CPU), not the ~3 ms above; the
  search's estimate (23 s) is 1.9x its measured CPU, a single stick-slip run's up to ~3x
  below it. A Stribeck wall (:mod:`stickslip.solvers.contact_stribeck`) costs
  :data:`STRIBECK_WALL_FACTOR` (10) x that: its search measured 78 runs, 158 063 phases,
  126.5 s CPU (0.47-1.84 ms a phase), estimated 23 s before the factor, 234 s with it.
* **distributed** (characteristics): ceil(T / dt) steps of dt = cell / c_1, ~ (1 + 0.5 S)
  us a step for S sections, ~ 48 bytes a recorded step (six series) and ~ 70 bytes a
  cell (two delay lines of Python floats).

The limits (:func:`limits`): memory ``STICKSLIP_MAX_MEMORY`` bytes (default: half the
machine's memory, at most 16 GiB) and estimated CPU time ``STICKSLIP_MAX_SECONDS``
(default 3600 s); a dense eigenproblem (one LAPACK call, which ``--max-time`` cannot
interrupt) estimated to outlast the deadline left is refused before it starts; one over
30 s is announced with a :class:`~stickslip.errors.LongRunWarning` before it starts. ``allow_large()`` (a context
manager; the CLI's ``--allow-large``) or ``STICKSLIP_ALLOW_LARGE=1`` lifts both on
purpose; a real ``MemoryError`` is still turned into a one-line :class:`ResourceError` by :func:`guarded`.
"""

from __future__ import annotations

import contextlib
import contextvars
import math
import os
import warnings
from collections.abc import Iterator
from dataclasses import dataclass

from ..errors import DeadlineError, InputError, LongRunWarning
from ..solvers.progress import deadline_left

GIB = 1024.0**3
PYTHON_PHASE_SECONDS = 1e-3  # a chain-solver phase's fixed cost [s]
#: A lumped run with a Stribeck wall (:mod:`stickslip.solvers.contact_stribeck`) costs this
#: many times the Coulomb wall's estimate (module doc: measured on volve-f5-survey's scan).
STRIBECK_WALL_FACTOR = 10.0
PENDULUM_PHASE_SECONDS = 1e-5  # a closed-form phase [s] (measured ~7 us)
FLOPS = 5e9  # dense linear algebra on one core [flop/s]

_ALLOW: contextvars.ContextVar[bool] = contextvars.ContextVar("stickslip_allow_large", default=False)


class ResourceError(InputError):
    """A problem too large for the limits (module doc); the message says how to lower it."""


@dataclass(frozen=True)
class Estimate:
    """What a computation will need, as orders of magnitude.

    Parameters
    ----------
    what : str
        What is estimated (``"lumped run"``, ``"map"``).
    memory : float
        Peak memory [bytes].
    seconds : float
        CPU time [s].
    size : str
        The sizes that drive it, in words.
    advice : str
        How to make it smaller.
    field : str
        The input to name in a refusal.
    value : object
        That input's value.
    uninterruptible : float
        CPU time [s] of the part done in one library call (a dense LAPACK eigenproblem)
        that no deadline can stop once started: refused up front when it would outlast
        the ``--max-time`` left (:func:`check`).
    """

    what: str
    memory: float
    seconds: float
    size: str
    advice: str
    field: str = "size"
    value: object = None
    uninterruptible: float = 0.0


def _physical_memory() -> float:
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return 8 * GIB


def _env_number(name: str, default: float) -> float:
    text = os.environ.get(name, "").strip()
    if not text:
        return default
    try:
        value = float(text)
    except ValueError:
        raise InputError(name, text, "a number (environment variable)") from None
    if not math.isfinite(value) or value <= 0:
        raise InputError(name, text, "a finite number > 0 (environment variable)")
    return value


def limits() -> tuple[float, float]:
    """(memory [bytes], CPU time [s]) a computation may be estimated to need (module doc)."""
    memory = _env_number("STICKSLIP_MAX_MEMORY", min(16 * GIB, 0.5 * _physical_memory()))
    return memory, _env_number("STICKSLIP_MAX_SECONDS", 3600.0)


def large_allowed() -> bool:
    """True inside :func:`allow_large` or with ``STICKSLIP_ALLOW_LARGE=1``."""
    return _ALLOW.get() or os.environ.get("STICKSLIP_ALLOW_LARGE", "").strip() in ("1", "true", "yes")


@contextlib.contextmanager
def allow_large(allowed: bool = True) -> Iterator[None]:
    """Inside the block, estimates over the limits are not refused (``--allow-large``)."""
    token = _ALLOW.set(bool(allowed))
    try:
        yield
    finally:
        _ALLOW.reset(token)


def _bytes(value: float) -> str:
    if not math.isfinite(value):
        return "unbounded"
    for unit, scale in (("TiB", 1024.0**4), ("GiB", GIB), ("MiB", 1024.0**2)):
        if value >= scale:
            return f"{value / scale:.3g} {unit}"
    return f"{value:.3g} bytes"


def _seconds(value: float) -> str:
    if not math.isfinite(value):
        return "unbounded"
    if value >= 86400.0:
        return f"{value / 86400.0:.3g} days"
    if value >= 3600.0:
        return f"{value / 3600.0:.3g} h"
    return f"{value:.3g} s"


#: an estimate above this CPU time [s] is announced (a LongRunWarning) before it starts
ANNOUNCE_SECONDS = 30.0


def check(estimate: Estimate) -> Estimate:
    """``estimate`` if within :func:`limits` (or large problems are allowed), else
    :class:`ResourceError` naming the limit passed and how to lower it. One that will take
    over :data:`ANNOUNCE_SECONDS` is announced with a :class:`~stickslip.errors.LongRunWarning`."""
    if not large_allowed():
        _refuse_over_limits(estimate)
    left = deadline_left()
    if left is not None and estimate.uninterruptible > max(left[0], 1.0):  # a call under 1 s: let it run
        raise DeadlineError(
            f"refused before starting: {estimate.size} takes ~{_seconds(estimate.uninterruptible)} of CPU time in one "
            f"call that --max-time {left[1]:g} s cannot interrupt; {estimate.advice}, or allow more time"
        )
    return announce(estimate)


def _refuse_over_limits(estimate: Estimate) -> None:
    memory_limit, time_limit = limits()
    over = []
    if not estimate.memory <= memory_limit:
        over.append(f"~{_bytes(estimate.memory)} of memory (limit {_bytes(memory_limit)}, STICKSLIP_MAX_MEMORY)")
    if not estimate.seconds <= time_limit:
        over.append(f"~{_seconds(estimate.seconds)} of CPU time (limit {_seconds(time_limit)}, STICKSLIP_MAX_SECONDS)")
    if over:
        raise ResourceError(
            estimate.field,
            estimate.value,
            f"a {estimate.what} within the limits; {estimate.size} needs "
            + " and ".join(over)
            + f": {estimate.advice}, or pass --allow-large (STICKSLIP_ALLOW_LARGE=1) to run it anyway",
        )


@contextlib.contextmanager
def guarded(what: str) -> Iterator[None]:
    """Turn a :class:`MemoryError` inside the block into a one-line :class:`ResourceError`."""
    try:
        yield
    except MemoryError:
        raise ResourceError(
            "size", what, "a problem that fits in memory (it ran out: fewer elements, cells, points or a shorter run)"
        ) from None


# -- the built-in models ------------------------------------------------------------------
def _pendulum_frequency(case) -> float:
    try:
        return math.sqrt(case.equivalent_stiffness / case.equivalent_inertia)
    except (ArithmeticError, ValueError, InputError):
        return 1.0


def pendulum_estimate(case, duration: float) -> Estimate:
    """Closed-form pendulum run of ``duration`` [s] (module doc)."""
    omega = _pendulum_frequency(case)
    phases = omega * duration / math.pi + 4.0
    try:
        below = case.wob < case.critical_wob() and case.rotary_speed_series is None
    except (ArithmeticError, ValueError, InputError):
        below = False
    if below:  # no sustained stick-slip: a transient of a few phases, then settled or stuck
        phases = min(phases, 1000.0)
    return Estimate(
        "pendulum run",
        phases * 400.0,
        phases * PENDULUM_PHASE_SECONDS,
        f"{duration:.6g} s at omega_n = {omega:.6g} rad/s (up to {phases:.3g} stick/slip phases)",
        "shorten the duration",
        "duration",
        duration,
    )


def chain_estimate(
    nodes: int, duration: float | None, omega: float, extra_states: int = 2, run_factor: float = 1.0
) -> Estimate:
    """Lumped chain of ``nodes`` nodes: the modal decomposition, and a run of ``duration``
    [s] (None: the modes only) at a first frequency ~ ``omega`` [rad/s], its phases'
    cost times ``run_factor`` (:data:`STRIBECK_WALL_FACTOR` for a Stribeck wall; module doc)."""
    m = 2.0 * nodes + extra_states
    memory = 64.0 * m * m
    seconds = eigen_seconds = 30.0 * m**3 / FLOPS
    size = f"{nodes} nodes (a dense {int(m)}-state eigenproblem)"
    field, value = "elements", nodes - 1
    if duration is not None:
        phases = 4.0 * duration * omega / (2.0 * math.pi) + 10.0
        run_memory = phases * 64.0 * m
        run_seconds = run_factor * phases * (PYTHON_PHASE_SECONDS + 2e-7 * m * m)
        if run_memory > memory or run_seconds > seconds:
            field, value = "duration", duration
        memory, seconds = memory + run_memory, seconds + run_seconds
        size += f" over {duration:.6g} s (up to {phases:.3g} phases)"
    return Estimate(
        "lumped run" if duration is not None else "lumped chain",
        memory,
        seconds,
        size,
        "use fewer elements (--elements, --element-length) or a shorter duration",
        field,
        value,
        uninterruptible=eigen_seconds,  # the modes: one LAPACK call
    )


def wave_estimate(
    cells: int, sections: int, time_step: float, duration: float, cell: float | None = None, record_step: float = 0.002
) -> Estimate:
    """Characteristics run: ``cells`` cells (of ``cell`` [m]) in ``sections`` sections,
    step ``time_step`` [s], over ``duration`` [s] (module doc)."""
    steps = math.ceil(duration / time_step) if time_step > 0 else math.inf
    records = steps / max(1.0, round(record_step / time_step)) + 2.0
    memory = 48.0 * records + 70.0 * cells
    seconds = steps * (1.0 + 0.5 * sections) * 1e-6 + cells * 1e-6
    field, value = ("duration", duration) if 48.0 * records > 70.0 * cells else ("element_length", cell)
    return Estimate(
        "distributed run",
        memory,
        seconds,
        f"{cells} cells in {sections} sections over {duration:.6g} s ({steps:.3g} steps of {time_step:.3g} s)",
        "use a longer cell (--element-length) or a shorter duration",
        field,
        value,
    )


def run_estimate(model, duration: float | None = None) -> Estimate:
    """The estimate of ``model.simulate(duration)`` for a built-in model (a registered model
    without a rule is estimated as free: it does its own checks)."""
    case = model.case
    duration = case.duration if duration is None else duration
    name = getattr(model, "name", "")
    if name == "pendulum":
        if getattr(model, "closed_form", False):
            return pendulum_estimate(case, duration)
        return chain_estimate(1, duration, _pendulum_frequency(case))
    if name == "lumped":
        return chain_estimate(lumped_nodes(case), duration, _pendulum_frequency(case), run_factor=_wall_factor(case))
    if name == "distributed":
        cells, sections, step, cell = wave_size(model)
        return wave_estimate(cells, sections, step, duration, cell)
    return Estimate(f"{name} run", 0.0, 0.0, "", "")


def _wall_factor(case) -> float:
    """:data:`STRIBECK_WALL_FACTOR` for a lumped run on the Stribeck contact solver (a
    Stribeck wall or bit law with wall contact, the rule of
    :func:`stickslip.models.contact.simulate_with_contact`), else 1."""
    if not (getattr(case, "contact_friction", 0.0) > 0.0 and getattr(case, "survey", None) is not None):
        return 1.0
    if getattr(case, "contact_stribeck_speed", None) is not None:
        return STRIBECK_WALL_FACTOR
    try:
        from ..physics.friction.stribeck import StribeckLaw

        return STRIBECK_WALL_FACTOR if isinstance(case.law, StribeckLaw) else 1.0
    except (ArithmeticError, ValueError, InputError):
        return 1.0


def lumped_nodes(case) -> int:
    """Nodes of the lumped chain of ``case``, counted without building it."""
    if case.chain is not None:
        return len(case.chain.inertias)
    if case.string is None:
        return 1
    from ..systems.chain import Discretisation

    flags = case.string.bha_flags
    rigid = case.bha == "rigid"
    meshed = [s.length for s, f in zip(case.string.sections, flags) if not (rigid and f)]
    if not meshed:
        return 1
    return int(sum(Discretisation(case.elements, case.element_length, case.bha).counts(meshed))) + 1


def wave_size(model) -> tuple[int, int, float, float]:
    """(cells, sections, time step [s], cell [m]) of a distributed model, from its wave
    string (cheap to build: the delay lines are made only when it runs)."""
    ws = model.wave_string()
    return sum(ws.cells), len(ws.sections), ws.time_step, ws.cell


def check_run(model, duration: float | None = None) -> Estimate:
    """:func:`check` of :func:`run_estimate` (called by the built-in models' ``simulate``)."""
    return check(run_estimate(model, duration))


def study_estimate(
    what: str, points: int, per_point: Estimate | None, workers: int = 1, field: str = "--x"
) -> Estimate:
    """A sweep or Monte Carlo study of ``points`` runs each like ``per_point`` (None: the
    vectorised closed form, ~ 40 arrays of 8 bytes and ~ 2 us a point), on ``workers``
    processes."""
    if per_point is None:
        memory, seconds = 320.0 * points, 2e-6 * points
    else:
        memory = 200.0 * points + per_point.memory * max(1, workers)
        seconds = points * per_point.seconds / max(1, workers)
    return Estimate(
        what,
        memory,
        seconds,
        f"{points} points" + (f" of {per_point.size}" if per_point is not None and per_point.size else ""),
        "use fewer points (a smaller COUNT on an axis, fewer --samples) or a cheaper model",
        field,
        points,
    )


def search_estimate(per_run: Estimate, probes: int) -> Estimate:
    """A search of up to ``probes`` runs each like ``per_run`` (a critical WOB's regime scan
    and bisections, :func:`stickslip.models.regimes.wob_transitions`; ``per_run`` the
    estimate of a probe's simulated time on average)."""
    return Estimate(
        "critical WOB search",
        per_run.memory,
        probes * per_run.seconds,
        f"up to {probes} probes, each about {per_run.size}",
        per_run.advice,
        per_run.field,
        per_run.value,
    )


def announce(estimate: Estimate) -> Estimate:
    """Announce ``estimate`` with a :class:`~stickslip.errors.LongRunWarning` if it will take
    over :data:`ANNOUNCE_SECONDS` (no refusal: each run of it is checked by :func:`check`)."""
    if estimate.seconds > ANNOUNCE_SECONDS and math.isfinite(estimate.seconds):
        warnings.warn(
            f"{estimate.what}: {estimate.size} will take roughly {_seconds(estimate.seconds)} of CPU time "
            f"({estimate.advice} to make it faster; --max-time bounds it)",
            LongRunWarning,
            stacklevel=2,
        )
    return estimate


def check_study(what: str, points: int, cases, vectorised: bool, workers: int | None = None, field: str = "--x"):
    """:func:`check` of a sweep or Monte Carlo study of ``points`` points: the vectorised
    closed form, or one run per point costing at most what the costliest of ``cases`` (the
    grid's corners) costs, on ``workers`` processes (default: the machine's cores)."""
    per_point = None
    if not vectorised:
        from .registry import build_model  # not .base: base imports regimes, which imports this module

        estimates = [run_estimate(build_model(case)) for case in cases]
        per_point = max(estimates, key=lambda e: (e.seconds, e.memory)) if estimates else None
    workers = workers if workers is not None else (os.cpu_count() or 1)
    return check(study_estimate(what, points, per_point, workers, field))
