"""Hostile and mistyped quantity text (issue #15 items 3, 4 and 7): refused at once with a
UnitError naming the field, never a hang, a traceback or a reinterpretation."""

import time

import pytest

from stickslip.errors import InputError, require_finite
from stickslip.units import MAX_TEXT_LENGTH, parse_quantity


@pytest.mark.parametrize(
    "text, match",
    [
        ("160,5 kN", "decimal point"),  # a decimal comma was read as a thousands separator (1605 kN)
        ("1,000", "decimal point"),
        ("160 " + "k" * 100_000 + "N", f"at most {MAX_TEXT_LENGTH} characters"),  # hung pint
        ("(1/0) kN", "not recognised"),  # ZeroDivisionError inside pint
        ("__import__('os').system('id')", "only digits"),  # AssertionError inside pint
        ("10**400 N", "powers"),  # OverflowError
        ("9**9**9 N", "powers"),  # a 370-million-digit integer
        ("2 ** (99) N", "powers"),
        ("1e400 kN", "finite"),
        ("nan kN", "not recognised|finite"),
        ("inf", "finite"),
    ],
)
def test_hostile_text_is_a_unit_error(text, match):
    start = time.process_time()
    with pytest.raises(InputError, match=match) as info:
        parse_quantity("wob", text, "force")
    assert info.value.field == "wob"
    assert time.process_time() - start < 5.0  # a deadline, not a timing claim: pint once hung here


@pytest.mark.parametrize(
    "text, kind, si",
    [
        ("160.5 kN", "force", 160.5e3),
        ("5.47 s^2/rad^2", "inverse_bit_speed_squared", 5.47),
        ("124.7 kg*m**2", "inertia", 124.7),
        ("2 m**-1 * m**2", "length", 2.0),
        ("1.5e3 rpm", "angular_speed", 1500 * 2 * 3.141592653589793 / 60),
    ],
)
def test_ordinary_text_still_parses(text, kind, si):
    assert parse_quantity("x", text, kind) == pytest.approx(si, rel=1e-12)


def test_integer_beyond_float_range_is_an_input_error():
    # a 400-digit integer in a TOML file raised OverflowError
    with pytest.raises(InputError, match="float range"):
        require_finite("wob", 10**400)
    with pytest.raises(InputError, match="float range"):
        parse_quantity("wob", 10**400, "force")


@pytest.mark.parametrize("value", ["", "0.5", "8 mm", float("inf"), float("nan"), [3]])
def test_elements_of_any_type_is_an_input_error(value):
    # Case.replace(elements='0.5') raised ValueError from int() (found by make fuzz)
    import stickslip as ss

    with pytest.raises(InputError, match="elements"):
        ss.load_case("tang2017").replace(elements=value)


@pytest.mark.parametrize(
    "line, match",
    [
        ('wob = "160 ' + "k" * 100_000 + 'N"', "at most"),  # hung the unit parser (issue #15 item 4)
        ("wob = " + "1" * 400, "float range"),  # OverflowError (item 7)
        ('wob = "160,5 kN"', "decimal point"),
    ],
)
def test_hostile_values_in_a_case_file(tmp_path, line, match):
    from pathlib import Path

    from stickslip.config.casefile import load_case

    builtin = Path(__file__).resolve().parents[1] / "src" / "stickslip" / "config" / "data" / "tang2017.toml"
    text = builtin.read_text(encoding="utf-8").replace('wob = "160 kN"', line, 1)
    assert line in text
    (tmp_path / "case.toml").write_text(text, encoding="utf-8")
    start = time.process_time()
    with pytest.raises(InputError, match=match):
        load_case(str(tmp_path / "case.toml"))
    assert time.process_time() - start < 10.0  # CPU seconds, not wall clock: a hang fails
