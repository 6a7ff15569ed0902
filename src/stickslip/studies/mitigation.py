"""Mitigation: top-drive settings from the literature, a tuner, and the envelope they buy.

"Will it stick-slip?" is followed by "what do I change?": less WOB, more rpm, or the
top-drive setting. For a case this module

1. derives the string quantities the tuning rules need (:func:`string_quantities`): the
   characteristic impedance Z of the top pipe (for a lumped chain given directly, the
   top element's sqrt(k_1 J_1)), the first natural frequency w_1 of the case's model, the
   bit's linearised load c_b + f' at the operating speed;
2. builds the drive settings the literature prescribes (:func:`literature_settings`), each
   a :class:`~stickslip.physics.topdrive.TopDrive` with the case's drive inertia, torque
   limit and loop delay (:class:`Drive`): the stiff speed PI (the baseline,
   :mod:`stickslip.physics.control.stiff`), soft-speed (Kyllingstad & Nessjoen 2009,
   :mod:`stickslip.physics.control.soft`) and impedance matching (the Z-Torque idea of
   Dwars 2015, :mod:`stickslip.physics.control.impedance`), and the case's own top;
3. tunes a soft-speed PI numerically (:func:`optimise_soft_speed`): minimises the
   severity at the operating WOB and rpm over (k_p / Z, w_s / w_1) -- a grid, then
   Nelder-Mead from its best point -- subject to the drive's limits (the torque limit is
   in the simulation as saturation; settings whose table speed exceeds the drive's speed
   limit are infeasible);
4. computes the stick-slip boundary (critical WOB) of every setting over a few rotary
   speeds (:func:`envelope`, the bisection of :func:`stickslip.models.base.bisect_critical_wob`
   on the case's model, in parallel worker processes) and each setting's reflection
   coefficient and loop margins (:mod:`stickslip.physics.control.tuning`, closed form);
5. ranks actions (:func:`rank_actions`): switch on a setting, reduce the WOB below the
   current critical WOB, raise the rpm until the current boundary clears the WOB -- each
   with the severity predicted by a run at the new operating point.

Limits of the method: the critical WOB is the bisection's (its relative tolerance
``rtol`` is reported); runs start from the case's start state (release by default), so
"stick-slip-free" means the release transient does not settle into a cycle; the
optimiser is local beyond its grid; the speed limit is a constraint on the runs, not a
modelled torque-speed curve of the motor.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from ..analysis.outcome import window_samples
from ..config.case import Case
from ..errors import InputError, SolverError, quiet_physics
from ..models import build_model
from ..models.base import bisect_critical_wob, top_drive, top_impedance
from ..physics.bit import bit_end_inertia
from ..physics.control import ImpedanceMatching, SoftSpeed, StiffSpeed
from ..physics.control import tuning as closed_form
from ..physics.control.stiff import STIFF_BANDWIDTH_RATIO
from ..physics.topdrive import TopDrive
from ..solvers.progress import Progress, part

#: Drive inertia assumed when the case's top is a prescribed speed (no inertia given) [kg m^2]:
#: a large electric top drive referred to the quill (the value of the shipped soft-torque example).
DEFAULT_DRIVE_INERTIA = 2000.0

#: Highest speed-loop bandwidth allowed by a loop delay tau: w_c <= 1 / (4 tau) [rad/s] keeps
#: the delay's phase lag at the stiff drive's crossover (~2 w_c for k_p = 2 w_c J_t) below 30 deg.
DELAY_BANDWIDTH_FACTOR = 0.25

#: Relative tolerance of the envelope's critical WOB (bisection) [-].
ENVELOPE_RTOL = 3e-2

#: The envelope's bisection looks for stick-slip up to this multiple of the operating WOB [-]
#: (a boundary above it is reported as "> that WOB").
WOB_RANGE = 4.0

#: Margin kept below a critical WOB when the action is "reduce WOB" [-].
WOB_MARGIN = 0.95
#: Margin kept above the boundary when the action is "raise rpm" [-].
RPM_MARGIN = 1.05


@dataclass(frozen=True)
class Drive:
    """The top drive's hardware, which every setting shares.

    inertia J_t [kg m^2] > 0, damping c_t [N m s/rad], torque_limit T_max [N m] (None:
    unlimited), speed_limit [rad/s] (None: unlimited), delay tau [s] (sensor + actuator).
    """

    inertia: float
    damping: float = 0.0
    torque_limit: float | None = None
    speed_limit: float | None = None
    delay: float = 0.0


def drive_of(case: Case, inertia=None, torque_limit=None, speed_limit=None, delay: float = 0.0) -> Drive:
    """The drive of ``case`` (its [top] inertia, damping, torque limit) with overrides;
    a prescribed-speed case gets :data:`DEFAULT_DRIVE_INERTIA`."""
    top = case.top
    J = inertia if inertia is not None else (top.inertia if top.inertia > 0 else DEFAULT_DRIVE_INERTIA)
    if not J > 0:
        raise InputError("drive inertia", J, "> 0 kg*m^2")
    limit = torque_limit if torque_limit is not None else top.torque_limit
    if limit is not None and not limit > 0:
        raise InputError("torque limit", limit, "> 0 N*m")
    if speed_limit is not None and not speed_limit > 0:
        raise InputError("speed limit", speed_limit, "> 0 rad/s")
    if not delay >= 0:
        raise InputError("delay", delay, ">= 0 s")
    return Drive(float(J), float(top.damping), limit, speed_limit, float(delay))


@dataclass(frozen=True)
class StringQuantities:
    """What the tuning rules read from the string (module doc), SI."""

    impedance: float  # Z of the top pipe [N m s/rad]
    first_frequency: float  # w_1 of the case's model [rad/s]
    bit_load_damping: float  # c_b + f'(phi) [N m s/rad]
    bit_inertia: float  # lumped bit/BHA inertia of the wave model [kg m^2]
    sections: tuple = ()  # the wave model's sections (for Z_in), empty for a chain given directly


def string_quantities(case: Case, model: str | None = None, rotary_speed: float | None = None) -> StringQuantities:
    """Z, w_1 and the bit's linearised load of ``case`` (module doc)."""
    name = model or case.model
    m = build_model(case, name)
    omega_1 = float(m.natural_frequencies(1)[0])
    phi = abs(case.rotary_speed if rotary_speed is None else rotary_speed)
    normal = case.wob * case.equivalent_radius
    slope = float(case.law.torque_slope(phi, normal)) if phi > 0 else 0.0
    sections, bit_inertia = (), 0.0
    if case.string is not None:
        Z = case.string.sections[0].impedance
        flags = case.string.bha_flags
        rigid = case.bha == "rigid"
        sections = tuple(s for s, f in zip(case.string.sections, flags) if not (rigid and f))
        bit_inertia = sum(s.mass_moment_of_inertia for s, f in zip(case.string.sections, flags) if rigid and f)
        bit_inertia += bit_end_inertia(rigid, case.bit_radius, case.bit_inertia, case.bit_body_inertia)  # physics.bit
    elif case.chain is not None:
        Z = math.sqrt(case.chain.stiffnesses[0] * case.chain.inertias[0])
    else:
        Z = math.sqrt(case.equivalent_stiffness * case.equivalent_inertia)
    return StringQuantities(float(Z), omega_1, float(case.damping + slope), float(bit_inertia), sections)


