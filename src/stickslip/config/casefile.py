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
    viscous_damping = "0 N*m*s/rad/m" # optional: mud drag per metre of string (lumped, distributed)
    contact_diameter = "168.3 mm"     # optional: what touches the wall (tool-joint OD), >= OD, default
                                      # the OD: the wall torque mu N r takes r = contact_diameter / 2

    [pendulum]                        # optional: J and K_D directly (override sections)
    inertia = "124.7 kg*m^2"
    stiffness = "335.6 N*m/rad"

    [bit]
    radius = "108 mm"                 # or diameter = "8.5 in"
    inertia = "0.172 kg*m^2"          # optional: the bit's own inertia (replaces the bit-body
                                      # estimate pi rho R_B^5, physics.bit)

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

Higher-fidelity models (every table optional)::

    [model]
    kind = "lumped"                   # pendulum | lumped | distributed
    equivalent = "tang2017"           # pendulum from the string: tang2017 | rigid-bha | first-mode
    elements = 50                     # lumped: element count (or element_length)
    element_length = "10 m"           # lumped element / distributed cell length
    bha = "discretised"               # or "rigid": BHA sections lumped on the bit
    bit_inertia = "0 kg*m^2"          # extra inertia at the bit (on top of the bit body)
    start = "release"                 # release (bit at break-away) | rest (start-up)

    [chain]                           # a lumped chain given directly, top to bit
    inertias = [2782.25, 750, 471.9698]          # kg*m^2
    stiffnesses = [698.063, 1080, 907.48]        # N*m/rad, spring i above node i
    dampings = [139.6126, 190, 181.49]           # N*m*s/rad, parallel to the springs
    node_dampings = [0, 0, 0]                    # optional: absolute damping per node
    bit_damping = 50                             # optional: added to the last node

    [top]                             # default: prescribed speed
    kind = "motor"                    # speed | motor | pi
    inertia = "930 kg*m^2"            # table / top-drive inertia
    damping = "425 N*m*s/rad"
    torque = "10 kN*m"                # motor
    kp = "300 N*m*s/rad"              # pi (or tuning = "soft-torque")
    ki = "1500 N*m/rad"

    [friction]
    law = "stribeck"                  # coulomb | stribeck | tanh
    decay = 0.9                       # stribeck gamma
    reference_speed = "1 rad/s"       # v_f
    regularisation = "0 rad/s"        # > 0: smooth tanh law, no true sticking

    [damping]
    placement = "bit"                 # bit | string (lumped: stiffness-proportional)
    string_ratio = 0.05               # along-string damping ratio at string_frequency (0: lossless)
    string_frequency = "100 rad/s"    # stiffness-proportional: zeta_n = string_ratio omega_n / omega_s

    [[sections]]
    bha = true                        # optional: mark BHA sections

The hole (optional; default vertical, in air, no wall friction)::

    [well]
    mud_density = "1460 kg/m^3"       # buoyancy ("1.46 sg", "12.2 ppg"; 0 to 3000 kg/m^3)
    contact_friction = 0.25           # string-wall friction factor mu_c (torque and drag)
    contact_static_friction = 0.3     # optional: wall break-away mu_c,s >= mu_c (default mu_c)
    contact_stribeck_speed = "0.5 rad/s"  # optional: Stribeck wall law; else Coulomb
    mud_viscosity = "30 cP"           # optional: Couette mud drag on sections without viscous_damping
    hole_diameter = "8.5 in"          # optional: hole for that drag (default the bit diameter)

    [well.survey]                     # stations: MD and angles in degrees
    md = [0, 500, 1000]               # m (or strings with units)
    inclination = [0, 10, 30]         # deg (angle_unit = "rad" for radians)
    azimuth = [0, 45, 45]             # deg
