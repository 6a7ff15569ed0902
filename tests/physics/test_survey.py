"""Minimum-curvature well paths (stickslip.physics.survey).

References: closed forms of a circular arc (a build at constant rate from vertical:
TVD = sin(I)/kappa, horizontal departure = (1 - cos I)/kappa); welleng 0.30's
minimum-curvature survey (an independent implementation, test extra) on the Volve 15/9-F-5
survey, to rounding; the survey table's own TVD/N/E/DLS columns (printed to 0.1 m, 0.001 m
and 0.01 deg/30 m from stations rounded to 0.01 deg: tolerances follow that rounding).
"""

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from stickslip.errors import InputError
from stickslip.physics.survey import Survey, check_depth, dogleg_angle, extended

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "volve-15_9-F-5"
VOLVE_SURVEY = DATA / "Volve_15_9_F_5_SURVEY.csv"


def _volve_rows():
    if not VOLVE_SURVEY.is_file():
        pytest.skip("../shared/data/volve-15_9-F-5 is not here (a user's clone)")
    rows = list(csv.reader(VOLVE_SURVEY.open(), delimiter=";"))[1:]
    return np.array(rows, dtype=float)


def test_build_arc_closed_form():
    kappa = math.radians(3.0) / 30.0  # 3 deg/30 m
    final = math.radians(60.0)
    length = final / kappa
    path = Survey((0.0, length), (0.0, final), (0.5, 0.5)).path()
    assert path.tvd[-1] == pytest.approx(math.sin(final) / kappa, rel=1e-13)
    departure = math.hypot(path.north[-1], path.east[-1])
    assert departure == pytest.approx((1 - math.cos(final)) / kappa, rel=1e-13)
    assert path.dogleg_severity[0] == pytest.approx(kappa, rel=1e-13)
    # on the arc between the stations: the circle, inclination growing linearly
    md = np.linspace(0.0, length, 7)
    at = path.at(md)
    assert np.allclose(at["tvd"], np.sin(kappa * md) / kappa, rtol=0, atol=1e-9)
    assert np.allclose(at["inclination"], kappa * md, rtol=0, atol=1e-13)
    assert np.allclose(at["curvature"], kappa)


def test_straight_tie_in_and_small_doglegs():
    path = Survey((100.0, 200.0), (0.3, 0.3), (1.0, 1.0)).path()  # the first station below MD 0
    assert path.tvd[0] == pytest.approx(100 * math.cos(0.3), rel=1e-15)
    assert path.tvd[1] == pytest.approx(200 * math.cos(0.3), rel=1e-14)
    at = path.at([50.0])
    assert at["tvd"][0] == pytest.approx(50 * math.cos(0.3), rel=1e-14)
    # tiny dogleg: the series forms keep full precision (no 0/0)
    tiny = Survey((0.0, 10.0), (0.2, 0.2 + 1e-9), (0.0, 0.0)).path()
    assert math.isfinite(tiny.tvd[1]) and tiny.dogleg[0] == pytest.approx(1e-9, rel=1e-6)


def test_depth_check_shorter_and_longer():
    survey = Survey((0.0, 1000.0, 2000.0), (0.0, 0.2, 0.4), (0.0, 0.0, 0.0))
    short = check_depth(survey, 1500.0)
    assert short.extension == 0.0 and "500.00 m shorter" in short.note
    long = check_depth(survey, 2300.0)
    assert long.extension == pytest.approx(300.0) and "longer" in long.note and "straight on" in long.note
    assert check_depth(survey, 2000.0).note == ""
    more = extended(survey, 2300.0).path()
    assert more.tvd[-1] - more.tvd[-2] == pytest.approx(300 * math.cos(0.4), rel=1e-13)


@pytest.mark.parametrize(
    ("md", "inc", "match"),
    [((0, 10, 10), (0, 0, 0), "strictly increasing"), ((0, 10), (0, 4), r"\[0, pi\]"), ((0,), (0,), "two stations")],
)
def test_bad_surveys_refused(md, inc, match):
    with pytest.raises(InputError, match=match):
        Survey(md, inc, (0,) * len(md))


