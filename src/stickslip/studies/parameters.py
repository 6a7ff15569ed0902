"""Case parameters that a map, sweep or Monte Carlo study can vary, with their units.

Each :class:`Parameter` knows its unit kind (:mod:`stickslip.units`: a bare number is
SI, except rotary speed, which is rpm), the unit it is shown in, and how to set it on a
:class:`~stickslip.config.case.Case` (validated by the case). Names (aliases in brackets)::

    wob                         weight on bit [N]           (operation.wob)
    rpm                         rotary speed [rad/s]        (rotary_speed, operation.rotary_speed)
    mu_static, mu_kinetic       bit friction [-]            (friction.mu_static, friction.mu_kinetic)
    damping_ratio               zeta [-]                    (zeta, damping.ratio)
    damping_coefficient         c [N m s/rad]               (damping.coefficient)
    bit_radius, bit_diameter    [m]                         (bit.radius, bit.diameter)
    inertia, stiffness          pendulum J, K_D             (pendulum.inertia, pendulum.stiffness)
    length                      string length = depth [m]   (depth): the first section takes the change
    sections.N.KEY              KEY of section N (1 = top): length, outer_diameter,
                                inner_diameter, density, shear_modulus, contact_diameter
                                (the tool-joint OD touching the wall, >= outer_diameter)
    decay, reference_speed, regularisation     friction law (friction.decay, ...)
    top_kp, top_ki, top_torque, top_inertia, top_damping   top drive (top.kp, ...)
    bit_inertia, elements, element_length, duration        model and run settings

Parameters marked with a ``primitive`` enter the closed-form pendulum directly
(:mod:`stickslip.analysis.pendulum_map` evaluates them as arrays without building a case).
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Callable
from dataclasses import dataclass

from ..config.case import Case
from ..errors import InputError
from ..units import RPM, parse_quantity


@dataclass(frozen=True)
class Parameter:
    """A variable case parameter.

    ``kind`` is a unit kind of :data:`stickslip.units.KINDS` (None: a pure number);
    ``unit``/``scale`` the display unit and SI value of one display unit; ``apply``
    returns a case with the value [SI] set; ``primitive`` names the closed-form pendulum
    input it sets directly, if any.
    """

    name: str
    kind: str | None
    unit: str
    scale: float
    description: str
    apply: Callable[[Case, float], Case]
    primitive: str | None = None
    integer: bool = False

    def parse(self, field: str, text) -> float:
        """SI value of ``text`` (a number or a quantity with a unit) for this parameter."""
        if self.kind is None:
            try:
                value = float(text)
            except (TypeError, ValueError):
                raise InputError(field, text, f"a number for {self.name}") from None
            if not math.isfinite(value):
                raise InputError(field, text, f"a finite number for {self.name}")
            if self.integer and value != int(value):
                raise InputError(field, text, f"a whole number for {self.name}")
            return value
        return parse_quantity(field, text, self.kind)

    def display(self, value: float) -> float:
        """``value`` [SI] in the display unit."""
        return value / self.scale


def _field(name: str) -> Callable[[Case, float], Case]:
    return lambda case, value: case.replace(**{name: value})


def _top(name: str) -> Callable[[Case, float], Case]:
    def apply(case: Case, value: float) -> Case:
        changes = {name: value}
        if name in ("kp", "ki"):
            changes["tuning"] = ""  # an explicit gain replaces a tuning rule
            other = "ki" if name == "kp" else "kp"
            if case.top.tuning and getattr(case.top, other) is None:
                raise InputError(f"top_{name}", value, f"a case with top.{other} given (not top.tuning)")
        return case.replace(top=dataclasses.replace(case.top, **changes))

    return apply


def _string_length(case: Case, value: float) -> Case:
    if case.string is None:
        raise InputError("length", value, "a case with [[sections]] (the first section takes the change)")
    sections = list(case.string.sections)
    rest = sum(s.length for s in sections[1:])
    if value <= rest:
        raise InputError("length", value, f"a string length above {rest:g} m (the sections below the first)")
    sections[0] = dataclasses.replace(sections[0], length=value - rest)
    return case.replace(string=dataclasses.replace(case.string, sections=tuple(sections)))


_SECTION_KEYS = {
    "length": "length",
    "outer_diameter": "length",
    "inner_diameter": "length",
    "density": "density",
    "shear_modulus": "pressure",
    "contact_diameter": "length",
}


def _section(index: int, key: str) -> Callable[[Case, float], Case]:
    def apply(case: Case, value: float) -> Case:
        name = f"sections.{index}.{key}"
        if case.string is None or not 1 <= index <= len(case.string.sections):
            count = 0 if case.string is None else len(case.string.sections)
            raise InputError(name, value, f"a section number from 1 to {count}")
        sections = list(case.string.sections)
        sections[index - 1] = dataclasses.replace(sections[index - 1], **{key: value})
        return case.replace(string=dataclasses.replace(case.string, sections=tuple(sections)))

    return apply


_P = Parameter
PARAMETERS: dict[str, Parameter] = {
    p.name: p
    for p in (
        _P("wob", "force", "kN", 1e3, "weight on bit", _field("wob"), "wob"),
        _P("rpm", "angular_speed", "rpm", RPM, "rotary speed", _field("rotary_speed"), "rotary_speed"),
        _P("mu_static", None, "-", 1.0, "static friction coefficient", _field("mu_static"), "mu_static"),
        _P("mu_kinetic", None, "-", 1.0, "kinetic friction coefficient", _field("mu_kinetic"), "mu_kinetic"),
        _P("damping_ratio", None, "-", 1.0, "damping ratio", _field("damping_ratio"), "damping_ratio"),
        _P(
            "damping_coefficient",
            "damping",
            "N·m·s/rad",
            1.0,
            "damping coefficient",
            _field("damping_coefficient"),
            "damping_coefficient",
        ),
        _P("bit_radius", "length", "mm", 1e-3, "bit radius", _field("bit_radius"), "bit_radius"),
        _P("bit_diameter", "length", "in", 0.0254, "bit diameter", lambda c, v: c.replace(bit_radius=v / 2)),
        _P("inertia", "inertia", "kg·m²", 1.0, "equivalent inertia J", _field("inertia"), "inertia"),
        _P("stiffness", "stiffness", "N·m/rad", 1.0, "torsional stiffness K_D", _field("stiffness"), "stiffness"),
        _P("length", "length", "m", 1.0, "string length (depth)", _string_length),
        _P("decay", None, "-", 1.0, "Stribeck decay", _field("friction_decay")),
        _P(
            "reference_speed", "bit_speed", "rad/s", 1.0, "friction reference speed", _field("friction_reference_speed")
        ),
        _P("regularisation", "bit_speed", "rad/s", 1.0, "friction regularisation", _field("friction_regularisation")),
        _P("top_kp", "damping", "N·m·s/rad", 1.0, "PI proportional gain", _top("kp")),
        _P("top_ki", "stiffness", "N·m/rad", 1.0, "PI integral gain", _top("ki")),
        _P("top_torque", "torque", "kN·m", 1e3, "motor torque", _top("torque")),
        _P("top_inertia", "inertia", "kg·m²", 1.0, "top-drive inertia", _top("inertia")),
        _P("top_damping", "damping", "N·m·s/rad", 1.0, "top-drive damping", _top("damping")),
        _P("bit_inertia", "inertia", "kg·m²", 1.0, "extra bit inertia", _field("bit_inertia")),
        _P(
            "elements",
            None,
            "-",
            1.0,
            "lumped elements",
            lambda c, v: c.replace(elements=int(v), element_length=None),
            integer=True,
        ),
        _P(
            "element_length",
            "length",
            "m",
            1.0,
            "element / cell length",
            lambda c, v: c.replace(element_length=v, elements=None),
        ),
        _P("duration", "time", "s", 1.0, "simulated time", _field("duration"), "duration"),
    )
}

ALIASES = {
    "rotary_speed": "rpm",
    "operation.rotary_speed": "rpm",
    "operation.wob": "wob",
    "zeta": "damping_ratio",
    "friction.mu_static": "mu_static",
    "friction.mu_kinetic": "mu_kinetic",
    "damping.ratio": "damping_ratio",
    "damping.coefficient": "damping_coefficient",
    "bit.radius": "bit_radius",
    "bit.diameter": "bit_diameter",
    "pendulum.inertia": "inertia",
    "pendulum.stiffness": "stiffness",
    "depth": "length",
    "friction.decay": "decay",
    "friction.reference_speed": "reference_speed",
    "friction.regularisation": "regularisation",
    "top.kp": "top_kp",
    "top.ki": "top_ki",
    "top.torque": "top_torque",
    "top.inertia": "top_inertia",
    "top.damping": "top_damping",
    "model.bit_inertia": "bit_inertia",
    "model.elements": "elements",
    "model.element_length": "element_length",
    "simulation.duration": "duration",
}

_SECTION_RE = re.compile(r"^sections?[.\[](\d+)\]?\.(\w+)$")


def parameter(name: str, field: str = "parameter") -> Parameter:
    """The :class:`Parameter` called ``name`` (an alias or ``sections.N.KEY``)."""
    key = str(name).strip().lower()
    key = ALIASES.get(key, key)
    if key in PARAMETERS:
        return PARAMETERS[key]
    match = _SECTION_RE.match(key)
    if match and match.group(2) in _SECTION_KEYS:
        index, attr = int(match.group(1)), match.group(2)
        kind = _SECTION_KEYS[attr]
        unit, scale = (
            ("mm", 1e-3)
            if "diameter" in attr
            else ({"length": "m", "density": "kg/m³"}.get(attr, "GPa"), 1.0 if attr != "shear_modulus" else 1e9)
        )
        return Parameter(
            f"sections.{index}.{attr}",
            kind,
            unit,
            scale,
            f"{attr.replace('_', ' ')} of section {index}",
            _section(index, attr),
        )
    allowed = ", ".join(PARAMETERS) + ", sections.N.(" + "|".join(_SECTION_KEYS) + ")"
    raise InputError(field, name, "a parameter name: " + allowed)


def apply_values(case: Case, values: dict[str, float]) -> Case:
    """``case`` with each named parameter set to its SI value (in the given order)."""
    for name, value in values.items():
        case = parameter(name).apply(case, value)
    return case
