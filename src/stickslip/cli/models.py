"""The commands that look at the string models: ``modes``, ``compare``."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Optional

import typer

from ..errors import InputError
from ..units import RPM
from .common import (
    CaseArg,
    CsvFileOpt,
    DurationOpt,
    ElementLengthOpt,
    ElementsOpt,
    JsonOpt,
    ProgressBar,
    QuietOpt,
    RpmOpt,
    SetOpt,
    StringModelOpt,
    WobOpt,
    ZetaOpt,
    build_case,
    console,
    fmt,
    guard,
    writing,
)


def modes(
    case: CaseArg = "tang2017",
    model: StringModelOpt = None,
    elements: ElementsOpt = None,
    element_length: ElementLengthOpt = None,
    set_: SetOpt = None,
    count: Annotated[int, typer.Option("--count", help="Number of modes.")] = 5,
    plot: Annotated[Optional[Path], typer.Option("--plot", help="Write the mode-shape figure (PNG) here.")] = None,
    csv: CsvFileOpt = None,
    json: JsonOpt = False,
) -> None:
    """Natural frequencies and mode shapes, string fixed at the table, bit free."""
    with guard():
        from ..io.files import json_text
        from ..models import build_model

        built = build_case(case, model=model, elements=elements, element_length=element_length, sets=set_)
        if count < 1:
            raise InputError("--count", count, "a whole number >= 1")
        string_model = build_model(built)
        omegas, shapes = string_model.mode_shapes(count)
        zetas = [float(z) for z in string_model.modal_damping(len(omegas))]
        record = {
            "case": built.name,
            "model": built.model,
            "natural_frequencies_rad_s": [float(w) for w in omegas],
            "natural_frequencies_Hz": [float(w) / (2 * math.pi) for w in omegas],
            "damping_ratios": [z if math.isfinite(z) else None for z in zetas],  # None: unknown or overdamped
        }
        written = []
        if csv is not None:
            import numpy as np

            from ..io.files import atomic_write_text, csv_text

            columns = {
                "mode": np.arange(1, len(omegas) + 1),
                "natural_frequency_rad_s": np.asarray(omegas, dtype=float),
                "natural_frequency_Hz": np.asarray(omegas, dtype=float) / (2 * math.pi),
                "period_s": 2 * math.pi / np.asarray(omegas, dtype=float),
                "damping_ratio": np.asarray(zetas, dtype=float),
            }
            written.append(atomic_write_text(csv, csv_text(columns)))
        if plot is not None:
            from ..plotting.figures import mode_shape_figure, save_figure

            labels = {f"mode {i + 1}: {w:.4g} rad/s": shape for i, (w, shape) in enumerate(zip(omegas, shapes))}
            written.append(save_figure(mode_shape_figure(labels), Path(plot) / "mode_shapes.png"))
        if json:
            record["files"] = [str(p) for p in written]
            typer.echo(json_text(record))
            return
        from rich.table import Table

        table = Table(title=f"{built.name}: torsional modes ({built.model} model)", header_style="bold")
        for column in ("mode", "ω [rad/s]", "f [Hz]", "period [s]", "ζ [-]"):
            table.add_column(column, justify="right")
        for i, (w, z) in enumerate(zip(omegas, zetas), start=1):
            zeta = "-" if math.isnan(z) else ("overdamped" if math.isinf(z) else f"{z:.4g}")
            table.add_row(str(i), f"{w:.7g}", f"{w / (2 * math.pi):.6g}", f"{2 * math.pi / w:.5g}", zeta)
        if built.model != "pendulum" and built.damping_spec.string_ratio == 0.0:
            from ..models.regimes import lossless_string

            undefined = lossless_string(built) is not None
            console().print(
                "along-string damping 0: the lossless string (the singular limit)"
                + ("; its critical WOB is undefined (transient only)" if undefined else "")
            )
        console().print(table)
        for path in written:
            console().print(f"wrote {path}")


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
    converge: Annotated[
        bool,
        typer.Option("--converge", help="Refine lumped and distributed until converged; show each number's error."),
    ] = False,
    tolerance: Annotated[float, typer.Option("--tolerance", help="Relative tolerance of --converge [-].")] = 0.01,
    csv: CsvFileOpt = None,
    json: JsonOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Run every model (each pendulum equivalent, lumped, distributed) on one operating point.

    --converge refines the discretised models (N, 2N, 4N, ... elements) until period, stick
    fraction, peak speed, severity and critical WOB change by less than --tolerance, and
    prints each with its discretisation error. Shows a progress bar on stderr once it has run
    for a second (--quiet: none).
    """
    with guard():
        from ..io.files import json_text
        from ..studies.compare import compare_models

        built = build_case(
            case,
            wob=wob,
            rpm=rpm,
            damping_ratio=damping_ratio,
            duration=duration,
            elements=elements,
            element_length=element_length,
            sets=set_,
        )
        with ProgressBar(f"compare {built.name}", not quiet) as bar:
            rows, curves = compare_models(
                built, critical=critical_wob, progress=bar, converge=converge, tolerance=tolerance
            )
        written = []
        with writing(f"compare {built.name}", quiet or (csv is None and plot is None)):
            if csv is not None:
                from ..io.files import atomic_write_text, csv_text

                columns = {key: [row[key] for row in rows] for key in rows[0]}
                written.append(atomic_write_text(csv, csv_text(columns)))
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
        from rich.table import Table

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
        if converge:
            table.add_column("elements", justify="right")

        def plus(value, error, scale=1.0):
            if value is None:
                return "—"
            if isinstance(value, float) and math.isnan(value):
                return "undefined (transient only)"
            text = fmt(value / scale)
            if error is None or value == float("inf"):
                return text
            return f"{text} ± {error / scale:.2g}"

        for row in rows:
            cells = [
                row["label"],
                f"{row['natural_frequency_rad_s']:.5g}",
                plus(row["critical_wob_N"], row["critical_wob_error_N"], 1e3),
                fmt(row["stick_slip"]) + f" ({row['regime']})",
                plus(row["period_s"], row["period_error_s"]),
                plus(row["max_bit_speed_rad_s"], row["peak_bit_speed_error_rad_s"]),
                plus(row["severity"], row["severity_error"]),
            ]
            if converge:
                cells.append(fmt(row["elements"]) + ("" if row["converged"] else " (not converged)"))
            table.add_row(*cells)
        console().print(table)
        console().print(
            "damping: pendulum rows use the case's damping model; lumped and distributed put the "
            "pendulum's c on the bit (see README, 'Models')"
        )
        undefined = [
            r["label"] for r in rows if isinstance(r["critical_wob_N"], float) and math.isnan(r["critical_wob_N"])
        ]
        if undefined:
            from ..models.regimes import lossless_string

            evidence = lossless_string(built.replace(model="distributed"))
            if evidence is not None:
                names = " and ".join(undefined)
                console().print(f"{names}: critical WOB undefined (transient only): {evidence.reason}")
        for path in written:
            console().print(f"wrote {path}")
