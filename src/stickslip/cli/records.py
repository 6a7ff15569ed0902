"""``stickslip record analyse | estimate`` and ``stickslip calibrate``: measured records.

Reading is :mod:`stickslip.io.measured`, the analysis :mod:`stickslip.analysis.records`,
the surface-to-downhole estimate :mod:`stickslip.analysis.downhole`, the fit
:mod:`stickslip.studies.calibrate`; this module parses flags and prints. Every output is
computed before anything is written, so bad input leaves no partial output.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Optional

import typer

from ..errors import InputError
from .common import JsonOpt, console, fmt, guard

record_app = typer.Typer(
    no_args_is_help=True,
    help="Measured records (rig or downhole logs): read, check, analyse, estimate the bit speed.",
)

FileArg = Annotated[Path, typer.Argument(help="Record file: .csv, .parquet, .mat (MATLAB) or .las.")]
ColumnOpt = Annotated[
    Optional[list[str]],
    typer.Option(
        "--column",
        help="QUANTITY=COLUMN: which file column holds time, bit_speed, top_speed (rpm), "
        "surface_torque, bit_torque, wob, hookload (repeatable).",
    ),
]
UnitOpt = Annotated[
    Optional[list[str]],
    typer.Option("--unit", help="QUANTITY=UNIT, e.g. bit_speed=rpm, wob=kN (default: rpm for speeds, SI otherwise)."),
]
MapOpt = Annotated[
    Optional[Path], typer.Option("--map", help="TOML column map: \\[columns] quantity = {column=..., unit=...}.")
]
FormatOpt = Annotated[Optional[str], typer.Option("--format", help="csv | parquet | mat | las (default: by suffix).")]
ChunkOpt = Annotated[int, typer.Option("--chunk", help="Samples read and analysed at a time (bounded memory).")]


def _pairs(flag: str, items) -> dict[str, str]:
    out = {}
    for item in items or ():
        key, sep, value = str(item).partition("=")
        if not sep or not key.strip() or not value.strip():
            raise InputError(flag, item, "QUANTITY=VALUE, e.g. bit_speed=Bit_Speed or bit_speed=rpm")
        out[key.strip()] = value.strip()
    return out


def column_map(map_file, columns, units):
    """The column map from ``--map`` and the ``--column``/``--unit`` flags (flags win)."""
    from ..io.measured import ColumnMap

    base = ColumnMap.from_file(map_file) if map_file is not None else ColumnMap()
    return base.merged(_pairs("--column", columns), _pairs("--unit", units))


def analyse_file(
    path, mapping, *, format=None, chunk=1_000_000, stick_below="2 rpm", slip_above="5 rpm", window="10 s", despike=()
):
    """(analysis, columns, format) of a record file, streamed in chunks of ``chunk`` samples."""
    from ..analysis.records import RecordAnalyser, Thresholds
    from ..io.measured import iter_record
    from ..units import parse_quantity

    if chunk < 2:
        raise InputError("--chunk", chunk, "a whole number of samples >= 2")
    thresholds = Thresholds(
        parse_quantity("--stick-below", stick_below, "angular_speed"),
        parse_quantity("--slip-above", slip_above, "angular_speed"),
    )
    analyser = RecordAnalyser(thresholds, window=parse_quantity("--window", window, "time"), despike=despike)
    columns, format, chunks = iter_record(path, mapping, format=format, chunk=chunk)
    for piece in chunks:
        time = piece.pop("time")
        analyser.feed(time, **piece)
    return analyser.finish(), columns, format


@record_app.command("analyse")
def analyse(
    file: FileArg,
    column: ColumnOpt = None,
    unit: UnitOpt = None,
    map_file: MapOpt = None,
    format: FormatOpt = None,
    stick_below: Annotated[
        str, typer.Option("--stick-below", help="Stuck below this bit speed (bare: rpm).")
    ] = "2 rpm",
    slip_above: Annotated[
        str, typer.Option("--slip-above", help="Slipping again above this bit speed (bare: rpm).")
    ] = "5 rpm",
    window: Annotated[str, typer.Option("--window", help="Window for SSI and spectra (bare: s).")] = "10 s",
    despike: Annotated[
        Optional[list[str]], typer.Option("--despike", help="De-spike this channel (Hampel), e.g. top_speed.")
    ] = None,
    chunk: ChunkOpt = 1_000_000,
    summary: Annotated[
        Optional[Path], typer.Option("--summary", help="Write the summary: FILE.json or FILE.csv (one row).")
    ] = None,
    csv: Annotated[
        Optional[Path], typer.Option("--csv", metavar="FILE", help="Write the per-window table (CSV).")
    ] = None,
    plot: Annotated[
        Optional[Path], typer.Option("--plot", help="Write the figure record.png into this folder.")
    ] = None,
    json: JsonOpt = False,
) -> None:
    """Stick intervals, stick fraction, onsets, period (three ways), SSI per window."""
    with guard():
        mapping = column_map(map_file, column, unit)
        result, columns, format = analyse_file(
            file,
            mapping,
            format=format,
            chunk=chunk,
            stick_below=stick_below,
            slip_above=slip_above,
            window=window,
            despike=tuple(despike or ()),
        )
        record = {"record": str(file), "format": format, "columns": columns.describe(), **result.summary()}
        outputs = _outputs(result, record, summary, csv, plot, Path(file).name)
        written = [_write(path, content) for path, content in outputs]
        if json:
            from ..io.files import json_text

            record["files"] = [str(p) for p in written]
            typer.echo(json_text(record))
            return
        console().print(_table(record))
        for line in record["notes"]:
            typer.echo(f"note: {line}", err=True)
        if written:
            console().print("wrote " + ", ".join(str(p) for p in written))


def _outputs(result, record, summary, csv, plot, name) -> list[tuple[Path, object]]:
    from ..io.files import csv_text, json_text

    outputs = []
    if summary is not None:
        if summary.suffix.lower() == ".csv":
            flat = {k: [v] for k, v in record.items() if not isinstance(v, (dict, list))}
            outputs.append((summary, csv_text(flat)))
        elif summary.suffix.lower() == ".json":
            outputs.append((summary, json_text(record)))
        else:
            raise InputError("--summary", str(summary), "a file name ending in .json or .csv")
    if csv is not None:
        outputs.append((csv, csv_text(result.window_columns())))
    if plot is not None:
        from ..plotting.records import record_figure

        outputs.append((Path(plot) / "record.png", record_figure(result, title=name)))
    return outputs


def _write(path: Path, content) -> Path:
    from ..io.files import atomic_write_text

    if isinstance(content, str):
        return atomic_write_text(path, content)
    from ..plotting.figures import save_figure

    return save_figure(content, path)


def _rpm(value):
    return None if value is None or not math.isfinite(value) else value * 60.0 / (2.0 * math.pi)


def _table(record: dict):
    from .common import quantity_table

    durations = (
        f"{fmt(record['stick_duration_median_s'], 's', 4)} median, "
        f"{fmt(record['stick_duration_mean_s'], 's', 4)} mean, "
        f"{fmt(record['stick_duration_max_s'], 's', 4)} max ({record['stick_duration_count']} complete)"
    )
    agree = record["periods_agree"]
    channels = record["channels"]
    quality = []
    for name, q in channels.items():
        bits = []
        if q["nonfinite_samples"]:
            bits.append(f"{q['nonfinite_samples']} missing")
        if q["spikes"]:
            bits.append(f"{q['spikes']} spikes")
        if q["dropout_intervals"]:
            bits.append(f"{len(q['dropout_intervals'])} dropout intervals")
        if q["despiked"]:
            bits.append(f"de-spiked ({q['replaced_samples']} samples replaced)")
        if bits:
            quality.append((f"  {name}", ", ".join(bits)))
    th = (record["stick_below_rad_s"], record["slip_above_rad_s"])
    rows = [
        ("samples", f"{record['samples']} at {fmt(record['sample_rate_Hz'], 'Hz')}"),
        ("duration", fmt(record["duration_s"], "s")),
        ("gaps / irregular intervals", f"{len(record['gaps'])} / {record['irregular_intervals']}"),
        *quality,
        (
            "stick thresholds",
            f"< {fmt(_rpm(th[0]), 'rpm', 4)}, > {fmt(_rpm(th[1]), 'rpm', 4)}",
        ),
        ("stick-slip", fmt(record["stick_slip"])),
        ("stick onsets", str(record["onsets"])),
        ("stick fraction", fmt(record["stick_fraction"], "", 4)),
        ("stick duration", durations),
        ("period (autocorrelation)", fmt(record["period_autocorrelation_s"], "s", 4)),
        ("period (Welch)", fmt(record["period_welch_s"], "s", 4)),
        ("period (crossings)", fmt(record["period_crossings_s"], "s", 4)),
        ("periods agree", "—" if agree is None else f"{fmt(agree)} (spread {fmt(record['period_spread'], '', 3)})"),
        ("SSI (whole record)", fmt(record["ssi"], "", 4)),
        ("SSI (median of windows)", fmt(record["ssi_median_window"], "", 4)),
        ("surface-torque SSI", fmt(record["torque_ssi"], "", 4)),
        ("peak / mean bit speed", fmt(record["peak_mean_ratio"], "", 4)),
        ("mean bit speed", fmt(_rpm(record["mean_bit_speed_rad_s"]), "rpm", 5)),
    ]
    return quantity_table(f"stickslip record analyse: {Path(record['record']).name}", rows)


@record_app.command("estimate")
def estimate(
    file: FileArg,
    case: Annotated[
        str, typer.Option("--case", help="Case (built-in name or TOML) whose \\[\\[sections]] are the string.")
    ],
    column: ColumnOpt = None,
    unit: UnitOpt = None,
    map_file: MapOpt = None,
    format: FormatOpt = None,
    table_inertia: Annotated[
        str, typer.Option("--table-inertia", help="Inertia between torque sensor and string (bare: kg*m^2).")
    ] = "0",
    despike: Annotated[
        Optional[list[str]], typer.Option("--despike", help="De-spike top_speed and/or surface_torque first (Hampel).")
    ] = None,
    window: Annotated[str, typer.Option("--window", help="Window for SSI (bare: s).")] = "10 s",
    csv: Annotated[Optional[Path], typer.Option("--csv", metavar="FILE", help="Write the estimated series.")] = None,
    plot: Annotated[Optional[Path], typer.Option("--plot", help="Write estimate.png into this folder.")] = None,
    json: JsonOpt = False,
) -> None:
    """Bit speed from surface torque and top speed (d'Alembert back-propagation), and its SSI."""
    with guard():
        import numpy as np

        from ..analysis.downhole import downhole_speed
        from ..analysis.records import analyse_record, hampel
        from ..config.casefile import load_case
        from ..io.measured import read_record
        from ..units import parse_quantity

        built = load_case(case)
        if built.string is None:
            raise InputError("--case", case, "a case with [[sections]] (the wave model needs the string)")
        mapping = column_map(map_file, column, unit)
        data = read_record(file, mapping, format=format, required=("time", "top_speed", "surface_torque"))
        series = {name: data[name].values for name in ("top_speed", "surface_torque")}
        for name in despike or ():
            if name not in series:
                raise InputError("--despike", name, "top_speed or surface_torque")
            series[name] = hampel(series[name])[0]
        result = downhole_speed(
            data.time.values,
            series["top_speed"],
            series["surface_torque"],
            built.string.sections,
            table_inertia=parse_quantity("--table-inertia", table_inertia, "inertia"),
        )
        analysis = analyse_record(result.time, result.bit_speed, window=parse_quantity("--window", window, "time"))
        record = {
            "record": str(file),
            "case": built.name,
            "travel_time_s": result.travel_time,
            "estimate_start_s": float(result.time[0]),
            "estimate_end_s": float(result.time[-1]),
            **{k: v for k, v in analysis.summary().items() if k != "channels"},
        }
        measured = None
        if "bit_speed" in data:
            measured = np.interp(result.time, data.time.values, data["bit_speed"].values)
            error = result.bit_speed - measured
            record["measured_rms_error_rad_s"] = float(np.sqrt(np.nanmean(error**2)))
            record["measured_mean_bit_speed_rad_s"] = float(np.nanmean(measured))
        outputs = []
        if csv is not None:
            from ..io.files import csv_text

            columns = {"time_s": result.time, "estimated_bit_speed_rad_s": result.bit_speed}
            if measured is not None:
                columns["measured_bit_speed_rad_s"] = measured
            outputs.append((csv, csv_text(columns)))
        if plot is not None:
            from ..plotting.records import estimate_figure

            outputs.append((Path(plot) / "estimate.png", estimate_figure(result.time, result.bit_speed, measured)))
        written = [_write(path, content) for path, content in outputs]
        if json:
            from ..io.files import json_text

            record["files"] = [str(p) for p in written]
            typer.echo(json_text(record))
            return
        from .common import quantity_table

        rows = [
            ("surface-to-bit travel time", fmt(result.travel_time, "s", 4)),
            ("estimated over", f"{result.time[0]:.4g} – {result.time[-1]:.4g} s"),
            ("stick onsets", str(analysis.onsets)),
            ("stick fraction", fmt(analysis.stick_fraction, "", 4)),
            ("period", fmt(analysis.periods.best, "s", 4)),
            ("SSI (whole estimate)", fmt(analysis.ssi, "", 4)),
            ("SSI (median of windows)", fmt(analysis.ssi_median_window, "", 4)),
            ("peak / mean bit speed", fmt(analysis.peak_mean_ratio, "", 4)),
        ]
        if measured is not None:
            rows.append(("rms error vs measured bit speed", fmt(_rpm(record["measured_rms_error_rad_s"]), "rpm", 4)))
        console().print(quantity_table(f"stickslip record estimate: {Path(file).name}", rows))
        if written:
            console().print("wrote " + ", ".join(str(p) for p in written))


def calibrate(
    case: Annotated[str, typer.Argument(help="Case to calibrate (built-in name or TOML): the starting values.")],
    record_file: Annotated[Path, typer.Option("--record", help="The measured record (.csv, .parquet, .mat, .las).")],
    fit: Annotated[
        str, typer.Option("--fit", help="Comma-separated: mu_static, mu_kinetic, damping_ratio, inertia, stiffness.")
    ] = "mu_static,mu_kinetic,damping_ratio",
    match: Annotated[str, typer.Option("--match", help="features | series (features first, then the series).")] = (
        "features"
    ),
    model: Annotated[str, typer.Option("--model", help="String model run for the fit (pendulum is fastest).")] = (
        "pendulum"
    ),
    column: ColumnOpt = None,
    unit: UnitOpt = None,
    map_file: MapOpt = None,
    format: FormatOpt = None,
    knot_step: Annotated[
        str, typer.Option("--knot-step", help="Top speed and WOB drive the model as knots this far apart (bare: s).")
    ] = "0.05 s",
    window: Annotated[str, typer.Option("--window", help="Window for the record analysis (bare: s).")] = "10 s",
    max_evaluations: Annotated[int, typer.Option("--max-evaluations", help="Model runs at most.")] = 200,
    plot: Annotated[Optional[Path], typer.Option("--plot", help="Write overlay.png into this folder.")] = None,
    json: JsonOpt = False,
) -> None:
    """Fit friction, damping (and J, K) to a measured record; the record's top speed and WOB drive the model."""
    with guard():
        from ..config.casefile import load_case
        from ..io.measured import read_record
        from ..studies.calibrate import Record
        from ..studies.calibrate import calibrate as fit_record
        from ..units import parse_quantity

        built = load_case(case)
        names = [n.strip() for n in fit.split(",") if n.strip()]
        step = parse_quantity("--knot-step", knot_step, "time")
        span = parse_quantity("--window", window, "time")
        if max_evaluations < 1:
            raise InputError("--max-evaluations", max_evaluations, "a whole number >= 1")
        mapping = column_map(map_file, column, unit)
        data = read_record(record_file, mapping, format=format, required=("time", "bit_speed", "top_speed"))
        result = fit_record(
            built, Record.from_dataset(data), names, match, knot_step=step, window=span, model=model,
            max_evaluations=max_evaluations,
        )  # fmt: skip
        outputs = []
        if plot is not None:
            from ..plotting.records import overlay_figure

            figure = overlay_figure(result.time, result.record_bit_speed, result.model_bit_speed)
            outputs.append((Path(plot) / "overlay.png", figure))
        written = [_write(path, content) for path, content in outputs]
        record = {"case": built.name, "record": str(record_file), "model": model, **result.summary()}
        if json:
            from ..io.files import json_text

            record["files"] = [str(p) for p in written]
            typer.echo(json_text(record))
            return
        from .common import quantity_table

        rows = [
            (name, f"{fmt(v, '', 5)} ± {fmt(u, '', 2)} (from {fmt(i, '', 4)})")
            for name, i, v, u in zip(result.names, result.initial, result.values, result.uncertainty)
        ]
        for key, value in result.record_features.items():
            found = result.model_features.get(key)
            rows.append((f"{key}: record / model", f"{fmt(value, '', 4)} / {fmt(found, '', 4)}"))
        rows.append(("reduced chi-square", fmt(result.reduced_chi_square, "", 4)))
        rows.append(("model runs", str(result.evaluations)))
        console().print(quantity_table(f"stickslip calibrate: {built.name} to {Path(record_file).name}", rows))
        for line in result.warnings:
            typer.echo(f"warning: {line}", err=True)
        if written:
            console().print("wrote " + ", ".join(str(p) for p in written))


@record_app.command("watch")
def watch(
    file: Annotated[Path, typer.Argument(help="A CSV record that is being written (a rig log).")],
    column: ColumnOpt = None,
    unit: UnitOpt = None,
    map_file: MapOpt = None,
    window: Annotated[str, typer.Option("--window", help="Rolling window (bare: s).")] = "10 s",
    interval: Annotated[str, typer.Option("--interval", help="Seconds between updates (bare: s).")] = "1 s",
    stick_below: Annotated[str, typer.Option("--stick-below", help="Stuck below (bare: rpm).")] = "2 rpm",
    slip_above: Annotated[str, typer.Option("--slip-above", help="Slipping above (bare: rpm).")] = "5 rpm",
    updates: Annotated[Optional[int], typer.Option("--updates", help="Stop after this many updates.")] = None,
) -> None:
    """Follow a growing CSV log and print the current window's SSI and stick fraction (Ctrl-C stops)."""
    with guard():
        import time as _time

        from ..analysis.records import RollingWindow, Thresholds
        from ..io.measured import follow_csv
        from ..units import parse_quantity

        rolling = RollingWindow(
            parse_quantity("--window", window, "time"),
            Thresholds(
                parse_quantity("--stick-below", stick_below, "angular_speed"),
                parse_quantity("--slip-above", slip_above, "angular_speed"),
            ),
        )
        pause = parse_quantity("--interval", interval, "time")
        if updates is not None and updates < 1:
            raise InputError("--updates", updates, "a whole number >= 1")
        _, read_new = follow_csv(file, column_map(map_file, column, unit))
        done = 0
        try:
            while updates is None or done < updates:
                new = read_new()
                rolling.add(new["time"], new["bit_speed"])
                snap = rolling.snapshot()
                if snap is not None:
                    ssi = "—" if snap.ssi is None else f"{snap.ssi:.3f}"
                    typer.echo(
                        f"t = {snap.time:.6g} s  SSI {ssi}  stick fraction {snap.stick_fraction:.3f}  "
                        f"mean {_rpm(snap.mean_bit_speed):.4g} rpm  {'STUCK' if snap.stuck else 'slipping'}  "
                        f"({snap.span:.3g} s window)"
                    )
                done += 1
                if updates is None or done < updates:
                    _time.sleep(pause)
        except KeyboardInterrupt:
            raise typer.Exit(130) from None
