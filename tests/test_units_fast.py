"""The pint-free fast path of units.parse_quantity: the same floats as pint, to the last bit."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.errors import UnitError
from stickslip.units import FAST_UNITS, KINDS, _fast_parse, parse_quantity, unit_registry


def _pint(text: str, kind: str) -> float:
    """The reference: pint's own conversion of the same string."""
    return float(unit_registry().Quantity(text).to(KINDS[kind].si_unit).magnitude)


@pytest.mark.parametrize("unit", sorted(FAST_UNITS))
def test_each_factor_is_pints_to_the_last_bit(unit):
    kind, factor = FAST_UNITS[unit]
    # pint converts a multiplicative unit as magnitude * factor; the table holds that factor
    assert factor == float(unit_registry().Quantity(1.0, unit).to(KINDS[kind].si_unit).magnitude)


@settings(max_examples=30)
@given(
    unit=st.sampled_from(sorted(FAST_UNITS)),
    number=st.floats(min_value=0.0, max_value=1e9, allow_nan=False) | st.integers(0, 10**6),
    space=st.sampled_from(["", " ", "  "]),
    sign=st.sampled_from(["", "-"]),
)
def test_fast_path_equals_pint(unit, number, space, sign):
    kind = FAST_UNITS[unit][0]
    text = f"{sign}{number!r}{space}{unit}"
    fast = _fast_parse(text, kind)
    assert fast is not None
    assert fast == _pint(text, kind)  # bit for bit: one multiplication by pint's factor
    assert parse_quantity("x", text, kind) == fast


def test_bare_rotary_speed_equals_pint():
    for number in (0.0, 1.0, 100.0, 127.1323, 60.0, 1e-3, 3e5):
        assert parse_quantity("--rpm", number, "angular_speed") == float(
            unit_registry().Quantity(number, "rpm").to("rad/s").magnitude
        )


@pytest.mark.parametrize(
    "text,kind",
    [
        ("160 kN", "length"),  # wrong dimension: pint's message decides
        ("3 furlong", "length"),  # not in the table
        ("2 * 80 kN", "force"),  # an expression
        ("100 1/s", "angular_speed"),  # a frequency, not an angle per time
        ("1e400 m", "length"),  # not finite
    ],
)
def test_everything_else_goes_to_pint(text, kind):
    assert _fast_parse(text, kind) is None


def test_errors_unchanged():
    with pytest.raises(UnitError, match="wrong dimension"):
        parse_quantity("--wob", "160 m", "force")
    with pytest.raises(UnitError, match="not a frequency"):
        parse_quantity("--rpm", "2 Hz", "angular_speed")
    assert parse_quantity("--rpm", "100 rpm", "bit_speed") == 100 * FAST_UNITS["rpm"][1]
    assert math.isclose(parse_quantity("--wob", "36klbf", "force"), 36e3 * 4.4482216152605, rel_tol=1e-15)
