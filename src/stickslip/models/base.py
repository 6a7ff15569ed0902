"""The model protocol, the registry of string models and what they share.

A string model turns a :class:`~stickslip.config.case.Case` into runs. Every model
registered here (:func:`register_model`; the built-ins are ``pendulum``, ``lumped`` and
``distributed``, one module each) provides

* ``simulate(duration=None)`` -> a run with ``phases``, ``duration`` and ``sample(t)``
  (the keys of :data:`stickslip.analysis.outcome.SAMPLE_KEYS`, SI units);
* ``summary(run)`` -> :class:`~stickslip.analysis.outcome.RunSummary`;
* ``natural_frequencies(count)`` [rad/s] (string fixed at the table, bit free);
* ``mode_shapes(count)`` -> (frequencies, [(depth [m], shape normalised to 1 at the bit)]);
* ``critical_wob()`` [N]: exact onset where a closed form exists, otherwise bisection on
  the simulated outcome (:func:`bisect_critical_wob`).

Damping for ``lumped``/``distributed`` built from a damping ratio: ``damping_placement =
"bit"`` puts the pendulum's c = 2 zeta sqrt(K J) on the bit (so a 1-element chain is the
``absolute`` pendulum); ``"string"`` (lumped only) uses stiffness-proportional dampers
d_i = (2 zeta / omega_1) k_i, giving ratio zeta on the first mode (a 1-element chain is the
``relative`` pendulum).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from ..analysis.cycle import SteadyRotation, operating_speed, steady_rotation
from ..analysis.outcome import WINDOW_FRACTION, RunSummary, streamed, summarise
from ..config.case import Case
from ..errors import InputError, require_positive
from ..physics.topdrive import TopDrive
from ..solvers.events import BitFriction, simulate_chain
from ..solvers.progress import Progress
from ..systems.chain import Chain, release_state
from .defaults import CRITICAL_RTOL, MAX_CRITICAL_WOB
from .regimes import wob_transitions
from .registry import build_model, model_names, register_model

__all__ = ["BaseModel", "Model", "bisect_critical_wob", "bit_friction", "build_model", "model_names", "register_model"]


@runtime_checkable
class Model(Protocol):
    """What every string model provides (module doc)."""

    name: str
    case: Case

    def simulate(self, duration: float | None = None): ...

    def summary(self, run) -> RunSummary: ...

    def natural_frequencies(self, count: int = 5) -> np.ndarray: ...

    def mode_shapes(self, count: int = 5) -> tuple[np.ndarray, list]: ...

    def critical_wob(self, **kwargs) -> float: ...


def bit_friction(case: Case) -> BitFriction:
    """The case's bit friction law with its normal torque W_B R_B_bar [N m]."""
    return BitFriction(case.law, case.wob * case.equivalent_radius)


def top_drive(case: Case, impedance: float | None, omega_1: float) -> TopDrive:
    """The case's top drive, soft-torque gains computed from the pipe impedance Z [N m s/rad]
    and the first natural frequency omega_1 [rad/s] where it asks for them."""
    top = case.top
    if top.kind == "pi" and top.tuning:
        if impedance is None:
            raise InputError(
                "top.tuning", top.tuning, "a string of [[sections]] (soft-torque needs the pipe impedance)"
            )
        return top.tuned(impedance, omega_1)
    return top


def top_impedance(case: Case) -> float | None:
    """Characteristic impedance of the top section [N m s/rad], None without sections."""
    if case.string is None:
        return None
    return case.string.sections[0].impedance


