"""Awkward inputs to the well surfaces (case import of a component table and a survey, the
mud density, a string longer than the survey) through the CLI: each is one line on stderr
naming the field, the value as given and what is allowed, exit 2, no traceback; and the
depth notes reach the user. References: the rules in stickslip.io.components,
stickslip.io.surveys, stickslip.physics.survey and config.parts.Well (their docs); the
densities 1.46 s.g. = 1460 kg/m^3 and 12.2 ppg = 12.2 x 0.45359237 kg / 3.785411784e-3 m^3
(the avoirdupois pound and the US gallon, exact by definition).
"""

from pathlib import Path

import pytest
from typer.testing import CliRunner

import stickslip as ss
from stickslip.cli.app import app

TABLE = "Type,Length (m),OD (in),ID (in),Weight (kg/m)\nBit,0.3,8.5,,\nDP,1000,5,4.276,29\nDC,100,6.5,2.8125,136.9\n"
HEADER = "MD (m),Inc (deg),Azim (deg)\n"


def _invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def _refused(result, *words):
    assert result.exit_code == 2, (result.exit_code, result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    assert "Traceback" not in result.stderr and "is not allowed" in lines[0]
    for word in words:
        assert word in lines[0], (word, lines[0])


@pytest.fixture
def table(tmp_path):
    path = tmp_path / "bha.csv"
    path.write_text(TABLE)
    return path


@pytest.mark.parametrize(
    ("rows", "words"),
    [
        # non-monotonic MD: the station, its value and the one above it
        ("0,0,0\n500,10,45\n400,20,45\n1000,30,45\n", ("survey.md[2] = 400", "strictly increasing", "500 m")),
        # a negative inclination, named in the degrees given (not radians)
        ("0,0,0\n500,-10,45\n1000,30,45\n", ("survey.inclination[1] = '-10 deg'", "0-180 deg")),
        ("-10,0,0\n500,10,45\n1000,30,45\n", ("survey.md[0] = -10", ">= 0")),
        ("0,0,0\n500,ten,45\n", ("line 3 inclination = 'ten'", "a number")),
        ("0,0,0\n500,10\n", ("line 3 azimuth = '(missing)'", "a number")),
        ("0,0,0\n500,nan,45\n", ("survey.inclination[1]", "finite")),
    ],
)
def test_bad_survey_tables(tmp_path, table, rows, words):
    survey = tmp_path / "survey.csv"
    survey.write_text(HEADER + rows)
    result = _invoke("case", "import", table, "--out", tmp_path / "x.toml", "--survey", survey)
    _refused(result, *words)
    assert not (tmp_path / "x.toml").exists()


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("Type,Length (m),OD (in),ID (in),Weight (kg/m)\nBit,0.3,8.5\nDP,100,5,4.276,29\n", ("line 2", "5 columns")),
        ("Type,Length (m),OD (in),ID (in),Weight (kg/m)\nBit,0.3,8.5,,\nDP,100,5,6,29\n", ("inner diameter",)),
        ("Type,Length (ft),OD (in),ID (in)\nBit,1,8.5,\nDP,100,5,4\n", ("linear weight (kg/m) or a density",)),
        (
            "Type,Length (m),OD (in),ID (in),Weight (kg/m),TJ OD (in)\nBit,0.3,8.5,,,\nDP,100,5,4,29,6.6\n",
            ("tool joints = 'the tool-joint OD only'", "length (or fraction)"),
        ),
        ("\x00\xff garbage", ("TABLE",)),
    ],
)
def test_malformed_component_tables(tmp_path, text, words):
    path = tmp_path / "bha.csv"
    path.write_bytes(text.encode("latin-1"))
    _refused(_invoke("case", "import", path, "--out", tmp_path / "x.toml"), *words)


@pytest.mark.parametrize(
    ("value", "words"),
    [
        ("-5", ("mud_density = -5", "greater than or equal to zero")),
        ("20000 kg/m^3", ("mud_density = 20000", "at most 3000 kg/m^3")),
        ("heavy", ("mud_density = 'heavy'", "1.46 sg, 12.2 ppg")),
    ],
)
def test_bad_mud_densities(tmp_path, table, value, words):
    _refused(_invoke("case", "import", table, "--out", tmp_path / "x.toml", "--mud-density", value), *words)


