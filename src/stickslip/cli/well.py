"""The ``stickslip well`` command: the case's well path and its static torque and drag."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import CaseArg, JsonOpt, RpmOpt, SetOpt, WobOpt, build_case, console, guard, quantity_table


def well(
    case: CaseArg = "volve-f5-survey",
    wob: WobOpt = None,
    rpm: RpmOpt = None,
    set_: SetOpt = None,
    element_length: Annotated[
        Optional[str], typer.Option("--element-length", help="Torque-and-drag element (bare: m; default 10 m).")
    ] = None,
    json: JsonOpt = False,
    csv: Annotated[Optional[Path], typer.Option("--csv", help="Write the profiles along the string (CSV, SI).")] = None,
    plot: Annotated[Optional[Path], typer.Option("--plot", help="Write the well-path and T&D figures here.")] = None,
) -> None:
    """The well path (minimum curvature: TVD, inclination, dogleg severity) and the
    soft-string torque and drag of the case's string in it (buoyed in the case's mud):
    hookload rotating on/off bottom, pulling out and running in, surface torque on/off bottom."""
    with guard():
        from ..config.well import DEFAULT_ELEMENT, MIN_ELEMENT, torque_and_drag
        from ..io.files import json_text
        from ..units import parse_quantity

        with warnings.catch_warnings():  # this command reports the hole itself (its note, below)
            warnings.filterwarnings("ignore", message=r"the \w+ model has no string-wall contact friction")
            warnings.filterwarnings("ignore", message=r"the string runs below the survey TD")
            built = build_case(case, wob=wob, rpm=rpm, sets=set_)
        if built.string is None:
            from ..errors import InputError

            raise InputError("CASE", case, "a case with [[sections]] (the string to lay in the hole)")
        length = (
            DEFAULT_ELEMENT if element_length is None else parse_quantity("--element-length", element_length, "length")
        )
        if not length >= MIN_ELEMENT:
            from ..errors import InputError

            raise InputError("--element-length", element_length, f"a length >= {MIN_ELEMENT:g} m")
        loads = torque_and_drag(built, length)
        summary = {"case": built.name, **loads.summary()}
        if csv is not None:
            _write_profiles(csv, loads)
        if plot is not None:
            from ..plotting.figures import save_figure
            from ..plotting.well import torque_drag_figure, well_path_figure

            plot.mkdir(parents=True, exist_ok=True)
            save_figure(
                well_path_figure(loads.path, loads.check.string_length, f"{built.name}: well path"),
                plot / "well_path.png",
            )
            save_figure(
                torque_drag_figure(loads, f"{built.name}: soft-string torque and drag"), plot / "torque_drag.png"
            )
        if json:
            typer.echo(json_text(summary))
            return
        _print(summary, built)


def _print(s: dict, case) -> None:
    def kn(key):
        return f"{s[key] / 1e3:.2f} kN (±{s[key.replace('_N', '_error_N')]:.2g} N)"

    def knm(key):
        return f"{s[key] / 1e3:.3f} kN·m (±{s[key.replace('_Nm', '_error_Nm')]:.2g} N·m)"

    rows = [
        ("survey", "none: vertical hole" if s["survey_td_m"] is None else f"TD {s['survey_td_m']:.2f} m MD"),
        ("bit depth", f"{s['bit_depth_m']:.2f} m MD, {s['bit_tvd_m']:.2f} m TVD"),
        ("max inclination / DLS", f"{s['max_inclination_deg']:.2f}° / {s['max_dogleg_severity_deg_30m']:.2f}°/30 m"),
        ("mud density / wall friction", f"{case.mud_density:.6g} kg/m³ / μ_c = {case.contact_friction:.4g}"),
        ("WOB / torque on bit", f"{case.wob / 1e3:.4g} kN / {s['torque_on_bit_Nm'] / 1e3:.3f} kN·m (μ_k W R̄)"),
        ("hookload rotating off bottom", kn("hookload_rotating_off_bottom_N")),
        ("hookload rotating on bottom", kn("hookload_rotating_on_bottom_N")),
        ("hookload pulling out", kn("hookload_pulling_out_N")),
        ("hookload running in", kn("hookload_running_in_N")),
        ("surface torque off bottom", knm("surface_torque_rotating_off_bottom_Nm")),
        ("surface torque on bottom", knm("surface_torque_rotating_on_bottom_Nm")),
        ("max wall contact force", f"{s['max_normal_force_per_length_N_m']:.1f} N/m (on bottom)"),
    ]
    console().print(quantity_table(f"stickslip well: {s['case']}", rows))
    if s["depth_note"]:
        typer.echo(f"note: {s['depth_note']}", err=True)


def _write_profiles(path: Path, loads) -> None:
    import numpy as np

    from ..io.files import atomic_write_text, csv_text

    md = loads.cases["rotating on bottom"].md
    state = loads.path.at(md)
    columns = {
        "md_m": md,
        "tvd_m": state["tvd"],
        "inclination_rad": state["inclination"],
        "azimuth_rad": state["azimuth"],
    }
    for name, result in loads.cases.items():
        key = name.replace(" ", "_")
        columns[f"axial_force_{key}_N"] = result.axial_force
        if np.any(result.torque):
            columns[f"torque_{key}_Nm"] = result.torque
        columns[f"normal_force_{key}_N"] = np.concatenate([result.normal_force, [np.nan]])
    atomic_write_text(path, csv_text(columns))
