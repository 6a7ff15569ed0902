"""The commands that run or describe one case: ``run``, ``critical``, ``show``, ``cases``."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Optional

import typer

from ..errors import InputError
from ..units import RPM, parse_quantity
from .common import (
    CaseArg,
    DurationOpt,
    ElementLengthOpt,
    ElementsOpt,
    InertiaOpt,
    JsonOpt,
    ModelOpt,
    MukOpt,
    MusOpt,
    ProgressBar,
    QuietOpt,
    RadiusOpt,
    RpmOpt,
    SetOpt,
    StiffOpt,
    StringModelOpt,
    WobOpt,
    ZetaOpt,
    build_case,
    console,
    fmt,
    guard,
    quantity_table,
    writing,
)


def run(
    case: CaseArg = "tang2017",
    wob: WobOpt = None,
    rpm: RpmOpt = None,
    damping_ratio: ZetaOpt = None,
    damping_model: ModelOpt = None,
    mu_static: MusOpt = None,
    mu_kinetic: MukOpt = None,
    bit_radius: RadiusOpt = None,
    inertia: InertiaOpt = None,
    stiffness: StiffOpt = None,
    duration: DurationOpt = None,
    model: StringModelOpt = None,
    elements: ElementsOpt = None,
    element_length: ElementLengthOpt = None,
    set_: SetOpt = None,
    plot: Annotated[Optional[Path], typer.Option("--plot", help="Write figures (PNG) into this folder.")] = None,
    csv: Annotated[Optional[Path], typer.Option("--csv", help="Write the time series (CSV, SI columns).")] = None,
    dt: Annotated[
        Optional[str], typer.Option("--dt", help="Sampling step of --csv/--plot (default min(5 ms, T_n/200)).")
    ] = None,
    json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Simulate the case and print its stick-slip summary (exact where the physics allows).

    A run of a simulated model that lasts more than a second shows a progress bar on
    stderr (--quiet: none).
    """
    with guard():
        from ..models import build_model
        from ..models.defaults import uses_closed_form

        built = build_case(
            case,
            wob=wob,
            rpm=rpm,
            damping_ratio=damping_ratio,
            damping_model=damping_model,
            mu_static=mu_static,
            mu_kinetic=mu_kinetic,
            bit_radius=bit_radius,
            inertia=inertia,
            stiffness=stiffness,
            duration=duration,
            model=model,
            elements=elements,
            element_length=element_length,
            sets=set_,
        )
        step = parse_quantity("--dt", dt, "time") if dt is not None else None
        chosen = build_model(built)
        if uses_closed_form(chosen):
            _run_pendulum(chosen, step, plot, csv, json, quiet)
        else:
            _run_model(chosen, step, plot, csv, json, quiet)


def _run_pendulum(chosen, step, plot, csv, json, quiet) -> None:
    from ..analysis.pendulum import analyse
    from ..io.files import atomic_write_text, csv_text, json_text
    from ..io.records import run_record, timeseries_columns

    built = chosen.case
    solution = chosen.simulate()
    summary = analyse(solution)
    if summary.regime == "undetermined":
        typer.echo(
            f"warning: the run ended before the motion settled or repeated; lengthen --duration "
            f"(now {built.duration:g} s)",
            err=True,
        )
    record = run_record(chosen, solution)
    written = []
    if csv is not None or plot is not None:
        with writing(f"run {built.name}", quiet):
            samples = solution.sample(solution.time_grid(step))
            if csv is not None:
                written.append(atomic_write_text(csv, csv_text(timeseries_columns(samples))))
            if plot is not None:
                from ..plotting.figures import run_figures, save_figures

                written += save_figures(run_figures(built.name, samples, built.rotary_speed, built.wob), plot)
    if json:
        record["files"] = [str(p) for p in written]
        typer.echo(json_text(record))
        return
    rows = [
        ("WOB", fmt(built.wob / 1e3, "kN") + (" at t = 0 (a series)" if built.wob_series is not None else "")),
        (
            "rotary speed",
            f"{fmt(built.rotary_speed / RPM, 'rpm')} ({fmt(built.rotary_speed, 'rad/s')})"
            + (" at t = 0 (a series)" if built.rotary_speed_series is not None else ""),
        ),
        ("damping model", built.damping_model.name),
        ("stick-slip", fmt(summary.stick_slip) + f" ({summary.regime})"),
        ("slip duration", fmt(summary.slip_duration, "s")),
        ("stick duration", fmt(summary.stick_duration, "s")),
        ("period", fmt(summary.period, "s")),
        ("first bit stop", fmt(summary.first_stop_time, "s")),
        ("max bit speed", fmt(summary.max_bit_speed, "rad/s")),
        ("max / table speed", fmt(summary.speed_ratio)),
        ("severity (ω_max−ω_min)/2ω", fmt(summary.severity)),
        ("steady lag", fmt(summary.steady_lag, "rad")),
        ("critical WOB", fmt(record["critical_wob_N"] / 1e3, "kN")),
    ]
    console().print(quantity_table(f"stickslip run: {built.name} ({built.duration:g} s simulated)", rows))
    for path in written:
        console().print(f"wrote {path}")


