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


LOSSLESS = ("tang2017", "--set", "damping.string_ratio=0", "--quiet")


def test_lossless_string_critical_is_undefined_plain_and_converged():
    """tang2017 with string_ratio = 0 (the damper at the bit only, the singular limit,
    stickslip.models.regimes.lossless_string): `critical` and `critical --converge`, lumped
    and distributed, say the critical WOB is undefined (transient only), why and what to
    change, exit 0 (a legitimate answer, like the NaN of a transient-only scan); JSON has
    no number (null, strict JSON has no NaN) and the modal evidence. On main before the rule
    these gave numbers (lumped 4 elements: 1219 kN plain, ladder 1532 / 2359 kN at 4 / 8
    elements 'not converged'); 4 elements and 2 levels keep a regression quick to see."""
    text = cli("critical", *LOSSLESS, "--model", "distributed")
    assert text.returncode == 0, text.stderr
    line = text.stdout.strip()
    assert line.startswith("critical WOB at 100 rpm (distributed model): undefined (transient only)")
    assert "singular limit" in line and "string_ratio > 0" in line and len(line.splitlines()) == 1
    plain = cli("critical", *LOSSLESS, "--model", "lumped", "--elements", "4", "--json")
    assert plain.returncode == 0, plain.stderr
    record = json.loads(plain.stdout)
    assert record["critical_wob_N"] is None and record["critical_wob_defined"] is False
    assert record["transitions"] == [] and "string_ratio > 0" in record["lossless"]["reason"]
    assert record["lossless"]["damping_ratios"][1] == pytest.approx(0.0097, rel=0.05)  # issue #10, mode 2
    ladder = cli("critical", *LOSSLESS, "--model", "lumped", "--elements", "4", "--converge", "--levels", "2")
    assert ladder.returncode == 0, ladder.stderr
    first, *rungs = ladder.stdout.strip().splitlines()
    assert "(lumped model): undefined (transient only)" in first and "string_ratio > 0" in first
    assert first.endswith("undefined at every level of the ladder")
    assert [r.split(":")[-1].strip() for r in rungs] == ["undefined", "undefined"]
    converged = cli("critical", *LOSSLESS, "--model", "distributed", "--converge", "--levels", "2", "--json")
    assert converged.returncode == 0, converged.stderr
    record = json.loads(converged.stdout)
    assert record["quantities"]["critical_wob"]["value"] is None
    assert record["quantities"]["onset"]["value"] == -1.0  # studies.convergence.ONSET_TRANSIENT
    assert "singular limit" in record["reason"] and record["lossless"]["decay_times_s"][4] > 100.0
