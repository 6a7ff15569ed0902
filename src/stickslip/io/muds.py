"""Drilling-fluid tables (CSV) -> the mud of one hole section: density and plastic viscosity.

A mud table has one row per hole section and a header naming the columns with units in
parentheses, e.g. the Volve 15/9-F-5 table::

    Section (in);Type;Density (s.g.);3 rpm;6 rpm;30 rpm;60 rpm;100 rpm;200 rpm;300 rpm;600 rpm;...
    8.5;oil-based;1.46;12;13;17;21;27;38;46;65;...

Columns read (case and punctuation ignored): the hole section ``section`` / ``hole`` /
``hole size`` (in, mm, m; default in), the density ``density`` / ``mud weight`` / ``mw``
(s.g., sg, kg/m3, g/cm3, ppg; default s.g.), the fluid ``type`` (optional) and the
viscometer dial readings ``600 rpm`` and ``300 rpm`` (optional; lbf/100 ft^2 as a Fann
viscometer reads them). The Bingham plastic viscosity is PV = theta_600 - theta_300 [cP]
(API RP 13B-1/13B-2), 1 cP = 1e-3 Pa s. Other columns are not read.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from .tables import HEADER as _HEADER
from .tables import read_table_text, table_rows

_LENGTH = {"in": 0.0254, "inch": 0.0254, "mm": 1e-3, "m": 1.0}
_DENSITY = {"s.g.": 1000.0, "sg": 1000.0, "kg/m3": 1.0, "kg/m^3": 1.0, "g/cm3": 1000.0, "ppg": 119.82642731689663}
_NAMES = {
    "section": ("section", "hole", "hole size", "hole section", "bit size"),
    "density": ("density", "mud weight", "mw", "mud density"),
    "type": ("type", "mud type", "fluid", "fluid type"),
    "theta_600": ("600 rpm", "theta 600", "r600"),
    "theta_300": ("300 rpm", "theta 300", "r300"),
}


@dataclass(frozen=True)
class Mud:
    """The mud of one hole section.

    Parameters
    ----------
    section : float
        Hole section (bit) diameter [m].
    density : float
        [kg/m^3].
    plastic_viscosity : float or None
        Bingham PV = theta_600 - theta_300 [Pa s]; None without the two readings.
    kind : str
        The fluid's type as the table names it ("" if absent).
    """

    section: float
    density: float
    plastic_viscosity: float | None = None
    kind: str = ""

    def describe(self) -> str:
        pv = "" if self.plastic_viscosity is None else f", PV {self.plastic_viscosity * 1e3:.4g} cP"
        kind = f"{self.kind}, " if self.kind else ""
        return f"{self.section / 0.0254:.4g} in section: {kind}{self.density / 1000:.4g} s.g.{pv}"


def _number(text: str, field: str) -> float:
    try:
        value = float(text.strip().replace(",", ".")) if text.count(",") == 1 and "." not in text else float(text)
    except ValueError:
        raise InputError(field, text, "a number") from None
    if not math.isfinite(value) or value < 0:
        raise InputError(field, text, "a finite number >= 0")
    return value


def parse_mud_table(text: str, source: str = "") -> tuple[Mud, ...]:
    """Every section of a mud table (module doc), in the table's order."""
    rows, _ = table_rows(text, source, "mud table", 2, "a header line and at least one section")
    columns: dict[str, tuple[int, float]] = {}
    for index, raw in enumerate(rows[0]):
        match = _HEADER.match(raw)
        words = " ".join(re.sub(r"[^a-z0-9]+", " ", (match.group("name") if match else raw).lower()).split())
        role = next((r for r, names in _NAMES.items() if words in names), None)
        if role is None or role in columns:
            continue
        unit = ((match.group("unit") or "").strip().lower() if match else "").replace(" ", "")
        factor = 1.0
        if role == "section":
            unit = unit or "in"
            if unit not in _LENGTH:
                raise InputError(f"column '{raw.strip()}'", unit, "a unit of " + ", ".join(_LENGTH))
            factor = _LENGTH[unit]
        elif role == "density":
            unit = unit or "s.g."
            if unit not in _DENSITY:
                raise InputError(f"column '{raw.strip()}'", unit, "a unit of " + ", ".join(_DENSITY))
            factor = _DENSITY[unit]
        columns[role] = (index, factor)
    for role in ("section", "density"):
        if role not in columns:
            raise InputError("mud table header", rows[0], f"a {role} column (e.g. Section (in); Density (s.g.))")
    muds = []
    for number, row in enumerate(rows[1:], start=2):
        where = f"{source or 'mud table'} line {number}"

        def cell(role):
            index = columns[role][0]
            return row[index].strip() if index < len(row) else ""

        values = {}
        for role in ("section", "density", "theta_600", "theta_300"):
            if role in columns and cell(role):
                values[role] = _number(cell(role), f"{where} {role.replace('_', ' ')}") * columns[role][1]
        for role in ("section", "density"):
            if not values.get(role):
                raise InputError(f"{where} {role}", cell(role), "a number > 0")
        pv = None
        if "theta_600" in values and "theta_300" in values:
            if values["theta_600"] < values["theta_300"]:
                raise InputError(
                    f"{where} 600 rpm", values["theta_600"], f">= the 300 rpm reading {values['theta_300']:g}"
                )
            pv = (values["theta_600"] - values["theta_300"]) * 1e-3
        muds.append(Mud(values["section"], values["density"], pv, cell("type") if "type" in columns else ""))
    return tuple(muds)


def read_mud_table(path: str | Path) -> tuple[Mud, ...]:
    """Read a mud table file (:func:`parse_mud_table`)."""
    return parse_mud_table(read_table_text(path, "MUD_TABLE"), str(path))


def section_mud(muds: tuple[Mud, ...], diameter: float, field: str = "mud section") -> Mud:
    """The mud of the section whose diameter is ``diameter`` [m] (to 0.01 in)."""
    for mud in muds:
        if abs(mud.section - diameter) <= 0.01 * 0.0254:
            return mud
    sections = ", ".join(f"{m.section / 0.0254:g} in" for m in muds)
    raise InputError(field, f"{diameter / 0.0254:g} in", f"a section of the mud table ({sections})")
