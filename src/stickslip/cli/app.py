"""Command-line interface: ``stickslip run | critical | show | modes | compare | map | risk | cases | reproduce``.

The CLI parses units and prints; all physics lives in the library. Bad input prints one
line ``error: <field> = <value> is not allowed: <what is>`` and exits with status 2.
"""

from __future__ import annotations

import contextlib
import math
import sys
import warnings
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.console import Console
from rich.table import Table

from ..errors import InputError, PhysicsWarning, SolverError
from ..units import RPM, parse_quantity

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Torsional stick-slip of drill strings: exact solutions (Tang et al. 2017 and beyond), "
    "operating maps and Monte Carlo risk.\n\n"
    "Bare numbers are SI (N, m, s, kg*m^2, N*m/rad), except rotary speed (rpm). "
    "Any value may carry a unit: '160 kN', '36 klbf', '100 rpm', '10.47 rad/s', '8.5 in'.",
)
console = Console(highlight=False, markup=False, soft_wrap=True, width=None if sys.stdout.isatty() else 140)


def _version(value: bool) -> None:
    if value:
        from .._version import __version__

        typer.echo(f"stickslip {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit.")
    ] = False,
) -> None:
    """Torsional stick-slip of drill strings."""


CaseArg = Annotated[str, typer.Argument(help="Built-in case name or a TOML case file.")]
WobOpt = Annotated[Optional[str], typer.Option("--wob", help="Weight on bit, e.g. '160 kN', '36 klbf' (bare: N).")]
RpmOpt = Annotated[
    Optional[str], typer.Option("--rpm", help="Rotary speed, e.g. '100 rpm', '10.47 rad/s' (bare: rpm).")
]
ZetaOpt = Annotated[Optional[float], typer.Option("--damping-ratio", help="Damping ratio zeta [-].")]
ModelOpt = Annotated[Optional[str], typer.Option("--damping-model", help="paper | absolute | relative.")]
MusOpt = Annotated[Optional[float], typer.Option("--mu-static", help="Static friction coefficient [-].")]
MukOpt = Annotated[Optional[float], typer.Option("--mu-kinetic", help="Kinetic friction coefficient [-].")]
RadiusOpt = Annotated[
    Optional[str], typer.Option("--bit-radius", help="Bit radius R_B, e.g. '108 mm', '4.25 in' (bare: m).")
]
InertiaOpt = Annotated[Optional[str], typer.Option("--inertia", help="Equivalent inertia J (bare: kg*m^2).")]
StiffOpt = Annotated[Optional[str], typer.Option("--stiffness", help="Torsional stiffness K_D (bare: N*m/rad).")]
DurationOpt = Annotated[Optional[str], typer.Option("--duration", help="Simulated time, e.g. '60 s' (bare: s).")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object (SI keys) instead of a table.")]
StringModelOpt = Annotated[
    Optional[str], typer.Option("--model", help="String model: pendulum | lumped | distributed.")
]
ElementsOpt = Annotated[
    Optional[int], typer.Option("--elements", help="Lumped elements (or distributed cells) over the string.")
]
ElementLengthOpt = Annotated[
    Optional[str], typer.Option("--element-length", help="Lumped element / distributed cell length (bare: m).")
]
SetOpt = Annotated[
    Optional[list[str]],
    typer.Option(
        "--set",
        help="Override a case-file value, TABLE.KEY=VALUE, e.g. friction.law=stribeck, "
        "top.kind=pi, top.tuning=soft-torque, model.bha=rigid (repeatable).",
    ),
]


def _fail(message: str, code: int) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


@contextlib.contextmanager
def _guard():
    """Turn input errors into one line + exit 2, solver errors into exit 1; echo warnings."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", PhysicsWarning)
        try:
            yield
        except InputError as exc:
            _fail(str(exc), 2)
        except SolverError as exc:
            _fail(str(exc), 1)
        except OSError as exc:  # e.g. --plot naming an existing file, a read-only folder
            target = f": {exc.filename}" if exc.filename else ""
            _fail(f"cannot write output{target} ({exc.strerror or exc})", 1)
        finally:
            seen = set()
            for item in caught:
                text = str(item.message)
                if issubclass(item.category, PhysicsWarning) and text not in seen:
                    seen.add(text)
                    typer.echo(f"warning: {text}", err=True)


_FLAGS = {
    "wob": "--wob",
    "rotary_speed": "--rpm",
    "damping_ratio": "--damping-ratio",
    "damping_model": "--damping-model",
    "mu_static": "--mu-static",
    "mu_kinetic": "--mu-kinetic",
    "bit_radius": "--bit-radius",
    "inertia": "--inertia",
    "stiffness": "--stiffness",
    "duration": "--duration",
    "model": "--model",
    "elements": "--elements",
    "element_length": "--element-length",
}


def _build_case(
    case,
    wob=None,
    rpm=None,
    damping_ratio=None,
    damping_model=None,
    mu_static=None,
    mu_kinetic=None,
    bit_radius=None,
    inertia=None,
    stiffness=None,
    duration=None,
    model=None,
    elements=None,
    element_length=None,
    sets=None,
):
    from ..config.casefile import load_case

    base = load_case(case, sets)
    changes = {}
    if model is not None:
        changes["model"] = model
    if elements is not None:
        changes["elements"] = elements
        changes["element_length"] = None
    if element_length is not None:
        changes["element_length"] = parse_quantity("--element-length", element_length, "length")
        changes["elements"] = None
    if wob is not None:
        changes["wob"] = parse_quantity("--wob", wob, "force")
    if rpm is not None:
        changes["rotary_speed"] = parse_quantity("--rpm", rpm, "angular_speed")
    if damping_ratio is not None:
        changes["damping_ratio"] = damping_ratio
    if damping_model is not None:
        changes["damping_model"] = damping_model
    if mu_static is not None:
        changes["mu_static"] = mu_static
    if mu_kinetic is not None:
        changes["mu_kinetic"] = mu_kinetic
    if bit_radius is not None:
        changes["bit_radius"] = parse_quantity("--bit-radius", bit_radius, "length")
    if inertia is not None:
        changes["inertia"] = parse_quantity("--inertia", inertia, "inertia")
    if stiffness is not None:
        changes["stiffness"] = parse_quantity("--stiffness", stiffness, "stiffness")
    if duration is not None:
        changes["duration"] = parse_quantity("--duration", duration, "time")
    if changes:
        try:
            return base.replace(**changes)
        except InputError as exc:
            if exc.field in _FLAGS:  # the case file's own values were checked when loaded
                raise type(exc)(_FLAGS[exc.field], exc.value, exc.allowed) from None
            raise
    return base


def _fmt(value, unit: str = "", digits: int = 5) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float) and math.isinf(value):
        return "none (∞)" if value > 0 else "−∞"
    return f"{value:.{digits}g} {unit}".strip()


def _table(title: str, rows: list[tuple[str, str]]) -> Table:
    table = Table(title=title, show_header=True, header_style="bold")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for name, value in rows:
        table.add_row(name, value)
    return table


@app.command()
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
) -> None:
    """Simulate the case and print its stick-slip summary (exact where the physics allows)."""
    with _guard():
        from ..models import build_model

        built = _build_case(
            case,
            wob,
            rpm,
            damping_ratio,
            damping_model,
            mu_static,
            mu_kinetic,
            bit_radius,
            inertia,
            stiffness,
            duration,
            model,
            elements,
            element_length,
            set_,
        )
        step = parse_quantity("--dt", dt, "time") if dt is not None else None
        chosen = build_model(built)
        if chosen.name == "pendulum" and chosen.closed_form:
            _run_pendulum(built, step, plot, csv, json)
        else:
            _run_model(chosen, step, plot, csv, json)


def _run_pendulum(built, step, plot, csv, json) -> None:
    from ..analysis.pendulum import analyse
    from ..io.files import atomic_write_text, csv_text, json_text
    from ..io.records import case_record, summary_record, timeseries_columns
    from ..solvers.closed_form import simulate

    solution = simulate(built.pendulum(), built.duration, built.initial_state)
    summary = analyse(solution)
    if summary.regime == "undetermined":
        typer.echo(
            f"warning: the run ended before the motion settled or repeated; lengthen --duration "
            f"(now {built.duration:g} s)",
            err=True,
        )
    record = {**case_record(built), **summary_record(summary), "critical_wob_N": built.critical_wob()}
    written = []
    if csv is not None or plot is not None:
        samples = solution.sample(solution.time_grid(step))
        if csv is not None:
            written.append(atomic_write_text(csv, csv_text(timeseries_columns(samples))))
        if plot is not None:
            from ..plotting.figures import run_figures, save_figures

            written += save_figures(run_figures(built.name, samples, built.rotary_speed), plot)
    if json:
        record["files"] = [str(p) for p in written]
        typer.echo(json_text(record))
        return
    rows = [
        ("WOB", _fmt(built.wob / 1e3, "kN")),
        ("rotary speed", f"{_fmt(built.rotary_speed / RPM, 'rpm')} ({_fmt(built.rotary_speed, 'rad/s')})"),
        ("damping model", built.damping_model.name),
        ("stick-slip", _fmt(summary.stick_slip) + f" ({summary.regime})"),
        ("slip duration", _fmt(summary.slip_duration, "s")),
        ("stick duration", _fmt(summary.stick_duration, "s")),
        ("period", _fmt(summary.period, "s")),
        ("first bit stop", _fmt(summary.first_stop_time, "s")),
        ("max bit speed", _fmt(summary.max_bit_speed, "rad/s")),
        ("max / table speed", _fmt(summary.speed_ratio)),
        ("severity (ω_max−ω_min)/2ω", _fmt(summary.severity)),
        ("steady lag", _fmt(summary.steady_lag, "rad")),
        ("critical WOB", _fmt(record["critical_wob_N"] / 1e3, "kN")),
    ]
    console.print(_table(f"stickslip run: {built.name} ({built.duration:g} s simulated)", rows))
    for path in written:
        console.print(f"wrote {path}")


def _run_model(chosen, step, plot, csv, json) -> None:
    from ..io.files import atomic_write_text, csv_text, json_text
    from ..io.records import case_record, model_record, model_timeseries_columns, run_summary_record
    from ..solvers.closed_form import uniform_grid

    built = chosen.case
    result = chosen.simulate()
    summary = chosen.summary(result)
    record = {**case_record(built), **model_record(chosen), **run_summary_record(summary)}
    written = []
    if csv is not None or plot is not None:
        if step is None:
            step = min(0.005, chosen.first_period / 200.0)
        samples = result.sample(uniform_grid(result.duration, step, "--dt"))
        if csv is not None:
            written.append(atomic_write_text(csv, csv_text(model_timeseries_columns(samples))))
        if plot is not None:
            from ..plotting.figures import model_run_figures, save_figures

            written += save_figures(
                model_run_figures(f"{built.name} ({chosen.name})", samples, built.rotary_speed), plot
            )
    if json:
        record["files"] = [str(p) for p in written]
        typer.echo(json_text(record))
        return
    omegas = ", ".join(f"{w:.5g}" for w in record["natural_frequencies_rad_s"])
    rows = [
        ("model", f"{chosen.name} (friction {built.law.name}, top {built.top.kind}, start {built.start})"),
        ("WOB", _fmt(built.wob / 1e3, "kN")),
        ("rotary speed", f"{_fmt(built.rotary_speed / RPM, 'rpm')} ({_fmt(built.rotary_speed, 'rad/s')})"),
        ("natural frequencies", f"{omegas} rad/s"),
        ("stick-slip (after transient)", _fmt(summary.stick_slip) + f" ({summary.regime})"),
        ("period (mean)", _fmt(summary.period, "s")),
        ("slip / stick of last cycle", f"{_fmt(summary.slip_duration, 's')} / {_fmt(summary.stick_duration, 's')}"),
        ("stick fraction", _fmt(summary.stick_fraction)),
        ("max bit speed", _fmt(summary.max_bit_speed, "rad/s")),
        ("max / table speed", _fmt(summary.speed_ratio)),
        ("severity (ω_max−ω_min)/2ω", _fmt(summary.severity)),
    ]
    title = f"stickslip run: {built.name} ({built.duration:g} s simulated, window from {summary.window_start:.4g} s)"
    console.print(_table(title, rows))
    for path in written:
        console.print(f"wrote {path}")


@app.command()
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
    json: JsonOpt = False,
) -> None:
    """Critical WOB at the case's rotary speed; with --wob, the critical rotary speed.

    Exact from the onset condition for the Coulomb pendulum under a prescribed speed (see
    `stickslip.physics.critical`); for any other model, friction law or top boundary, found by
    bracketing and bisection on the simulated outcome after the transient (relative
    tolerance 2e-3; --duration sets the run length).
    """
    with _guard():
        from ..io.files import json_text
        from ..models import build_model
        from ..physics.critical import critical_friction_drop_number

        built = _build_case(
            case,
            wob,
            rpm,
            damping_ratio,
            damping_model,
            mu_static,
            mu_kinetic,
            bit_radius,
            inertia,
            stiffness,
            duration,
            model,
            elements,
            element_length,
            set_,
        )
        chosen = build_model(built)
        if not (chosen.name == "pendulum" and chosen.closed_form):
            if wob is not None:
                raise InputError(
                    "--wob",
                    wob,
                    "no --wob with this model (the critical rotary speed is exact "
                    "only for the Coulomb pendulum); run the model at several --rpm values",
                )
            value = chosen.critical_wob(duration=built.duration if duration is not None else None)
            record = {
                "case": built.name,
                "model": chosen.name,
                "friction_law": built.law.name,
                "top": built.top.kind,
                "rotary_speed_rad_s": built.rotary_speed,
                "critical_wob_N": value,
                "method": "bisection on simulated outcome",
                "rtol": 2e-3,
            }
            if json:
                typer.echo(json_text(record))
            else:
                shown = "none up to 1e8 N" if math.isinf(value) else f"{value / 1e3:.5g} kN (bisection, ±0.2 %)"
                console.print(
                    f"critical WOB at {built.rotary_speed / RPM:.6g} rpm ({chosen.name} model): {shown}; "
                    "stick-slip after the transient above it"
                )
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
                "none — no WOB gives stick-slip" if math.isinf(value) else f"{value / 1e3:.7g} kN ({value:.9g} N)"
            )
            text += "; stick-slip above it"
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
            console.print(text)


@app.command()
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
    with _guard():
        from ..io.files import json_text
        from ..io.records import case_record, equivalents_record, model_record
        from ..models import build_model

        built = _build_case(
            case,
            wob,
            rpm,
            damping_ratio,
            damping_model,
            mu_static,
            mu_kinetic,
            bit_radius,
            inertia,
            stiffness,
            duration,
            model,
            elements,
            element_length,
            set_,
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
            sections = Table(title=f"{built.name}: string ({built.string.length:g} m)", header_style="bold")
            for column in ("section", "length [m]", "OD [mm]", "ID [mm]", "ρ [kg/m³]", "G [GPa]", "K [N·m/rad]"):
                sections.add_column(column, justify="right")
            for s in built.string.sections:
                sections.add_row(
                    s.name,
                    f"{s.length:g}",
                    f"{s.outer_diameter * 1e3:g}",
                    f"{s.inner_diameter * 1e3:g}",
                    f"{s.density:g}",
                    f"{s.shear_modulus / 1e9:g}",
                    f"{s.torsional_stiffness:.5g}",
                )
            console.print(sections)
        rows = [
            ("WOB", _fmt(built.wob / 1e3, "kN")),
            ("rotary speed", f"{_fmt(built.rotary_speed / RPM, 'rpm')} ({_fmt(built.rotary_speed, 'rad/s')})"),
            (
                "bit radius R_B / equivalent 2R_B/3",
                f"{built.bit_radius * 1e3:.5g} / {built.equivalent_radius * 1e3:.5g} mm",
            ),
            ("μ_s / μ_k", f"{built.mu_static:g} / {built.mu_kinetic:g}"),
            ("equivalent inertia J", _fmt(record["inertia_kg_m2"], "kg·m²", 7)),
            ("stiffness K_D", _fmt(record["stiffness_N_m_rad"], "N·m/rad", 7)),
            ("natural frequency ω_n", _fmt(record["natural_frequency_rad_s"], "rad/s", 7)),
            ("damping ratio ζ", _fmt(record["damping_ratio"])),
            ("damping coefficient c", _fmt(record["damping_coefficient_N_m_s_rad"], "N·m·s/rad")),
            ("damped frequency ω_d", _fmt(record["damped_frequency_rad_s"], "rad/s")),
            ("decay rate ζω_n", _fmt(record["decay_rate_1_s"], "1/s")),
            ("static torque μ_s W R̄", _fmt(record["static_torque_N_m"], "N·m")),
            ("kinetic torque μ_k W R̄", _fmt(record["kinetic_torque_N_m"], "N·m")),
            ("break-away angle θ_Br", _fmt(record["break_away_relative_angle_rad"], "rad")),
            ("damping model", f"{built.damping_model.name}: {built.damping_model.description}"),
        ]
        console.print(_table(f"{built.name}: equivalent pendulum", rows))
        omegas = ", ".join(f"{w:.5g}" for w in record["natural_frequencies_rad_s"])
        console.print(
            f"model: {chosen.name}; friction law {built.law.name}; top {built.top.kind}; "
            f"first natural frequencies {omegas} rad/s"
        )
        if "equivalents" in record:
            console.print(_equivalents_table(record["equivalents"]))


def _equivalents_table(rows: list[dict]) -> Table:
    table = Table(title="equivalent pendulums of the string", header_style="bold")
    for column in ("rule", "J [kg·m²]", "K [N·m/rad]", "ω_n [rad/s]", "critical WOB [kN]"):
        table.add_column(column, justify="right")
    for row in rows:
        table.add_row(
            row["equivalent"],
            f"{row['inertia_kg_m2']:.5g}",
            f"{row['stiffness_N_m_rad']:.5g}",
            f"{row['natural_frequency_rad_s']:.5g}",
            _fmt(row["critical_wob_N"] / 1e3),
        )
    return table


@app.command()
def modes(
    case: CaseArg = "tang2017",
    model: StringModelOpt = None,
    elements: ElementsOpt = None,
    element_length: ElementLengthOpt = None,
    set_: SetOpt = None,
    count: Annotated[int, typer.Option("--count", help="Number of modes.")] = 5,
    plot: Annotated[Optional[Path], typer.Option("--plot", help="Write the mode-shape figure (PNG) here.")] = None,
    json: JsonOpt = False,
) -> None:
    """Natural frequencies and mode shapes, string fixed at the table, bit free."""
    with _guard():
        from ..io.files import json_text
        from ..models import build_model

        built = _build_case(case, model=model, elements=elements, element_length=element_length, sets=set_)
        if count < 1:
            raise InputError("--count", count, "a whole number >= 1")
        omegas, shapes = build_model(built).mode_shapes(count)
        record = {
            "case": built.name,
            "model": built.model,
            "natural_frequencies_rad_s": [float(w) for w in omegas],
            "natural_frequencies_Hz": [float(w) / (2 * math.pi) for w in omegas],
        }
        written = []
        if plot is not None:
            from ..plotting.figures import mode_shape_figure, save_figure

            labels = {f"mode {i + 1}: {w:.4g} rad/s": shape for i, (w, shape) in enumerate(zip(omegas, shapes))}
            written.append(save_figure(mode_shape_figure(labels), Path(plot) / "mode_shapes.png"))
        if json:
            record["files"] = [str(p) for p in written]
            typer.echo(json_text(record))
            return
        table = Table(title=f"{built.name}: torsional modes ({built.model} model)", header_style="bold")
        for column in ("mode", "ω [rad/s]", "f [Hz]", "period [s]"):
            table.add_column(column, justify="right")
        for i, w in enumerate(omegas, start=1):
            table.add_row(str(i), f"{w:.7g}", f"{w / (2 * math.pi):.6g}", f"{2 * math.pi / w:.5g}")
        console.print(table)
        for path in written:
            console.print(f"wrote {path}")


@app.command()
def compare(
    case: CaseArg = "tang2017",
    wob: WobOpt = None,
    rpm: RpmOpt = None,
    damping_ratio: ZetaOpt = None,
    elements: ElementsOpt = None,
    element_length: ElementLengthOpt = None,
    set_: SetOpt = None,
    duration: DurationOpt = None,
    critical_wob: Annotated[
        bool, typer.Option("--critical/--no-critical", help="Also find each model's critical WOB (bisection).")
    ] = True,
    plot: Annotated[
        Optional[Path], typer.Option("--plot", help="Write overlaid figures (PNG) into this folder.")
    ] = None,
    json: JsonOpt = False,
) -> None:
    """Run every model (each pendulum equivalent, lumped, distributed) on one operating point."""
    with _guard():
        from ..io.files import json_text
        from ..studies.compare import compare_models

        built = _build_case(
            case,
            wob,
            rpm,
            damping_ratio,
            duration=duration,
            elements=elements,
            element_length=element_length,
            sets=set_,
        )
        rows, curves = compare_models(built, critical=critical_wob)
        written = []
        if plot is not None:
            from ..plotting.figures import bit_speed_figure, save_figure, torque_figure

            written.append(
                save_figure(
                    bit_speed_figure(curves, built.rotary_speed, "Bit speed, all models"),
                    Path(plot) / "compare_bit_speed.png",
                )
            )
            written.append(
                save_figure(
                    torque_figure(curves, "driving_torque", "String torque on the bit, all models"),
                    Path(plot) / "compare_driving_torque.png",
                )
            )
        if json:
            typer.echo(json_text({"case": built.name, "models": rows, "files": [str(p) for p in written]}))
            return
        table = Table(
            title=f"{built.name}: models compared at {built.wob / 1e3:g} kN, {built.rotary_speed / RPM:.4g} rpm",
            header_style="bold",
        )
        for column in (
            "model",
            "ω_1 [rad/s]",
            "critical WOB [kN]",
            "stick-slip",
            "period [s]",
            "peak bit speed [rad/s]",
            "severity",
        ):
            table.add_column(column, justify="right")
        for row in rows:
            wc = row["critical_wob_N"]
            table.add_row(
                row["label"],
                f"{row['natural_frequency_rad_s']:.5g}",
                "—" if wc is None else _fmt(wc / 1e3),
                _fmt(row["stick_slip"]) + f" ({row['regime']})",
                _fmt(row["period_s"]),
                _fmt(row["max_bit_speed_rad_s"]),
                _fmt(row["severity"]),
            )
        console.print(table)
        console.print(
            "damping: pendulum rows use the case's damping model; lumped and distributed put the "
            "pendulum's c on the bit (see README, 'Models')"
        )
        for path in written:
            console.print(f"wrote {path}")


DEFAULT_MAP = ("wob=50kN:250kN:201", "rpm=20:200:181")  # the window around Tang et al. (2017)'s cases
OutOpt = Annotated[Path, typer.Option("--out", help="Output folder: dataset, figures, and the resumable store.")]
WorkersOpt = Annotated[
    Optional[int],
    typer.Option(
        "--workers",
        help="Local worker processes (default: 1 for the closed-form pendulum, all cores for simulated models).",
    ),
]
SchedulerOpt = Annotated[
    Optional[str], typer.Option("--scheduler", help="Run on this Dask scheduler, e.g. tcp://10.0.0.5:8786.")
]
DaskLocalOpt = Annotated[
    Optional[int], typer.Option("--dask-local", help="Start a local Dask cluster of N worker processes.")
]
QuietOpt = Annotated[bool, typer.Option("--quiet", help="No progress bar (for scripts).")]
FreshOpt = Annotated[
    bool, typer.Option("--fresh", help="Discard a store of another sweep in --out instead of refusing it.")
]
CsvFlag = Annotated[bool, typer.Option("--csv", help="Also write the results as CSV (one row per point).")]
PlotsFlag = Annotated[bool, typer.Option("--plots/--no-plots", help="Write the figures (PNG).")]


@contextlib.contextmanager
def _resumable(store: Path):
    try:
        yield
    except KeyboardInterrupt:
        typer.echo(f"interrupted: finished chunks are kept in {store}/; rerun the same command to resume", err=True)
        raise typer.Exit(130) from None


@app.command("map")
def map_(
    case: CaseArg = "tang2017",
    x: Annotated[
        Optional[str],
        typer.Option(
            "--x",
            help="First axis NAME=START:STOP:COUNT (or =V1,V2,...), e.g. "
            "wob=50kN:250kN:201. Without --x and --y: the default WOB x rpm map.",
        ),
    ] = None,
    y: Annotated[
        Optional[str], typer.Option("--y", help="Second axis, e.g. rpm=20:200:181 (omit for a one-parameter sweep).")
    ] = None,
    model: StringModelOpt = None,
    elements: ElementsOpt = None,
    element_length: ElementLengthOpt = None,
    set_: SetOpt = None,
    duration: DurationOpt = None,
    out: OutOpt = Path("map-output"),
    csv: CsvFlag = False,
    plots: PlotsFlag = True,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    dask_local: DaskLocalOpt = None,
    critical_wob: Annotated[
        bool,
        typer.Option(
            "--critical",
            help="Also bisect each point's critical WOB (simulated models; "
            "the closed-form pendulum always has it exactly).",
        ),
    ] = False,
    quiet: QuietOpt = False,
    fresh: FreshOpt = False,
    json: JsonOpt = False,
) -> None:
    """Operating map over one or two parameters: stick-slip, severity, period, peak speed.

    Parameters: wob, rpm, mu_static, mu_kinetic, damping_ratio, damping_coefficient,
    bit_radius, bit_diameter, inertia, stiffness, length (depth), sections.N.(length|
    outer_diameter|inner_diameter|density|shear_modulus), decay, reference_speed,
    regularisation, top_kp, top_ki, top_torque, top_inertia, top_damping, bit_inertia,
    elements, element_length, duration. Results go to OUT/map.nc (NetCDF), figures to OUT/,
    finished chunks to OUT/store/ (rerun the same command to resume an interrupted map).
    """
    with _guard():
        from ..io.files import atomic_write_text, csv_text, dataset_columns, json_text, write_netcdf
        from ..studies.sweeps import critical_boundary, parse_axis, sweep

        built = _build_case(
            case, duration=duration, model=model, elements=elements, element_length=element_length, sets=set_
        )
        if x is None and y is None:
            x, y = DEFAULT_MAP
        elif x is None:
            raise InputError("--x", None, "a first axis whenever --y is given")
        axes = [parse_axis(x, "--x")] + ([parse_axis(y, "--y")] if y is not None else [])
        stats: dict = {}
        with _resumable(out / "store"):
            ds = sweep(
                built,
                axes[0],
                axes[1] if len(axes) > 1 else None,
                workers=workers,
                scheduler=scheduler,
                dask_local=dask_local,
                store=out / "store",
                fresh=fresh,
                progress=not quiet,
                critical=critical_wob,
                stats=stats,
            )
        written = [write_netcdf(ds, out / "map.nc")]
        if csv:
            written.append(atomic_write_text(out / "map.csv", csv_text(dataset_columns(ds))))
        if plots:
            from ..plotting.figures import save_figures
            from ..plotting.maps import map_figures

            boundary = reference = None
            if ds.attrs["method"].startswith("closed form"):
                boundary = critical_boundary(built, axes)
            elif len(axes) == 2 and built.law.piecewise_linear and built.top.kind == "speed":
                reference = critical_boundary(built.replace(model="pendulum"), axes)
            written += save_figures(map_figures(ds, boundary, reference), out)
        points = int(ds.status.size)
        failed = int(ds.attrs["failed_points"])
        share = float((ds.stick_slip.values == 1).sum()) / max(points - failed, 1)
        record = {
            "case": built.name,
            "model": built.model,
            "points": points,
            "failed_points": failed,
            "stick_slip_fraction": share,
            "chunks": stats["chunks"],
            "computed_chunks": stats["computed"],
            "resumed_chunks": stats["resumed"],
            "method": ds.attrs["method"],
            "files": [str(p) for p in written],
        }
        if json:
            typer.echo(json_text(record))
            return
        console.print(
            f"map {built.name} ({built.model}): {points} points, {share:.1%} in stick-slip, "
            f"{failed} failed; {stats['computed']} of {stats['chunks']} chunks computed, "
            f"{stats['resumed']} resumed from {out / 'store'}"
        )
        console.print(f"method: {ds.attrs['method']}")
        if failed:
            from json import loads

            first = loads(ds.attrs["failures"])[:1]
            console.print(f"first failure: {first[0] if first else '?'}")
        for path in written:
            console.print(f"wrote {path}")


@app.command()
def risk(
    case: CaseArg = "tang2017",
    vary: Annotated[
        Optional[list[str]],
        typer.Option(
            "--vary",
            help="Uncertain input NAME=DIST(ARGS): normal(mean,sd), "
            "uniform(low,high), triangular(low,mode,high), "
            "lognormal(median,log_sd) (repeatable).",
        ),
    ] = None,
    samples: Annotated[int, typer.Option("--samples", help="Monte Carlo samples.")] = 1000,
    seed: Annotated[int, typer.Option("--seed", help="Random seed (reproducible results).")] = 0,
    x: Annotated[Optional[str], typer.Option("--x", help="Axis of the risk curve (default wob=0:2×WOB:41).")] = None,
    confidence: Annotated[float, typer.Option("--confidence", help="Level of the confidence band.")] = 0.95,
    model: StringModelOpt = None,
    elements: ElementsOpt = None,
    element_length: ElementLengthOpt = None,
    set_: SetOpt = None,
    duration: DurationOpt = None,
    out: OutOpt = Path("risk-output"),
    csv: CsvFlag = False,
    plots: PlotsFlag = True,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    dask_local: DaskLocalOpt = None,
    quiet: QuietOpt = False,
    fresh: FreshOpt = False,
    json: JsonOpt = False,
) -> None:
    """Monte Carlo risk: P(stick-slip) vs WOB with confidence bands, critical-WOB spread, sensitivities."""
    with _guard():
        from ..io.files import atomic_write_text, csv_text, json_text, write_netcdf
        from ..studies.montecarlo import risk as run_risk

        built = _build_case(
            case, duration=duration, model=model, elements=elements, element_length=element_length, sets=set_
        )
        stats: dict = {}
        with _resumable(out / "store"):
            ds = run_risk(
                built,
                vary or [],
                x,
                samples=samples,
                seed=seed,
                workers=workers,
                scheduler=scheduler,
                dask_local=dask_local,
                store=out / "store",
                fresh=fresh,
                progress=not quiet,
                confidence=confidence,
                stats=stats,
            )
        dim = ds.attrs["axis"]
        written = [write_netcdf(ds, out / "risk.nc")]
        curve = {
            f"{dim}_SI": ds[dim].values,
            "probability": ds.probability.values,
            "probability_low": ds.probability_low.values,
            "probability_high": ds.probability_high.values,
            "valid_samples": ds.valid_samples.values,
        }
        if csv:
            written.append(atomic_write_text(out / "risk_curve.csv", csv_text(curve)))
            per_sample = {str(n): ds[str(n)].values for n in ds.input.values}
            per_sample["critical_wob_N"] = ds.critical_wob.values
            written.append(atomic_write_text(out / "risk_samples.csv", csv_text(per_sample)))
        if plots:
            from ..plotting.figures import save_figures
            from ..plotting.maps import risk_figures

            written += save_figures(risk_figures(ds), out)
        scale = float(ds[dim].attrs["display_scale"])
        unit = ds[dim].attrs["display_unit"]
        record = {
            "case": built.name,
            "model": built.model,
            "samples": samples,
            "seed": seed,
            "vary": ds.attrs["vary"],
            "axis": dim,
            "risk_curve": [
                {"x_SI": float(v), "probability": float(p), "low": float(lo), "high": float(hi)}
                for v, p, lo, hi in zip(
                    ds[dim].values, ds.probability.values, ds.probability_low.values, ds.probability_high.values
                )
            ],
            "critical_wob_quantiles_N": dict(
                zip([f"{q:g}" for q in ds["quantile"].values], ds.critical_wob_quantile.values.tolist())
            ),
            "critical_wob_method": ds.attrs["critical_wob_method"],
            "sensitivity": dict(zip([str(n) for n in ds.input.values], ds.sensitivity.values.tolist())),
            "failed_points": ds.attrs["failed_points"],
            "files": [str(p) for p in written],
        }
        if json:
            typer.echo(json_text(record))
            return
        table = Table(
            title=f"{built.name}: P(stick-slip), {samples} samples, seed {seed} "
            f"({float(ds.attrs['confidence']):.0%} Wilson band)",
            header_style="bold",
        )
        for column in (f"{dim} [{unit}]", "P(stick-slip)", "band"):
            table.add_column(column, justify="right")
        step = max(1, ds.sizes[dim] // 12)
        for i in list(range(0, ds.sizes[dim], step)) + ([ds.sizes[dim] - 1] if (ds.sizes[dim] - 1) % step else []):
            table.add_row(
                f"{ds[dim].values[i] / scale:.5g}",
                f"{ds.probability.values[i]:.4f}",
                f"{ds.probability_low.values[i]:.4f} – {ds.probability_high.values[i]:.4f}",
            )
        console.print(table)
        q = dict(zip(ds["quantile"].values.tolist(), ds.critical_wob_quantile.values.tolist()))
        if not math.isnan(q[0.5]):
            console.print(
                "critical WOB [kN]: P5 {} · P50 {} · P95 {} ({})".format(
                    *(_fmt(q[k] / 1e3) for k in (0.05, 0.5, 0.95)), ds.attrs["critical_wob_method"]
                )
            )
        ranking = ", ".join(f"{n} {r:+.3f}" for n, r in zip(ds.input.values, ds.sensitivity.values))
        console.print(f"sensitivity (Spearman ρ with {ds.attrs['sensitivity_response']}): {ranking}")
        if ds.attrs["failed_points"]:
            console.print(f"{ds.attrs['failed_points']} points failed (left out of the probabilities)")
        for path in written:
            console.print(f"wrote {path}")


@app.command()
def cases(json: JsonOpt = False) -> None:
    """List the built-in cases."""
    with _guard():
        from ..config.casefile import builtin_case_path, builtin_cases
        from ..io.files import json_text

        found = builtin_cases()
        if json:
            typer.echo(
                json_text([{"name": k, "description": v, "path": str(builtin_case_path(k))} for k, v in found.items()])
            )
            return
        for name, description in found.items():
            console.print(f"{name}  {description}  [{builtin_case_path(name)}]")


@app.command()
def reproduce(
    paper: Annotated[str, typer.Argument(help="The paper to reproduce: tang2017.")] = "tang2017",
    out: Annotated[Path, typer.Option("--out", help="Report folder (replaced atomically).")] = Path("reproduction"),
) -> None:
    """Reproduce a paper's tables and figures with a side-by-side report."""
    with _guard():
        from ..validation.tang2017 import REPRODUCTIONS

        if paper not in REPRODUCTIONS:
            raise InputError("PAPER", paper, "one of " + ", ".join(REPRODUCTIONS))
        written = REPRODUCTIONS[paper](out)
        console.print(f"wrote {len(written)} files to {out}/ (report: {out / 'report.md'})")


def main() -> None:
    """Entry point of the ``stickslip`` command.

    Usage errors (unknown option or command, a value of the wrong type) are printed as one
    ``error:`` line with exit status 2, like every other bad input.
    """
    try:
        code = app(standalone_mode=False)
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)
    except Exception as exc:  # click/typer usage errors carry these two attributes
        if not (hasattr(exc, "format_message") and hasattr(exc, "exit_code")):
            raise
        if type(exc).__name__ == "NoArgsIsHelpError":
            typer.echo(app_help_text(), err=False)
            sys.exit(0)
        context = getattr(exc, "ctx", None)
        where = f" (see '{context.command_path} --help')" if context is not None else ""
        typer.echo(f"error: {exc.format_message()}{where}", err=True)
        sys.exit(exc.exit_code)
    sys.exit(code if isinstance(code, int) else 0)


def app_help_text() -> str:
    """The top-level help, as ``stickslip --help`` prints it."""
    command = typer.main.get_command(app)
    with command.make_context("stickslip", ["--help"], resilient_parsing=True) as context:
        return command.get_help(context)
