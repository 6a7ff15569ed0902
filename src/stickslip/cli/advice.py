"""The commands that give one answer with its error: ``converge``, ``advise``."""

from __future__ import annotations

from typing import Annotated, Optional

import typer

from ..errors import InputError
from ..units import RPM
from .common import (
    CaseArg,
    DurationOpt,
    ElementsOpt,
    JsonOpt,
    ProgressBar,
    QuietOpt,
    RpmOpt,
    SetOpt,
    StringModelOpt,
    WobOpt,
    build_case,
    console,
    fmt,
    guard,
)

ToleranceOpt = Annotated[
    float, typer.Option("--tolerance", help="Relative tolerance of a converged quantity [-], e.g. 0.01.")
]
LevelsOpt = Annotated[int, typer.Option("--levels", help="Most refinement levels (N, 2N, 4N, ...), >= 2.")]
WHATS = ("run", "critical")


def converge(
    case: CaseArg = "tang2017",
    model: StringModelOpt = None,
    what: Annotated[
        str, typer.Option("--what", help="run (period, stick fraction, peak speed, severity) | critical (WOB).")
    ] = "run",
    wob: WobOpt = None,
    rpm: RpmOpt = None,
    elements: ElementsOpt = None,
    duration: DurationOpt = None,
    set_: SetOpt = None,
    tolerance: ToleranceOpt = 0.01,
    levels: LevelsOpt = 4,
    json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Refine the lumped chain or distributed string (N, 2N, 4N, ... elements) until the
    run's quantities or the critical WOB change by less than --tolerance; print each with
    its discretisation error and the whole ladder."""
    with guard():
        from ..io.files import json_text
        from ..studies.convergence import ONSET_TRANSIENT, critical_quantity, run_quantities
        from ..studies.convergence import converge as run_ladder

        if what not in WHATS:
            raise InputError("--what", what, "one of " + ", ".join(WHATS))
        built = build_case(case, wob=wob, rpm=rpm, duration=duration, model=model, elements=elements, sets=set_)
        evaluate = run_quantities if what == "run" else critical_quantity
        with ProgressBar(f"converge {built.name}", not quiet) as bar:
            result = run_ladder(built, evaluate, tolerance=tolerance, max_levels=levels, progress=bar)
        if json:
            typer.echo(json_text({"case": built.name, **result.to_dict()}))
            return
        from rich.table import Table

        table = Table(title=f"{built.name}: {result.model} model, {result.reason}", header_style="bold")
        for column in ("quantity", "value", "± error", "relative", "order", "converged"):
            table.add_column(column, justify="right")
        for name, est in result.estimates.items():
            table.add_row(
                name,
                fmt(est.value, digits=7),
                fmt(est.error, digits=2),
                fmt(est.relative_error, digits=2),
                fmt(est.order, digits=2),
                fmt(est.converged),
            )
        console().print(table)
        ladder = Table(title="levels", header_style="bold")
        names = list(result.estimates)
        for column in ("elements", "length [m]", *names):
            ladder.add_column(column, justify="right")
        for level in result.levels:
            ladder.add_row(
                fmt(level.elements),
                fmt(level.element_length, digits=4),
                *(fmt(level.values.get(n), digits=7) for n in names),
            )
        console().print(ladder)
        if what == "critical" and result["onset"].value == ONSET_TRANSIENT:
            from ..models.regimes import lossless_string

            evidence = lossless_string(built)
            if evidence is not None:
                console().print(f"critical WOB undefined (transient only): {evidence.reason}")


def advise(
    case: CaseArg = "tang2017",
    wob: WobOpt = None,
    rpm: RpmOpt = None,
    duration: DurationOpt = None,
    set_: SetOpt = None,
    tolerance: ToleranceOpt = 0.01,
    levels: LevelsOpt = 4,
    models: Annotated[
        Optional[str], typer.Option("--models", help="Comma-separated subset: pendulum,lumped,distributed.")
    ] = None,
    json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """The model ladder (pendulum rules, lumped and distributed converged): which model to
    trust for this string and why, and the safe WOB at the rotary speed with the spread
    across the credible models."""
    with guard():
        from ..io.files import json_text
        from ..studies.advice import advise as climb

        built = build_case(case, wob=wob, rpm=rpm, duration=duration, sets=set_)
        chosen = None if models is None else tuple(m for m in models.split(",") if m.strip())
        with ProgressBar(f"advise {built.name}", not quiet) as bar:
            advice = climb(built, tolerance=tolerance, max_levels=levels, models=chosen, progress=bar)
        if json:
            typer.echo(json_text(advice.to_dict()))
            return
        from rich.table import Table

        table = Table(
            title=f"{built.name}: critical WOB at {built.rotary_speed / RPM:.4g} rpm, model by model",
            header_style="bold",
        )
        for column in ("model", "critical WOB [kN]", "± [kN]", "ω_1 [rad/s]", "elements", "status", "why"):
            table.add_column(column, justify="right" if column not in ("status", "why") else "left")
        for a in advice.answers:
            table.add_row(
                a.label,
                fmt(None if a.critical_wob is None else a.critical_wob / 1e3),
                fmt(None if a.error is None else a.error / 1e3, digits=2),
                fmt(a.natural_frequency),
                fmt(a.elements),
                a.status,
                a.why,
            )
        console().print(table)
        if advice.safe_wob is not None:
            low, high = advice.spread
            console().print(
                f"safe WOB at {built.rotary_speed / RPM:.4g} rpm: below {advice.safe_wob / 1e3:.4g} kN "
                f"(credible onsets {low / 1e3:.4g}–{high / 1e3:.4g} kN; reference: {advice.reference})"
            )
        console().print(f"at {built.wob / 1e3:.4g} kN: {advice.verdict}")
        for note in advice.notes:
            console().print(f"note: {note}")
