"""The studies over many points: ``map`` (operating maps) and ``risk`` (Monte Carlo)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Optional

import typer

from ..errors import InputError, quiet_physics
from .common import (
    CaseArg,
    DurationOpt,
    ElementLengthOpt,
    ElementsOpt,
    JsonOpt,
    ProgressBar,
    QuietOpt,
    SetOpt,
    StringModelOpt,
    build_case,
    console,
    fmt,
    guard,
    resumable,
    writing,
)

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
FreshOpt = Annotated[
    bool, typer.Option("--fresh", help="Discard a store of another sweep in --out instead of refusing it.")
]
CsvFlag = Annotated[bool, typer.Option("--csv", help="Also write the results as CSV (one row per point).")]
PlotsFlag = Annotated[bool, typer.Option("--plots/--no-plots", help="Write the figures (PNG).")]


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
    critical_rtol: Annotated[
        Optional[float],
        typer.Option(
            "--critical-rtol",
            help="Relative tolerance of the --critical bisections on a simulated map (default 2e-3, that of "
            "`critical`): every regime transition of each line is bisected to it between the map's cells.",
        ),
    ] = None,
    quiet: QuietOpt = False,
    fresh: FreshOpt = False,
    json: JsonOpt = False,
) -> None:
    """Operating map over one or two parameters: stick-slip, severity, period, peak speed.

    Parameters: wob, rpm, mu_static, mu_kinetic, damping_ratio, damping_coefficient,
    bit_radius, bit_diameter, inertia, stiffness, length (depth), sections.N.(length|
    outer_diameter|inner_diameter|density|shear_modulus|contact_diameter), decay, reference_speed,
    regularisation, top_kp, top_ki, top_torque, top_inertia, top_damping, bit_inertia,
    elements, element_length, duration. Results go to OUT/map.nc (NetCDF), figures to OUT/,
    finished chunks to OUT/store/ (rerun the same command to resume an interrupted map).
    """
    with guard():
        from ..io.files import atomic_write_text, csv_text, dataset_columns, json_text, write_netcdf
        from ..studies.sweeps import critical_boundary, parse_axis, sweep

        built = build_case(
            case, duration=duration, model=model, elements=elements, element_length=element_length, sets=set_
        )
        if x is None and y is None:
            x, y = DEFAULT_MAP
        elif x is None:
            raise InputError("--x", None, "a first axis whenever --y is given")
        axes = [parse_axis(x, "--x")] + ([parse_axis(y, "--y")] if y is not None else [])
        stats: dict = {}
        bar = ProgressBar(f"map {built.name} ({built.model})", not quiet, points=True)
        with resumable(out / "store"), bar:
            ds = sweep(
                built,
                axes[0],
                axes[1] if len(axes) > 1 else None,
                workers=workers,
                scheduler=scheduler,
                dask_local=dask_local,
                store=out / "store",
                fresh=fresh,
                progress=bar,
                critical=critical_wob,
                stats=stats,
                **({} if critical_rtol is None else {"critical_rtol": critical_rtol}),
            )
        with writing(f"map {built.name}", quiet):
            written = [write_netcdf(ds, out / "map.nc")]
            if csv:
                written.append(atomic_write_text(out / "map.csv", csv_text(dataset_columns(ds))))
            if plots:
                from ..plotting.figures import save_figures
                from ..plotting.maps import map_figures

                boundary = reference = None
                if ds.attrs["method"].startswith("closed form"):
                    boundary = critical_boundary(built, axes)
                elif len(axes) == 2 and _closed_form_pendulum(built):
                    with quiet_physics():  # a reference line, not the run: its case's notes are not the map's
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
        if "transitions" in ds.attrs:
            from json import loads as _loads

            record["transitions"] = _loads(ds.attrs["transitions"])
        if json:
            typer.echo(json_text(record))
            return
        console().print(
            f"map {built.name} ({built.model}): {points} points, {share:.1%} in stick-slip, "
            f"{failed} failed; {stats['computed']} of {stats['chunks']} chunks computed, "
            f"{stats['resumed']} resumed from {out / 'store'}"
        )
        console().print(f"method: {ds.attrs['method']}")
        for row in record.get("transitions", []):
            where = ", ".join(
                f"{k} = {v / float(ds[k].attrs.get('display_scale', 1.0)):.6g} {ds[k].attrs.get('display_unit', '')}"
                for k, v in row.items()
                if k not in _TRANSITION_KEYS
            ).strip()
            console().print(
                f"transition {row['below']} -> {row['above']} at {row['wob_N'] / 1e3:.5g} kN "
                f"(+- {row['error_N'] / 1e3:.2g} kN){'; ' + where if where else ''}"
            )
        if failed:
            from json import loads

            first = loads(ds.attrs["failures"])[:1]
            console().print(f"first failure: {first[0] if first else '?'}")
        for path in written:
            console().print(f"wrote {path}")


#: keys of a map transition that are not the other axis's value
_TRANSITION_KEYS = ("wob_N", "error_N", "low_N", "below", "above")


def _closed_form_pendulum(case) -> bool:
    """Whether the case's equivalent pendulum has the closed form (and so an exact boundary)."""
    from ..models import build_model
    from ..models.defaults import uses_closed_form

    with quiet_physics():  # a probe of the equivalent pendulum: its notes (no wall contact) are not the map's
        return uses_closed_form(build_model(case.replace(model="pendulum")))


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
    with guard():
        from ..io.files import atomic_write_text, csv_text, json_text, write_netcdf
        from ..studies.montecarlo import risk as run_risk

        built = build_case(
            case, duration=duration, model=model, elements=elements, element_length=element_length, sets=set_
        )
        stats: dict = {}
        bar = ProgressBar(f"risk {built.name} ({built.model})", not quiet, points=True)
        with resumable(out / "store"), bar:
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
                progress=bar,
                confidence=confidence,
                stats=stats,
            )
        dim = ds.attrs["axis"]
        with writing(f"risk {built.name}", quiet):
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
        from rich.table import Table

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
        console().print(table)
        q = dict(zip(ds["quantile"].values.tolist(), ds.critical_wob_quantile.values.tolist()))
        if not math.isnan(q[0.5]):
            console().print(
                "critical WOB [kN]: P5 {} · P50 {} · P95 {} ({})".format(
                    *(fmt(q[k] / 1e3) for k in (0.05, 0.5, 0.95)), ds.attrs["critical_wob_method"]
                )
            )
        ranking = ", ".join(f"{n} {r:+.3f}" for n, r in zip(ds.input.values, ds.sensitivity.values))
        console().print(f"sensitivity (Spearman ρ with {ds.attrs['sensitivity_response']}): {ranking}")
        if ds.attrs["failed_points"]:
            console().print(f"{ds.attrs['failed_points']} points failed (left out of the probabilities)")
        for path in written:
            console().print(f"wrote {path}")