def test_mud_density_in_field_units_and_zero(tmp_path, table):
    for value, expect in (("1.46 sg", 1460.0), ("12.2 ppg", 12.2 * 0.45359237 / 3.785411784e-3), ("0", 0.0)):
        out = tmp_path / "x.toml"
        result = _invoke("case", "import", table, "--out", out, "--mud-density", value)
        assert result.exit_code == 0, result.stderr
        assert ss.load_case(out).mud_density == pytest.approx(expect, rel=1e-12)  # 0: in air, no buoyancy


def test_a_string_longer_than_the_survey_is_reported(tmp_path, table):
    survey = tmp_path / "survey.csv"
    survey.write_text(HEADER + "0,0,0\n500,10,45\n")
    out = tmp_path / "x.toml"
    result = _invoke("case", "import", table, "--out", out, "--survey", survey, "--contact-friction", "0.25")
    assert result.exit_code == 0, result.stderr
    assert "note: the string (1100.00 m) is 600.00 m longer than the survey TD (500.00 m)" in result.stderr
    assert "runs below the survey TD" not in result.stderr  # said once, in full
    well = _invoke("well", out)
    assert well.exit_code == 0 and "600.00 m longer" in well.stderr
    assert "warning" not in well.stderr  # `well` reports the hole itself: no case warnings about it
    show = _invoke("show", out, "--model", "lumped")
    assert show.exit_code == 0
    assert show.stderr.count("warning: the string runs below the survey TD (500.00 m MD)") == 1


def test_a_string_shorter_than_the_survey_is_noted_on_import(tmp_path, table):
    survey = tmp_path / "survey.csv"
    survey.write_text(HEADER + "0,0,0\n500,10,45\n2000,30,45\n")
    result = _invoke("case", "import", table, "--out", tmp_path / "x.toml", "--survey", survey)
    assert result.exit_code == 0, result.stderr
    assert "note: the string (1100.00 m) is 900.00 m shorter than the survey TD (2000.00 m)" in result.stderr
    assert "runs below" not in _invoke("show", tmp_path / "x.toml").stderr


def test_a_spreadsheet_is_refused_with_the_hint(tmp_path, table):
    sheet = tmp_path / "bha.xlsx"
    sheet.write_bytes(b"PK\x03\x04\x14\x00\x06\x00")  # a zip header, as an .xlsx starts
    _refused(_invoke("case", "import", sheet, "--out", tmp_path / "x.toml"), "TABLE", "save the sheet as CSV")
    _refused(
        _invoke("case", "import", table, "--out", tmp_path / "x.toml", "--survey", sheet), "SURVEY", "save the sheet"
    )


def test_european_and_tab_separated_tables(tmp_path):
    """Excel's CSV in a decimal-comma locale (';' and '0,24') and a tab-separated paste
    with field units: 19.5 lb/ft = 19.5 x 0.45359237 / 0.3048 kg/m (exact by definition)."""
    eu = tmp_path / "eu.csv"
    eu.write_text("Type;Length (m);OD (in);ID (in);Lin. weight (kg/m)\nBit;0,24;8,5;;\nDP;3024;5;4,276;29\n")
    tab = tmp_path / "tab.csv"
    tab.write_text("Type\tLength (ft)\tOD (in)\tID (in)\tWeight (lb/ft)\nBit\t1\t8.5\t\t\nDP\t9000\t5\t4.276\t19.5\n")
    for path, length, weight in ((eu, 3024.0, 29.0), (tab, 9000 * 0.3048, 19.5 * 0.45359237 / 0.3048)):
        out = tmp_path / "x.toml"
        result = _invoke("case", "import", path, "--out", out)
        assert result.exit_code == 0, result.stderr
        (pipe,) = ss.load_case(out).string.sections
        area = 3.141592653589793 / 4 * (0.127**2 - (4.276 * 0.0254) ** 2)
        assert pipe.length == pytest.approx(length, rel=1e-12)
        assert pipe.density * area == pytest.approx(weight, rel=1e-12)