@dataclass(frozen=True)
class Setting:
    """A named top-drive setting: ``top`` (a TopDrive), its ``gains`` (printable, SI) and
    the ``rule`` (source) that gave them."""

    name: str
    top: TopDrive
    gains: dict = field(default_factory=dict)
    rule: str = ""


def _bandwidth(string: StringQuantities, drive: Drive) -> float:
    w_c = STIFF_BANDWIDTH_RATIO * string.first_frequency
    if drive.delay > 0:
        w_c = min(w_c, DELAY_BANDWIDTH_FACTOR / drive.delay)
    return w_c


def literature_settings(case: Case, drive: Drive, string: StringQuantities) -> list[Setting]:
    """The case's own top (if it follows a speed set-point) and the three literature
    settings with the drive's limits (module doc)."""
    J, Z, w1 = drive.inertia, string.impedance, string.first_frequency
    limits = {"torque_limit": drive.torque_limit, "delay": drive.delay}
    w_c = _bandwidth(string, drive)
    out = []
    own = top_drive(case, top_impedance(case), w1)  # soft-torque gains resolved as the model does
    if own.kind != "motor":
        label = "prescribed speed" if own.kind == "speed" else f"as given ({own.kind})"
        gains = {"kp": own.kp, "ki": own.ki} if own.kind == "pi" else {}
        out.append(Setting("as-given", own, {k: v for k, v in gains.items() if v is not None}, label))
    stiff = StiffSpeed.tuned(J, w_c, **limits)
    out.append(
        Setting(
            "stiff",
            TopDrive(inertia=J, damping=drive.damping, controller=stiff),
            {"kp": stiff.kp, "ki": stiff.ki, "bandwidth": w_c},
            "stiff speed PI, pole placement at w_c (Astrom & Murray 2008)",
        )
    )
    soft = SoftSpeed.tuned(Z, w1, J, **limits)
    same = own.kind == "pi" and (own.kp, own.ki, own.torque_limit) == (soft.kp, soft.ki, soft.torque_limit)
    if same and not drive.delay and own.inertia == J:  # the case's own top is this rule: list it once
        out[0] = Setting(
            "as-given", own, out[0].gains, "the case's top: k_p = Z, k_i = w_1^2 J_t (Kyllingstad & Nessjoen 2009)"
        )
    else:
        out.append(
            Setting(
                "soft-speed",
                TopDrive(inertia=J, damping=drive.damping, controller=soft),
                {"kp": soft.kp, "ki": soft.ki},
                "k_p = Z, k_i = w_1^2 J_t (Kyllingstad & Nessjoen 2009)",
            )
        )
    imp = ImpedanceMatching.tuned(Z, w1, J, w_c, **limits)
    out.append(
        Setting(
            "impedance",
            TopDrive(inertia=J, damping=drive.damping, controller=imp),
            {"Z": Z, "kp": imp.kp, "ki": imp.ki, "filter_time": imp.filter_time},
            "torque feedback, presents Z (Z-Torque idea, Dwars 2015)",
        )
    )
    return out


