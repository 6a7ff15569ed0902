"""One recommended answer with its uncertainty: the model ladder (``stickslip advise``).

For a case at its rotary speed, :func:`advise` climbs the ladder of string models

1. the pendulum by each equivalence rule (``tang2017``, ``rigid-bha``, ``first-mode``):
   exact onset (closed form) or bisection;
2. the lumped chain, refined until its critical WOB converges
   (:func:`stickslip.studies.convergence.converge`);
3. the distributed string, refined the same way;

and says which answer to trust and why:

* the **reference** is the converged distributed answer (the continuous string); failing
  that the converged lumped one; failing both, no model is trusted and the spread is all
  the tool can say (a case given as J and K directly has only the pendulum, its reference);
* every other model **agrees** when its critical WOB lies within the sum of its own error
  and the reference's; otherwise it **does not apply** to this string, with the reason
  the tool can see (its natural frequency against the string's first mode, a
  discretisation that did not converge, a heavy or light BHA);
* the **safe WOB** at the operating speed is the lowest critical WOB minus its error
  over the credible models (reference and those that agree), and the **spread** is the
  range of their critical WOBs;
* on the **lossless string** (``[damping] string_ratio = 0``, the singular limit:
  :func:`stickslip.models.regimes.lossless_string`) the lumped and distributed critical
  WOBs are undefined (transient only) at every level, so the verdict is that the critical
  WOB is undefined, with the modal evidence and the change that makes it defined
  (``string_ratio`` > 0); the pendulum rows keep their numbers (their own mode-1 damping)
  but do not apply to the string they stand for.

Units SI: N, rad/s, s.
"""

from __future__ import annotations

import dataclasses
from dataclasses import asdict, dataclass, field

from ..config.case import EQUIVALENTS, Case
from ..errors import InputError, quiet_physics
from ..models import build_model
from ..models.regimes import LosslessString, lossless_string
from ..solvers.progress import Progress, part
from .convergence import (
    DEFAULT_TOLERANCE,
    MAX_LEVELS,
    ONSET_TRANSIENT,
    converge,
    critical_quantity,
    refinable,
)

#: statuses of a model's row
REFERENCE, AGREES, DOES_NOT_APPLY, UNTRUSTED = "reference", "agrees", "does not apply", "not converged"


@dataclass(frozen=True)
class ModelAnswer:
    """One rung of the ladder: a model's critical WOB [N] with its error [N]."""

    label: str
    model: str
    critical_wob: float | None
    error: float | None
    natural_frequency: float
    converged: bool
    elements: int | None
    status: str = ""
    why: str = ""
    onset: float = 1.0

    def to_dict(self) -> dict:
        out = asdict(self)
        out["critical_wob_N"] = out.pop("critical_wob")
        out["error_N"] = out.pop("error")
        out["natural_frequency_rad_s"] = out.pop("natural_frequency")
        return out


@dataclass(frozen=True)
class Advice:
    """The answer of :func:`advise` (module doc)."""

    case: str
    wob: float
    rotary_speed: float
    answers: list
    reference: str | None
    safe_wob: float | None
    spread: tuple | None
    verdict: str
    notes: list = field(default_factory=list)
    lossless: LosslessString | None = None

    def to_dict(self) -> dict:
        return {
            "lossless": None if self.lossless is None else self.lossless.to_dict(),
            "case": self.case,
            "wob_N": self.wob,
            "rotary_speed_rad_s": self.rotary_speed,
            "reference": self.reference,
            "safe_wob_N": self.safe_wob,
            "spread_N": None if self.spread is None else list(self.spread),
            "verdict": self.verdict,
            "notes": list(self.notes),
            "models": [a.to_dict() for a in self.answers],
        }


def _variants(case: Case) -> list[tuple[str, Case]]:
    out = []
    if case.string is not None and case.inertia is None and case.stiffness is None:
        out += [(f"pendulum ({rule})", case.replace(model="pendulum", equivalent=rule)) for rule in EQUIVALENTS]
    else:
        out.append(("pendulum", case.replace(model="pendulum")))
    if case.string is not None or case.chain is not None:
        out.append(("lumped", case.replace(model="lumped")))
    if case.string is not None:
        out.append(("distributed", case.replace(model="distributed")))
    return out


