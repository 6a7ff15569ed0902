"""Component-table import (stickslip.io.components) and the built-in volve-f5 case.

References: the densities are rho = w / (pi/4 (D^2 - d^2)) by hand (closed form); the
Volve rows are the raw table in ../shared/data (skipped where it is absent) against the
numbers written in the built-in case file; the issue's own figure, 12 196 kg/m^3 for the
LWD at 134.7 kg/m on 6.75 x 4.875 in, is a hand calculation.
"""

import math
import subprocess
import sys
from pathlib import Path

import pytest

import stickslip as ss
from stickslip.config.casefile import case_from_dict
from stickslip.errors import InputError
from stickslip.io.components import case_file_dict, parse_component_table, read_component_table

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "volve-15_9-F-5"
VOLVE_TABLE = DATA / "Volve_15_9_F_5_8_5.csv"

BIT_FIRST = """Type;Length (m);OD (in);ID (in) / TFA (in2);Lin. weight (kg/m)
Bit;0.3;8.5;0.75;120
Collar;100;6.5;2.8125;136.9
Drill pipe;2000;5;4.276;29
"""


def _annulus(od_in, id_in):
    return math.pi / 4 * ((od_in * 0.0254) ** 2 - (id_in * 0.0254) ** 2)


def test_bit_first_table_reversed_and_densities_backed_out():
    table = parse_component_table(BIT_FIRST)
    assert table.source_order == "bit-first"
    sections = table.sections()
    assert [s.name for s in sections] == ["Drill pipe", "Collar"]  # table -> bit
    assert [s.bha for s in sections] == [False, True]
    # closed form: rho = w / annulus area (exact arithmetic up to rounding)
    assert sections[0].density == pytest.approx(29 / _annulus(5, 4.276), rel=1e-14)
    assert sections[1].density == pytest.approx(136.9 / _annulus(6.5, 2.8125), rel=1e-14)
    assert table.bit.outer_diameter == pytest.approx(8.5 * 0.0254, rel=1e-15)
    assert table.bit.nozzle_area == pytest.approx(0.75 * 0.0254**2, rel=1e-15)  # the bit row's "ID" is TFA
    # bit inertia m D^2 / 8 of a solid disc: 0.3 m x 120 kg/m = 36 kg
    assert table.bit_inertia() == pytest.approx(36 * (8.5 * 0.0254) ** 2 / 8, rel=1e-14)


def test_either_order_gives_the_same_sections():
    lines = BIT_FIRST.strip().splitlines()
    top_first = "\n".join([lines[0], *reversed(lines[1:])])
    a, b = parse_component_table(BIT_FIRST), parse_component_table(top_first)
    assert b.source_order == "top-first"
    assert a.sections() == b.sections() and a.bit == b.bit


def test_units_density_column_and_tool_joints():
    text = """Component,Length (ft),OD (in),ID (in),Density (sg),TJ OD (in),TJ ID (in),Tool joint fraction (%)
Drill pipe,9000,5,4.276,7.85,6.625,3.25,5
Collar,300,6.5,2.8125,7.85,,,
Bit,1,8.5,,7.85,,,
"""
    table = parse_component_table(text)
    dp, collar = table.sections()
    assert dp.length == pytest.approx(9000 * 0.3048, rel=1e-15)
    f = 0.05
    # closed forms (module doc): series compliance per joint, mass of body + joints
    ip_body = math.pi / 32 * ((5 * 0.0254) ** 4 - (4.276 * 0.0254) ** 4)
    ip_joint = math.pi / 32 * ((6.625 * 0.0254) ** 4 - (3.25 * 0.0254) ** 4)
    assert dp.shear_modulus == pytest.approx(8e10 / ((1 - f) + f * ip_body / ip_joint), rel=1e-14)
    rho = 7850 * ((1 - f) + f * _annulus(6.625, 3.25) / _annulus(5, 4.276))
    assert dp.density == pytest.approx(rho, rel=1e-14)
    assert collar.density == pytest.approx(7850, rel=1e-15) and collar.shear_modulus == 8e10
    # the joints stiffen the pipe: 1 / ((1-f) + f Ip_b / Ip_j) > 1
    assert dp.torsional_stiffness > ss.Section("x", dp.length, dp.outer_diameter, dp.inner_diameter).torsional_stiffness


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("Type;Length (m);OD (in);ID (in)\nDP;10;5;4\nBit;0.3;8.5;1\n", "linear weight"),
        ("Type;Length (furlong);OD (in);ID (in);Weight (kg/m)\nDP;10;5;4;29\nBit;1;8.5;1;100\n", "unit of"),
        ("Type;Length (m);OD (in);ID (in);Weight (kg/m)\nDP;10;5;6;29\nBit;1;8.5;1;100\n", "less than the outer"),
        ("Type;Length (m);OD (in);ID (in);Weight (kg/m)\nDP;10;5;4;29\nCollar;10;6;2;100\n", "no bit row"),
        ("Type;Length (m);OD (in);ID (in);Weight (kg/m)\nDP;10;5;4;29\nBit;1;8.5;1;100\nDC;1;6;2;9\n", "first or last"),
        ("Type;Length (m);OD (in);ID (in);Weight (kg/m)\nDP;-10;5;4;29\nBit;1;8.5;1;100\n", ">= 0"),
        ("Type;Length (m);OD (in);ID (in);Weight (kg/m)\nDP;ten;5;4;29\nBit;1;8.5;1;100\n", "a number"),
        ("Type;Length (m);OD (in);ID (in);Weight (kg/m)\nDP;10;5;4\nBit;1;8.5;1;100\n", "columns like the header"),
        ("Type;Length (m);ID (in);Weight (kg/m)\nDP;10;4;29\nBit;1;1;100\n", "outer diameter column"),
    ],
)
def test_bad_tables_refused_with_the_reason(text, match):
    with pytest.raises(InputError, match=match):
        parse_component_table(text)