def test_mud_viscosity_on_import(tmp_path, table):
    out = tmp_path / "x.toml"
    assert _invoke("case", "import", table, "--out", out, "--mud-viscosity", "19 cP").exit_code == 0
    assert ss.load_case(out).mud_viscosity == pytest.approx(0.019, rel=1e-12)  # 1 cP = 1e-3 Pa s
    _refused(_invoke("case", "import", table, "--out", out, "--mud-viscosity", "thick"), "mud_viscosity = 'thick'")


def test_a_near_bit_stabiliser_and_a_bit_sub_are_not_the_bit(tmp_path):
    """Both carry the word 'bit': the near-bit stabiliser made the table 'two bit rows'."""
    path = tmp_path / "bha.csv"
    path.write_text(
        "Type;Length (m);OD (in);ID (in) / TFA (in2);Lin. weight (kg/m)\nPDC Bit;0.3;8.5;0.7;120\n"
        "Near-bit stabilizer;1.5;8.25;2.8;150\nBit sub;0.9;6.5;2.8;130\nDrill pipe;2000;5;4.276;29\n"
    )
    out = tmp_path / "x.toml"
    result = _invoke("case", "import", path, "--out", out)
    assert result.exit_code == 0, result.stderr
    case = ss.load_case(out)
    assert [s.name for s in case.string.sections] == ["Drill pipe", "Bit sub", "Near-bit stabilizer"]
    assert 2 * case.bit_radius == pytest.approx(8.5 * 0.0254, rel=1e-15)


def test_running_totals_and_other_columns_are_not_read(tmp_path):
    """A BHA sheet's cumulative length and weight (derived) and serial/connection columns:
    'Cum. length (m)' was refused as a second length column."""
    path = tmp_path / "bha.csv"
    path.write_text(
        "Type;Length (m);Cum. length (m);OD (in);ID (in);Weight (kg/m);Cum. weight (kN);Connection\n"
        "Bit;0.3;0.3;8.5;;;;4-1/2 REG\nDC;100;100.3;6.5;2.8125;136.9;134;NC46\n"
        "Drill pipe;2000;2100.3;5;4.276;29;700;NC50\n"
    )
    out = tmp_path / "x.toml"
    result = _invoke("case", "import", path, "--out", out)
    assert result.exit_code == 0, result.stderr
    assert [s.length for s in ss.load_case(out).string.sections] == [2000.0, 100.0]


def test_an_inclined_first_station_without_a_tie_in_is_warned(tmp_path, table):
    survey = tmp_path / "survey.csv"
    survey.write_text(HEADER + "500,17,45\n1200,30,45\n")
    out = tmp_path / "x.toml"
    result = _invoke("case", "import", table, "--out", out, "--survey", survey)
    assert result.exit_code == 0, result.stderr
    assert "first station (MD 500 m) is inclined (17 deg) with no tie-in above it" in result.stderr
    survey.write_text(HEADER + "500,0,0\n1200,30,45\n")  # vertical above a vertical first station: exact
    result = _invoke("case", "import", table, "--out", out, "--survey", survey)
    assert result.exit_code == 0 and "tie-in" not in result.stderr


@pytest.mark.parametrize("value", ["0", "-5", "0.001 m"])
def test_well_element_length_bounds(value):
    """0 was a traceback, -5 silently the stations-only grid, 1 mm a 3-million-element hang."""
    _refused(_invoke("well", "--element-length", value), f"--element-length = '{value}'", ">= 0.1 m")


def test_library_element_length_bound():
    from stickslip.config.well import torque_and_drag
    from stickslip.errors import InputError

    with pytest.raises(InputError, match="max_length"):
        torque_and_drag(ss.load_case("volve-f5-survey"), 0.0)


def test_a_smooth_bit_law_with_wall_contact_is_refused_naming_what_runs():
    """The Coulomb solver's refusal said 'coulomb' only, though a Stribeck bit runs (by the
    Stribeck many-contact solver)."""
    result = _invoke("run", "volve-f5-survey", "--model", "lumped", "--set", "friction.law=tanh", "--quiet")
    _refused(result, "friction.law = 'tanh'", "coulomb or stribeck with wall contact")


@pytest.mark.parametrize("name", ["volve-f5", "volve-f5-survey"])
def test_the_volve_cases_carry_the_attribution_line(name):
    """The Volve data licence requires it wherever the data goes (issue #12, item 1)."""
    from stickslip.config.casefile import builtin_case_path

    text = builtin_case_path(name).read_text()
    assert "Contains data from the Volve field, courtesy of Equinor and the Volve licence partners." in text


