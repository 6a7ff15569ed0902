"""``stickslip critical --converge``: the critical WOB with its discretisation error."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from stickslip.models.defaults import CRITICAL_RTOL


def cli(*args):
    return subprocess.run([sys.executable, "-m", "stickslip", *args], capture_output=True, text=True, timeout=300)


def test_converged_critical_is_the_finest_plain_critical_with_the_ladder_error():
    """Lumped, rigid BHA, 25 -> 50 elements: the finest level is what the plain `critical`
    at 50 elements gives (an independent call of the command without --converge), and the
    stated error is the last change plus the bisection tolerance (studies.convergence)."""
    args = ("tang2017", "--model", "lumped", "--set", "model.bha=rigid", "--quiet", "--json")
    out = cli("critical", *args, "--elements", "25", "--converge", "--levels", "2")
    assert out.returncode == 0, out.stderr
    record = json.loads(out.stdout)
    assert record["model"] == "lumped"
    levels = [lv["values"]["critical_wob"] for lv in record["levels"]]
    assert [lv["elements"] for lv in record["levels"]] == [25, 50]
    plain = cli("critical", *args, "--elements", "50")
    assert plain.returncode == 0, plain.stderr
    assert levels[-1] == pytest.approx(json.loads(plain.stdout)["critical_wob_N"], rel=1e-9)
    est = record["quantities"]["critical_wob"]
    assert est["value"] == levels[-1]
    assert est["discretisation_error"] == pytest.approx(abs(levels[1] - levels[0]), rel=1e-12)
    # the method error: the bisection's relative tolerance, at its largest over the levels
    assert est["method_error"] == pytest.approx(CRITICAL_RTOL * max(levels), rel=1e-9)
    assert est["error"] == pytest.approx(est["discretisation_error"] + est["method_error"], rel=1e-12)


def test_converged_critical_line_for_a_model_without_discretisation():
    out = cli("critical", "tang2017", "--converge", "--quiet")
    assert out.returncode == 0, out.stderr
    first = out.stdout.splitlines()[0]
    # the exact onset of the Coulomb pendulum (Tang et al. 2017 Table 1, README: 125.96 kN)
    assert first.startswith("critical WOB at 100 rpm (pendulum model): 125.96 ± ")
    assert "nothing to refine" in first


@pytest.mark.parametrize(
    "extra, field",
    [(("--tolerance", "0"), "tolerance"), (("--levels", "1"), "max_levels"), (("--wob", "100 kN"), "--wob")],
)
def test_bad_converge_settings_are_one_line_exit_2(extra, field):
    out = cli("critical", "tang2017", "--model", "lumped", "--converge", "--quiet", *extra)
    assert out.returncode == 2
    assert out.stderr.strip().startswith(f"error: {field}") and len(out.stderr.strip().splitlines()) == 1
    assert "Traceback" not in out.stderr