# -- closed forms per setting -----------------------------------------------------------
def reflection(setting: Setting, drive: Drive, string: StringQuantities, omega) -> np.ndarray:
    """r(w) of the setting's top against the pipe impedance (closed form)."""
    top = setting.top
    H = closed_form.top_impedance(top.control, top.inertia or drive.inertia, top.damping, omega)
    return closed_form.reflection_coefficient(H, string.impedance)


def margins(setting: Setting, drive: Drive, string: StringQuantities, omega) -> closed_form.Margins:
    """Gain and phase margins of the setting's loop on the linearised string (closed form)."""
    top = setting.top
    if not string.sections:
        return closed_form.Margins(None, None, None, None, False, "a chain given directly (no wave sections)")
    Z_in = closed_form.string_input_impedance(string.sections, string.bit_load_damping, string.bit_inertia, omega)
    return closed_form.loop_margins(
        top.control, top.inertia or drive.inertia, top.damping, Z_in, omega, string.bit_load_damping
    )


# -- runs --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Outcome:
    """A run at one operating point: regime, severity, peak motor torque [N m] and table speed [rad/s]."""

    regime: str
    stick_slip: bool
    severity: float | None
    peak_torque: float | None
    peak_table_speed: float
    mean_table_speed: float = 0.0
    period: float | None = None  # of the stick-slip cycle [s]


#: The series an :class:`Outcome` reads from a run's window, and at how many times.
OUTCOME_SERIES = (("top_torque", "table_speed"), 4001)