"""

from __future__ import annotations

import dataclasses
import tomllib
from importlib import resources
from pathlib import Path

from ..errors import CaseFileError, InputError
from ..physics.friction import friction_law_entry
from ..physics.geometry import DrillString, Section
from ..physics.inputs import Series
from ..physics.survey import Survey
from ..physics.topdrive import TopDrive
from ..solvers.closed_form import InitialState
from ..systems.chain import Chain
from ..units import parse_quantity
from .case import Case
from .parts import FLAT_FIELDS, part_defaults

_TABLES = {
    "sections": None,
    "pendulum": {"inertia": "inertia", "stiffness": "stiffness"},
    "bit": {"radius": "length", "diameter": "length", "inertia": "inertia"},
    "friction": {
        "mu_static": None,
        "mu_kinetic": None,
        "law": "text",
        "decay": None,
        "reference_speed": "bit_speed",
        "regularisation": "bit_speed",
    },
    "operation": {
        "wob": "force",
        "rotary_speed": "angular_speed",
        "rotary_speed_series": ("series", "angular_speed"),
        "wob_series": ("series", "force"),
    },
    "damping": {
        "ratio": None,
        "coefficient": "damping",
        "model": "text",
        "placement": "text",
        "string_ratio": None,
        "string_frequency": "angular_frequency",
    },
    "simulation": {"duration": "time"},
    "initial": {"relative_angle": "angle", "bit_speed": "bit_speed"},
    "model": {
        "kind": "text",
        "equivalent": "text",
        "elements": "integer",
        "element_length": "length",
        "bha": "text",
        "bit_inertia": "inertia",
        "start": "text",
    },
    "chain": {
        "inertias": ("list", "inertia"),
        "stiffnesses": ("list", "stiffness"),
        "dampings": ("list", "damping"),
        "node_dampings": ("list", "damping"),
        "bit_damping": "damping",
    },
    "top": {
        "kind": "text",
        "inertia": "inertia",
        "damping": "damping",
        "torque": "torque",
        "kp": "damping",
        "ki": "stiffness",
        "tuning": "text",
        "torque_limit": "torque",
        "tracking_time": "time",
    },
    "well": {
        "mud_density": "density",
        "contact_friction": None,
        "contact_static_friction": None,
        "contact_stribeck_speed": "bit_speed",
        "mud_viscosity": "viscosity",
        "hole_diameter": "length",
        "survey": "survey",
    },
}
#: Keys of a ``[well.survey]`` table: station depths and angles (degrees unless
#: ``angle_unit = "rad"``, which the writer uses so that a case round-trips exactly).
SURVEY_KEYS = {"md": ("list", "length"), "inclination": ("list", None), "azimuth": ("list", None), "angle_unit": "text"}
#: Case-file keys that are one flat input of the case each (``Case.from_values``); the
#: defaults of the ones left out live in :mod:`stickslip.config.parts`, nowhere else.
FLAT_KEYS = {
    ("pendulum", "inertia"): "inertia",
    ("pendulum", "stiffness"): "stiffness",
    ("bit", "inertia"): "bit_body_inertia",
    ("friction", "mu_static"): "mu_static",
    ("friction", "mu_kinetic"): "mu_kinetic",
    ("friction", "law"): "friction_law",
    ("friction", "decay"): "friction_decay",
    ("friction", "reference_speed"): "friction_reference_speed",
    ("friction", "regularisation"): "friction_regularisation",
    ("operation", "wob"): "wob",
    ("operation", "rotary_speed"): "rotary_speed",
    ("operation", "rotary_speed_series"): "rotary_speed_series",
    ("operation", "wob_series"): "wob_series",
    ("damping", "ratio"): "damping_ratio",
    ("damping", "coefficient"): "damping_coefficient",
    ("damping", "model"): "damping_model",
    ("damping", "placement"): "damping_placement",
    ("damping", "string_ratio"): "string_damping_ratio",
    ("damping", "string_frequency"): "string_damping_frequency",
    ("simulation", "duration"): "duration",
    ("model", "kind"): "model",
    ("model", "equivalent"): "equivalent",
    ("model", "elements"): "elements",
    ("model", "element_length"): "element_length",
    ("model", "bha"): "bha",
    ("model", "bit_inertia"): "bit_inertia",
    ("model", "start"): "start",
    ("well", "mud_density"): "mud_density",
    ("well", "contact_friction"): "contact_friction",
    ("well", "contact_static_friction"): "contact_static_friction",
    ("well", "contact_stribeck_speed"): "contact_stribeck_speed",
    ("well", "mud_viscosity"): "mud_viscosity",
    ("well", "hole_diameter"): "hole_diameter",
    ("well", "survey"): "survey",
}
#: Keys every case file gives, in the order they are checked.
REQUIRED_KEYS = (
    ("friction", "mu_static"),
    ("friction", "mu_kinetic"),
    ("operation", "wob"),
    ("operation", "rotary_speed"),
)
_SECTION_KEYS = {
    "name": "text",
    "length": "length",
    "outer_diameter": "length",
    "inner_diameter": "length",
    "density": "density",
    "shear_modulus": "pressure",
    "bha": "boolean",
    "viscous_damping": "damping_per_length",
    "contact_diameter": "length",
}


def builtin_cases() -> dict[str, str]:
    """Names and descriptions of the cases shipped with stickslip."""
    out = {}
    for entry in sorted(resources.files("stickslip.config.data").iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".toml"):
            data = tomllib.loads(entry.read_text(encoding="utf-8"))
            out[entry.name[:-5]] = data.get("description", "")
    return out


def builtin_case_path(name: str):
    """Resource path of a built-in case file."""
    return resources.files("stickslip.config.data") / f"{name}.toml"


def load_case(source: str | Path = "tang2017", overrides: list[str] | None = None) -> Case:
    """Load a built-in case by name, or a TOML case file by path.

    ``overrides`` are ``table.key=value`` strings applied to the file before it is read
    (values as in the file: numbers, quantities with units, words, ``true``/``false``,
    or ``[a, b, c]`` lists), e.g. ``friction.law=stribeck``, ``top.torque=10 kN*m``.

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
        try:
            is_file = path.is_file()
        except (OSError, ValueError):  # a name too long for the OS, a NUL byte
            is_file = False
        if len(text_source) > 4096 or not is_file:
            text_source = text_source if len(text_source) <= 200 else text_source[:60] + "..."
            raise CaseFileError(
                "CASE", text_source, "a built-in case (" + ", ".join(builtin_cases()) + ") or an existing TOML file"
            )
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise CaseFileError("CASE", text_source, f"a readable UTF-8 TOML file ({exc})") from None
        default_name = path.stem
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseFileError("CASE", text_source, f"valid TOML ({exc})") from None
    for item in overrides or ():
        apply_override(data, item)
    return case_from_dict(data, default_name)


