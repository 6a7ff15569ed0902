"""Models through the case files and the CLI: run, critical, show, modes, compare, errors."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from stickslip.config.casefile import load_case
from stickslip.models import build_model
from stickslip.physics.bit import bit_body_inertia
from stickslip.systems.modes import distributed_frequencies


def cli(*args):
    return subprocess.run([sys.executable, "-m", "stickslip", *args], capture_output=True, text=True, timeout=300)


def test_soft_torque_gains_follow_the_documented_rule():
    """k_p = Z of the top section, k_i = omega_1^2 J_t (Kyllingstad & Nessjoen 2009)."""
    case = load_case("tang2017", ["model.kind=lumped", "top.kind=pi", "top.inertia=2000", "top.tuning=soft-torque"])
    chain = build_model(case).chain()
    pipe = case.string.sections[0]
    Z = pipe.polar_moment_of_area * math.sqrt(pipe.shear_modulus * pipe.density)
    omega_1 = build_model(case).natural_frequencies(1)[0]
    assert chain.top.kp == pytest.approx(Z, rel=1e-12)
    assert chain.top.ki == pytest.approx(omega_1**2 * 2000.0, rel=1e-12)


@pytest.mark.parametrize("kind", ["pendulum", "lumped", "distributed"])
def test_pi_top_drive_holds_the_set_point(kind):
    """Integral action: at 100 kN (no stick-slip) the table settles at the set-point."""
    case = load_case(
        "tang2017",
        [
            f"model.kind={kind}",
            "operation.wob=100 kN",
            "top.kind=pi",
            "top.inertia=500",
            "top.kp=3000",
            "top.ki=6000",
            "model.elements=20",
        ],
    )
    model = build_model(case)
    run = model.simulate(200.0)
    end = run.sample(np.linspace(190.0, 200.0, 101))["table_speed"]
    assert np.allclose(end, case.rotary_speed, rtol=2e-3)


def test_run_json_for_each_model():
    for kind, extra in (("lumped", ["--elements", "10"]), ("distributed", ["--element-length", "20 m"])):
        out = cli("run", "--model", kind, *extra, "--duration", "30 s", "--json")
        assert out.returncode == 0, out.stderr
        record = json.loads(out.stdout)
        assert record["model"] == kind and "stick_slip" in record and "severity" in record
        assert len(record["natural_frequencies_rad_s"]) == 3


def test_run_writes_csv_and_plots_for_a_higher_model(tmp_path):
    out = cli(
        "run",
        "--model",
        "distributed",
        "--duration",
        "10",
        "--csv",
        str(tmp_path / "ts.csv"),
        "--plot",
        str(tmp_path / "fig"),
    )
    assert out.returncode == 0, out.stderr
    header = (tmp_path / "ts.csv").read_text().splitlines()[0]
    assert "bit_speed_rad_s" in header and "top_torque_Nm" in header
    assert (tmp_path / "fig" / "bit_speed.png").stat().st_size > 1000


def test_modes_json_gives_the_exact_frequencies(tmp_path):
    """The distributed model's frequencies are the exact roots for its string with the bit
    body (0.362 kg m^2 on the discretised BHA); the 200-element chain, whose bit node
    carries the same bit body (physics.bit, the rule both models share), converges to the
    string's."""
    out = cli("modes", "--model", "distributed", "--count", "4", "--json", "--plot", str(tmp_path))
    assert out.returncode == 0, out.stderr
    record = json.loads(out.stdout)
    sections = load_case("tang2017").string.sections
    expected = distributed_frequencies(sections, 4, bit_body_inertia(0.108))
    assert np.allclose(record["natural_frequencies_rad_s"], expected, rtol=1e-12)
    assert (tmp_path / "mode_shapes.png").exists()
    lumped = json.loads(cli("modes", "--model", "lumped", "--elements", "200", "--count", "2", "--json").stdout)
    string = distributed_frequencies(sections, 2, bit_body_inertia(0.108))
    assert np.allclose(lumped["natural_frequencies_rad_s"], string, rtol=1e-4)