@dataclass
class BaseModel:
    """What the built-in models share: summary, bisected critical WOB, chain runs."""

    case: Case

    name = "model"

    @property
    def first_period(self) -> float:
        return 2.0 * math.pi / float(self.natural_frequencies(1)[0])

    def summary(self, run) -> RunSummary:
        """Model-independent summary (:mod:`stickslip.analysis.outcome`). Under a table-speed
        series, severity and speed ratio are relative to the mean table speed over the window;
        under a constant motor torque, to the drive's steady operating speed."""
        speed = self.case.rotary_speed
        if self.case.rotary_speed_series is not None:
            start = run.duration * (1.0 - WINDOW_FRACTION)
            speed = float(np.mean(run.sample(np.linspace(start, run.duration, 2001))["table_speed"]))
        return summarise(run, speed, self.first_period, reference_speed=self.operating_speed)

    def summary_only(self, duration: float | None = None) -> RunSummary:
        """``summary(simulate(duration))``, the run solved for its summary only where the
        model can (:meth:`summarised_run`); the same summary. For studies that need no
        samples of the run."""
        return self.summarised_run(duration)[1]

    def summarised_run(self, duration: float | None = None, keep: tuple | None = None) -> tuple[object, RunSummary]:
        """(run, ``summary(run)``) of ``simulate(duration)``, the run solved for its summary
        only where the model can (:func:`~stickslip.analysis.outcome.streamed`): a chain run
        (lumped, pendulum off its closed form) releases its slip phases' step data as it
        goes, so memory stays bounded however long the run, and keeps its phases (times,
        outcomes and the state at each phase's start: what the return map needs,
        :func:`stickslip.analysis.cycle.releases`); the distributed string keeps its
        recorded series in a rolling buffer released behind the summary's needs
        (:mod:`stickslip.solvers.characteristics`); sampling released data is refused. The
        summary is the full record's. The closed-form pendulum, a smooth (never sticking)
        law and a run under a table-speed series (its summary samples the table speed)
        return their full run. ``keep=(fields, points)``: the run also keeps those series at
        that many times of the summary's window, read with
        :func:`~stickslip.analysis.outcome.window_samples` (from a full run too)."""
        if self.case.rotary_speed_series is not None:
            run = self.simulate(duration)
            return run, self.summary(run)
        with streamed(self.first_period, keep=keep):
            run = self.simulate(duration)
        return run, self.summary(run)

    def steady_chain(self) -> Chain | None:
        """The chain whose linearisation decides the steady rotation's stability (the
        model's own chain; None if it has none)."""
        build = getattr(self, "chain", None)
        return build() if build is not None else None

    @functools.cached_property
    def operating_speed(self) -> float | None:
        """Steady operating speed [rad/s] under a constant motor torque
        (:func:`stickslip.analysis.cycle.operating_speed`); None for a prescribed speed or
        a speed controller (the table speed is the reference)."""
        if self.case.top.kind != "motor":
            return None
        chain = self.steady_chain()
        return None if chain is None else operating_speed(chain, bit_friction(self.case))

    def steady_rotation(self) -> SteadyRotation | None:
        """The steady rotation at the operating speed and its linear stability
        (:func:`stickslip.analysis.cycle.steady_rotation`), None without a chain."""
        chain = self.steady_chain()
        return None if chain is None else steady_rotation(chain, bit_friction(self.case))

    def modal_damping(self, count: int = 5) -> np.ndarray:
        """Damping ratio zeta [-] of each of the first ``count`` modes; NaN where the model
        does not know it (a model overrides this)."""
        return np.full(count, np.nan)

    def critical_wob(self, **kwargs) -> float:
        """Critical WOB [N] by bisection on the simulated outcome."""
        return bisect_critical_wob(self.case, **kwargs)

    def _run_time(self, duration: float | None) -> float:
        return self.case.duration if duration is None else require_positive("duration", duration)

    def _simulate_chain(self, chain: Chain, duration: float, y0=None):
        """Run ``chain`` with the case's bit friction, from ``y0`` or the case's start."""
        friction = bit_friction(self.case)
        if y0 is None and self.case.start == "release":
            y0 = release_state(chain, friction.break_away_torque)
        inputs = self.case.inputs
        if inputs is not None:  # time-varying phi(t), W(t): exact between knots
            from ..solvers.driven import simulate_driven

            return simulate_driven(chain, friction, duration, y0, inputs=inputs)
        return simulate_chain(chain, friction, duration, y0)


def bisect_critical_wob(
    case: Case,
    model: str | None = None,
    rtol: float = CRITICAL_RTOL,
    duration: float | None = None,
    max_wob: float = MAX_CRITICAL_WOB,
    progress: Progress | None = None,
) -> float:
    """Lowest WOB [N] at which a stick-slip limit cycle exists (``stick-slip`` or ``bistable``).

    From the coarse scan of :func:`stickslip.models.regimes.wob_transitions`, stopped at
    the first WOB with a cycle, and the bisection of that change (each WOB probed until its outcome no
    longer depends on the run length: cycle found, died out, or a transient capped), to a
    relative tolerance ``rtol``; ``duration`` is the first probe run length (default the
    case's duration, doubled up to 4 times while the outcome is open). NaN when sticking occurs only as a transient
    (no cycle: the critical WOB is undefined), inf if no WOB up to ``max_wob`` gives
    stick-slip. ``progress(done, total)`` is told the fraction done.
    """
    if case.wob_series is not None:
        raise InputError("operation.wob_series", "a series", "a constant WOB (the critical WOB is a constant WOB)")
    if case.rotary_speed == 0.0 and case.top.kind == "speed":
        return math.inf  # a table held still: the bit stops once and stays stuck at any WOB
    found = wob_transitions(case, model, rtol, duration=duration, max_wob=max_wob, progress=progress, first_only=True)
    return found.critical_wob