def run_outcome(
    case: Case, model: str | None = None, duration: float | None = None, summary_only: bool = True
) -> Outcome:
    """Simulate ``case`` and summarise it (window: the run's second half).

    ``summary_only`` (default): the run is solved for its summary and the window's motor
    torque and table speed only, where the model can
    (:meth:`stickslip.models.base.BaseModel.summarised_run` with ``keep``: memory bounded
    in the duration); the outcome is the full record's field for field. False: the full
    record."""
    with quiet_physics():
        m = build_model(case, model)
        summarised = getattr(m, "summarised_run", None) if summary_only else None
        if summarised is not None:
            run, summary = summarised(duration, keep=OUTCOME_SERIES)
        else:
            run = m.simulate(duration)
            summary = m.summary(run)
        fields, points = OUTCOME_SERIES
        if hasattr(m, "first_period"):  # a built-in model: in the chunks its stream keeps them
            sample = window_samples(run, m.first_period, fields, points)
        else:
            sample = run.sample(np.linspace(summary.window_start, run.duration, points))
    top_torque = np.asarray(sample["top_torque"], dtype=float)
    peak = float(np.max(np.abs(top_torque))) if case.top.is_dof else None
    return Outcome(
        summary.regime,
        summary.stick_slip,
        summary.severity,
        peak,
        float(np.max(np.abs(sample["table_speed"]))),
        float(np.mean(sample["table_speed"])),
        summary.period,
    )


def _critical_task(args) -> float:
    case, model, rtol, duration, max_wob = args
    from threadpoolctl import threadpool_limits

    with quiet_physics(), threadpool_limits(limits=1):
        try:
            return bisect_critical_wob(case, model=model, rtol=rtol, duration=duration, max_wob=max_wob)
        except SolverError:  # a point the solver refuses: nan, reported as failed
            return math.nan


def _outcome_task(args) -> Outcome:
    case, model, duration = args
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        try:
            return run_outcome(case, model, duration)
        except SolverError as exc:
            return Outcome(f"failed: {exc}", True, None, None, math.nan)


def _map(function, tasks: list, workers: int | None, progress: Progress | None, start: float = 0.0):
    """function(task) for every task, in ``workers`` processes (None: all cores; 1: here),
    reporting (start + done) tasks to ``progress``; results in task order."""
    total = start + len(tasks)
    workers = min(os.cpu_count() or 1, len(tasks)) if workers is None else min(int(workers), len(tasks))
    results = [None] * len(tasks)
    if workers <= 1:
        for k, task in enumerate(tasks):
            results[k] = function(task)
            if progress is not None:
                progress(start + k + 1, total)
        return results
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = {pool.submit(function, task): k for k, task in enumerate(tasks)}
        done = 0
        for future in as_completed(futures):
            results[futures[future]] = future.result()
            done += 1
            if progress is not None:
                progress(start + done, total)
    return results


def at_speed(case: Case, top: TopDrive, rotary_speed: float) -> Case:
    """``case`` with ``top`` at ``rotary_speed`` [rad/s]."""
    return case.replace(top=top, rotary_speed=rotary_speed)


# -- the tuner ----------------------------------------------------------------------------
@dataclass(frozen=True)
class TuningResult:
    """The optimised soft-speed setting and the evaluations that found it."""

    setting: Setting
    outcome: Outcome
    ratio: float  # k_p / Z
    frequency_ratio: float  # w_s / w_1
    evaluations: int


