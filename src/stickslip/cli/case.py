"""The ``stickslip case`` command group: ``case import`` (a component table -> a case file)."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import JsonOpt, MukOpt, MusOpt, RpmOpt, WobOpt, ZetaOpt, guard

app = typer.Typer(no_args_is_help=True, help="Build case files: import a component (BHA and string) table.")


@app.command("import")
def import_(
    table: Annotated[Path, typer.Argument(help="Component table (CSV; bit -> top or top -> bit).")],
    out: Annotated[Path, typer.Option("--out", help="The case file to write (TOML).")],
    order: Annotated[str, typer.Option("--order", help="auto (the bit row decides) | bit-first | top-first.")] = "auto",
    name: Annotated[Optional[str], typer.Option("--name", help="Case name (default: the output file name).")] = None,
    bit_diameter: Annotated[
        Optional[str], typer.Option("--bit-diameter", help="Bit diameter when the table has no bit row (bare: m).")
    ] = None,
    wob: WobOpt = None,
    rpm: RpmOpt = None,
    mu_static: MusOpt = None,
    mu_kinetic: MukOpt = None,
    damping_ratio: ZetaOpt = None,
    survey: Annotated[
        Optional[Path], typer.Option("--survey", help="Survey table (CSV: MD, Inc, Azim) to put in \\[well.survey].")
    ] = None,
    mud_density: Annotated[
        Optional[str], typer.Option("--mud-density", help="Mud density, e.g. '1460 kg/m^3' (bare: kg/m^3).")
    ] = None,
    contact_friction: Annotated[
        Optional[float], typer.Option("--contact-friction", help="String-wall friction factor mu_c [-].")
    ] = None,
    mud_viscosity: Annotated[
        Optional[str],
        typer.Option(
            "--mud-viscosity", help="Mud (plastic) viscosity for the Couette drag along the string, e.g. '19 cP'."
        ),
    ] = None,
    mud_table: Annotated[
        Optional[Path],
        typer.Option(
            "--mud-table",
            help="Mud table (CSV: Section (in), Density (s.g.), 600/300 rpm readings): density and PV of the "
            "bit's section (or --mud-section); --mud-density / --mud-viscosity override.",
        ),
    ] = None,
    mud_section: Annotated[
        Optional[str], typer.Option("--mud-section", help="Hole section of --mud-table, e.g. '8.5 in' (bare: in).")
    ] = None,
    json: JsonOpt = False,
) -> None:
    r"""Import a component table (CSV with Type, Length, OD, ID, linear weight or density,
    optional tool-joint columns) into a case file, optionally with a survey table, the mud
    density and viscosity and the wall friction (\[well]); the case is checked by reading it back."""
    with guard():
        from ..config.casefile import case_from_dict
        from ..io.components import case_file_dict, case_file_text, read_component_table
        from ..io.files import atomic_write_text, json_text

        components = read_component_table(table, order=order)
        operating: dict = {}
        for key, value in (("wob", wob), ("rotary_speed", rpm)):
            if value is not None:
                operating.setdefault("operation", {})[key] = value
        for key, value in (("mu_static", mu_static), ("mu_kinetic", mu_kinetic)):
            if value is not None:
                operating.setdefault("friction", {})[key] = value
        if damping_ratio is not None:
            operating["damping"] = {"ratio": damping_ratio}
        if bit_diameter is not None:
            operating["bit"] = {"diameter": bit_diameter}
        if survey is not None:
            from ..io.surveys import read_survey_table, survey_table_dict

            operating.setdefault("well", {})["survey"] = survey_table_dict(read_survey_table(survey))
        mud_note = ""
        if mud_table is not None:
            from ..io.muds import read_mud_table, section_mud
            from ..units import parse_quantity

            if mud_section is not None:
                section = parse_quantity(
                    "--mud-section", mud_section if not _bare(mud_section) else f"{mud_section} in", "length"
                )
            elif bit_diameter is not None:
                section = parse_quantity("--bit-diameter", bit_diameter, "length")
            elif components.bit is not None:
                section = components.bit.outer_diameter
            else:
                from ..errors import InputError

                raise InputError("--mud-section", None, "the hole section to read (the table has no bit row)")
            mud = section_mud(read_mud_table(mud_table), section, "--mud-section")
            well_table = operating.setdefault("well", {})
            well_table["mud_density"] = mud.density
            if mud.plastic_viscosity is not None:
                well_table["mud_viscosity"] = mud.plastic_viscosity
            mud_note = f"mud from {mud_table.name}: {mud.describe()}"
        if mud_density is not None:
            operating.setdefault("well", {})["mud_density"] = mud_density
        if contact_friction is not None:
            operating.setdefault("well", {})["contact_friction"] = contact_friction
        if mud_viscosity is not None:
            operating.setdefault("well", {})["mud_viscosity"] = mud_viscosity
        case_name = name or out.stem
        data = case_file_dict(components, case_name, f"imported from {table.name}", operating)
        with warnings.catch_warnings():  # the depth note below says it in full
            warnings.filterwarnings("ignore", message=r"the string runs below the survey TD")
            case = case_from_dict(data, case_name)  # refuses a bad value before anything is written
        atomic_write_text(out, case_file_text(components, data))
        summary = {
            "case_file": str(out),
            "name": case.name,
            "sections": len(case.string.sections),
            "string_length_m": case.string.length,
            "bit_radius_m": case.bit_radius,
            "order": components.source_order,
            "critical_wob_N": case.critical_wob(),
        }
        depth_note = ""
        if case.survey is not None:
            from ..physics.survey import check_depth

            depth_note = check_depth(case.survey, case.string.length).note
            summary["depth_note"] = depth_note
        if mud_note:
            summary["mud_note"] = mud_note
        if json:
            typer.echo(json_text(summary))
            return
        typer.echo(
            f"wrote {out}: {summary['sections']} sections, {case.string.length:.2f} m to the bit "
            f"(read {components.source_order}), bit {2 * case.bit_radius / 0.0254:.4g} in; "
            f"critical WOB {summary['critical_wob_N'] / 1e3:.2f} kN at the default operating point"
        )
        if depth_note:
            typer.echo(f"note: {depth_note}", err=True)
        if mud_note:
            typer.echo(f"note: {mud_note}", err=True)


def _bare(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