def test_compare_json_has_every_model(tmp_path):
    out = cli("compare", "--duration", "40", "--no-critical", "--json", "--plot", str(tmp_path))
    assert out.returncode == 0, out.stderr
    rows = json.loads(out.stdout)["models"]
    labels = [r["label"] for r in rows]
    assert labels == ["pendulum (tang2017)", "pendulum (rigid-bha)", "pendulum (first-mode)", "lumped", "distributed"]
    assert rows[0]["stick_slip"] is True
    # the first-mode pendulum has the string's omega_1; the distributed model adds the bit
    # body (0.362 kg m^2 of ~390 on the string: 8e-4 lower)
    assert rows[2]["natural_frequency_rad_s"] == pytest.approx(rows[4]["natural_frequency_rad_s"], rel=1e-3)
    assert (tmp_path / "compare_bit_speed.png").exists()


def test_critical_by_bisection_brackets_the_outcome():
    """The critical WOB of the 1-DOF chain with a Stribeck law of very fast decay (nearly
    Coulomb; relative damping) against #2's exact Coulomb onset. It sits up to 3 % above it:
    the critical WOB is now the onset of a sustained cycle, and between 145.8 and 149.5 kN
    the integrated slip phase of this stiff law does not stop the bit (its speed dips to
    -0.08 rad/s at 147 kN without a stop event, one dip below 5 % of table speed, then
    steady rotation); the old rule counted any stick in the second half of one run."""
    out = cli(
        "critical",
        "--damping-model",
        "relative",
        "--set",
        "friction.law=stribeck",
        "--set",
        "friction.decay=1e4",
        "--json",
    )
    assert out.returncode == 0, out.stderr
    value = json.loads(out.stdout)["critical_wob_N"]
    exact = load_case("tang2017").replace(damping_model="relative").critical_wob()  # 145.79 kN
    assert exact * (1 - 3e-3) <= value <= exact * 1.03


@pytest.mark.parametrize(
    "args, field",
    [
        (["run", "--model", "spring"], "model"),
        (["run", "--set", "friction.law=magic"], "friction.law"),
        (["run", "--set", "top.kind=pi"], "top.kp"),
        (["run", "--set", "nonsense"], "--set"),
        (["run", "--model", "lumped", "--elements", "0"], "--elements"),
        (["modes", "--count", "0"], "--count"),
        (["run", "--model", "distributed", "--set", "damping.placement=string"], "damping.placement"),
    ],
)
def test_bad_model_input_is_one_line_exit_2(args, field):
    out = cli(*args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and field in lines[0], out.stderr
    assert "Traceback" not in out.stderr


def test_modes_reports_modal_damping_and_labels_the_lossless_string():
    """``modes`` gives each mode's damping ratio (the chain's complex eigenvalues; here
    checked against Model.modal_damping) and says when the string is the lossless limit."""
    out = json.loads(cli("modes", "--model", "lumped", "--elements", "30", "--count", "3", "--json").stdout)
    expected = build_model(load_case("tang2017", ["model.kind=lumped", "model.elements=30"])).modal_damping(3)
    assert out["damping_ratios"] == pytest.approx(list(expected), rel=1e-9)
    lossless = cli("modes", "--model", "lumped", "--elements", "30", "--set", "damping.string_ratio=0")
    assert lossless.returncode == 0 and "lossless" in lossless.stdout
    assert "critical WOB is undefined (transient only)" in lossless.stdout  # models.regimes.lossless_string
    pendulum = json.loads(cli("modes", "--json").stdout)
    assert pendulum["damping_ratios"] == [0.1]


def test_critical_of_a_motor_driven_string_lists_every_transition():
    """The shipped 4-DOF example (constant motor torque, rotary speed 0 by construction) has
    a critical WOB -- it answered 0 kN before (issue #10) -- and three transitions. Reference:
    a 0.25 kN sweep of plain 150 s runs of the case (tests/models/test_regimes.py): steady
    to 57.25 kN, stick-slip from 57.5 kN, stuck from 62.75 kN."""
    example = Path(__file__).resolve().parents[2] / "examples" / "navarro_lopez_4dof.toml"
    out = subprocess.run(
        [sys.executable, "-m", "stickslip", "critical", str(example), "--json", "--quiet"],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert out.returncode == 0, out.stderr
    record = json.loads(out.stdout)
    assert 57.25e3 <= record["critical_wob_N"] <= 57.5e3 + 200
    kinds = [(t["below"], t["above"]) for t in record["transitions"]]
    assert kinds[0] == ("steady", "bistable") and kinds[-1][1] == "stuck"
    assert 62.25e3 - 300 <= record["transitions"][-1]["wob_N"] <= 62.75e3 + 300
    assert record["operating_speed_rad_s"] > 0