def optimise_soft_speed(
    case: Case,
    drive: Drive,
    string: StringQuantities,
    model: str | None = None,
    duration: float | None = None,
    grid: int = 3,
    polish: int = 6,
    workers: int | None = None,
    progress: Progress | None = None,
) -> TuningResult:
    """Minimise the severity at the case's WOB and rpm over the soft-speed PI's
    (a = k_p / Z in [0.5, 4], b = w_s / w_1 in [0.7, 1.4]) (module doc).

    A ``grid`` x ``grid`` log-spaced grid (parallel), then at most ``polish`` Nelder-Mead
    evaluations in (log a, log b) from the grid's best. A setting whose table speed exceeds
    the drive's speed limit scores as infeasible (severity + 10). The torque limit is in
    the runs (saturation). Ties between settings that do not stick-slip are broken by the
    lower peak motor torque.
    """
    J, Z, w1 = drive.inertia, string.impedance, string.first_frequency
    limits = {"torque_limit": drive.torque_limit, "delay": drive.delay}

    def top_of(a: float, b: float) -> TopDrive:
        return TopDrive(inertia=J, damping=drive.damping, controller=SoftSpeed.tuned(Z, b * w1, J, a, **limits))

    def score(o: Outcome) -> float:
        s = o.severity if o.severity is not None else 10.0
        if drive.speed_limit is not None and o.peak_table_speed > drive.speed_limit:
            s += 10.0
        if not o.stick_slip and o.peak_torque is not None and drive.torque_limit is not None:
            s += 1e-3 * o.peak_torque / drive.torque_limit
        return s

    a_values = np.geomspace(0.5, 4.0, grid)
    b_values = np.geomspace(0.7, 1.4, grid)
    points = [(a, b) for a in a_values for b in b_values]
    tasks = [(case.replace(top=top_of(a, b)), model, duration) for a, b in points]
    total = len(points) + polish
    outcomes = _map(_outcome_task, tasks, workers, progress and (lambda d, t: progress(d, total)))
    scores = [score(o) for o in outcomes]
    seen = {points[k]: (scores[k], outcomes[k]) for k in range(len(points))}
    best = min(range(len(points)), key=scores.__getitem__)
    evaluations = len(points)
    if polish > 0:
        from scipy.optimize import minimize

        def objective(x):
            nonlocal evaluations
            a, b = float(np.clip(np.exp(x[0]), 0.1, 20.0)), float(np.clip(np.exp(x[1]), 0.3, 3.0))
            if (a, b) not in seen:
                o = run_outcome(case.replace(top=top_of(a, b)), model, duration)
                seen[(a, b)] = (score(o), o)
                evaluations += 1
                if progress is not None:
                    progress(min(len(points) + evaluations - len(points), total), total)
            return seen[(a, b)][0]

        a0, b0 = points[best]
        minimize(
            objective,
            np.log([a0, b0]),
            method="Nelder-Mead",
            options={"maxfev": polish, "xatol": 0.02, "fatol": 1e-3, "initial_simplex": _simplex(a0, b0)},
        )
    (a, b), (s, o) = min(seen.items(), key=lambda item: item[1][0])
    if progress is not None:
        progress(total, total)
    controller = top_of(a, b).control
    setting = Setting(
        "tuned soft-speed",
        top_of(a, b),
        {"kp": controller.kp, "ki": controller.ki, "kp/Z": a, "w_s/w_1": b},
        "soft-speed PI, gains optimised for the lowest severity at the operating point",
    )
    return TuningResult(setting, o, a, b, evaluations)


def _simplex(a: float, b: float) -> np.ndarray:
    x = np.log([a, b])
    return np.array([x, x + [0.35, 0.0], x + [0.0, 0.2]])


# -- envelope and actions -----------------------------------------------------------------
@dataclass(frozen=True)
class Envelope:
    """Critical WOB [N] of each setting (rows, ``names``) at each rotary speed
    (``speeds`` [rad/s]); inf: no stick-slip up to ``max_wob`` [N]. ``rtol``: the
    bisection's relative tolerance."""

    names: tuple
    speeds: np.ndarray
    critical_wob: np.ndarray
    rtol: float
    max_wob: float = math.inf


def envelope(
    case: Case,
    settings: list[Setting],
    speeds,
    model: str | None = None,
    rtol: float = ENVELOPE_RTOL,
    duration: float | None = None,
    workers: int | None = None,
    progress: Progress | None = None,
) -> Envelope:
    """The stick-slip boundary of every setting over ``speeds`` [rad/s] (module doc), looked
    for up to :data:`WOB_RANGE` times the case's WOB (scaled with the speed above the
    operating one, as the boundary grows about linearly with rpm)."""
    speeds = np.asarray(speeds, dtype=float)
    top = WOB_RANGE * case.wob
    scale = [max(1.0, abs(phi / case.rotary_speed)) if case.rotary_speed else 1.0 for phi in speeds]
    tasks = [
        (at_speed(case, s.top, phi), model, rtol, duration, top * f) for s in settings for phi, f in zip(speeds, scale)
    ]
    values = _map(_critical_task, tasks, workers, progress)
    grid = np.array(values, dtype=float).reshape(len(settings), len(speeds))
    return Envelope(tuple(s.name for s in settings), speeds, grid, rtol, top)