def test_no_bit_row_with_order_given_needs_a_bit_diameter():
    text = "Type;Length (m);OD (in);ID (in);Weight (kg/m)\nDP;1000;5;4.276;29\nDC;100;6.5;2.8125;136.9\n"
    table = parse_component_table(text, order="top-first")
    assert [s.name for s in table.sections()] == ["DP", "DC"] and table.bit is None
    with pytest.raises(InputError, match="bit diameter"):
        case_file_dict(table, "x")
    case = case_from_dict(case_file_dict(table, "x", operating={"bit": {"diameter": "8.5 in"}}))
    assert case.bit_radius == pytest.approx(8.5 * 0.0254 / 2)


def test_builtin_volve_case_numbers():
    """The built-in case as written: 12 sections, 3126.19 m above the bit, the issue's LWD figure."""
    case = ss.load_case("volve-f5")
    assert len(case.string.sections) == 12
    assert case.string.length == pytest.approx(3126.19, abs=1e-9)
    lwd = [s for s in case.string.sections if s.name == "LWD"]
    assert round(lwd[0].density) == 12196  # the issue: 134.7 kg/m on 6.75 x 4.875 in
    assert case.bit_radius == pytest.approx(4.25 * 0.0254)
    assert [s.bha for s in case.string.sections] == [False] + [True] * 11
    text = ss.config.casefile.builtin_case_path("volve-f5").read_text()
    assert "Contains data from the Volve field, courtesy of Equinor and the Volve licence partners." in text


@pytest.mark.skipif(not VOLVE_TABLE.is_file(), reason="../shared/data/volve-15_9-F-5 is not here (a user's clone)")
def test_volve_raw_table_imports_to_the_builtin_case():
    """The importer on the raw Volve table gives the built-in case's sections to the last
    bit (the built-in file writes the table's own numbers with their units)."""
    table = read_component_table(VOLVE_TABLE)
    assert table.source_order == "bit-first"
    builtin = ss.load_case("volve-f5")
    assert table.sections() == builtin.string.sections
    assert table.bit_inertia() == builtin.bit_body_inertia  # the bit body (physics.bit), not extra
    assert builtin.bit_inertia == 0.0
    assert 2 * builtin.bit_radius == table.bit.outer_diameter
    assert table.bit.nozzle_area == pytest.approx(0.703 * 0.0254**2, rel=1e-15)
    assert table.length == pytest.approx(3126.43, abs=1e-9)


def test_cli_case_import_writes_a_case_that_runs(tmp_path):
    source = tmp_path / "bha.csv"
    source.write_text(BIT_FIRST)
    out = tmp_path / "well.toml"
    cmd = [sys.executable, "-m", "stickslip", "case", "import", str(source), "--out", str(out), "--wob", "120 kN"]
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "2 sections" in result.stdout
    case = ss.load_case(out)
    assert case.wob == 120e3 and case.string.sections == parse_component_table(BIT_FIRST).sections()
    bad = tmp_path / "bad.csv"
    bad.write_text("Type;Length (m);OD (in);ID (in)\nDP;10;5;4\nBit;0.3;8.5;1\n")
    result = subprocess.run(
        [sys.executable, "-m", "stickslip", "case", "import", str(bad), "--out", str(tmp_path / "b.toml")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2 and result.stderr.startswith("error:") and "Traceback" not in result.stderr
    assert not (tmp_path / "b.toml").exists()
