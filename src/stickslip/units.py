"""Parsing quantities with units at the boundary (case files, CLI) into SI floats.

Inside stickslip everything is SI: N, m, s, rad, rad/s, kg m^2, N m/rad, N m s/rad,
kg/m^3, Pa. A bare number is taken as SI, except rotary speed, where a bare number is
rpm (as drillers give it). Strings such as ``"160 kN"``, ``"36 klbf"``, ``"100 rpm"``,
``"10.47 rad/s"``, ``"8.5 in"``, ``"9843 ft"`` are parsed with pint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

from .errors import UnitError, require_finite


@dataclass(frozen=True)
class QuantityKind:
    """A physical kind of input: its SI unit and the unit a bare number means."""

    name: str
    si_unit: str
    bare_unit: str
    examples: str
    needs_angle: bool = False


KINDS: dict[str, QuantityKind] = {
    k.name: k
    for k in (
        QuantityKind("force", "N", "N", "160 kN, 36 klbf"),
        QuantityKind("length", "m", "m", "2800 m, 9843 ft, 8.5 in, 127 mm"),
        QuantityKind("angular_speed", "rad/s", "rpm", "100 rpm, 10.47 rad/s", needs_angle=True),
        QuantityKind("bit_speed", "rad/s", "rad/s", "30 rad/s, 286 rpm", needs_angle=True),
        QuantityKind("inverse_bit_speed", "s/rad", "s/rad", "1.91 s/rad", needs_angle=True),
        QuantityKind("inverse_bit_speed_squared", "s**2/rad**2", "s**2/rad**2", "5.47 s^2/rad^2", needs_angle=True),
        QuantityKind("angle", "rad", "rad", "-27.5 rad, 90 deg"),
        QuantityKind("time", "s", "s", "60 s, 2 min"),
        QuantityKind("inertia", "kg*m**2", "kg*m**2", "124.7 kg*m^2"),
        QuantityKind("stiffness", "N*m/rad", "N*m/rad", "335.6 N*m/rad"),
        QuantityKind("damping", "N*m*s/rad", "N*m*s/rad", "40.9 N*m*s/rad"),
        QuantityKind("density", "kg/m**3", "kg/m**3", "7850 kg/m^3"),
        QuantityKind("pressure", "Pa", "Pa", "80 GPa"),
        QuantityKind("torque", "N*m", "N*m", "9216 N*m, 6.8 kft*lbf"),
    )
}


@lru_cache(maxsize=1)
def unit_registry():
    """The shared pint registry (built once, on first use)."""
    import pint

    registry = pint.UnitRegistry()
    registry.define("klbf = 1000 * force_pound")
    registry.define("kft = 1000 * foot")
    return registry


def _has_angle(quantity) -> bool:
    return "radian" in quantity.to_root_units()._units


def parse_quantity(field: str, value, kind: str) -> float:
    """Convert ``value`` (number or string with units) to an SI float.

    Parameters
    ----------
    field : str
        Name used in error messages.
    value : float or str
        A number (SI; rpm for angular speed) or a string with a unit.
    kind : str
        A key of :data:`KINDS`.

    Raises
    ------
    UnitError
        Unknown unit, wrong dimension, or not a finite number.
    """
    spec = KINDS[kind]
    allowed = f"{kind.replace('_', ' ')} such as {spec.examples} (bare numbers are {spec.bare_unit})"
    if isinstance(value, bool):
        raise UnitError(field, value, allowed)
    if isinstance(value, (int, float)):
        number = require_finite(field, value)
        if spec.bare_unit == spec.si_unit:
            return number
        return float(unit_registry().Quantity(number, spec.bare_unit).to(spec.si_unit).magnitude)
    if not isinstance(value, str):
        raise UnitError(field, value, allowed)
    text = value.strip()
    try:
        number = float(text)
    except ValueError:
        pass
    else:
        return parse_quantity(field, number, kind)
    import pint

    registry = unit_registry()
    try:
        quantity = registry.Quantity(text)
    except (pint.errors.PintError, SyntaxError, ValueError, TypeError, AttributeError, KeyError):
        raise UnitError(field, value, f"{allowed}; the unit was not recognised") from None
    if not isinstance(quantity, registry.Quantity):
        raise UnitError(field, value, allowed)
    try:
        magnitude = float(quantity.to(spec.si_unit).magnitude)
    except pint.errors.DimensionalityError:
        raise UnitError(field, value, f"{allowed}; its unit has the wrong dimension") from None
    if spec.needs_angle and not _has_angle(quantity):
        raise UnitError(field, value, f"{allowed}; give an angle per time (rpm, rad/s), not a frequency")
    if not math.isfinite(magnitude):
        raise UnitError(field, value, "a finite number with a unit")
    return magnitude


RPM = 2.0 * math.pi / 60.0  # rad/s per rpm