@dataclass(frozen=True)
class Action:
    """One thing the driller can change, with the predicted outcome at the new point."""

    kind: str  # "controller" | "reduce WOB" | "raise rpm" | "none"
    text: str
    wob: float  # [N]
    rotary_speed: float  # [rad/s]
    outcome: Outcome | None
    critical_wob: float | None = None  # at the operating rpm with this action [N]


def speed_to_clear(env: Envelope, row: int, wob: float) -> float | None:
    """Lowest rotary speed [rad/s] on the envelope's row where the boundary exceeds
    ``wob`` [N] (linear between speeds); None if none does."""
    w = env.critical_wob[row]
    for k in range(len(env.speeds)):
        if not w[k] > wob:  # below, or nan (failed)
            continue
        if w[k] > wob:
            if k == 0:
                return float(env.speeds[0])
            if not (math.isfinite(w[k]) and math.isfinite(w[k - 1])):
                return float(env.speeds[k])
            f = (wob - w[k - 1]) / (w[k] - w[k - 1])
            return float(env.speeds[k - 1] + f * (env.speeds[k] - env.speeds[k - 1]))
    return None


def rank_actions(
    case: Case,
    settings: list[Setting],
    env: Envelope,
    current: int,
    model: str | None = None,
    duration: float | None = None,
    speed_limit: float | None = None,
    workers: int | None = None,
    progress: Progress | None = None,
) -> list[Action]:
    """Actions ranked by predicted severity (then: keep WOB and rpm before raising rpm
    before reducing WOB). ``current``: the row of the setting in use."""
    phi, wob = case.rotary_speed, case.wob
    k_op = int(np.argmin(np.abs(env.speeds - phi)))
    candidates: list[tuple[str, str, float, float, TopDrive, float | None]] = []
    for row, s in enumerate(settings):
        if row == current:
            continue
        text = f"switch the top drive to {s.name} ({_gains_text(s.gains)})"
        candidates.append(("controller", text, wob, phi, s.top, float(env.critical_wob[row, k_op])))
    own = settings[current]
    wc = float(env.critical_wob[current, k_op])
    if math.isfinite(wc) and wc <= wob:  # nan (failed) and inf give no WOB action
        target = WOB_MARGIN * wc
        candidates.append(("reduce WOB", f"reduce WOB to {target / 1e3:.1f} kN", target, phi, own.top, wc))
    up = speed_to_clear(env, current, wob / WOB_MARGIN)
    if up is not None and up > phi:
        target = RPM_MARGIN * up
        if speed_limit is None or target <= speed_limit:
            candidates.append(
                ("raise rpm", f"raise rpm to {target * 30 / math.pi:.0f} rpm", wob, target, own.top, None)
            )
    tasks = [(case.replace(top=top, wob=w, rotary_speed=r), model, duration) for _, _, w, r, top, _ in candidates]
    outcomes = _map(_outcome_task, tasks, workers, progress)
    order = {"controller": 0, "raise rpm": 1, "reduce WOB": 2}
    actions = [Action(k, t, w, r, o, c) for (k, t, w, r, _top, c), o in zip(candidates, outcomes)]
    actions.sort(key=lambda a: (a.outcome.stick_slip, _severity_key(a.outcome.severity), order[a.kind]))
    return actions


def _severity_key(severity) -> float:
    return math.inf if severity is None or not math.isfinite(severity) else severity