def _run_model(chosen, step, plot, csv, json, quiet) -> None:
    from ..io.files import atomic_write_text, csv_text, json_text
    from ..io.records import run_record, timeseries_columns
    from ..models.defaults import sampling_step
    from ..solvers.closed_form import uniform_grid
    from ..solvers.progress import reporting

    built = chosen.case
    with ProgressBar(f"run {built.name} ({chosen.name})", not quiet) as bar, reporting(bar):
        result = chosen.simulate()
    summary = chosen.summary(result)
    record = run_record(chosen, result, summary)
    written = []
    if csv is not None or plot is not None:
        with writing(f"run {built.name} ({chosen.name})", quiet):
            if step is None:
                step = sampling_step(chosen)
            samples = result.sample(uniform_grid(result.duration, step, "--dt"))
            if csv is not None:
                written.append(atomic_write_text(csv, csv_text(timeseries_columns(samples))))
            if plot is not None:
                from ..plotting.figures import model_run_figures, save_figures

                written += save_figures(
                    model_run_figures(f"{built.name} ({chosen.name})", samples, built.rotary_speed, built.wob), plot
                )
    if json:
        record["files"] = [str(p) for p in written]
        typer.echo(json_text(record))
        return
    omegas = ", ".join(f"{w:.5g}" for w in record["natural_frequencies_rad_s"])
    rows = [
        ("model", f"{chosen.name} (friction {built.law.name}, top {built.top.kind}, start {built.start})"),
        ("WOB", fmt(built.wob / 1e3, "kN") + (" at t = 0 (a series)" if built.wob_series is not None else "")),
        (
            "rotary speed",
            f"{fmt(built.rotary_speed / RPM, 'rpm')} ({fmt(built.rotary_speed, 'rad/s')})"
            + (" at t = 0 (a series)" if built.rotary_speed_series is not None else ""),
        ),
        ("natural frequencies", f"{omegas} rad/s"),
        ("stick-slip (after transient)", fmt(summary.stick_slip) + f" ({summary.regime})"),
        ("period (mean)", fmt(summary.period, "s")),
        ("slip / stick of last cycle", f"{fmt(summary.slip_duration, 's')} / {fmt(summary.stick_duration, 's')}"),
        ("stick fraction", fmt(summary.stick_fraction)),
        ("max bit speed", fmt(summary.max_bit_speed, "rad/s")),
        ("max / table speed", fmt(summary.speed_ratio)),
        ("severity (ω_max−ω_min)/2ω", fmt(summary.severity)),
    ]
    title = f"stickslip run: {built.name} ({built.duration:g} s simulated, window from {summary.window_start:.4g} s)"
    console().print(quantity_table(title, rows))
    for path in written:
        console().print(f"wrote {path}")


