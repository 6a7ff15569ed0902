"""`stickslip well` and `stickslip case import --survey` through the CLI."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

import stickslip as ss

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "volve-15_9-F-5"


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "stickslip", *args], capture_output=True, text=True, timeout=300)


def test_well_json_csv_plot(tmp_path):
    result = _cli("well", "volve-f5-survey", "--json", "--csv", str(tmp_path / "p.csv"), "--plot", str(tmp_path))
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["bit_depth_m"] == pytest.approx(3126.19) and summary["survey_td_m"] == 3790.0
    assert summary["surface_torque_rotating_off_bottom_Nm"] > 1e4
    assert (tmp_path / "well_path.png").stat().st_size > 1000 and (tmp_path / "torque_drag.png").is_file()
    header = (tmp_path / "p.csv").read_text().splitlines()[0]
    assert header.startswith("md_m,tvd_m,inclination_rad") and "torque_rotating_on_bottom_Nm" in header


def test_well_table_notes_the_short_string_and_refuses_a_direct_pendulum():
    result = _cli("well", "volve-f5-survey", "--wob", "150 kN")
    assert result.returncode == 0 and "150 kN" in result.stdout and "663.81 m shorter" in result.stderr
    bad = _cli("well", "volve-f5-survey", "--set", "well.contact_friction=-1")
    assert bad.returncode == 2 and bad.stderr.startswith("error:")


@pytest.mark.skipif(not DATA.is_dir(), reason="../shared/data/volve-15_9-F-5 is not here (a user's clone)")
def test_case_import_with_survey_reproduces_the_builtin_case(tmp_path):
    out = tmp_path / "v.toml"
    result = _cli(
        "case",
        "import",
        str(DATA / "Volve_15_9_F_5_8_5.csv"),
        "--survey",
        str(DATA / "Volve_15_9_F_5_SURVEY.csv"),
        "--mud-density",
        "1460 kg/m^3",
        "--contact-friction",
        "0.25",
        "--out",
        str(out),
    )
    assert result.returncode == 0, result.stderr
    mine, builtin = ss.load_case(out), ss.load_case("volve-f5-survey")
    assert mine.string == builtin.string and mine.well.mud_density == builtin.well.mud_density
    # degrees written by the importer, read back: to the last bit or one rounding
    assert max(abs(a - b) for a, b in zip(mine.survey.inclination, builtin.survey.inclination)) < 1e-15


def test_the_pendulum_contact_note_follows_the_model_run():
    """The note that the pendulum ignores the wall is printed for the pendulum only: a
    --model lumped run of the survey case carries the contact and says nothing of it."""
    note = "has no string-wall contact friction"
    assert note in _cli("show", "volve-f5-survey").stderr  # the case file's own model
    lumped = _cli("show", "volve-f5-survey", "--model", "lumped")
    assert lumped.returncode == 0, lumped.stderr
    assert note not in lumped.stderr
