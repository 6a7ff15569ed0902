"""Case files (TOML) and the built-in cases.

Schema (every dimensional value is a number in SI -- rpm for rotary speed -- or a
string with a unit, e.g. ``"160 kN"``, ``"100 rpm"``, ``"8.5 in"``)::

    name = "tang2017"                 # optional, default: the file name
    description = "..."               # optional

    [[sections]]                      # table to bit; or give [pendulum]
    name = "drill pipe"
    length = "2800 m"
    outer_diameter = "127 mm"
    inner_diameter = "108.6 mm"
    density = "7850 kg/m^3"           # optional, default steel 7850 kg/m^3
    shear_modulus = "80 GPa"          # optional, default steel 80 GPa

    [pendulum]                        # optional: J and K_D directly (override sections)
    inertia = "124.7 kg*m^2"
    stiffness = "335.6 N*m/rad"

    [bit]
    radius = "108 mm"                 # or diameter = "8.5 in"

    [friction]
    mu_static = 0.8
    mu_kinetic = 0.5

    [operation]
    wob = "160 kN"
    rotary_speed = "100 rpm"

    [damping]
    ratio = 0.1                       # or coefficient = "40.9 N*m*s/rad"
    model = "paper"                   # paper | absolute | relative

    [simulation]
    duration = "60 s"

    [initial]                         # optional; default: release from break-away
    relative_angle = "-27.46 rad"
    bit_speed = "0 rad/s"
"""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

from .case import Case
from .errors import CaseFileError, InputError
from .geometry import DrillString, Section
from .solver import InitialState
from .units import parse_quantity

_TABLES = {
    "sections": None,
    "pendulum": {"inertia": "inertia", "stiffness": "stiffness"},
    "bit": {"radius": "length", "diameter": "length"},
    "friction": {"mu_static": None, "mu_kinetic": None},
    "operation": {"wob": "force", "rotary_speed": "angular_speed"},
    "damping": {"ratio": None, "coefficient": "damping", "model": "text"},
    "simulation": {"duration": "time"},
    "initial": {"relative_angle": "angle", "bit_speed": "bit_speed"},
}
_SECTION_KEYS = {
    "name": "text", "length": "length", "outer_diameter": "length", "inner_diameter": "length",
    "density": "density", "shear_modulus": "pressure",
}


def builtin_cases() -> dict[str, str]:
    """Names and descriptions of the cases shipped with stickslip."""
    out = {}
    for entry in sorted(resources.files("stickslip.data").iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".toml"):
            data = tomllib.loads(entry.read_text(encoding="utf-8"))
            out[entry.name[:-5]] = data.get("description", "")
    return out


def builtin_case_path(name: str):
    """Resource path of a built-in case file."""
    return resources.files("stickslip.data") / f"{name}.toml"


def load_case(source: str | Path = "tang2017") -> Case:
    """Load a built-in case by name, or a TOML case file by path.

    Raises
    ------
    CaseFileError
        Missing file, unreadable TOML, unknown keys or tables, missing values.
    InputError, UnitError
        A value outside its allowed range, or with a bad unit.
    """
    text_source = str(source)
    if text_source in builtin_cases():
        text = builtin_case_path(text_source).read_text(encoding="utf-8")
        default_name = text_source
    else:
        path = Path(text_source)
        if not path.is_file():
            raise CaseFileError("CASE", text_source,
                                "a built-in case (" + ", ".join(builtin_cases()) + ") or an existing TOML file")
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise CaseFileError("CASE", text_source, f"a readable UTF-8 TOML file ({exc})") from None
        default_name = path.stem
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseFileError("CASE", text_source, f"valid TOML ({exc})") from None
    return case_from_dict(data, default_name)


def _value(table: str, key: str, raw, kind):
    field = f"{table}.{key}"
    if kind is None:
        if isinstance(raw, bool) or not isinstance(raw, (int, float)):
            raise CaseFileError(field, raw, "a number")
        return float(raw)
    if kind == "text":
        if not isinstance(raw, str):
            raise CaseFileError(field, raw, "a string")
        return raw
    return parse_quantity(field, raw, kind)