def _critical_converged(built, tolerance: float, levels: int, json: bool, quiet: bool) -> None:
    """``critical --converge``: the critical WOB with its error from the refinement ladder
    (:func:`stickslip.studies.convergence.converge` of
    :func:`~stickslip.studies.convergence.critical_quantity`), one line and the ladder."""
    from ..io.files import json_text
    from ..models.regimes import lossless_string
    from ..studies.convergence import ONSET_NONE, ONSET_TRANSIENT, critical_quantity
    from ..studies.convergence import converge as run_ladder

    with ProgressBar(f"critical WOB {built.name} ({built.model}, converging)", not quiet) as bar:
        result = run_ladder(built, critical_quantity, tolerance=tolerance, max_levels=levels, progress=bar)
    est, onset = result["critical_wob"], result["onset"].value
    lossless = lossless_string(built) if onset == ONSET_TRANSIENT else None
    if json:
        record = {"case": built.name, "rotary_speed_rad_s": built.rotary_speed, **result.to_dict()}
        if lossless is not None:
            record["reason"] = "undefined at every level of the ladder (the lossless string's singular limit)"
        record["lossless"] = None if lossless is None else lossless.to_dict()
        typer.echo(json_text(record))
        return
    reason = result.reason
    if lossless is not None:
        shown, reason = f"undefined (transient only): {lossless.reason}", "undefined at every level of the ladder"
    elif onset == ONSET_TRANSIENT:
        shown = "undefined: the bit sticks only in transients (no stick-slip cycle at any WOB scanned)"
    elif onset == ONSET_NONE:
        shown = "none up to the search limit"
    elif est.value is None or est.error is None:
        shown = "not defined at every level" if est.value is None else f"{est.value / 1e3:.5g} kN (error unknown)"
    else:
        shown = (
            f"{est.value / 1e3:.5g} ± {est.error / 1e3:.2g} kN (discretisation ±{est.discretisation_error / 1e3:.2g}, "
            f"method ±{est.method_error / 1e3:.2g})"
        )
    lines = [f"critical WOB at {built.rotary_speed / RPM:.6g} rpm ({result.model} model): {shown}; {reason}"]
    for level in result.levels:
        wc = level.values.get("critical_wob")
        size = "" if level.elements is None else f"{level.elements} elements ({level.element_length:.4g} m): "
        lines.append(f"  {size}{'undefined' if wc is None else f'{wc / 1e3:.6g} kN'}")
    console().print("\n".join(lines), highlight=False)