def apply_override(data: dict, item: str) -> None:
    """Set ``table.key=value`` in a parsed case-file dict (see :func:`load_case`)."""
    if "=" not in item:
        raise CaseFileError("--set", item, "table.key=value, e.g. friction.law=stribeck")
    path, _, raw = item.partition("=")
    parts = [p.strip() for p in path.strip().split(".")]
    if len(parts) != 2 or not all(parts) or parts[0] == "sections":
        raise CaseFileError(
            "--set",
            item,
            "table.key=value with a table of the case-file schema "
            "(" + ", ".join(t for t in _TABLES if t != "sections") + ")",
        )
    table, key = parts
    if table not in _TABLES:
        raise CaseFileError("--set", item, "a known table: " + ", ".join(t for t in _TABLES if t != "sections"))
    raw = raw.strip()
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw  # a bare word or a quantity such as 10 kN*m
    data.setdefault(table, {})
    if not isinstance(data[table], dict):
        raise CaseFileError(table, data[table], "a TOML table")
    data[table][key] = value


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
    if kind == "boolean":
        if not isinstance(raw, bool):
            raise CaseFileError(field, raw, "true or false")
        return raw
    if kind == "integer":
        if isinstance(raw, bool) or not isinstance(raw, int):
            raise CaseFileError(field, raw, "a whole number")
        return raw
    if kind == "survey":
        return _survey(field, raw)
    if isinstance(kind, tuple) and kind[0] == "series":  # {time = [...], value = [...]}
        if not isinstance(raw, dict) or set(raw) != {"time", "value"}:
            raise CaseFileError(field, raw, "an inline table {time = [...], value = [...]} (time in s)")
        times = _value(table, f"{key}.time", raw["time"], ("list", "time"))
        values = _value(table, f"{key}.value", raw["value"], ("list", kind[1]))
        return Series(times, values, name=field)
    if isinstance(kind, tuple):
        if not isinstance(raw, list) or not raw:
            raise CaseFileError(field, raw, "a non-empty array of values")
        return [_value(table, f"{key}[{i}]", item, kind[1]) for i, item in enumerate(raw)]
    return parse_quantity(field, raw, kind)


def _survey(field: str, raw) -> Survey:
    """A ``[well.survey]`` table -> Survey (angles in degrees, or radians with angle_unit)."""
    if not isinstance(raw, dict):
        raise CaseFileError(field, raw, "a table [well.survey] with md, inclination, azimuth (degrees)")
    unknown = sorted(set(raw) - set(SURVEY_KEYS))
    if unknown:
        raise CaseFileError(f"{field}.{unknown[0]}", raw[unknown[0]], "one of " + ", ".join(SURVEY_KEYS))
    values = {key: _value(field, key, value, SURVEY_KEYS[key]) for key, value in raw.items()}
    for key in ("md", "inclination", "azimuth"):
        _require(values, field, key)
    unit = values.get("angle_unit", "deg")
    if unit not in ("deg", "rad"):
        raise CaseFileError(f"{field}.angle_unit", unit, "deg or rad")
    if unit == "deg":
        return Survey.from_degrees(values["md"], values["inclination"], values["azimuth"])
    return Survey(tuple(values["md"]), tuple(values["inclination"]), tuple(values["azimuth"]))