@given(
    st.lists(st.tuples(st.floats(5, 200), st.floats(0, math.pi), st.floats(-7, 7)), min_size=1, max_size=6),
    st.floats(0, 1),
)
def test_arcs_are_unit_speed_and_hit_the_stations(steps, where):
    """Property: along the interpolated arcs |dr/ds| = 1, the tangent is the stations' at the
    stations, and positions there are the minimum-curvature coordinates."""
    md = np.concatenate([[0.0], np.cumsum([s[0] for s in steps])])
    inc = np.array([0.1] + [s[1] for s in steps])
    azi = np.array([0.0] + [s[2] for s in steps])
    path = Survey(tuple(md), tuple(inc), tuple(azi)).path()
    at = path.at(md)
    assert np.allclose(at["tvd"], path.tvd, atol=1e-8 * md[-1])
    assert np.allclose(at["north"], path.north, atol=1e-8 * md[-1])
    tangent = np.stack([np.sin(inc) * np.cos(azi), np.sin(inc) * np.sin(azi), np.cos(inc)], axis=1)
    assert np.allclose(at["tangent"], tangent, atol=1e-9)
    s = where * md[-1]
    h = 1e-4
    pts = path.at(np.clip([s - h, s + h], 0, md[-1]))
    step = np.clip([s - h, s + h], 0, md[-1])
    speed = math.dist(
        (pts["north"][0], pts["east"][0], pts["tvd"][0]), (pts["north"][1], pts["east"][1], pts["tvd"][1])
    ) / max(step[1] - step[0], 1e-300)
    if step[1] > step[0]:
        assert speed == pytest.approx(1.0, abs=1e-6)
    # the dogleg never exceeds the sum of the inclination and azimuth changes' bound
    beta = dogleg_angle(inc[:-1], azi[:-1], inc[1:], azi[1:])
    assert np.all(beta <= math.pi + 1e-12) and np.all(beta >= 0)


def test_volve_survey_against_its_own_columns():
    a = _volve_rows()
    path = Survey.from_degrees(a[:, 0], a[:, 1], a[:, 2]).path()
    # TVD printed to 0.1 m from angles rounded to 0.01 deg: within 0.1 m over 3790 m
    assert np.max(np.abs(path.tvd - a[:, 3])) < 0.1
    assert np.max(np.abs(path.east - (a[:, 4] - a[0, 4]))) < 0.1
    assert np.max(np.abs(path.north - (a[:, 5] - a[0, 5]))) < 0.1
    dls = np.degrees(path.dogleg_severity) * 30.0
    assert np.max(np.abs(dls - a[1:, 6])) < 0.03  # printed to 0.01 deg/30 m


def test_volve_survey_against_welleng():
    """welleng (independent minimum curvature) on the same stations: to rounding. The
    stations are the built-in volve-f5-survey case's (the survey file's, as written in the
    case), so the check runs on any clone, not only where ../shared/data is."""
    import stickslip as ss

    survey = ss.load_case("volve-f5-survey").survey
    a = np.column_stack([survey.md, np.degrees(survey.inclination), np.degrees(survey.azimuth)])
    welleng = pytest.importorskip("welleng.survey")
    theirs = welleng.Survey(md=a[:, 0], inc=a[:, 1], azi=a[:, 2])
    path = Survey.from_degrees(a[:, 0], a[:, 1], a[:, 2]).path()
    # welleng puts TVD 0 at the first station; ours at MD 0 (a straight tie-in above it)
    assert np.max(np.abs(theirs.tvd - (path.tvd - path.tvd[0]))) < 1e-9
    assert np.max(np.abs(theirs.n - path.north)) < 1e-9 and np.max(np.abs(theirs.e - path.east)) < 1e-9
    assert np.max(np.abs(theirs.dls[1:] - np.degrees(path.dogleg_severity) * 30)) < 1e-9