def advise(
    case: Case,
    tolerance: float = DEFAULT_TOLERANCE,
    max_levels: int = MAX_LEVELS,
    models: tuple[str, ...] | None = None,
    progress: Progress | None = None,
) -> Advice:
    """Run the model ladder on ``case`` at its rotary speed and give the trusted answer.

    Parameters
    ----------
    case : Case
        The well's case; its WOB is the operating point judged against the answer.
    tolerance : float
        Relative tolerance [-] of the converged critical WOBs (and of the bisection).
    max_levels : int
        Most refinement levels per discretised model.
    models : tuple of str, optional
        Restrict the ladder to these model names (``pendulum``, ``lumped``, ``distributed``).
    progress : callable, optional
        ``progress(done, total)``: each rung an equal share.
    """
    if case.wob_series is not None or case.rotary_speed_series is not None:
        raise InputError("operation", "a series", "constant WOB and rotary speed (advice is for an operating point)")
    variants = _variants(case)
    if models is not None:
        wanted = {m.strip().lower() for m in models}
        variants = [(label, c) for label, c in variants if c.model in wanted]
        if not variants:
            raise InputError("models", ",".join(models), "one or more of pendulum, lumped, distributed")
    rtol = min(tolerance / 4.0, 2e-3)
    raw: list[ModelAnswer] = []
    for i, (label, variant) in enumerate(variants):
        share = part(progress, i / len(variants), (i + 1) / len(variants))
        with quiet_physics():
            omega = float(build_model(variant).natural_frequencies(1)[0])
            if refinable(variant):
                result = converge(
                    variant,
                    lambda c: critical_quantity(c, rtol),
                    tolerance=tolerance,
                    max_levels=max_levels,
                    progress=share,
                )
                est = result["critical_wob"]
                raw.append(
                    ModelAnswer(
                        label,
                        variant.model,
                        est.value,
                        est.error,
                        omega,
                        result.converged,
                        result.levels[-1].elements,
                        why=result.reason,
                        onset=result["onset"].value,
                    )
                )
            else:
                found = critical_quantity(variant, rtol)
                wc, err = found["critical_wob"] if found["critical_wob"] is not None else (None, None)
                raw.append(
                    ModelAnswer(
                        label, variant.model, wc, err, omega, True, None, why="no discretisation", onset=found["onset"]
                    )
                )
        if progress is not None:
            progress((i + 1) / len(variants), 1.0)
    strings = [c for _, c in variants if c.model in ("lumped", "distributed")]
    return _judge(case, raw, lossless_string(strings[0]) if strings else None)


def _judge(case: Case, raw: list[ModelAnswer], lossless: LosslessString | None = None) -> Advice:
    """The statuses, safe WOB and verdict of the ladder's answers ``raw`` (module doc);
    ``lossless``: the evidence that the case's string is the lossless singular limit."""
    by_label = {a.label: a for a in raw}
    reference = None
    for label in ("distributed", "lumped"):
        a = by_label.get(label)
        if a is not None and a.converged:
            reference = a
            break
    if reference is None and len(raw) == 1 and raw[0].label == "pendulum" and case.chain is None:
        reference = raw[0]  # J and K given directly: the pendulum is the case's only model
    notes: list[str] = []
    answers: list[ModelAnswer] = []
    for a in raw:
        if reference is not None and a.label == reference.label:
            why = f"the converged {a.model} string ({a.elements} elements): the finest model of the continuous string"
            if a.model == "pendulum":
                why = "J and K are given directly: the pendulum is this case's only model"
            answers.append(_with(a, REFERENCE, why))
            continue
        if not a.converged:
            answers.append(_with(a, UNTRUSTED, a.why))
            continue
        if reference is None:
            answers.append(_with(a, UNTRUSTED, "no converged continuous-string answer to compare with"))
            continue
        status, why = _compare(a, reference)
        answers.append(_with(a, status, why))
    if lossless is not None:
        answers = [_lossless_row(a, lossless) for a in answers]
    credible = [a for a in answers if a.status in (REFERENCE, AGREES)]
    finite = [a for a in credible if a.critical_wob is not None]
    safe = spread = None
    if reference is None:
        verdict = "no model converged: no trusted answer (see the notes); raise the levels or the tolerance"
        values = [a.critical_wob for a in answers if a.critical_wob is not None]
        spread = (min(values), max(values)) if values else None
    elif lossless is not None and reference.critical_wob is None and reference.onset == ONSET_TRANSIENT:
        verdict = f"critical WOB undefined (transient only): {lossless.reason}"
    elif not finite:
        verdict = f"no sustained stick-slip at this speed by the reference: {_no_onset(reference)}"
    else:
        safe = min(a.critical_wob - (a.error or 0.0) for a in finite)
        spread = (min(a.critical_wob for a in finite), max(a.critical_wob for a in finite))
        if case.wob < safe:
            verdict = f"safe: {case.wob / 1e3:.4g} kN is {(safe - case.wob) / 1e3:.4g} kN below the onset"
        elif case.wob <= spread[1] + max(a.error or 0.0 for a in finite):
            verdict = (
                f"at the onset: {case.wob / 1e3:.4g} kN lies within the credible models' critical WOBs; "
                f"reduce WOB below {safe / 1e3:.4g} kN"
            )
        else:
            verdict = f"stick-slip expected: reduce WOB below {safe / 1e3:.4g} kN or raise the rotary speed"
    if case.rotary_speed == 0.0:
        notes.append("rotary speed 0: the critical WOB is 0 by construction; set the operating speed")
    return Advice(
        case.name,
        case.wob,
        case.rotary_speed,
        answers,
        None if reference is None else reference.label,
        safe,
        spread,
        verdict,
        notes,
        lossless,
    )