def friction_keys(law) -> dict:
    """Keys of a ``[friction]`` table for the named ``law`` -> unit kind: the classic keys
    and the law's own (declared when it was registered,
    :func:`~stickslip.physics.friction.register_friction_law`)."""
    keys = dict(_TABLES["friction"])
    try:
        entry = friction_law_entry(str(law))
    except InputError:
        return keys  # the unknown law is reported by the case
    keys.update({p.name: p.kind for p in entry.parameters if p.name not in keys})
    return keys


def _read_table(data: dict, table: str) -> dict:
    raw = data.get(table, {})
    if not isinstance(raw, dict):
        raise CaseFileError(table, raw, "a TOML table [" + table + "]")
    allowed = _TABLES[table] if table != "friction" else friction_keys(raw.get("law", "coulomb"))
    unknown = sorted(set(raw) - set(allowed))
    if unknown:
        raise CaseFileError(
            f"{table}.{unknown[0]}", raw[unknown[0]], "a known key of [" + table + "]: " + ", ".join(allowed)
        )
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
            raise CaseFileError(
                f"sections[{index}].{unknown[0]}", raw[unknown[0]], "one of " + ", ".join(_SECTION_KEYS)
            )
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
    model = _read_table(data, "model")
    chain_table = _read_table(data, "chain")
    top_table = _read_table(data, "top")
    well = _read_table(data, "well")
    if "radius" in bit and "diameter" in bit:
        raise CaseFileError("bit", bit, "either radius or diameter, not both")
    if "diameter" in bit:
        radius = bit["diameter"] / 2.0
    else:
        radius = _require(bit, "bit", "radius")
    if "ratio" in damping and "coefficient" in damping:
        raise CaseFileError("damping", damping, "either ratio or coefficient, not both")
    if "ratio" not in damping and "coefficient" not in damping and "chain" not in data:
        raise CaseFileError("damping.ratio", None, "a damping ratio (or damping.coefficient)")
    name = data.get("name", default_name)
    if not isinstance(name, str):
        raise CaseFileError("name", name, "a string")
    initial_state = None
    if initial:
        initial_state = InitialState(_require(initial, "initial", "relative_angle"), initial.get("bit_speed", 0.0))
    chain = None
    if chain_table:
        inertias = _require(chain_table, "chain", "inertias")
        n = len(inertias)
        node = list(chain_table.get("node_dampings", [0.0] * n))
        if len(node) == n:
            node[-1] += chain_table.get("bit_damping", 0.0)
        chain = Chain(
            tuple(inertias),
            tuple(_require(chain_table, "chain", "stiffnesses")),
            tuple(chain_table.get("dampings", [0.0] * n)),
            tuple(node),
        )
    top = TopDrive(**top_table) if top_table else TopDrive()
    tables = {
        "bit": bit,
        "pendulum": pendulum,
        "friction": friction,
        "operation": operation,
        "damping": damping,
        "simulation": simulation,
        "model": model,
        "well": well,
    }
    values = {flat: tables[table][key] for (table, key), flat in FLAT_KEYS.items() if key in tables[table]}
    own = {k: v for k, v in friction.items() if k not in _TABLES["friction"]}  # the law's own keys
    if own:
        values["friction_parameters"] = own
    for scalar, series in (("rotary_speed", "rotary_speed_series"), ("wob", "wob_series")):
        if series in operation:  # a series gives the start value; a scalar beside it must agree
            values.setdefault(scalar, float(operation[series].value(0.0)))
            operation.setdefault(scalar, values[scalar])
    for table, key in REQUIRED_KEYS:
        _require(tables[table], table, key)
    try:
        return Case.from_values(
            name,
            description=str(data.get("description", "")),
            string=DrillString(tuple(sections)) if sections else None,
            bit_radius=radius,
            initial_state=initial_state,
            chain=chain,
            top=top,
            **values,
        )
    except CaseFileError:
        raise
    except InputError as exc:
        if exc.field == "string":
            raise CaseFileError(
                "sections", [], "at least one [[sections]] table, or [pendulum] inertia and stiffness"
            ) from None
        raise