MUDS = "Section (in);Type;Density (s.g.);300 rpm;600 rpm\n12.25;oil-based;1.43;52;73\n8.5;oil-based;1.46;46;65\n"
VOLVE = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "volve-15_9-F-5"


def test_mud_from_a_mud_table_by_the_bit_section(tmp_path):
    """The bit row's 8.5 in picks the row; PV = theta_600 - theta_300 (Bingham, API RP 13B):
    65 - 46 = 19 cP; 1.46 s.g. = 1460 kg/m^3. --mud-density overrides the table's."""
    muds = tmp_path / "mud.csv"
    muds.write_text(MUDS)
    bha = tmp_path / "bha.csv"
    bha.write_text(TABLE)
    out = tmp_path / "x.toml"
    result = _invoke("case", "import", bha, "--out", out, "--mud-table", muds)
    assert result.exit_code == 0, result.stderr
    assert "note: mud from mud.csv: 8.5 in section: oil-based, 1.46 s.g., PV 19 cP" in result.stderr
    case = ss.load_case(out)
    assert case.mud_density == pytest.approx(1460.0, rel=1e-14) and case.mud_viscosity == pytest.approx(0.019)
    result = _invoke("case", "import", bha, "--out", out, "--mud-table", muds, "--mud-section", "12.25")
    assert result.exit_code == 0 and ss.load_case(out).mud_viscosity == pytest.approx(0.021)
    result = _invoke("case", "import", bha, "--out", out, "--mud-table", muds, "--mud-density", "1.2 sg")
    assert result.exit_code == 0 and ss.load_case(out).mud_density == pytest.approx(1200.0)
    _refused(
        _invoke("case", "import", bha, "--out", out, "--mud-table", muds, "--mud-section", "17.5 in"),
        "--mud-section = '17.5 in'",
        "(12.25 in, 8.5 in)",
    )
    muds.write_text("Section (in);Density (s.g.);300 rpm;600 rpm\n8.5;1.46;65;46\n")
    _refused(_invoke("case", "import", bha, "--out", out, "--mud-table", muds), "line 2 600 rpm", ">= the 300 rpm")


@pytest.mark.skipif(not VOLVE.is_dir(), reason="../shared/data/volve-15_9-F-5 is not here (a user's clone)")
def test_the_volve_mud_table_gives_the_builtin_mud(tmp_path):
    """The raw Volve tables (string, survey, mud) import to the built-in volve-f5-survey's
    string, survey and mud density, and the README's hand-read 19 cP."""
    out = tmp_path / "v.toml"
    result = _invoke(
        "case", "import", VOLVE / "Volve_15_9_F_5_8_5.csv", "--out", out, "--contact-friction", "0.25",
        "--survey", VOLVE / "Volve_15_9_F_5_SURVEY.csv", "--mud-table", VOLVE / "Volve_15_9_F_5.csv",
    )  # fmt: skip
    assert result.exit_code == 0, result.stderr
    mine, builtin = ss.load_case(out), ss.load_case("volve-f5-survey")
    assert mine.string == builtin.string and mine.mud_density == builtin.mud_density == 1460.0
    for key in ("md", "inclination", "azimuth"):  # written in degrees: the last bit of a radian may move
        assert getattr(mine.survey, key) == pytest.approx(getattr(builtin.survey, key), rel=1e-15, abs=1e-15)
    assert mine.mud_viscosity == pytest.approx(0.019)


def test_a_lumped_map_does_not_warn_of_the_pendulum_reference(tmp_path):
    """The map's closed-form reference line builds the equivalent pendulum; its 'no
    wall contact' note is not the lumped map's (it printed on every lumped survey map)."""
    args = ["map", "volve-f5-survey", "--x", "wob=100kN:300kN:2", "--y", "rpm=80:120:2", "--quiet"]
    args += ["--model", "lumped", "--elements", "4", "--set", "model.bha=rigid", "--duration", "5"]
    result = _invoke(*args, "--out", tmp_path / "m")
    assert result.exit_code == 0, result.stderr
    assert "no string-wall contact friction" not in result.stderr