def _read_table(data: dict, table: str) -> dict:
    raw = data.get(table, {})
    if not isinstance(raw, dict):
        raise CaseFileError(table, raw, "a TOML table [" + table + "]")
    allowed = _TABLES[table]
    unknown = sorted(set(raw) - set(allowed))
    if unknown:
        raise CaseFileError(f"{table}.{unknown[0]}", raw[unknown[0]],
                            "a known key of [" + table + "]: " + ", ".join(allowed))
    return {key: _value(table, key, value, allowed[key]) for key, value in raw.items()}


def _require(values: dict, table: str, key: str):
    if key not in values:
        raise CaseFileError(f"{table}.{key}", None, "a value (missing from the case file)")
    return values[key]


def case_from_dict(data: dict, default_name: str = "case") -> Case:
    """Build a :class:`Case` from a parsed case-file dict (schema in the module doc)."""
    top_keys = {"name", "description"} | set(_TABLES)
    unknown = sorted(set(data) - top_keys)
    if unknown:
        raise CaseFileError(unknown[0], data[unknown[0]], "a known table or key: " + ", ".join(sorted(top_keys)))
    sections_raw = data.get("sections", [])
    if not isinstance(sections_raw, list):
        raise CaseFileError("sections", sections_raw, "an array of tables [[sections]]")
    sections = []
    for index, raw in enumerate(sections_raw, start=1):
        if not isinstance(raw, dict):
            raise CaseFileError(f"sections[{index}]", raw, "a table with name, length, outer/inner diameter")
        unknown = sorted(set(raw) - set(_SECTION_KEYS))
        if unknown:
            raise CaseFileError(f"sections[{index}].{unknown[0]}", raw[unknown[0]],
                                "one of " + ", ".join(_SECTION_KEYS))
        values = {k: _value(f"sections[{index}]", k, v, _SECTION_KEYS[k]) for k, v in raw.items()}
        values.setdefault("name", f"section {index}")
        for key in ("length", "outer_diameter", "inner_diameter"):
            _require(values, f"sections[{index}]", key)
        sections.append(Section(**values))
    pendulum = _read_table(data, "pendulum")
    bit = _read_table(data, "bit")
    friction = _read_table(data, "friction")
    operation = _read_table(data, "operation")
    damping = _read_table(data, "damping")
    simulation = _read_table(data, "simulation")
    initial = _read_table(data, "initial")
    if "radius" in bit and "diameter" in bit:
        raise CaseFileError("bit", bit, "either radius or diameter, not both")
    if "diameter" in bit:
        radius = bit["diameter"] / 2.0
    else:
        radius = _require(bit, "bit", "radius")
    if "ratio" in damping and "coefficient" in damping:
        raise CaseFileError("damping", damping, "either ratio or coefficient, not both")
    if "ratio" not in damping and "coefficient" not in damping:
        raise CaseFileError("damping.ratio", None, "a damping ratio (or damping.coefficient)")
    name = data.get("name", default_name)
    if not isinstance(name, str):
        raise CaseFileError("name", name, "a string")
    initial_state = None
    if initial:
        initial_state = InitialState(_require(initial, "initial", "relative_angle"), initial.get("bit_speed", 0.0))
    try:
        return Case(
            name=name,
            description=str(data.get("description", "")),
            string=DrillString(tuple(sections)) if sections else None,
            inertia=pendulum.get("inertia"),
            stiffness=pendulum.get("stiffness"),
            bit_radius=radius,
            mu_static=_require(friction, "friction", "mu_static"),
            mu_kinetic=_require(friction, "friction", "mu_kinetic"),
            wob=_require(operation, "operation", "wob"),
            rotary_speed=_require(operation, "operation", "rotary_speed"),
            damping_ratio=damping.get("ratio"),
            damping_coefficient=damping.get("coefficient"),
            damping_model=damping.get("model", "paper"),
            duration=simulation.get("duration", 60.0),
            initial_state=initial_state,
        )
    except CaseFileError:
        raise
    except InputError as exc:
        if exc.field == "string":
            raise CaseFileError("sections", [], "at least one [[sections]] table, or [pendulum] inertia and stiffness") from None
        raise
