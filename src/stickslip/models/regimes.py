"""The regime of a case from its cycle and its steady rotation, and every WOB transition.

:func:`probe` answers "what does this string do at this WOB" independently of the run
length (rules: :mod:`stickslip.analysis.outcome`, cycle and steady rotation:
:mod:`stickslip.analysis.cycle`):

1. **from the case's start** (release from break-away, or rest): the model is run for
   D_0 = the case's duration and the run length doubled (up to ``max_factor`` D_0)
   while the outcome is ``undetermined`` (sticking that has not repeated yet) or an
   aperiodic ``transient`` -- i.e. the return map is iterated until it reaches its fixed
   point, dies out, or the cap is reached (then it is a transient still running, lifetime
   > duration). A stick-slip outcome is the fixed point of the return map with its
   multiplier (:func:`stickslip.analysis.cycle.cycle_from_run`); for a chain run (lumped
   model, pendulum run by the chain solver) it is **confirmed by shooting** on the return
   map from the run's last break-away (:func:`stickslip.analysis.cycle.shoot_cycle`:
   Broyden on P(y) - y = 0 with the exact event solver, the multiplier from a perturbed
   fixed point), so the reported cycle is the converged fixed point, not the end of a
   finite run; a shot cycle that is unstable (|lambda| >= 1) means the run only lingered
   near it: ``transient``.
2. **from steady rotation**: the linear stability of the steady rotation at the
   operating speed (:func:`stickslip.analysis.cycle.steady_rotation`).

The regime is the run's, except that a stick-slip cycle with a stable steady rotation is
``bistable``.

:func:`wob_transitions` finds every change of that regime with WOB: a coarse scan
(``points`` WOBs from a reference WOB of the case: the equivalent pendulum's onset under a
prescribed speed or a speed controller, T_m / (mu_k R_B_bar) for a constant motor torque
-- the WOB above which the motor cannot keep the bit turning) and a bisection of each
change to the relative tolerance ``rtol``. Changes between scan points closer than the
scan step (a narrow band) are not seen: give ``wobs`` (or more ``points``) to look closer.
The **critical WOB** is the lowest WOB at which a stick-slip cycle (``stick-slip`` or
``bistable``) appears; it is undefined (NaN) where sticking occurs only as a transient
and ``inf`` where no WOB up to the scan's end gives any.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..analysis.cycle import LimitCycle, SteadyRotation, cycle_from_run, releases, shoot_cycle
from ..analysis.outcome import STICK_SLIP_REGIMES, RunSummary
from ..config.case import Case
from ..errors import InputError, quiet_physics
from ..solvers.progress import Progress, Steps
from .defaults import CRITICAL_RTOL, MAX_CRITICAL_WOB
from .registry import build_model

#: Longest probe run, as a multiple of the first run length D_0.
MAX_PROBE_FACTOR = 4
#: WOBs of the coarse scan of :func:`wob_transitions`.
SCAN_POINTS = 24


@dataclass(frozen=True)
class Probe:
    """The regime at one WOB (module doc): ``summary`` of the last run (length
    ``duration`` [s]), its ``cycle`` (stick-slip) and the ``steady`` rotation."""

    wob: float
    regime: str
    summary: RunSummary
    duration: float
    cycle: LimitCycle | None
    steady: SteadyRotation | None

    @property
    def stick_slip(self) -> bool:
        return self.regime in STICK_SLIP_REGIMES

    @property
    def lifetime(self) -> float | None:
        """Lifetime of a stick-slip transient [s] (None: none, or still running)."""
        return self.summary.lifetime


def probe(
    case: Case,
    model: str | None = None,
    duration: float | None = None,
    max_factor: float = MAX_PROBE_FACTOR,
    summary_only: bool = True,
):
    """The :class:`Probe` of ``case`` (module doc).

    ``summary_only`` (default): each run is solved for its summary only where the model
    offers it (:meth:`stickslip.models.base.BaseModel.summarised_run`: memory bounded in the
    duration); the shooting needs only the run's phases (the state at its last
    break-away, the states at its releases for the multiplier), which such a run keeps, so
    the probe is the full record's field for field. False: the full record."""
    chosen = build_model(case, model)
    base = duration or case.duration
    run_time = base
    summarised = getattr(chosen, "summarised_run", None) if summary_only else None
    while True:
        if summarised is not None:
            run, summary = summarised(run_time)
        else:
            run = chosen.simulate(run_time)
            summary = chosen.summary(run)
        open_ended = summary.regime == "undetermined" or (summary.regime == "transient" and summary.lifetime is None)
        if not open_ended or 2.0 * run_time > max_factor * base * (1 + 1e-12):
            break
        run_time *= 2.0
    steady = chosen.steady_rotation()
    regime = summary.regime
    cycle = None
    if regime == "stick-slip":
        cycle = cycle_from_run(run, summary)
        shot = confirm_cycle(case, run, cycle)
        if shot is not None:
            cycle = shot
            if shot.converged and not shot.stable:
                regime = "transient"  # the run only lingered near an unstable cycle
        if regime == "stick-slip" and steady is not None and steady.stable:
            regime = "bistable"
    return Probe(case.wob, regime, summary, run_time, cycle, steady)


