"""Convergence as a feature: refine the discretisation until the answer stops moving.

A lumped chain of N elements and a distributed string of cells of length dx are
approximations of the continuous string; every number they give carries a discretisation
error. :func:`converge` runs a model at N, 2N, 4N, ... elements (cells), evaluates the
quantities asked for at each level and stops when each changed, between the last two
levels, by less than ``tolerance`` relative to its value. It reports the finest level's
values with an error estimate, the observed order and the whole ladder, so that no
number leaves the tool without its discretisation error.

Error estimate (finest level q_k, with d_k = q_k - q_{k-1}):

* |d_k|, the last change itself: an upper bound of the remaining error for a monotone
  convergence of order p >= 1 (the remainder is |d_k| r / (1 - r) <= |d_k| for
  r = d_k / d_{k-1} <= 1/2);
* from three levels whose differences shrink monotonically but slowly (1/2 < r < 1), the
  larger geometric (Richardson) remainder |d_k| r / (1 - r); the observed order
  p = -log2 r (for a halving of the element length) is reported whenever 0 < r < 1.

The finest level's value is the answer; it is not extrapolated.

A quantity's own method error (e.g. the bisection tolerance of a critical WOB) is added
to its discretisation error. A quantity that exists at some levels and not at others (a
period where one level sticks and the next does not) is not converged, whatever the
numbers say. A model with nothing to refine (the pendulum, a chain given directly) is
reported as exact in its discretisation: one level, discretisation error 0.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field

from ..config.case import Case
from ..errors import InputError, quiet_physics, require_positive
from ..models import build_model
from ..models.defaults import CRITICAL_RTOL
from ..solvers.progress import Progress, Steps

#: Default relative tolerance of a converged quantity [-].
DEFAULT_TOLERANCE = 0.01
#: Most refinement levels tried (N, 2N, ..., 2^(levels-1) N).
MAX_LEVELS = 5
#: Finest discretisation a ladder may reach: elements (lumped) or cells (distributed).
MAX_ELEMENTS = 4096
#: Quantities of a run summary that :func:`run_quantities` reports.
RUN_QUANTITIES = ("period", "stick_fraction", "peak_bit_speed", "severity")

#: an evaluation: quantity name -> value, or (value, method error); None when undefined
Evaluation = Mapping[str, "float | None | tuple[float | None, float]"]


@dataclass(frozen=True)
class Level:
    """One rung of the ladder: ``elements`` elements/cells and what was evaluated there."""

    elements: int | None
    element_length: float | None
    values: dict

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class Estimate:
    """A converged (or not) quantity: the finest level's value and its error.

    ``error`` [same unit as value] = discretisation error + method error; ``order`` is the
    observed order of convergence in the element length (None where it cannot be seen).
    """

    name: str
    value: float | None
    error: float | None
    discretisation_error: float | None
    method_error: float
    order: float | None
    converged: bool

    @property
    def relative_error(self) -> float | None:
        if self.value is None or self.error is None or self.value == 0:
            return None
        return self.error / abs(self.value)

    def to_dict(self) -> dict:
        return {**asdict(self), "relative_error": self.relative_error}


@dataclass(frozen=True)
class Convergence:
    """The result of :func:`converge` (module doc)."""

    model: str
    tolerance: float
    converged: bool
    estimates: dict
    levels: list = field(default_factory=list)
    reason: str = ""

    def __getitem__(self, name: str) -> Estimate:
        return self.estimates[name]

    def to_dict(self) -> dict:
        return {
            "model": self.model,
            "tolerance": self.tolerance,
            "converged": self.converged,
            "reason": self.reason,
            "quantities": {k: e.to_dict() for k, e in self.estimates.items()},
            "levels": [level.to_dict() for level in self.levels],
        }


def refinable(case: Case, model: str | None = None) -> bool:
    """Whether ``model`` (default the case's) discretises a sectioned string."""
    name = (model or case.model).strip().lower()
    return name in ("lumped", "distributed") and case.string is not None and case.chain is None


def starting_elements(case: Case, model: str | None = None) -> int:
    """Elements (cells) of the case's own discretisation: the ladder's first rung."""
    name = (model or case.model).strip().lower()
    if case.elements is not None:
        return int(case.elements)
    meshed = _meshed_length(case)
    if case.element_length is not None:
        return max(1, round(meshed / case.element_length))
    if name == "distributed":
        from ..models.distributed import DEFAULT_CELL

        return max(1, round(meshed / DEFAULT_CELL))
    from ..systems.chain import DEFAULT_ELEMENTS

    return DEFAULT_ELEMENTS


def _meshed_length(case: Case) -> float:
    flags = case.string.bha_flags
    rigid = case.bha == "rigid"
    return sum(s.length for s, f in zip(case.string.sections, flags) if not (rigid and f))


def converge(
    case: Case,
    evaluate: Callable[[Case], Evaluation],
    model: str | None = None,
    tolerance: float = DEFAULT_TOLERANCE,
    start: int | None = None,
    max_levels: int = MAX_LEVELS,
    max_elements: int = MAX_ELEMENTS,
    progress: Progress | None = None,
) -> Convergence:
    """Refine ``case`` under ``model`` until ``evaluate`` converges (module doc).

    Parameters
    ----------
    case : Case
        The case; its ``elements``/``element_length`` is the first rung unless ``start``.
    evaluate : callable
        ``evaluate(case) -> {name: value or (value, method_error) or None}``, run at each
        level on the refined case.
    model : str, optional
        ``lumped`` or ``distributed`` (default the case's model).
    tolerance : float
        Relative change [-] below which a quantity is converged, > 0.
    start : int, optional
        Elements (cells) of the first rung, >= 1.
    max_levels : int
        Most rungs, >= 2 (one rung only for a model with nothing to refine).
    max_elements : int
        Finest discretisation allowed; the ladder stops (not converged) before passing it.
    progress : callable, optional
        ``progress(done, total)`` told the fraction done, each level's own work included.
    """
    tolerance = require_positive("tolerance", tolerance)
    if int(max_levels) != max_levels or max_levels < 2:
        raise InputError("max_levels", max_levels, "a whole number >= 2")
    name = (model or case.model).strip().lower()
    case = case.replace(model=name)
    if not refinable(case, name):
        with Steps(progress, 1) as steps, steps.next():
            values = _normalise(evaluate(case))
        estimates = {
            k: Estimate(k, v, None if v is None else m, 0.0 if v is not None else None, m, None, True)
            for k, (v, m) in values.items()
        }
        return Convergence(
            name,
            tolerance,
            True,
            estimates,
            [Level(None, None, {k: v for k, (v, _) in values.items()})],
            "nothing to refine: the model has no discretisation error",
        )
    n = int(start) if start is not None else starting_elements(case, name)
    if n < 1:
        raise InputError("start", start, "a whole number of elements >= 1")
    levels: list[Level] = []
    history: list[dict] = []
    method: dict[str, float] = {}
    reason = ""
    converged = False
    with Steps(progress, max_levels) as steps:
        for _ in range(max_levels):
            if n > max_elements:
                reason = f"stopped before {n} elements (more than max_elements = {max_elements})"
                break
            refined = case.replace(elements=n, element_length=None)
            with steps.next(), quiet_physics():
                values = _normalise(evaluate(refined))
            history.append({k: v for k, (v, _) in values.items()})
            method.update({k: max(method.get(k, 0.0), m) for k, (_, m) in values.items()})
            levels.append(Level(n, _meshed_length(case) / n, history[-1]))
            if len(history) >= 2:
                estimates = _estimates(history, method, tolerance)
                if all(e.converged for e in estimates.values()):
                    converged = True
                    break
            n *= 2
        else:
            reason = f"not converged to {tolerance:g} in {max_levels} levels"
    estimates = _estimates(history, method, tolerance) if len(history) >= 2 else _single(history, method)
    if converged:
        reason = f"converged to {tolerance:g} at {levels[-1].elements} elements"
    elif not reason:
        reason = "not converged"
    return Convergence(name, tolerance, converged, estimates, levels, reason)


def _normalise(values: Evaluation) -> dict[str, tuple[float | None, float]]:
    out = {}
    for k, v in dict(values).items():
        if isinstance(v, tuple):
            value, err = v
        else:
            value, err = v, 0.0
        if value is not None:
            value = float(value)
            if not math.isfinite(value):
                value = None
        out[str(k)] = (value, float(err))
    return out


def _single(history: list[dict], method: dict) -> dict:
    last = history[-1] if history else {}
    return {k: Estimate(k, v, None, None, method.get(k, 0.0), None, False) for k, v in last.items()}


def _estimates(history: list[dict], method: dict, tolerance: float) -> dict:
    out = {}
    for name in history[-1]:
        series = [h.get(name) for h in history]
        value = series[-1]
        m = method.get(name, 0.0)
        if all(v is None for v in series[-2:]):
            out[name] = Estimate(name, None, None, None, m, None, True)
            continue
        if any(v is None for v in series[-2:]):
            out[name] = Estimate(name, value, None, None, m, None, False)
            continue
        d2 = series[-1] - series[-2]
        error, order = abs(d2), None
        if len(series) >= 3 and series[-3] is not None:
            d1 = series[-2] - series[-3]
            if d1 != 0.0 and d2 != 0.0:
                r = d2 / d1
                if 0.0 < r < 1.0:
                    error = abs(d2) * max(1.0, r / (1.0 - r))
                    order = -math.log2(r)
            elif d2 == 0.0 and d1 == 0.0:
                order = None
        scale = max(abs(value), 1e-300)
        ok = abs(d2) <= tolerance * scale and error <= tolerance * scale
        out[name] = Estimate(name, value, error + m, error, m, order, ok)
    return out


def run_quantities(case: Case, duration: float | None = None) -> dict:
    """The run summary's period, stick fraction, peak bit speed and severity (
    :data:`RUN_QUANTITIES`) of ``case`` under its model, the run solved for its summary only
    where the model offers it (``summary_only``: memory bounded in the duration)."""
    model = build_model(case)
    only = getattr(model, "summary_only", None)
    summary = only(duration) if only is not None else model.summary(model.simulate(duration))
    return {name: getattr(summary, name) for name in RUN_QUANTITIES} | {"stick_slip": float(summary.stick_slip)}


#: ``onset`` codes of :func:`critical_quantity`
ONSET_FOUND, ONSET_NONE, ONSET_TRANSIENT = 1.0, 0.0, -1.0


def critical_quantity(case: Case, rtol: float = CRITICAL_RTOL) -> dict:
    """The critical WOB [N] of ``case`` under its model, with the bisection's tolerance as
    its method error, and ``onset``: 1 where a stick-slip cycle appears, 0 where no WOB up
    to the search limit gives one (critical WOB inf), -1 where sticking occurs only as a
    transient (critical WOB undefined, :mod:`stickslip.models.regimes`). The critical WOB
    is None unless the onset is found."""
    from ..models.defaults import uses_closed_form

    model = build_model(case)
    if uses_closed_form(model):  # exact onset, root-found to ~1e-12 relative
        wc, err = model.critical_wob(), 1e-12
    else:
        wc, err = model.critical_wob(rtol=rtol), rtol
    if math.isnan(wc):
        return {"critical_wob": None, "onset": ONSET_TRANSIENT}
    if not math.isfinite(wc):
        return {"critical_wob": None, "onset": ONSET_NONE}
    return {"critical_wob": (wc, err * wc), "onset": ONSET_FOUND}
