"""The README's examples run as written and print what the README shows."""

import contextlib
import io
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

README = Path(__file__).resolve().parent.parent / "README.md"


def _python_block(heading):
    text = README.read_text()
    section = text[text.index(heading) :]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


@pytest.mark.parametrize(
    "heading",
    [
        "## Quick start: Python API",
        "## Case files (TOML)",
        "## Plug-in physics and time-varying inputs",
        "## Operating maps, sweeps and risk",
    ],
)
def test_python_examples_print_what_readme_shows(heading):
    block = _python_block(heading)
    code = "\n".join(line for line in block.splitlines() if not line.startswith("# "))
    expected = [line[2:] for line in block.splitlines() if line.startswith("# ")]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {})
    assert out.getvalue().splitlines() == expected


@pytest.mark.parametrize(
    "command,expected",
    [
        (["critical"], "critical WOB at 100 rpm: 125.9601 kN (125960.149 N); stick-slip above it"),
        (
            ["critical", "--wob", "36 klbf"],
            "critical rotary speed at 160.136 kN: 127.1323 rpm (13.31326 rad/s); stick-slip below it",
        ),
    ],
)
def test_cli_lines_in_readme(command, expected):
    assert expected in README.read_text()
    result = subprocess.run([sys.executable, "-m", "stickslip", *command], capture_output=True, text=True)
    assert result.stdout.strip() == expected


def test_readme_run_example_with_plots(tmp_path):
    shutil.copytree(README.parent / "examples", tmp_path / "examples")
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "stickslip",
            "run",
            "examples/deep_well_ft.toml",
            "--plot",
            "figs",
            "--csv",
            "figs/series.csv",
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "figs" / "series.csv").exists() and (tmp_path / "figs" / "phase_plane.png").exists()


# -- the README's figures against independent references ------------------------------------
# The tests above check that the README shows what the program prints today (consistency:
# they would pass a wrong program whose README was regenerated). The tests below check the
# printed physics figures themselves against references that do not use the package's
# solvers: the paper (Tang et al. 2017, Table 2 and Sec. 4, ../shared/docs/PAPER_NOTES.md),
# a closed form written out here, the independent ODE of stickslip.testing.chain_reference
# (its own equations and stick/slip logic, built from Table 1's section data), and the
# scaling law of the pendulum's onset. Figures that are inputs or qualitative (the case-file
# round trip, the torque limit, the speed steps, the regime words) and the Monte Carlo risk
# probabilities (binomial error 0.003 at 20 000 samples) are checked for consistency only.
TABLE1 = [(2800.0, 0.127, 0.1086, 7850.0, 8e10), (200.0, 0.1651, 0.0572, 7850.0, 8e10)]  # (L, D, d, rho, G)


def _printed(heading, pattern):
    """The numbers of the README's expected-output line matching ``pattern`` (a regex with groups)."""
    block = _python_block(heading)
    for line in block.splitlines():
        found = re.fullmatch(pattern, line[2:]) if line.startswith("# ") else None
        if found:
            return [float(g) for g in found.groups()]
    raise AssertionError(f"no README line matches {pattern!r}")


def _paper_pendulum(wob, rpm=100.0, length=3000.0):
    from stickslip.testing.chain_reference import tang_pendulum_from_sections

    sections = [(length - 200.0, *TABLE1[0][1:]), TABLE1[1]]
    return tang_pendulum_from_sections(sections, 0.108, wob, 0.8, 0.5, 0.1, rpm, damping="paper")


def _first_cycle(wob, rpm=100.0, horizon=6.0, max_step=1e-3):
    """The reference released from eq. (9) (spring at the static limit, bit at rest): every
    cycle starts from that state, so the first cycle is the limit cycle (PAPER_NOTES)."""
    reference = _paper_pendulum(wob, rpm)
    x0 = -reference.normal_torque * reference.mu_static / reference.stiffnesses[0]
    t, y = reference.simulate(horizon, [x0, 0.0], mode=1, max_step=max_step)
    return reference, t, y


QUICK = "## Quick start: Python API"
SWEEPS = "## Operating maps, sweeps and risk"


def test_readme_140_kN_cycle_against_the_paper_and_an_independent_ode():
    slip, stick, period = _printed(QUICK, r"stick-slip ([\d.]+) ([\d.]+) ([\d.]+)")
    peak, severity = _printed(QUICK, r"peak bit speed ([\d.]+) rad/s, severity ([\d.]+)")
    # Table 2, 140 kN: slip 2.96 s, stick 1.22 s, period 4.18 s (printed to 0.01 s)
    assert (slip, stick, period) == pytest.approx((2.96, 1.22, 4.18), abs=0.01)
    reference, t, y = _first_cycle(140e3)
    stop, release = reference.stops()[0], reference.break_aways()[0]
    # the reference's events carry ~1e-8 s; the README prints 4 decimals (half a unit: 5e-5)
    assert slip == pytest.approx(stop, abs=5.1e-5)
    assert stick == pytest.approx(release - stop, abs=5.1e-5)
    assert period == pytest.approx(release, abs=5.1e-5)
    # peak over the slip (the limit cycle repeats it); steps of 1 ms sample it to ~1e-5 rad/s
    top = float(y[1][t <= stop].max())
    assert peak == pytest.approx(top, abs=5.1e-4)
    assert severity == pytest.approx(top / (2 * reference.rotary_speed), abs=5.1e-4)  # (max - 0) / (2 phi)