# -- writing -----------------------------------------------------------------------------
def _defaults(cls, names) -> dict:
    """The dataclass defaults of ``names`` (written once, in the class itself)."""
    fields = {f.name: f.default for f in dataclasses.fields(cls)}
    return {name: fields[name] for name in names}


_SECTION_DEFAULTS = _defaults(Section, ("density", "shear_modulus", "bha", "viscous_damping", "contact_diameter"))
_TOP_DEFAULTS = _defaults(
    TopDrive, ("inertia", "damping", "torque", "kp", "ki", "tuning", "torque_limit", "tracking_time")
) | {"torque": 0.0}  # None there means "not given": a motor must give it, the other kinds hold 0


def _file_value(table: str, key: str, value):
    """A case's SI value as the case file writes it: bare SI numbers, except a rotary
    speed (bare numbers there are rpm), written exactly with its SI unit."""
    if (table, key) == ("operation", "rotary_speed"):
        return f"{float(value)!r} rad/s"
    if isinstance(value, Series):
        if not value.piecewise_linear:
            raise InputError(f"{table}.{key}", value, "knots (a function of time cannot be written)")
        times, values = value.knots
        rows = [f"{v!r} rad/s" for v in values.tolist()] if key == "rotary_speed_series" else values.tolist()
        return {"time": times.tolist(), "value": rows}
    if hasattr(value, "name") and table == "damping":  # a DampingModel
        return value.name
    if isinstance(value, Survey):  # radians, exactly as held
        return {
            "md": list(value.md),
            "inclination": list(value.inclination),
            "azimuth": list(value.azimuth),
            "angle_unit": "rad",
        }
    return value


def case_to_dict(case: Case) -> dict:
    """The case-file dict of ``case`` (:func:`case_from_dict` reads it back to an equal case).

    Values equal to their defaults (:mod:`stickslip.config.parts`) are left out; numbers
    are SI (the rotary speed carries ``rad/s``) and written with all their digits.
    """
    data: dict = {"name": case.name}
    if case.description:
        data["description"] = case.description
    data["bit"] = {"radius": case.bit_radius}
    if case.string is not None:
        rows = []
        for s in case.string.sections:
            row = {
                "name": s.name,
                "length": s.length,
                "outer_diameter": s.outer_diameter,
                "inner_diameter": s.inner_diameter,
            }
            row.update({k: getattr(s, k) for k, d in _SECTION_DEFAULTS.items() if getattr(s, k) != d})
            rows.append(row)
        data["sections"] = rows
    for (table, key), flat in FLAT_KEYS.items():
        part, attr = FLAT_FIELDS[flat]
        value = getattr(case, flat)
        default = part_defaults(part).get(attr, object())
        if value is None or (value == default and (table, key) not in REQUIRED_KEYS):
            continue
        data.setdefault(table, {})[key] = _file_value(table, key, value)
    if case.bit.custom is not None:
        raise InputError("friction", case.bit.custom, "a named friction law (a Python law object cannot be written)")
    for key, value in case.bit.parameters:
        data.setdefault("friction", {})[key] = value
    if case.initial_state is not None:
        data["initial"] = {
            "relative_angle": case.initial_state.relative_angle,
            "bit_speed": case.initial_state.bit_speed,
        }
    if case.chain is not None:
        c = case.chain
        data["chain"] = {
            "inertias": list(c.inertias),
            "stiffnesses": list(c.stiffnesses),
            "dampings": list(c.spring_damping),
            "node_dampings": list(c.node_damping),
        }
    top = case.top
    if top.controller is not None:
        raise InputError("top", top.controller, "a named controller (a Python controller object cannot be written)")
    if top.kind != "speed":
        data["top"] = {"kind": top.kind}
        data["top"].update({k: getattr(top, k) for k, d in _TOP_DEFAULTS.items() if getattr(top, k) != d})
    return data


def case_toml(case: Case) -> str:
    """The case as TOML text (:func:`case_to_dict`)."""
    import tomli_w

    return tomli_w.dumps(case_to_dict(case))


def write_case(case: Case, path: str | Path) -> Path:
    """Write ``case`` as a TOML case file (atomically: a temporary file, then a rename)."""
    import os
    import tempfile

    path = Path(path)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            stream.write(case_toml(case))
        mask = os.umask(0o022)  # mkstemp makes 0600: give the file the umask's permissions
        os.umask(mask)
        os.chmod(temporary, 0o666 & ~mask)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path