def critical(
    case: CaseArg = "tang2017",
    wob: WobOpt = None,
    rpm: RpmOpt = None,
    damping_ratio: ZetaOpt = None,
    damping_model: ModelOpt = None,
    mu_static: MusOpt = None,
    mu_kinetic: MukOpt = None,
    bit_radius: RadiusOpt = None,
    inertia: InertiaOpt = None,
    stiffness: StiffOpt = None,
    model: StringModelOpt = None,
    elements: ElementsOpt = None,
    element_length: ElementLengthOpt = None,
    set_: SetOpt = None,
    duration: DurationOpt = None,
    converge: Annotated[
        bool,
        typer.Option(
            "--converge",
            help="Refine the lumped chain / distributed cells (N, 2N, ...) until the critical WOB "
            "converges; print it with its discretisation error.",
        ),
    ] = False,
    tolerance: Annotated[float, typer.Option("--tolerance", help="Relative tolerance of --converge [-].")] = 0.01,
    levels: Annotated[int, typer.Option("--levels", help="Most refinement levels of --converge, >= 2.")] = 4,
    json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Critical WOB at the case's rotary speed; with --wob, the critical rotary speed.

    Exact from the onset condition for the Coulomb pendulum under a prescribed speed (see
    `stickslip.physics.critical`); for any other model, friction law or top boundary, found by
    bracketing and bisection on the simulated outcome after the transient (relative
    tolerance 2e-3; --duration sets the run length), with a progress bar on stderr
    (--quiet: none). --converge refines the lumped or distributed model until the critical
    WOB changes by less than --tolerance (`stickslip.studies.convergence`) and reports it
    with its error (discretisation + bisection) and the ladder.
    """
    with guard():
        from ..io.files import json_text
        from ..models import build_model
        from ..models.defaults import CRITICAL_RTOL, MAX_CRITICAL_WOB, uses_closed_form
        from ..physics.critical import critical_friction_drop_number

        built = build_case(
            case,
            wob=wob,
            rpm=rpm,
            damping_ratio=damping_ratio,
            damping_model=damping_model,
            mu_static=mu_static,
            mu_kinetic=mu_kinetic,
            bit_radius=bit_radius,
            inertia=inertia,
            stiffness=stiffness,
            duration=duration,
            model=model,
            elements=elements,
            element_length=element_length,
            sets=set_,
        )
        chosen = build_model(built)
        if converge:
            if wob is not None:
                raise InputError("--wob", wob, "no --wob with --converge (it converges the critical WOB)")
            _critical_converged(built, tolerance, levels, json, quiet)
            return
        if not uses_closed_form(chosen):
            if wob is not None:
                raise InputError(
                    "--wob",
                    wob,
                    "no --wob with this model (the critical rotary speed is exact "
                    "only for the Coulomb pendulum); run the model at several --rpm values",
                )
            from ..models.regimes import wob_transitions

            with ProgressBar(f"critical WOB {built.name} ({chosen.name})", not quiet) as bar:
                found = wob_transitions(
                    built, chosen.name, duration=built.duration if duration is not None else None, progress=bar
                )
            value = found.critical_wob
            record = {
                "case": built.name,
                "model": chosen.name,
                "friction_law": built.law.name,
                "top": built.top.kind,
                "rotary_speed_rad_s": built.rotary_speed,
                "operating_speed_rad_s": chosen.operating_speed,
                "critical_wob_N": None if math.isnan(value) else value,
                "critical_wob_defined": not math.isnan(value),
                "transitions": [t.to_dict() for t in found.transitions],
                "lossless": None if found.lossless is None else found.lossless.to_dict(),
                "method": "regime scan + bisection of every change (cycle from the case's start, "
                "steady rotation's linear stability)",
                "rtol": CRITICAL_RTOL,
            }
            if json:
                typer.echo(json_text(record))
            else:
                if found.lossless is not None:
                    shown = f"undefined (transient only): {found.lossless.reason}"
                elif math.isnan(value):
                    shown = "undefined: the bit sticks only in transients (no stick-slip cycle at any WOB scanned)"
                elif math.isinf(value):
                    shown = f"none up to {_power_of_ten(MAX_CRITICAL_WOB)} N"
                else:
                    shown = f"{value / 1e3:.5g} kN (bisection, ±{CRITICAL_RTOL * 100:g} %)"
                speed = chosen.operating_speed if chosen.operating_speed is not None else built.rotary_speed
                lines = [f"critical WOB at {speed / RPM:.6g} rpm ({chosen.name} model): {shown}"]
                lines += [
                    f"  {t.below} -> {t.above} at {t.wob / 1e3:.5g} kN (±{t.error / 2e3:.2g} kN)"
                    for t in found.transitions
                ]
                console().print("\n".join(lines), highlight=False)
            return
        record = {
            "case": built.name,
            "damping_model": built.damping_model.name,
            "damping_ratio": built.zeta,
            "critical_friction_drop_number": critical_friction_drop_number(built.zeta),
            "rotary_speed_rad_s": built.rotary_speed,
            "critical_wob_N": None,
            "critical_rotary_speed_rad_s": None,
        }
        if wob is None:
            value = built.critical_wob()
            record["critical_wob_N"] = value
            text = f"critical WOB at {built.rotary_speed / RPM:.6g} rpm: " + (
                "none — no WOB gives stick-slip"
                if math.isinf(value)
                else f"{value / 1e3:.7g} kN ({value:.9g} N); stick-slip above it"
            )
        else:
            value = built.critical_rotary_speed()
            record["wob_N"] = built.wob
            record["critical_rotary_speed_rad_s"] = value
            if math.isinf(value):
                text = f"critical rotary speed at {built.wob / 1e3:.6g} kN: none — stick-slip at every speed"
            else:
                text = (
                    f"critical rotary speed at {built.wob / 1e3:.6g} kN: {value / RPM:.7g} rpm "
                    f"({value:.7g} rad/s); stick-slip below it"
                )
        if json:
            typer.echo(json_text(record))
        else:
            typer.echo(text)  # one plain line (no markup, no wrapping): no need to load rich


def _power_of_ten(value: float) -> str:
    """1e8 as '1e8' (Python's 'g' gives '1e+08')."""
    mantissa, exponent = f"{value:.0e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def show(
    case: CaseArg = "tang2017",
    wob: WobOpt = None,
    rpm: RpmOpt = None,
    damping_ratio: ZetaOpt = None,
    damping_model: ModelOpt = None,
    mu_static: MusOpt = None,
    mu_kinetic: MukOpt = None,
    bit_radius: RadiusOpt = None,
    inertia: InertiaOpt = None,
    stiffness: StiffOpt = None,
    duration: DurationOpt = None,
    model: StringModelOpt = None,
    elements: ElementsOpt = None,
    element_length: ElementLengthOpt = None,
    set_: SetOpt = None,
    json: JsonOpt = False,
) -> None:
    """Show the case's parameters, the derived J, K_D, ω_n, c and torques, and the model."""
    with guard():
        from ..io.files import json_text
        from ..io.records import case_record, equivalents_record, model_record
        from ..models import build_model

        built = build_case(
            case,
            wob=wob,
            rpm=rpm,
            damping_ratio=damping_ratio,
            damping_model=damping_model,
            mu_static=mu_static,
            mu_kinetic=mu_kinetic,
            bit_radius=bit_radius,
            inertia=inertia,
            stiffness=stiffness,
            duration=duration,
            model=model,
            elements=elements,
            element_length=element_length,
            sets=set_,
        )
        record = case_record(built)
        chosen = build_model(built)
        record.update(model_record(chosen))
        if built.string is not None:
            record["equivalents"] = equivalents_record(built)
        if json:
            typer.echo(json_text(record))
            return
        if built.string is not None:
            from rich.table import Table

            sections = Table(title=f"{built.name}: string ({built.string.length:g} m)", header_style="bold")
            # the contact (tool-joint) OD column only where a section sets one; "= OD" where
            # a section leaves it out (its wall torque's lever arm is then the body OD / 2)
            contact = any(s.contact_diameter is not None for s in built.string.sections)
            columns = ["section", "length [m]", "OD [mm]", "ID [mm]"]
            columns += ["contact OD [mm]"] if contact else []
            columns += ["ρ [kg/m³]", "G [GPa]", "K [N·m/rad]"]
            for column in columns:
                sections.add_column(column, justify="right")
            for s in built.string.sections:
                cells = [s.name, f"{s.length:g}", f"{s.outer_diameter * 1e3:g}", f"{s.inner_diameter * 1e3:g}"]
                if contact:
                    cells.append("= OD" if s.contact_diameter is None else f"{s.contact_diameter * 1e3:g}")
                cells += [f"{s.density:g}", f"{s.shear_modulus / 1e9:g}", f"{s.torsional_stiffness:.5g}"]
                sections.add_row(*cells)
            console().print(sections)
        rows = [
            ("WOB", fmt(built.wob / 1e3, "kN")),
            ("rotary speed", f"{fmt(built.rotary_speed / RPM, 'rpm')} ({fmt(built.rotary_speed, 'rad/s')})"),
            (
                "bit radius R_B / equivalent 2R_B/3",
                f"{built.bit_radius * 1e3:.5g} / {built.equivalent_radius * 1e3:.5g} mm",
            ),
            ("μ_s / μ_k", f"{built.mu_static:g} / {built.mu_kinetic:g}"),
            ("equivalent inertia J", fmt(record["inertia_kg_m2"], "kg·m²", 7)),
            ("stiffness K_D", fmt(record["stiffness_N_m_rad"], "N·m/rad", 7)),
            ("natural frequency ω_n", fmt(record["natural_frequency_rad_s"], "rad/s", 7)),
            ("damping ratio ζ", fmt(record["damping_ratio"])),
            ("damping coefficient c", fmt(record["damping_coefficient_N_m_s_rad"], "N·m·s/rad")),
            ("damped frequency ω_d", fmt(record["damped_frequency_rad_s"], "rad/s")),
            ("decay rate ζω_n", fmt(record["decay_rate_1_s"], "1/s")),
            ("static torque μ_s W R̄", fmt(record["static_torque_N_m"], "N·m")),
            ("kinetic torque μ_k W R̄", fmt(record["kinetic_torque_N_m"], "N·m")),
            ("break-away angle θ_Br", fmt(record["break_away_relative_angle_rad"], "rad")),
            ("damping model", f"{built.damping_model.name}: {built.damping_model.description}"),
        ]
        console().print(quantity_table(f"{built.name}: equivalent pendulum", rows))
        omegas = ", ".join(f"{w:.5g}" for w in record["natural_frequencies_rad_s"])
        console().print(
            f"model: {chosen.name}; friction law {built.law.name}; top {built.top.kind}; "
            f"first natural frequencies {omegas} rad/s"
        )
        if "equivalents" in record:
            console().print(_equivalents_table(record["equivalents"]))


def _equivalents_table(rows: list[dict]):
    from rich.table import Table

    table = Table(title="equivalent pendulums of the string", header_style="bold")
    for column in ("rule", "J [kg·m²]", "K [N·m/rad]", "ω_n [rad/s]", "critical WOB [kN]"):
        table.add_column(column, justify="right")
    for row in rows:
        table.add_row(
            row["equivalent"],
            f"{row['inertia_kg_m2']:.5g}",
            f"{row['stiffness_N_m_rad']:.5g}",
            f"{row['natural_frequency_rad_s']:.5g}",
            fmt(row["critical_wob_N"] / 1e3),
        )
    return table


def cases(json: JsonOpt = False) -> None:
    """List the built-in cases."""
    with guard():
        from ..config.casefile import builtin_case_path, builtin_cases
        from ..io.files import json_text

        found = builtin_cases()
        if json:
            typer.echo(
                json_text([{"name": k, "description": v, "path": str(builtin_case_path(k))} for k, v in found.items()])
            )
            return
        for name, description in found.items():
            console().print(f"{name}  {description}  [{builtin_case_path(name)}]")
