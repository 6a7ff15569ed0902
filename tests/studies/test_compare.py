"""``compare`` on the lossless string (stickslip.studies.compare, models.regimes.lossless_string)."""

from __future__ import annotations

import math

import pytest

from stickslip.config.casefile import load_case
from stickslip.studies.compare import compare_models


def test_lossless_converged_rows_have_an_undefined_critical_wob():
    """tang2017 with string_ratio = 0, --converge: the lumped and distributed rows' critical
    WOB is NaN (undefined, transient only: the ladder is undefined at every level; before,
    the converged row turned that into inf, "none"; the plain rows take the models' own NaN,
    tests/models/test_regimes), while the pendulum rows keep
    their exact onsets (Tang et al. 2017 Table 1, paper's rule: 125.96 kN, README). The run
    length (0.5 s) only sets the rows' run quantities, not the verdict."""
    case = load_case("tang2017", ["damping.string_ratio=0"]).replace(duration=0.5)
    rows = {r["label"]: r for r in compare_models(case, converge=True, points=51)[0]}
    assert math.isnan(rows["lumped"]["critical_wob_N"]) and math.isnan(rows["distributed"]["critical_wob_N"])
    assert rows["pendulum (tang2017)"]["critical_wob_N"] == pytest.approx(125.96e3, rel=1e-4)