def _gains_text(gains: dict) -> str:
    units = {"kp": "N*m*s/rad", "ki": "N*m/rad", "Z": "N*m*s/rad", "filter_time": "s", "bandwidth": "rad/s"}
    parts = []
    for key, value in gains.items():
        unit = units.get(key, "")
        parts.append(f"{key} = {value:.4g}{' ' + unit if unit else ''}")
    return ", ".join(parts) if parts else "no gains"


def explain_limit(setting: Setting, drive: Drive, string: StringQuantities, outcome: Outcome) -> list[str]:
    """Why a setting does (not) cure stick-slip, in numbers: the absorption band of its
    reflection coefficient, the drive's inertia reactance at w_1 against Z, the peak motor
    torque against the limit."""
    lines = []
    omega = np.geomspace(0.05 * string.first_frequency, 20 * string.first_frequency, 4000)
    r = reflection(setting, drive, string, omega)
    r1 = float(np.abs(reflection(setting, drive, string, [string.first_frequency])[0]))
    band = closed_form.absorption_band(omega, r)
    lines.append(
        f"|r| at w_1 = {string.first_frequency:.4g} rad/s: {r1:.3f} "
        f"(absorbs {100 * (1 - r1**2):.0f} % of the wave energy)"
    )
    if band is None:
        lines.append("|r| > 0.5 at every frequency: the top reflects most of every wave")
    else:
        lines.append(
            f"absorption band (|r| <= 0.5): {band[0]:.3g} to {band[1]:.3g} rad/s "
            f"({band[0] / string.first_frequency:.2f} to {band[1] / string.first_frequency:.2f} w_1)"
        )
    if outcome.stick_slip and outcome.period:
        w_cycle = 2.0 * math.pi / outcome.period
        r_cycle = float(np.abs(reflection(setting, drive, string, [w_cycle])[0]))
        why = (
            "the cycle moves off the absorbed frequency"
            if r_cycle > 0.5
            else (
                f"the top absorbs most of it, yet the bit's velocity weakening (c_b + f' = "
                f"{string.bit_load_damping:.3g} N*m*s/rad at the operating speed) feeds the cycle"
                if string.bit_load_damping < 0
                else "the top absorbs most of it: the cycle is sustained by the friction drop at each stick"
            )
        )
        lines.append(
            f"the stick-slip cycle runs at {w_cycle:.4g} rad/s ({w_cycle / string.first_frequency:.2f} w_1, period "
            f"{outcome.period:.4g} s), where |r| = {r_cycle:.3f}: {why}"
        )
    lines.append(
        f"drive inertia reactance at w_1: J_t w_1 = {drive.inertia * string.first_frequency:.4g} N*m*s/rad "
        f"= {drive.inertia * string.first_frequency / string.impedance:.2f} Z (Z = {string.impedance:.4g} N*m*s/rad)"
    )
    if outcome.peak_torque is not None:
        limit = drive.torque_limit
        lines.append(
            f"peak motor torque {outcome.peak_torque / 1e3:.3g} kN*m"
            + (
                f" (limit {limit / 1e3:.3g} kN*m{', saturated' if outcome.peak_torque >= limit * 0.999 else ''})"
                if limit
                else ""
            )
        )
    return lines


# -- the whole study ------------------------------------------------------------------------
#: Rotary speeds of the envelope as multiples of the operating speed [-].
SPEED_FACTORS = (0.5, 1.0, 1.5)


@dataclass
class MitigationReport:
    """Everything ``stickslip mitigate`` prints and plots (module doc), SI."""

    case: Case
    model: str
    drive: Drive
    string: StringQuantities
    settings: list
    current: int  # row of the setting in use (the case's own top, or the stiff baseline)
    outcomes: list  # Outcome of each setting at the operating point
    envelope: Envelope
    omega: np.ndarray
    reflections: np.ndarray  # (settings, omega) complex r
    margins: list
    actions: list
    tuning: TuningResult | None
    own_outcome: Outcome | None = None  # the case's own top when it is not in the envelope (constant torque)
    passivity: list = field(default_factory=list)  # min Re H / Z of each setting (>= 0: passive top)

    @property
    def operating_column(self) -> int:
        return int(np.argmin(np.abs(self.envelope.speeds - self.case.rotary_speed)))

    def critical_at_operating(self, row: int) -> float:
        """Critical WOB [N] of setting ``row`` at the operating rotary speed."""
        return float(self.envelope.critical_wob[row, self.operating_column])

    def gain(self, row: int) -> float:
        """Critical WOB of ``row`` over that of the setting in use, at the operating rpm [-]."""
        base = self.critical_at_operating(self.current)
        return self.critical_at_operating(row) / base if base > 0 else math.inf

    @property
    def best(self) -> int:
        """Row with the highest critical WOB at the operating rpm."""
        return max(range(len(self.settings)), key=self.critical_at_operating)


