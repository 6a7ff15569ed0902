"""`make demo` works on a fresh clone, again on its own output, and refuses an older
map store in one line that says what differs, where the store is and what to do."""

import json
import re
import subprocess
import sys
from pathlib import Path

MAKEFILE = Path(__file__).resolve().parent.parent / "Makefile"


def _demo_commands() -> list[list[str]]:
    """The demo target's command lines, as `python -m stickslip ARGS` (the venv's script)."""
    recipe = re.search(r"^demo:.*\n((?:\t.*\n)+)", MAKEFILE.read_text(), re.M).group(1)
    commands = []
    for line in recipe.splitlines():
        words = line.split()
        assert words[0] == "$(BIN)/stickslip", line  # the demo is stickslip commands only
        commands.append([sys.executable, "-m", "stickslip", *words[1:]])
    return commands


def _run(command, cwd):
    return subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=600)


def test_demo_runs_twice_and_refuses_an_older_store_in_one_line(tmp_path):
    commands = _demo_commands()
    assert [c[3] for c in commands] == ["run", "map"]
    for attempt in ("fresh clone", "second run"):
        for command in commands:
            result = _run(command, tmp_path)
            assert result.returncode == 0, (attempt, command, result.stderr)
    # the second map reused every chunk the first wrote
    assert "0 of 1 chunks computed, 1 resumed" in result.stdout

    # an older version's store: its case description lacked a field and had another value
    manifest = tmp_path / "demo-output" / "map" / "store" / "manifest.json"
    stored = json.loads(manifest.read_text())
    del stored["sweep"]["case"]["contact_friction"]
    stored["sweep"]["case"]["mu_static"] = 0.7
    stored["fingerprint"] = "0" * 64
    manifest.write_text(json.dumps(stored))
    refused = _run(commands[1], tmp_path)
    assert refused.returncode == 2
    lines = refused.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in refused.stderr, refused.stderr
    line = lines[0]
    assert "'demo-output/map/store'" in line  # where
    assert "case.contact_friction was absent, now 0.0" in line  # what differs
    assert "case.mu_static was 0.7, now 0.8" in line
    assert "--fresh" in line and "another output folder" in line  # what to do
    # and --fresh discards it
    assert _run([*commands[1], "--fresh"], tmp_path).returncode == 0