def _lossless_row(a: ModelAnswer, lossless: LosslessString) -> ModelAnswer:
    """A row's reason on the lossless string: the string models' undefined onset, the
    pendulum's number from a mode-1 damping the string it stands for does not have above mode 1."""
    if a.model in ("lumped", "distributed") and a.critical_wob is None and a.onset == ONSET_TRANSIENT:
        return _with(a, a.status, "undefined (transient only): the lossless string's singular limit (see the verdict)")
    if a.model == "pendulum" and a.critical_wob is not None and a.status == DOES_NOT_APPLY:
        return _with(
            a,
            a.status,
            f"finds {a.critical_wob / 1e3:.4g} kN from its own mode-1 damping; the string it stands for is "
            "lossless above mode 1 (the singular limit, see the verdict)",
        )
    return a


def _with(a: ModelAnswer, status: str, why: str) -> ModelAnswer:
    return dataclasses.replace(a, status=status, why=why)


def _no_onset(a: ModelAnswer) -> str:
    if a.onset == ONSET_TRANSIENT:
        return "sticking only as a transient (no sustained cycle: critical WOB undefined)"
    return "no stick-slip onset up to the largest WOB tried"


def _compare(a: ModelAnswer, ref: ModelAnswer) -> tuple[str, str]:
    if a.critical_wob is None or ref.critical_wob is None:
        if a.critical_wob is None and ref.critical_wob is None and a.onset == ref.onset:
            return AGREES, f"like the reference: {_no_onset(a)}"
        if a.critical_wob is None:
            return DOES_NOT_APPLY, f"{_no_onset(a)}, where the reference finds {ref.critical_wob / 1e3:.4g} kN"
        return DOES_NOT_APPLY, f"finds {a.critical_wob / 1e3:.4g} kN where the reference finds {_no_onset(ref)}"
    gap = abs(a.critical_wob - ref.critical_wob)
    allowed = (a.error or 0.0) + (ref.error or 0.0)
    rel = gap / ref.critical_wob
    if gap <= allowed:
        return AGREES, f"within the errors ({rel:.2%} from the reference, allowed {allowed / ref.critical_wob:.2%})"
    freq = a.natural_frequency / ref.natural_frequency - 1.0
    if abs(freq) > 0.02:
        reason = f"its natural frequency is {freq:+.1%} off the string's first mode"
    elif a.model == "pendulum":
        reason = (
            "its natural frequency matches the first mode, but its damping and friction act on one "
            "degree of freedom: the higher modes of this string take part in the onset"
        )
    else:
        reason = "its discretisation error is larger than it estimates (refine further)"
    return DOES_NOT_APPLY, f"{rel:.1%} from the reference (allowed {allowed / ref.critical_wob:.2%}): {reason}"