def mitigate(
    case: Case,
    model: str | None = None,
    speeds=None,
    drive: Drive | None = None,
    tune: bool = True,
    rtol: float = ENVELOPE_RTOL,
    duration: float | None = None,
    workers: int | None = None,
    progress: Progress | None = None,
) -> MitigationReport:
    """Settings, tuning, envelope and ranked actions for ``case`` (module doc).

    ``speeds`` [rad/s]: the envelope's rotary speeds (default :data:`SPEED_FACTORS` times
    the operating speed); ``drive``: default :func:`drive_of` (case); ``duration`` [s]:
    of every run, the bisection's included (default: the case's duration -- shorter than
    the bisection's own default of 30 first periods, so the boundary is that of a run of
    the case's length; lengthen it to settle slow transients). A case driven by a
    constant motor torque (no set point) is operated at the mean table speed of its own
    run, which the speed-controlled settings then take as their set point.
    """
    name = (model or case.model).strip().lower()
    case = case.replace(model=name)
    duration = case.duration if duration is None else duration
    drive = drive or drive_of(case)
    own_outcome = None
    if case.top.kind == "motor":
        own_outcome = run_outcome(case, name, duration)
        case = case.replace(rotary_speed=own_outcome.mean_table_speed)
    if case.rotary_speed == 0.0:
        raise InputError("rotary_speed", 0.0, "a nonzero operating rotary speed (mitigation compares set points)")
    string = string_quantities(case, name)
    settings = literature_settings(case, drive, string)
    stages = (0.0, 0.35 if tune else 0.0, 0.85, 1.0)
    tuning = None
    if tune:
        tuning = optimise_soft_speed(
            case, drive, string, name, duration, workers=workers, progress=part(progress, stages[0], stages[1])
        )
        settings.append(tuning.setting)
    names = [s.name for s in settings]
    current = names.index("as-given") if "as-given" in names else names.index("stiff")  # the stiff PI stands in
    speeds = np.asarray(speeds if speeds is not None else [f * case.rotary_speed for f in SPEED_FACTORS], float)
    if not np.any(np.isclose(speeds, case.rotary_speed)):
        speeds = np.sort(np.append(speeds, case.rotary_speed))
    env = envelope(case, settings, speeds, name, rtol, duration, workers, part(progress, stages[1], stages[2]))
    tasks = [(case.replace(top=s.top), name, duration) for s in settings]
    outcomes = _map(_outcome_task, tasks, workers, None)
    actions = rank_actions(
        case, settings, env, current, name, duration, drive.speed_limit, workers, part(progress, stages[2], stages[3])
    )
    omega = np.geomspace(0.05, 50.0, 1500) * string.first_frequency
    reflections = np.array([reflection(s, drive, string, omega) for s in settings])
    passivity = [
        closed_form.passivity_index(
            closed_form.top_impedance(s.top.control, s.top.inertia or drive.inertia, s.top.damping, omega),
            string.impedance,
        )
        for s in settings
    ]
    margin_grid = np.geomspace(1e-3, 1e3, 20000) * string.first_frequency
    report_margins = [margins(s, drive, string, margin_grid) for s in settings]
    return MitigationReport(
        case,
        name,
        drive,
        string,
        settings,
        current,
        outcomes,
        env,
        omega,
        reflections,
        report_margins,
        actions,
        tuning,
        own_outcome,
        passivity,
    )
