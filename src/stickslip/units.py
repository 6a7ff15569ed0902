"""Parsing quantities with units at the boundary (case files, CLI) into SI floats.

Inside stickslip everything is SI: N, m, s, rad, rad/s, kg m^2, N m/rad, N m s/rad,
kg/m^3, Pa. A bare number is taken as SI, except rotary speed, where a bare number is
rpm (as drillers give it). Strings such as ``"160 kN"``, ``"36 klbf"``, ``"100 rpm"``,
``"10.47 rad/s"``, ``"8.5 in"``, ``"9843 ft"`` are parsed with pint.

A plain "number unit" string whose unit is one of the common units of :data:`FAST_UNITS`
is converted without pint (building pint's registry takes ~0.3 s, most of a CLI call):
one multiplication by the unit's SI factor, which is how pint converts a multiplicative
unit, with the factor pint itself computes (checked to the last bit in tests/test_units.py).
Everything else goes through pint.

Hostile or mistyped text is refused before pint sees it (:func:`screen_text`): more than
:data:`MAX_TEXT_LENGTH` characters (pint's prefix parser is slow on long unit names), a comma
(``"160,5 kN"`` is a decimal comma in much of the world and a thousands separator in the
rest; neither is guessed), characters outside numbers, unit names and ``* / ^ ( ) + -``, and
powers whose exponent is not a small plain number (``9**9**9`` would build a huge integer).
Whatever pint raises on the rest (a division by zero, an overflow, its own assertion) is a
:class:`~stickslip.errors.UnitError` naming the field.
"""

from __future__ import annotations

import math
import re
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
        QuantityKind("angular_frequency", "rad/s", "rad/s", "100 rad/s", needs_angle=True),
        QuantityKind("inverse_bit_speed", "s/rad", "s/rad", "1.91 s/rad", needs_angle=True),
        QuantityKind("inverse_bit_speed_squared", "s**2/rad**2", "s**2/rad**2", "5.47 s^2/rad^2", needs_angle=True),
        QuantityKind("angle", "rad", "rad", "-27.5 rad, 90 deg"),
        QuantityKind("time", "s", "s", "60 s, 2 min"),
        QuantityKind("inertia", "kg*m**2", "kg*m**2", "124.7 kg*m^2"),
        QuantityKind("stiffness", "N*m/rad", "N*m/rad", "335.6 N*m/rad"),
        QuantityKind("damping", "N*m*s/rad", "N*m*s/rad", "40.9 N*m*s/rad"),
        QuantityKind("damping_per_length", "N*s/rad", "N*s/rad", "0.5 N*m*s/rad/m"),
        QuantityKind("density", "kg/m**3", "kg/m**3", "7850 kg/m^3, 1.46 sg, 12.2 ppg"),
        QuantityKind("pressure", "Pa", "Pa", "80 GPa"),
        QuantityKind("viscosity", "Pa*s", "Pa*s", "0.03 Pa*s, 30 cP"),
        QuantityKind("torque", "N*m", "N*m", "9216 N*m, 6.8 kft*lbf"),
    )
}


#: unit -> (kind, SI factor): the units converted without pint. Each factor is the float
#: pint gives for ``Quantity(1.0, unit).to(KINDS[kind].si_unit)`` (``ft`` is 0.3048 in pint's
#: arithmetic, 0.30479999999999996); tests/test_units.py checks each against pint.
FAST_UNITS: dict[str, tuple[str, float]] = {
    "N": ("force", 1.0),
    "kN": ("force", 1000.0),
    "MN": ("force", 1000000.0),
    "lbf": ("force", 4.4482216152605005),
    "klbf": ("force", 4448.221615260501),
    "m": ("length", 1.0),
    "mm": ("length", 0.001),
    "cm": ("length", 0.01),
    "km": ("length", 1000.0),
    "in": ("length", 0.0254),
    "ft": ("length", 0.30479999999999996),
    "rpm": ("angular_speed", 0.10471975511965977),
    "rad/s": ("angular_speed", 1.0),
    "rad": ("angle", 1.0),
    "deg": ("angle", 0.017453292519943295),
    "s": ("time", 1.0),
    "ms": ("time", 0.001),
    "min": ("time", 60.0),
    "h": ("time", 3600.0),
    "kg*m^2": ("inertia", 1.0),
    "kg*m**2": ("inertia", 1.0),
    "N*m/rad": ("stiffness", 1.0),
    "kN*m/rad": ("stiffness", 1000.0),
    "N*m*s/rad": ("damping", 1.0),
    "kg/m^3": ("density", 1.0),
    "kg/m**3": ("density", 1.0),
    "Pa": ("pressure", 1.0),
    "kPa": ("pressure", 1000.0),
    "MPa": ("pressure", 1000000.0),
    "GPa": ("pressure", 1000000000.0),
    "N*m": ("torque", 1.0),
    "kN*m": ("torque", 1000.0),
    "ft*lbf": ("torque", 1.3558179483314001),
    "kft*lbf": ("torque", 1355.8179483314002),
}
#: kinds that share their units with another kind
_SAME_UNITS = {"bit_speed": "angular_speed", "angular_frequency": "angular_speed"}
#: the longest quantity text accepted [characters]
MAX_TEXT_LENGTH = 100
_ALLOWED_CHARACTERS = re.compile(r"[0-9A-Za-z_ .+\-*/^()µμ°·]*")
_POWER = re.compile(r"(\*\*|\^)\s*(\S)")
_EXPONENT = re.compile(r"(?:\*\*|\^)\s*[+-]?(\d+(?:\.\d*)?)(?:[eE][+-]?\d+)?\s*(\*\*|\^)?")
_PLAIN = re.compile(r"\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(\S+)\s*")


