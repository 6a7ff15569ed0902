"""Progress bars of the CLI: on stderr only, never on stdout; --quiet and a non-terminal
stderr show none; the new flags (--csv FILE, --json) behave as on the other commands."""

import csv
import io
import json
import os
import pty
import select
import subprocess
import sys

from stickslip.cli.common import ProgressBar


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_bar_draws_only_when_enabled_on_a_terminal():
    shown = _Terminal()
    with ProgressBar("work", True, delay=0.0, stream=shown) as bar:
        for k in range(5):
            bar(k + 1, 5)
    assert "work" in shown.getvalue()
    for enabled, stream in ((False, _Terminal()), (True, io.StringIO())):
        with ProgressBar("work", enabled, delay=0.0, stream=stream) as bar:
            bar(1, 2)
        assert stream.getvalue() == ""


def test_bar_waits_for_its_delay():
    stream = _Terminal()
    with ProgressBar("work", True, delay=3600.0, stream=stream) as bar:
        bar(1, 2)
    assert stream.getvalue() == ""


def test_bar_opens_at_its_delay_before_any_report():
    # work that reports late (the solvers' first-use compilation, one long probe) still
    # shows a bar: the timer opens it, with no total yet (the old bar waited for a report)
    shown = _Terminal()
    with ProgressBar("work", True, delay=0.01, stream=shown) as bar:
        bar.timer.join(timeout=60)  # the timer has fired: no report was made
        assert bar.bar is not None
    assert "work" in shown.getvalue()


def test_report_after_the_timer_shows_its_count():
    shown = _Terminal()
    with ProgressBar("sweep", True, points=True, delay=0.01, stream=shown) as bar:
        bar.timer.join(timeout=60)
        bar(3, 7)
    assert "3/7" in shown.getvalue()


def test_timer_opens_nothing_when_disabled_or_not_a_terminal():
    for enabled, stream in ((False, _Terminal()), (True, io.StringIO())):
        with ProgressBar("work", enabled, delay=0.01, stream=stream) as bar:
            assert bar.timer is None
        assert stream.getvalue() == ""


LUMPED_RUN = ("run", "--model", "lumped", "--elements", "5", "--duration", "20")


def _run_with_terminal_stderr(*args):
    """Run the CLI with stderr on a pseudo-terminal (a bar may show) and stdout on a pipe."""
    master, slave = pty.openpty()
    env = dict(os.environ, STICKSLIP_PROGRESS_DELAY="0")
    process = subprocess.Popen(
        [sys.executable, "-m", "stickslip", *args], stdout=subprocess.PIPE, stderr=slave, env=env
    )
    os.close(slave)
    seen = b""
    while True:
        ready, _, _ = select.select([master], [], [], 1.0)
        if ready:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the child closed the terminal
                break
            if not chunk:
                break
            seen += chunk
        elif process.poll() is not None:
            break
    out = process.stdout.read().decode()
    process.wait(timeout=300)
    os.close(master)
    return process.returncode, out, seen.decode(errors="replace")


def test_run_bar_on_stderr_and_json_stays_parseable():
    code, out, err = _run_with_terminal_stderr(
        "run", "--model", "lumped", "--elements", "5", "--duration", "20", "--json"
    )
    assert code == 0, err
    assert json.loads(out)["model"] == "lumped"  # nothing but the JSON object on stdout
    assert "run tang2017 (lumped)" in err  # the bar, on the terminal


def test_writing_the_figures_shows_its_own_bar(tmp_path):
    # the last stage (sampling the series, the figures: over a second on a loaded machine)
    # was silent after the run's bar had closed
    code, out, err = _run_with_terminal_stderr(*LUMPED_RUN, "--plot", str(tmp_path), "--json")
    assert code == 0, err
    assert json.loads(out)["files"] and "run tang2017 (lumped): writing files" in err
    code, out, err = _run_with_terminal_stderr(*LUMPED_RUN, "--plot", str(tmp_path), "--json", "--quiet")
    assert code == 0 and "writing files" not in err


def test_quiet_shows_no_bar():
    code, out, err = _run_with_terminal_stderr(*LUMPED_RUN, "--json", "--quiet")
    assert code == 0, err
    assert json.loads(out)["model"] == "lumped"
    assert "run tang2017" not in err


def test_no_bar_when_stderr_is_not_a_terminal():
    result = subprocess.run(
        [sys.executable, "-m", "stickslip", "run", "--model", "lumped", "--elements", "5", "--duration", "20"],
        capture_output=True,
        text=True,
        env=dict(os.environ, STICKSLIP_PROGRESS_DELAY="0"),
        timeout=300,
    )
    assert result.returncode == 0 and result.stderr == ""
    assert "stick-slip" in result.stdout


def test_modes_csv_and_reproduce_json_flags(tmp_path):
    target = tmp_path / "modes.csv"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "stickslip",
            "modes",
            "--model",
            "distributed",
            "--count",
            "3",
            "--csv",
            str(target),
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    record = json.loads(result.stdout)
    with open(target) as stream:
        rows = list(csv.DictReader(stream))
    assert [float(r["natural_frequency_rad_s"]) for r in rows] == record["natural_frequencies_rad_s"]
    assert record["files"] == [str(target)]
