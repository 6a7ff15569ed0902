"""The README's examples run as written and print what the README shows."""

import contextlib
import io
import re
import shutil
import subprocess
import sys
from pathlib import Path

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
