"""The [well] table: survey, mud density, wall friction in case files, and the case's T&D grid."""

import math
import tomllib

import numpy as np
import pytest

import stickslip as ss
from stickslip.config.casefile import builtin_case_path, case_from_dict, case_toml
from stickslip.config.well import element_grid, hole, rotating_normal_force, section_boundaries
from stickslip.errors import CaseFileError, InputError


def _volve_data():
    return tomllib.loads(builtin_case_path("volve-f5-survey").read_text())


def test_volve_survey_case_reads_and_round_trips():
    case = ss.load_case("volve-f5-survey")
    assert len(case.survey.md) == 100 and case.survey.md[-1] == 3790.0
    assert case.survey.inclination[-1] == pytest.approx(math.radians(52.67), rel=1e-15)
    assert case.mud_density == 1460.0 and case.contact_friction == 0.25
    assert case_from_dict(tomllib.loads(case_toml(case))) == case  # radians written exactly
    # the survey is the only difference from volve-f5
    assert ss.load_case("volve-f5").replace(survey=case.survey, name=case.name, description=case.description) == case


@pytest.mark.parametrize(
    ("change", "error", "match"),
    [
        ({"mud_density": -1.0}, InputError, "mud_density"),
        ({"contact_friction": "a lot"}, CaseFileError, "a number"),
        ({"survey": {"md": [0, 100], "inclination": [0, 1]}}, CaseFileError, "azimuth"),
        (
            {"survey": {"md": [0, 100], "inclination": [0, 1], "azimuth": [0, 0], "angle_unit": "grad"}},
            CaseFileError,
            "deg or rad",
        ),
        ({"survey": {"md": [0, 100], "inclination": [0, 200], "azimuth": [0, 0]}}, InputError, "0-180 deg"),
        ({"survey": {"md": [100, 0], "inclination": [0, 1], "azimuth": [0, 0]}}, InputError, "increasing"),
        ({"depth": 3}, CaseFileError, "known key"),
    ],
)
def test_bad_well_tables_refused(change, error, match):
    data = _volve_data()
    data["well"].update(change)
    with pytest.raises(error, match=match):
        case_from_dict(data)


def test_element_grid_and_contact_force_bookkeeping():
    case = ss.load_case("volve-f5-survey")
    survey, check = hole(case)
    grid = element_grid(case, survey, 10.0)
    assert np.all(np.diff(grid) <= 10.0 + 1e-9)
    assert set(section_boundaries(case)) <= set(grid.tolist())  # sections are whole elements
    stations = [m for m in survey.md if m < grid[-1]]
    assert set(stations) <= set(grid.tolist())
    # the contact force on coarser intervals is the sum of the fine elements' (same total)
    bounds = np.linspace(0.0, case.string.length, 51)
    coarse = rotating_normal_force(case, bounds)
    fine = rotating_normal_force(case, np.linspace(0.0, case.string.length, 201))
    assert coarse.shape == (50,) and np.all(coarse >= 0)
    assert coarse.sum() == pytest.approx(fine.sum(), rel=1e-4)
    assert np.all(rotating_normal_force(ss.load_case("volve-f5"), bounds) == 0.0)  # vertical: no contact


def test_wall_law_and_mud_viscosity_keys_read_and_round_trip():
    """The wall law's static coefficient and Stribeck speed, the mud viscosity and the hole
    diameter: read with units, written back, read again to the same case."""
    data = _volve_data()
    data["well"].update(
        contact_static_friction=0.3,
        contact_stribeck_speed="6 rpm",
        mud_viscosity="19 cP",
        hole_diameter="8.5 in",
    )
    case = case_from_dict(data)
    assert case.contact_static_friction == 0.3
    assert case.contact_stribeck_speed == pytest.approx(6 * 2 * math.pi / 60, rel=1e-12)
    assert case.mud_viscosity == pytest.approx(0.019, rel=1e-12)
    assert case.hole_diameter == pytest.approx(8.5 * 0.0254, rel=1e-12)
    assert case_from_dict(tomllib.loads(case_toml(case))) == case
    plain = ss.load_case("volve-f5-survey")
    assert plain.contact_static_friction is None and plain.mud_viscosity == 0.0


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"contact_static_friction": 0.2}, "contact_friction"),
        ({"contact_stribeck_speed": "0 rad/s"}, "contact_stribeck_speed"),
        ({"mud_viscosity": "-1 cP"}, "mud_viscosity"),
        ({"hole_diameter": "0 in"}, "hole_diameter"),
    ],
)
def test_bad_wall_law_and_mud_keys_refused(change, match):
    data = _volve_data()
    data["well"].update(change)
    with pytest.raises(InputError, match=match):
        case_from_dict(data)