def _fast_parse(text: str, kind: str) -> float | None:
    """SI value of a plain "number unit" string in a unit of :data:`FAST_UNITS` of this
    kind, else None (pint decides: other units, expressions, the wrong dimension)."""
    match = _PLAIN.fullmatch(text)
    if match is None:
        return None
    entry = FAST_UNITS.get(match.group(2))
    if entry is None or entry[0] != _SAME_UNITS.get(kind, kind):
        return None
    magnitude = float(match.group(1)) * entry[1]
    return magnitude if math.isfinite(magnitude) else None


def screen_text(field: str, value: str, allowed: str) -> str:
    """The stripped text of ``value`` if it may be handed to pint, else :class:`UnitError`
    (module doc: length, commas, characters, powers)."""
    text = value.strip()
    if len(text) > MAX_TEXT_LENGTH:
        raise UnitError(field, value[:40] + "...", f"{allowed}; at most {MAX_TEXT_LENGTH} characters")
    if "," in text:
        raise UnitError(
            field, value, f"{allowed}; use a decimal point and no thousands separator (e.g. '160.5 kN', '1000 rpm')"
        )
    if not _ALLOWED_CHARACTERS.fullmatch(text):
        raise UnitError(field, value, f"{allowed}; only digits, unit names and * / ^ ( ) + - are understood")
    for match in _POWER.finditer(text):
        exponent = _EXPONENT.match(text, match.start())
        if exponent is None or len(exponent.group(1)) > 4 or float(exponent.group(1)) > 12 or exponent.group(2):
            raise UnitError(field, value, f"{allowed}; powers must be small plain numbers (m**2, s^-1)")
    return text


@lru_cache(maxsize=1)
def unit_registry():
    """The shared pint registry (built once, on first use)."""
    import pint

    registry = pint.UnitRegistry()
    registry.define("klbf = 1000 * force_pound")
    registry.define("kft = 1000 * foot")
    # mud densities as drillers give them: specific gravity (s.g., water = 1000 kg/m^3) and
    # pounds per US gallon (1 ppg = 119.826 kg/m^3)
    registry.define("sg = 1000 * kilogram / meter ** 3 = specific_gravity")
    registry.define("ppg = pound / gallon")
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
        if spec.bare_unit in FAST_UNITS:
            return number * FAST_UNITS[spec.bare_unit][1]
        return float(unit_registry().Quantity(number, spec.bare_unit).to(spec.si_unit).magnitude)
    if not isinstance(value, str):
        raise UnitError(field, value, allowed)
    text = screen_text(field, value, allowed)
    try:
        number = float(text)
    except ValueError:
        pass
    else:
        return parse_quantity(field, number, kind)
    fast = _fast_parse(text, kind)
    if fast is not None:
        return fast
    import pint

    registry = unit_registry()
    try:
        quantity = registry.Quantity(text)
    except Exception:  # pint raises many types on bad text (ZeroDivisionError, AssertionError, ...)
        raise UnitError(field, value, f"{allowed}; the unit was not recognised") from None
    if not isinstance(quantity, registry.Quantity):
        raise UnitError(field, value, allowed)
    try:
        magnitude = float(quantity.to(spec.si_unit).magnitude)
    except pint.errors.DimensionalityError:
        raise UnitError(field, value, f"{allowed}; its unit has the wrong dimension") from None
    except (ArithmeticError, TypeError, ValueError):  # an overflow, a complex result
        raise UnitError(field, value, "a finite number with a unit") from None
    if spec.needs_angle and not _has_angle(quantity):
        raise UnitError(field, value, f"{allowed}; give an angle per time (rpm, rad/s), not a frequency")
    if not math.isfinite(magnitude):
        raise UnitError(field, value, "a finite number with a unit")
    return magnitude


RPM = 2.0 * math.pi / 60.0  # rad/s per rpm
