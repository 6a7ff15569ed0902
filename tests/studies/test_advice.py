"""``advise`` on the lossless string (stickslip.studies.advice, models.regimes.lossless_string)."""

from __future__ import annotations

import dataclasses

import pytest

from stickslip.config.casefile import load_case
from stickslip.studies.advice import DOES_NOT_APPLY, REFERENCE, _judge, advise


def test_advise_says_the_lossless_critical_wob_is_undefined():
    """tang2017 with string_ratio = 0: the lumped and distributed ladders are undefined at
    every level (transient only), so the verdict is an undefined critical WOB with the reason
    and the change (string_ratio > 0), no safe WOB; the pendulum rows keep their exact onsets
    (Tang et al. 2017 Table 1: 125.96 kN by the paper's rule, README) and do not apply.
    The ladders cost nothing here (no scan on the singular limit); before the rule advise
    would have bisected each rung."""
    case = load_case("tang2017", ["damping.string_ratio=0"])
    advice = advise(case, max_levels=2)
    assert advice.verdict.startswith("critical WOB undefined (transient only): the lossless string")
    assert "string_ratio > 0" in advice.verdict
    assert advice.safe_wob is None and advice.lossless is not None
    assert advice.to_dict()["lossless"]["reason"] == advice.lossless.reason
    rows = {a.label: a for a in advice.answers}
    assert rows["distributed"].status == REFERENCE
    for label in ("lumped", "distributed"):
        assert rows[label].critical_wob is None and rows[label].onset == -1.0
        assert "singular limit" in rows[label].why
    pendulum = rows["pendulum (tang2017)"]
    assert pendulum.status == DOES_NOT_APPLY and pendulum.critical_wob == pytest.approx(125.96e3, rel=1e-4)
    # the verdict comes from the evidence: the same answers without it read as a plain transient
    plain = _judge(case, [dataclasses.replace(a, status="", why="") for a in advice.answers])
    assert plain.verdict.startswith("no sustained stick-slip") and plain.lossless is None
