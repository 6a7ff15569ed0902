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

**Why the onset of a cycle, not of any sticking** (decided on volve-f5, rigid BHA, 100 rpm,
where the lumped ladder once reported a 129-143 kN "transient" band). The critical WOB is
the WOB above which a string at constant WOB and speed keeps sticking. Sticking from a
release that dies out (the string returns to steady rotation) is not that: between 128.8
and 129.4 kN the sticking of both models stops after ~50 s (last release 49.5 s in 480 s
runs: lumped 100 and 200 elements, distributed 10 m cells alike), and from ~129.4 kN both
settle on the same stable period-1 cycle (4.49-4.54 s over 129-143 kN, stick fraction
0.08-0.11; 480 s runs repeat it to 1 ms). The band was not chaotic sticking: the shot
cycles there contract by |lambda| ~ 0.8, and a 6-return fit of the multiplier had taken a
perturbation's start-up growth for instability (fixed in :mod:`stickslip.analysis.cycle`:
power iteration). An unstable shot cycle still makes the run ``transient``: it has not
reached its attractor. Sustained aperiodic sticking would be stick-slip to a driller, but a
finite run cannot tell it from a long chaotic transient (the lossless string's, below, dies
after 130-740 s), so aperiodic sticking at the probe's cap is ``transient`` with lifetime >
duration: :func:`wob_transitions` lists it (never hidden), and it does not set the onset.
On volve-f5 such a band lies above the onset (182-184 kN, lumped 100 elements: a period-6
cycle of 29.07 s that settles only after the probe's 240 s; a 960 s lumped run and a 480 s
distributed run end on it).