def test_readme_bit_speed_samples_by_the_closed_form():
    # eq. (6) with relative damping, released at eq. (9): x = theta_Br, J x'' + c x' + K x =
    # -T_k, x(0) = -T_s / K, x'(0) = -phi (bit at rest); the bit speed is phi + x'
    reference = _paper_pendulum(140e3)
    J, K, c = reference.inertias[0], reference.stiffnesses[0], reference.spring_dampings[0]
    phi, N = reference.rotary_speed, reference.normal_torque
    wn = math.sqrt(K / J)
    zeta = c / (2 * math.sqrt(K * J))
    wd = wn * math.sqrt(1 - zeta**2)
    A = -0.8 * N / K + 0.5 * N / K
    B = (-phi + zeta * wn * A) / wd
    t = np.array([0.0, 0.01, 0.02])
    decay = np.exp(-zeta * wn * t)
    speed = phi + decay * ((-zeta * wn * A + wd * B) * np.cos(wd * t) + (-zeta * wn * B - wd * A) * np.sin(wd * t))
    block = _python_block(QUICK)
    printed = re.search(r"# \[([^\]]*)\]", block).group(1).split()
    np.testing.assert_allclose([float(v) for v in printed], speed, rtol=0, atol=5.1e-9)  # 8 decimals


def _stops_in_first_swing(wob, rpm=100.0):
    # below the onset the slip spirals into steady rotation (its first dip is the deepest);
    # above it the first slip stops: 6 s covers 1.5 damped periods. max_step 4 ms (T_n / 1000)
    reference, _, _ = _first_cycle(wob, rpm, horizon=6.0, max_step=0.004)
    return len(reference.stops()) > 0


def test_readme_critical_wob_against_the_paper_and_an_independent_ode():
    (printed,) = _printed(QUICK, r"critical WOB ([\d.]+) kN")
    (swept,) = _printed(SWEEPS, r"critical WOB at 100 rpm ([\d.]+) kN; .*")
    cli = re.search(r"critical WOB at 100 rpm: ([\d.]+) kN", README.read_text()).group(1)
    # Sec. 4: 125.9 kN (truncated; 126 yes, 125 no)
    for value in (printed, swept, float(cli)):
        assert 125.9 <= value < 126.0
    # the reference stops the bit 1e-4 above the README's figure and not 1e-4 below it
    assert _stops_in_first_swing(printed * 1e3 * (1 + 1e-4))
    assert not _stops_in_first_swing(printed * 1e3 * (1 - 1e-4))


def test_readme_critical_rotary_speed_against_an_independent_ode():
    found = re.search(r"critical rotary speed at ([\d.]+) kN: ([\d.]+) rpm", README.read_text())
    wob, rpm = float(found.group(1)), float(found.group(2))
    assert wob == pytest.approx(36 * 4.4482216152605, abs=5e-4)  # 36 klbf (1 lbf = 4.4482216152605 N)
    assert _stops_in_first_swing(wob * 1e3, rpm * (1 - 1e-4))  # stick-slip below it
    assert not _stops_in_first_swing(wob * 1e3, rpm * (1 + 1e-4))


def test_readme_sweep_period_and_depth_line_against_independent_references():
    (period,) = _printed(SWEEPS, r"critical WOB at 100 rpm [\d.]+ kN; 160 kN: stick-slip 1, period ([\d.]+) s")
    assert period == pytest.approx(4.32, abs=0.01)  # Table 2, 160 kN
    reference, _, _ = _first_cycle(160e3)
    assert period == pytest.approx(reference.break_aways()[0], abs=5.1e-4)
    depth_line = re.search(r"# \[([\d. ]+)\]\n.*risk", _python_block(SWEEPS)).group(1)
    critical = [float(v) for v in depth_line.split()]

    # the onset depends on zeta and the drop number dmu W R_bar / (phi sqrt(K J)) alone (the
    # slip equation scaled by omega_n and dmu W R_bar / K), so at fixed zeta it scales with
    # sqrt(K J) of eqs. (1)-(4): from the README's 3000 m onset (checked above against the
    # paper and the independent ODE)
    (anchor,) = _printed(QUICK, r"critical WOB ([\d.]+) kN")

    def root_kj(length):
        p = _paper_pendulum(1.0, length=length)
        return math.sqrt(p.inertias[0] * p.stiffnesses[0])

    expected = [anchor * root_kj(L) / root_kj(3000.0) for L in (1000.0, 3000.0, 5000.0, 7000.0)]
    np.testing.assert_allclose(critical, expected, rtol=0, atol=0.051)  # printed to 0.1 kN