def confirm_cycle(case: Case, run, cycle: LimitCycle | None) -> LimitCycle | None:
    """The cycle a chain run settled on, confirmed by shooting on the return map
    (:func:`stickslip.analysis.cycle.shoot_cycle`, from the run's last break-away with its
    recurrence and period), or None where shooting does not apply: a run without states at
    its phases (closed-form pendulum, distributed string), wall contact along the string
    (its own solver), time-varying inputs (the return map is not autonomous), or a return
    that does not happen. A result with ``converged``
    False is kept as the run's cycle with that flag: no fixed point was found near it."""
    from ..solvers.events import ChainSolution

    # exactly a chain run: a wall-contact or time-varying run (subclasses) has other physics
    if cycle is None or type(run) is not ChainSolution or case.inputs is not None:
        return None
    found = releases(run)
    if not found:
        return None
    shot = shoot_cycle(run.chain, run.friction, found[-1][1], cycle.recurrence, cycle.period)
    if shot is None:
        return None
    if not shot.converged:
        return dataclasses.replace(cycle, converged=False, method="shooting", residual=shot.residual)
    return shot


@dataclass(frozen=True)
class Transition:
    """A change of regime from ``below`` to ``above`` between WOBs ``low`` and ``high`` [N]."""

    low: float
    high: float
    below: str
    above: str

    @property
    def wob(self) -> float:
        """The transition WOB [N]: the bracket's upper end (first WOB with ``above``)."""
        return self.high

    @property
    def error(self) -> float:
        """Bracket width [N]."""
        return self.high - self.low

    def to_dict(self) -> dict:
        return {"wob_N": self.wob, "error_N": self.error, "below": self.below, "above": self.above}


@dataclass(frozen=True)
class Transitions:
    """Every regime change found (module doc) with the scan it came from."""

    transitions: tuple[Transition, ...]
    scan: tuple[tuple[float, str], ...] = field(default=())

    @property
    def critical_wob(self) -> float:
        """Lowest WOB [N] at which a stick-slip cycle appears; NaN if sticking is only ever
        a transient; inf if never."""
        for tr in self.transitions:
            if tr.above in STICK_SLIP_REGIMES and tr.below not in STICK_SLIP_REGIMES:
                return tr.wob
        regimes = [r for _, r in self.scan]
        if regimes and regimes[0] in STICK_SLIP_REGIMES:
            return 0.0 if self.scan[0][0] == 0.0 else self.scan[0][0]
        if "transient" in regimes:
            return math.nan
        return math.inf

    def to_dict(self) -> dict:
        return {
            "critical_wob_N": self.critical_wob,
            "transitions": [t.to_dict() for t in self.transitions],
            "scan": [{"wob_N": w, "regime": r} for w, r in self.scan],
        }


def reference_wob(case: Case) -> float:
    """The WOB that sets the scale of the scan [N] (module doc)."""
    top = case.top
    if top.kind == "motor":
        arm = case.law.mu_kinetic * case.equivalent_radius
        if top.torque and arm > 0:
            return abs(top.torque) / arm
    with quiet_physics():
        guess = case.critical_wob()
    if not math.isfinite(guess) or guess <= 0:
        guess = 1e5
    return guess


def scan_wobs(case: Case, points: int = SCAN_POINTS) -> np.ndarray:
    """Default coarse scan [N]: 0.1 .. 1.5 x the motor WOB limit, or 0.25 .. 3 x the
    pendulum's onset."""
    ref = reference_wob(case)
    if case.top.kind == "motor":
        return np.linspace(0.1, 1.5, points) * ref
    return np.linspace(0.25, 3.0, points) * ref


def wob_transitions(
    case: Case,
    model: str | None = None,
    rtol: float = CRITICAL_RTOL,
    wobs=None,
    points: int = SCAN_POINTS,
    duration: float | None = None,
    max_wob: float = MAX_CRITICAL_WOB,
    progress: Progress | None = None,
    first_only: bool = False,
    known: dict[float, str] | None = None,
) -> Transitions:
    """Every regime transition with WOB (module doc); ``first_only``: stop the scan at the
    first WOB with a stick-slip cycle and bisect only the onset (the critical WOB).

    ``known``: regimes already probed (WOB [N] -> regime, by :func:`probe` with the same
    ``model`` and ``duration``), e.g. a map's own cells: they are not probed again, so the
    transitions bracket between exactly the regimes the caller shows."""
    if case.wob_series is not None:
        raise InputError("operation.wob_series", "a series", "a constant WOB (the critical WOB is a constant WOB)")
    grid = sorted(float(w) for w in (scan_wobs(case, points) if wobs is None else wobs))
    bisections = math.ceil(math.log2(1.0 / rtol)) + 1
    cache: dict[float, str] = {float(w): r for w, r in (known or {}).items()}
    with Steps(progress, len(grid) + 3 * bisections) as steps:

        def regime(w: float) -> str:
            if w not in cache:
                with quiet_physics(), steps.next():
                    cache[w] = probe(case.replace(wob=w), model, duration).regime
            return cache[w]

        scan = []
        for w in grid:
            scan.append((w, regime(w)))
            if first_only and scan[-1][1] in STICK_SLIP_REGIMES:
                break
        # under a prescribed speed, a scan that never reaches a cycle goes on up, doubling
        if wobs is None and case.top.kind != "motor":
            while not any(r in STICK_SLIP_REGIMES or r == "stuck" for _, r in scan) and scan[-1][0] * 2 <= max_wob:
                w = scan[-1][0] * 2.0
                scan.append((w, regime(w)))
        found: list[Transition] = []
        pairs = list(zip(scan[:-1], scan[1:]))
        if first_only:  # only the step into the first cycle
            pairs = pairs[-1:] if scan[-1][1] in STICK_SLIP_REGIMES else []
        for (w0, r0), (w1, r1) in pairs:
            low, left = w0, r0
            while left != r1:
                high, right = w1, r1
                while high - low > rtol * high:
                    mid = 0.5 * (low + high)
                    r = regime(mid)
                    if r == left:
                        low = mid
                    else:
                        high, right = mid, r
                found.append(Transition(low, high, left, right))
                low, left = high, right
                if first_only and right in STICK_SLIP_REGIMES:
                    break
    return Transitions(tuple(found), tuple(scan))