**The lossless string (the singular limit).** :func:`lossless_string` recognises a lumped
or distributed string whose only damping is the damper at the bit: no along-string damping
(``[damping] string_ratio = 0``), no mud drag on any section (``viscous_damping``, ``[well]
mud_viscosity``), no wall friction along it (a survey with ``contact_friction`` > 0: its
Coulomb losses on the slipping nodes damp the higher modes), the damper placed at the
bit -- **and** whose higher modes, computed, lose
that damping: the decay rates sigma_n = zeta_n omega_n [1/s] of the continuous string's modes
(:meth:`stickslip.models.distributed.DistributedModel.modal_damping`, the exact modes the
lumped chain and the wave cells converge to) fall with mode number, sigma_5 below
:data:`SINGULAR_DECAY_FRACTION` x sigma_2 (the bit is nearly a node of the higher modes,
so the damper there barely reaches them; a bit end that damps every mode alike -- a
massless bit on a uniform lossless string, whose reflection loses the same fraction of every
wave -- is not the singular limit). On such a string stick-slip is a chaotic transient
that ends in steady rotation after a lifetime that jumps with WOB (issue #10, tang2017
distributed: 130 s at 660 kN, 738 s at 680 kN, 252 s at 700 kN; modes 2-4 zeta 0.0097 /
0.0024 / 0.0009, decay times 1/sigma 25 / 56 / 101 s, growing without bound with the mode
number and so under refinement): the onset of a sustained cycle does not exist as a
discretisation-independent number (measured on main at 7ef5edf, before this rule: the lumped scan's
onset 1219 / 2359 / 2504 / 2737 kN at 4 / 8 / 16 / 50 elements, distributed 10 m 2468 kN,
each a run-length artefact). :func:`wob_transitions` then scans nothing and its
:attr:`Transitions.critical_wob` is NaN with the evidence (:class:`LosslessString`:
the modes' damping ratios and decay times) and the change that makes it defined: give the
string its damping (``[damping] string_ratio`` > 0, default 0.05 at 100 rad/s). The
lossless run itself (``run``, ``map`` cells, :func:`probe`) stays available. The pendulum has
its own mode-1 damping and is not affected.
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
#: Modes of the continuous string whose damping :func:`lossless_string` looks at (1 .. this).
SINGULAR_MODES = 5
#: sigma_5 / sigma_2 below which the bit damper does not reach the higher modes [-] (module doc).
SINGULAR_DECAY_FRACTION = 0.5
#: What to change on a lossless string for a defined critical WOB.
LOSSLESS_FIX = "set [damping] string_ratio > 0 (default 0.05 at 100 rad/s: the along-string damping of a string in mud)"


@dataclass(frozen=True)
class LosslessString:
    """Evidence that a case is the lossless string's singular limit (module doc): the
    continuous string's first modes, ``frequencies`` omega_n [rad/s] and ``damping_ratios``
    zeta_n [-] (table fixed, bit free, the damper at the bit the only loss)."""

    frequencies: tuple[float, ...]
    damping_ratios: tuple[float, ...]

    @property
    def decay_rates(self) -> tuple[float, ...]:
        """sigma_n = zeta_n omega_n [1/s]: the rate at which mode n's free motion dies out."""
        return tuple(z * w for z, w in zip(self.damping_ratios, self.frequencies))

    @property
    def decay_times(self) -> tuple[float, ...]:
        """1 / sigma_n [s]: a disturbance of mode n lives this long (e-fold)."""
        return tuple(math.inf if s <= 0.0 else 1.0 / s for s in self.decay_rates)

    @property
    def reason(self) -> str:
        """Why the critical WOB is undefined, with the evidence and what to change."""
        zetas = " / ".join(f"{z:.2g}" for z in self.damping_ratios[1:])
        times = " / ".join(f"{t:.3g}" for t in self.decay_times[1:])
        last = len(self.damping_ratios)
        return (
            "the lossless string (damping.string_ratio = 0, the singular limit): the damper at the bit "
            f"barely reaches the higher modes (modes 2-{last}: zeta {zetas}, decay times {times} s, "
            "growing with the mode number and so without bound under refinement); stick-slip is a transient "
            "whose lifetime jumps with WOB and run length, so the threshold does not converge; " + LOSSLESS_FIX
        )

    def to_dict(self) -> dict:
        return {
            "natural_frequencies_rad_s": list(self.frequencies),
            "damping_ratios": list(self.damping_ratios),
            "decay_times_s": list(self.decay_times),
            "reason": self.reason,
        }


def lossless_string(case: Case, model: str | None = None) -> LosslessString | None:
    """The evidence that ``case`` under ``model`` (default the case's) is the lossless
    string's singular limit, or None where it is not (module doc): only the lumped and
    distributed models of a sectioned string, with no along-string damping, no mud drag,
    no wall contact, the damper at the bit, and the continuous string's decay rate of mode
    :data:`SINGULAR_MODES` below :data:`SINGULAR_DECAY_FRACTION` of mode 2's."""
    name = (model or case.model).strip().lower()
    if name not in ("lumped", "distributed") or case.string is None or case.chain is not None:
        return None
    if case.damping_spec.string_ratio != 0.0 or case.damping_placement != "bit":
        return None
    from ..config.well import drag_sections

    if case.contact_friction > 0.0 and case.survey is not None:
        return None  # wall friction along the string takes energy from the higher modes
    if any(s.viscous_damping > 0.0 for s in drag_sections(case)):
        return None
    with quiet_physics():
        continuous = build_model(case.replace(model="distributed"))  # the continuous string's exact modes
        omegas = continuous.natural_frequencies(SINGULAR_MODES)
        zetas = continuous.modal_damping(SINGULAR_MODES)
    found = LosslessString(tuple(float(w) for w in omegas), tuple(float(z) for z in zetas))
    rates = found.decay_rates
    if len(rates) < 3 or not all(math.isfinite(r) for r in rates):
        return None
    if not rates[-1] < SINGULAR_DECAY_FRACTION * rates[1]:
        return None  # the bit end damps the higher modes too: not the singular limit
    return found


#: Simulated time of a probe on average, as a multiple of its first run length D_0 [-]: it
#: doubles its run only while the outcome is open (measured on volve-f5-survey at 100 rpm:
#: 1.4 D_0 over the lumped scan's 30 probes, 2.05 D_0 over the distributed scan's 42).
TYPICAL_PROBE_FACTOR = 2.0


def announce_search(case: Case, model: str | None, duration: float | None, probes: int) -> None:
    """Announce (a LongRunWarning, :func:`stickslip.models.resources.announce`) a search of
    up to ``probes`` probes estimated to take long, each probe's runs
    :data:`TYPICAL_PROBE_FACTOR` x its first run length. The probes' own estimates are
    silenced inside them (:func:`~stickslip.errors.quiet_physics`), so a long ``critical``
    had no note before it started."""
    from .resources import announce, run_estimate, search_estimate

    chosen = build_model(case, model)
    typical = TYPICAL_PROBE_FACTOR * (duration or case.duration)
    announce(search_estimate(run_estimate(chosen, typical), probes))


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
    lossless: LosslessString | None = None

    @property
    def critical_wob(self) -> float:
        """Lowest WOB [N] at which a stick-slip cycle appears; NaN if sticking is only ever
        a transient (the lossless string's singular limit among them: ``lossless``); inf if
        never."""
        if self.lossless is not None:
            return math.nan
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
            "lossless": None if self.lossless is None else self.lossless.to_dict(),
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
    transitions bracket between exactly the regimes the caller shows.

    On the lossless string's singular limit (:func:`lossless_string`) nothing is scanned:
    the result has no transitions, its ``lossless`` evidence and a NaN critical WOB (every
    change a scan could bracket there is a run-length artefact, module doc)."""
    if case.wob_series is not None:
        raise InputError("operation.wob_series", "a series", "a constant WOB (the critical WOB is a constant WOB)")
    lossless = lossless_string(case, model)
    if lossless is not None:
        return Transitions((), (), lossless)
    grid = sorted(float(w) for w in (scan_wobs(case, points) if wobs is None else wobs))
    bisections = math.ceil(math.log2(1.0 / rtol)) + 1
    if wobs is None and known is None:  # a search of its own (not a map's lines): say if it is long
        announce_search(case, model, duration, len(grid) + 3 * bisections)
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
