"""Component (BHA and string) tables as engineers keep them -> string sections of a case.

A component table is a CSV file (``,``, ``;`` or tab separated; the delimiter is sniffed)
with one row per component and a header naming each column with its unit in parentheses,
e.g. the Volve 15/9-F-5 table::

    Type;Length (m);OD (in);ID (in) / TFA (in2);Lin. weight (kg/m)
    Bit;0.24;8.5;0.703;123.1
    Stabilizer;0.67;7.625;3;233.8
    ...
    Drillpipe;3024;5;4.276;29

Columns are recognised by name (case and punctuation ignored):

==================  =====================================  ===============================
column              header words                           units (default)
==================  =====================================  ===============================
component           ``type``, ``component``, ``name``      --
length              ``length``                             any length (m)
outer diameter      ``od``, ``outer diameter``             any length (in)
inner diameter      ``id``, ``inner diameter``             any length (in)
nozzle area         ``tfa`` (also ``ID / TFA``: the bit    any area (in^2)
                    row's value is its total flow area)
linear weight       ``weight``, ``lin weight``,            kg/m, lb/ft, ppf (kg/m)
                    ``mass per length``
density             ``density``                            kg/m^3, g/cm^3, sg (kg/m^3)
shear modulus       ``shear modulus``                      any pressure (Pa; default 80 GPa)
tool joint OD/ID    ``tool joint od``, ``tj od``, ...      any length (in)
tool joint length   ``tool joint fraction`` (0-1) or       -, or a length (m)
                    ``tool joint length`` + ``joint length``
==================  =====================================  ===============================

Either the linear weight or the density must be given for every non-bit row. Columns
named by none of these words (serial numbers, connections) and running totals (``Cum.
length``, ``Cumulative weight``, ``Total weight``) are not read.

Rules (the importer's, documented so that a case built from a table can be checked):

* **Order**: rows may run bit -> top (as the Volve table) or top -> bit; the bit row
  decides (first or last row). A table without a bit row needs ``order`` given.
  Cases list sections top -> bit.
* **Bit row** (component name with the word ``bit``, not a ``bit sub`` or a ``near-bit``
  stabiliser or reamer): its OD is the bit diameter (-> ``[bit] diameter``), its
  ``ID / TFA`` value the nozzle total flow area (reported, not used by the torsional
  models); its mass (linear weight x length) gives
  the bit body's inertia m D^2 / 8 (a solid disc of the bit's diameter; ``[bit] inertia``);
  a bit row without a weight leaves ``[bit] inertia`` unset, so the case takes the default
  bit body pi rho R_B^5 (:mod:`stickslip.physics.bit`).
* **Density from linear weight**: rho = w / (pi/4 (D^2 - d^2)) on the body's annulus, so
  that each section carries its real mass per metre (a tool whose internals are dense, such
  as the Volve LWD at 134.7 kg/m on a 6.75 x 4.875 in body, gets 12 196 kg/m^3).
* **Tool joints** (drill pipe, heavy-weight pipe: any row with tool-joint columns): the
  torsional compliance of a joint of body plus tool joint is the series sum, so the
  section's shear modulus becomes G_eff = G / ((1 - f) + f I_p,body / I_p,joint) with f the
  tool-joint length fraction (stiffness exact per joint); when the row gives density rather
  than weight, its effective density adds the tool joints' mass,
  rho_eff = rho ((1 - f) + f A_joint / A_body). A linear weight (API "adjusted weight")
  already includes the joints.
  The tool joints, not the body, touch the wall: the section's ``contact_diameter`` is the
  tool-joint OD, the lever arm of the wall friction mu N r in the torque and drag and the
  dynamic models (the mud drag keeps the body OD).
* Rows of the same kind are kept separate (a section per row); BHA = every row below the
  last drill-pipe row (``drill pipe`` / ``drillpipe`` / ``DP``, not heavy-weight), or every
  row but the top one when no row is drill pipe.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..physics.geometry import Section
from .tables import HEADER as _HEADER
from .tables import SPREADSHEETS, read_table_text, table_rows  # noqa: F401 (SPREADSHEETS: part of this module's API)

#: SI factors of the units a component table uses (pint is not needed for these).
_LENGTH = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "in": 0.0254, "inch": 0.0254, "ft": 0.3048}
_AREA = {"in2": 0.0254**2, "in^2": 0.0254**2, "sqin": 0.0254**2, "mm2": 1e-6, "mm^2": 1e-6, "m2": 1.0, "m^2": 1.0}
_LINEAR = {"kg/m": 1.0, "lb/ft": 0.45359237 / 0.3048, "ppf": 0.45359237 / 0.3048, "lbm/ft": 0.45359237 / 0.3048}
_DENSITY = {"kg/m3": 1.0, "kg/m^3": 1.0, "g/cm3": 1000.0, "g/cm^3": 1000.0, "sg": 1000.0, "s.g.": 1000.0}
_PRESSURE = {"pa": 1.0, "kpa": 1e3, "mpa": 1e6, "gpa": 1e9, "psi": 6894.757293168361}
_FRACTION = {"": 1.0, "-": 1.0, "%": 0.01}

_BIT = re.compile(r"\bbit\b", re.IGNORECASE)
#: names with the word "bit" that are not the bit: a bit sub, a near-bit stabiliser or reamer
_NOT_BIT = re.compile(r"\bsub\b|near[\s_-]*bit", re.IGNORECASE)
_DRILL_PIPE = re.compile(r"^\s*(drill\s*-?\s*pipe|dp)\s*$", re.IGNORECASE)

#: column role -> (header words that name it, unit table, default unit)
_ROLES = {
    "component": (("type", "component", "name", "description", "item"), None, ""),
    "length": (("length",), _LENGTH, "m"),
    "outer_diameter": (("od", "outer diameter", "outside diameter", "outer dia"), _LENGTH, "in"),
    "inner_diameter": (("id", "inner diameter", "inside diameter", "inner dia", "bore"), _LENGTH, "in"),
    "nozzle_area": (("tfa", "nozzle area", "total flow area"), _AREA, "in2"),
    "linear_weight": (
        ("weight", "lin weight", "linear weight", "mass per length", "unit weight", "nominal weight"),
        _LINEAR,
        "kg/m",
    ),
    "density": (("density",), _DENSITY, "kg/m3"),
    "shear_modulus": (("shear modulus", "g"), _PRESSURE, "pa"),
    "tool_joint_od": (("tool joint od", "tj od", "tool joint outer diameter"), _LENGTH, "in"),
    "tool_joint_id": (("tool joint id", "tj id", "tool joint inner diameter"), _LENGTH, "in"),
    "tool_joint_fraction": (("tool joint fraction", "tj fraction"), _FRACTION, ""),
    "tool_joint_length": (("tool joint length", "tj length"), _LENGTH, "m"),
    "joint_length": (("joint length", "pipe joint length"), _LENGTH, "m"),
}

STEEL_SHEAR_MODULUS = 8.0e10  # [Pa]


def _words(text: str) -> str:
    return " ".join(re.sub(r"[^a-z0-9]+", " ", text.lower()).split())


@dataclass(frozen=True)
class Component:
    """One row of a component table, in SI.

    Parameters
    ----------
    kind : str
        The component's name (``Type`` column).
    length : float
        [m].
    outer_diameter : float
        [m] (the bit's: the bit diameter).
    inner_diameter : float or None
        [m]; None for the bit.
    linear_weight, density : float or None
        Mass per length [kg/m] and material density [kg/m^3] as given.
    nozzle_area : float or None
        Bit nozzle total flow area [m^2] (bit row only).
    shear_modulus : float
        [Pa].
    tool_joint_od, tool_joint_id : float or None
        Tool-joint diameters [m].
    tool_joint_fraction : float or None
        Length fraction of the tool joints in a pipe joint [-].
    is_bit : bool
        The bit row.
    """

    kind: str
    length: float
    outer_diameter: float
    inner_diameter: float | None
    linear_weight: float | None = None
    density: float | None = None
    nozzle_area: float | None = None
    shear_modulus: float = STEEL_SHEAR_MODULUS
    tool_joint_od: float | None = None
    tool_joint_id: float | None = None
    tool_joint_fraction: float | None = None
    is_bit: bool = False

    @property
    def body_area(self) -> float:
        """Annulus area of the body pi/4 (D^2 - d^2) [m^2]."""
        return math.pi / 4.0 * (self.outer_diameter**2 - (self.inner_diameter or 0.0) ** 2)

    @property
    def has_tool_joints(self) -> bool:
        return self.tool_joint_od is not None and self.tool_joint_fraction is not None

    def effective_density(self) -> float:
        """Density that gives the row its mass per metre on the body annulus [kg/m^3]
        (module doc: from the linear weight, or the density plus the tool joints' mass)."""
        if self.linear_weight is not None:
            return self.linear_weight / self.body_area
        rho = float(self.density)
        if self.has_tool_joints:
            f = self.tool_joint_fraction
            joint_area = math.pi / 4.0 * (self.tool_joint_od**2 - (self.tool_joint_id or 0.0) ** 2)
            rho *= (1.0 - f) + f * joint_area / self.body_area
        return rho

    def effective_shear_modulus(self) -> float:
        """G, or with tool joints the series-compliance G_eff (module doc) [Pa]."""
        if not self.has_tool_joints:
            return self.shear_modulus
        f = self.tool_joint_fraction
        body = math.pi * (self.outer_diameter**4 - (self.inner_diameter or 0.0) ** 4) / 32.0
        joint = math.pi * (self.tool_joint_od**4 - (self.tool_joint_id or 0.0) ** 4) / 32.0
        return self.shear_modulus / ((1.0 - f) + f * body / joint)

    @property
    def contact_diameter(self) -> float | None:
        """What touches the wall [m]: the tool-joint OD of a row with tool joints wider
        than its body (module doc), else None (the body's OD)."""
        if self.has_tool_joints and self.tool_joint_od > self.outer_diameter:
            return self.tool_joint_od
        return None

    @property
    def mass(self) -> float | None:
        """Mass [kg] from the linear weight, if given."""
        return None if self.linear_weight is None else self.linear_weight * self.length


@dataclass(frozen=True)
class ComponentTable:
    """A component table read in: the string components top -> bit, and the bit.

    Parameters
    ----------
    components : tuple of Component
        String components from the top down to the one above the bit.
    bit : Component or None
        The bit row.
    source_order : str
        ``bit-first`` or ``top-first``: how the file listed them.
    source : str
        Where it came from (a path), for reports.
    """

    components: tuple[Component, ...]
    bit: Component | None
    source_order: str
    source: str = ""

    @property
    def length(self) -> float:
        """String length from the top to the bit face (bit included) [m]."""
        return sum(c.length for c in self.components) + (self.bit.length if self.bit else 0.0)

    def bha_flags(self) -> list[bool]:
        """BHA = every row below the last drill-pipe row (module doc)."""
        pipe = [i for i, c in enumerate(self.components) if _DRILL_PIPE.match(c.kind)]
        last = pipe[-1] if pipe else 0
        return [i > last for i in range(len(self.components))]

    def sections(self) -> tuple[Section, ...]:
        """The case's sections, top -> bit (the bit itself is not a section)."""
        out = []
        for comp, bha in zip(self.components, self.bha_flags()):
            out.append(
                Section(
                    comp.kind,
                    comp.length,
                    comp.outer_diameter,
                    comp.inner_diameter,
                    density=comp.effective_density(),
                    shear_modulus=comp.effective_shear_modulus(),
                    bha=bha,
                    contact_diameter=comp.contact_diameter,
                )
            )
        return tuple(out)

    def bit_inertia(self) -> float:
        """The bit's own inertia m D^2 / 8 [kg m^2] (a solid disc); 0 without a bit weight
        (the case file then leaves ``[bit] inertia`` to its default, module doc)."""
        if self.bit is None or self.bit.mass is None:
            return 0.0
        return self.bit.mass * self.bit.outer_diameter**2 / 8.0

    def case_tables(self) -> dict:
        """Case-file tables from the table: ``sections`` and ``bit`` (diameter and, from the
        bit row's weight, ``inertia``: the bit body of :mod:`stickslip.physics.bit`, which
        replaces its pi rho R_B^5 estimate) (SI numbers; merge them into a case-file dict)."""
        rows = []
        for s in self.sections():
            row = {
                "name": s.name,
                "length": s.length,
                "outer_diameter": s.outer_diameter,
                "inner_diameter": s.inner_diameter,
                "density": s.density,
                "bha": bool(s.bha),
            }
            if s.shear_modulus != STEEL_SHEAR_MODULUS:
                row["shear_modulus"] = s.shear_modulus
            if s.contact_diameter is not None:
                row["contact_diameter"] = s.contact_diameter
            rows.append(row)
        out: dict = {"sections": rows}
        if self.bit is not None:
            out["bit"] = {"diameter": self.bit.outer_diameter}
            inertia = self.bit_inertia()
            if inertia > 0.0:
                out["bit"]["inertia"] = inertia
        return out


def _unit_factor(role: str, unit: str, field: str) -> float:
    table = _ROLES[role][1]
    key = unit.strip().lower().replace(" ", "").replace("²", "2").replace("³", "3")
    if table is None:
        return 1.0
    lowered = {k.lower(): v for k, v in table.items()}
    if key not in lowered:
        raise InputError(field, unit, "a unit of " + ", ".join(sorted(k for k in table if k)) + " (or none)")
    return lowered[key]


#: leading words of derived columns (a running length or weight), which are not read
_DERIVED = ("cum ", "cumulative ", "accumulated ", "total ")


def _match_role(words: str) -> str | None:
    if words.startswith(_DERIVED) and not any(words in names for names, _, _ in _ROLES.values()):
        return None  # e.g. "Cum. length (m)", "Total weight (kN)": derived from the rows
    best = None
    for role, (names, _, _) in _ROLES.items():
        for name in names:
            if words == name or words.startswith(name + " ") or words.endswith(" " + name):
                if best is None or len(name) > best[1]:
                    best = (role, len(name))
    return best[0] if best else None


def _columns(header: list[str]) -> list[list[tuple[str, float]]]:
    """For each column: the (role, SI factor) pairs it carries (``ID / TFA``: two)."""
    out = []
    seen: set[str] = set()
    for raw in header:
        pieces = []
        for piece in raw.split("/") if "(" in raw and raw.count("(") > 1 else [raw]:
            match = _HEADER.match(piece)
            if match is None:
                continue
            words = _words(match.group("name"))
            role = _match_role(words)
            if role is None:
                continue
            unit = match.group("unit")
            if unit is None:
                unit = _ROLES[role][2]
            pieces.append((role, _unit_factor(role, unit, f"column '{raw.strip()}'")))
        for role, _ in pieces:
            if role in seen:
                raise InputError("component table", raw.strip(), f"one column for {role.replace('_', ' ')}")
            seen.add(role)
        out.append(pieces)
    for role in ("component", "length", "outer_diameter"):
        if role not in seen:
            raise InputError(
                "component table header", header, f"a {role.replace('_', ' ')} column (e.g. Type; Length (m); OD (in))"
            )
    if "linear_weight" not in seen and "density" not in seen:
        raise InputError("component table header", header, "a linear weight (kg/m) or a density (kg/m^3) column")
    return out


def _number(text: str, field: str) -> float | None:
    text = text.strip()
    if not text:
        return None
    try:
        value = float(text.replace(",", ".")) if text.count(",") == 1 and "." not in text else float(text)
    except ValueError:
        raise InputError(field, text, "a number") from None
    if not math.isfinite(value) or value < 0:
        raise InputError(field, text, "a finite number >= 0")
    return value


def parse_component_table(text: str, *, order: str = "auto", source: str = "") -> ComponentTable:
    """Read a component table from CSV text (module doc for the columns and rules).

    Parameters
    ----------
    text : str
        The CSV text, header first.
    order : str
        ``auto`` (the bit row decides), ``bit-first`` or ``top-first``.
    source : str
        A label for messages (the path).

    Raises
    ------
    InputError
        An unknown unit, a missing column or value, an impossible row (ID >= OD), a bit row
        not at either end, or no bit row with ``order = "auto"``.
    """
    if order not in ("auto", "bit-first", "top-first"):
        raise InputError("order", order, "auto, bit-first or top-first")
    rows, delimiter = table_rows(text, source, "component table", 2, "a header line and at least one row")
    header, body = rows[0], rows[1:]
    columns = _columns(header)
    components = []
    for number, row in enumerate(body, start=2):
        where = f"{source or 'table'} line {number}"
        if len(row) != len(header):
            raise InputError(where, delimiter.join(row), f"{len(header)} columns like the header")
        values: dict = {}
        kind = ""
        for cell, pieces in zip(row, columns):
            for role, factor in pieces:
                if role == "component":
                    kind = cell.strip()
                    continue
                value = _number(cell, f"{where} {role.replace('_', ' ')}")
                if value is not None:
                    values[role] = value * factor
        if not kind:
            raise InputError(f"{where} component", kind, "a component name")
        is_bit = bool(_BIT.search(kind)) and not _NOT_BIT.search(kind)
        components.append(_component(kind, values, is_bit, where))
    bits = [i for i, c in enumerate(components) if c.is_bit]
    if len(bits) > 1 or (bits and bits[0] not in (0, len(components) - 1)):
        raise InputError("component table", [components[i].kind for i in bits], "one bit row, first or last")
    if order == "auto":
        if not bits:
            raise InputError("order", "auto", "bit-first or top-first (the table has no bit row to tell)")
        order = "bit-first" if bits[0] == 0 and len(components) > 1 else "top-first"
        if len(components) == 1:
            raise InputError("component table", source, "string rows besides the bit")
    if order == "bit-first":
        components.reverse()
    bit = components.pop() if components and components[-1].is_bit else None
    if bits and bit is None:
        raise InputError("order", order, "the order that puts the bit row at the bottom")
    if not components:
        raise InputError("component table", source, "string rows besides the bit")
    return ComponentTable(tuple(components), bit, order, source)


def _component(kind: str, values: dict, is_bit: bool, where: str) -> Component:
    for role in ("length", "outer_diameter"):
        if not values.get(role):
            raise InputError(f"{where} {role.replace('_', ' ')}", values.get(role), "a number > 0")
    if is_bit:
        return Component(
            kind,
            values["length"],
            values["outer_diameter"],
            None,
            linear_weight=values.get("linear_weight"),
            density=values.get("density"),
            nozzle_area=values.get("nozzle_area"),  # an "ID / TFA" column: the TFA on this row
            is_bit=True,
        )
    if "inner_diameter" not in values:
        raise InputError(f"{where} inner diameter", None, "a number >= 0 (0 for a solid bar)")
    if values["inner_diameter"] >= values["outer_diameter"]:
        raise InputError(f"{where} inner diameter", values["inner_diameter"], "less than the outer diameter")
    if values.get("linear_weight") is None and values.get("density") is None:
        raise InputError(f"{where} linear weight", None, "a linear weight or a density > 0")
    for role in ("linear_weight", "density"):
        if role in values and values[role] <= 0.0:
            raise InputError(f"{where} {role.replace('_', ' ')}", values[role], "a number > 0")
    fraction = values.get("tool_joint_fraction")
    if fraction is None and "tool_joint_length" in values:
        joint = values.get("joint_length")
        if not joint:
            raise InputError(f"{where} joint length", joint, "the pipe joint length, with the tool joint length")
        fraction = values["tool_joint_length"] / joint
    if fraction is not None and not 0.0 <= fraction < 1.0:
        raise InputError(f"{where} tool joint fraction", fraction, "a fraction in [0, 1)")
    tj_od = values.get("tool_joint_od")
    if (tj_od is None) != (fraction is None):
        given = "the tool-joint OD only" if fraction is None else "a tool-joint length or fraction only"
        raise InputError(f"{where} tool joints", given, "both the tool-joint OD and its length (or fraction)")
    if tj_od is not None and tj_od <= values["outer_diameter"] * (1 - 1e-12) and fraction:
        raise InputError(f"{where} tool joint od", tj_od, "larger than the pipe body OD")
    return Component(
        kind,
        values["length"],
        values["outer_diameter"],
        values["inner_diameter"],
        linear_weight=values.get("linear_weight"),
        density=values.get("density"),
        shear_modulus=values.get("shear_modulus", STEEL_SHEAR_MODULUS),
        tool_joint_od=tj_od,
        tool_joint_id=values.get("tool_joint_id", values["inner_diameter"] if tj_od is not None else None),
        tool_joint_fraction=fraction,
    )


def read_component_table(path: str | Path, *, order: str = "auto") -> ComponentTable:
    """Read a component table file (:func:`parse_component_table`)."""
    return parse_component_table(read_table_text(path, "TABLE"), order=order, source=str(path))


#: Operating defaults of an imported case (a table gives no operating point): the ones the
#: built-in ``volve-f5`` case uses (README, "The Volve 15/9-F-5 case").
IMPORT_DEFAULTS = {
    "friction": {"mu_static": 0.8, "mu_kinetic": 0.5},
    "operation": {"wob": "100 kN", "rotary_speed": "100 rpm"},
    "damping": {"ratio": 0.1},
}


def case_file_dict(table: ComponentTable, name: str, description: str = "", operating: dict | None = None) -> dict:
    """A complete case-file dict from ``table``: its sections, bit and bit inertia, with
    ``operating`` tables (``friction``, ``operation``, ``damping``, ...) over
    :data:`IMPORT_DEFAULTS`. A table without a bit row needs ``operating["bit"]``."""
    data: dict = {"name": name}
    if description:
        data["description"] = description
    tables = table.case_tables()
    data["sections"] = tables["sections"]
    merged = {k: dict(v) for k, v in IMPORT_DEFAULTS.items()}
    for key in ("bit", "model"):
        if key in tables:
            merged[key] = dict(tables[key])
    for key, values in (operating or {}).items():
        merged.setdefault(key, {}).update(values)
    if "bit" not in merged:
        raise InputError("bit", None, "a bit row in the table, or a bit diameter (--bit-diameter)")
    data.update(merged)
    return data


def case_file_text(table: ComponentTable, data: dict) -> str:
    """TOML text of ``data`` (:func:`case_file_dict`), headed by comments naming the source
    and what the importer did (SI numbers: m, kg/m^3, kg m^2)."""
    import tomli_w

    bit = table.bit
    lines = [
        f"# Imported by stickslip from the component table {table.source or '(text)'}",
        f"# ({table.source_order}; {len(table.components)} string rows, {table.length:.2f} m bit included).",
        "# Sections table -> bit in SI (m, kg/m^3, Pa) (rules: stickslip.io.components).",
    ]
    weighed = [c for c in table.components if c.linear_weight is not None]
    if weighed:
        lines.append(
            f"# Densities backed out from the linear weight on the body annulus: {len(weighed)} of "
            f"{len(table.components)} rows."
        )
    joints = [c.kind for c in table.components if c.has_tool_joints]
    if joints:
        lines.append(f"# Tool joints folded into G (and rho where a density was given): {', '.join(joints)}.")
    touching = [c.kind for c in table.components if c.contact_diameter is not None]
    if touching:
        lines.append(f"# contact_diameter = the tool-joint OD (the wall torque's lever arm): {', '.join(touching)}.")
    if bit is not None:
        tfa = "" if bit.nozzle_area is None else f", nozzle TFA {bit.nozzle_area / 0.0254**2:.4g} in^2"
        lines.append(f"# Bit: {bit.kind}, {bit.outer_diameter / 0.0254:.4g} in{tfa}.")
    lines.append("# The operating point and friction below are defaults: set them for your well.")
    return "\n".join(lines) + "\n\n" + tomli_w.dumps(data)
