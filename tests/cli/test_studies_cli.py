"""The study commands' printouts (stickslip.cli.studies): what `map --critical` prints is
what it stores."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest
import xarray as xr

TRANSITION = re.compile(
    r"^transition (?P<below>\S+) -> (?P<above>\S+) at (?P<wob>\S+) kN \(\+- (?P<error>\S+) kN\)"
    r"(?:; rpm = (?P<rpm>\S+) rpm)?$"
)


def test_map_critical_prints_the_transitions_it_stores(tmp_path):
    """A small lumped map with --critical (tang2017, 4 elements, damper along the string --
    the case of tests/studies/test_maps.py's boundary test, on one rpm line: two transitions,
    steady -> oscillating -> bistable, measured at 113.67 and 124.13 kN): every
    printed transition line is one of the transitions stored in map.nc (attribute
    ``transitions``), in the same order, with the WOB printed to 5
    significant digits, its bracket to 2, and the line's rpm."""
    out = tmp_path / "map"
    args = ["map", "tang2017", "--model", "lumped", "--elements", "4", "--set", "damping.placement=string"]
    args += ["--x", "wob=100kN:400kN:4", "--y", "rpm=60", "--critical", "--no-plots", "--quiet", "--workers", "1"]
    shown = subprocess.run(
        [sys.executable, "-m", "stickslip", *args, "--out", str(out)], capture_output=True, text=True, timeout=300
    )
    assert shown.returncode == 0, shown.stderr
    stored = json.loads(xr.open_dataset(out / "map.nc").attrs["transitions"])
    assert stored and all(row["below"] != row["above"] for row in stored)
    printed = [m.groupdict() for m in map(TRANSITION.match, shown.stdout.splitlines()) if m]
    assert len(printed) == len(stored) == sum(line.startswith("transition") for line in shown.stdout.splitlines())
    for line, row in zip(printed, stored):
        assert (line["below"], line["above"]) == (row["below"], row["above"])
        assert float(line["wob"]) == pytest.approx(row["wob_N"] / 1e3, rel=5e-5)
        assert float(line["error"]) == pytest.approx(row["error_N"] / 1e3, rel=5e-2)
        assert float(line["rpm"]) == pytest.approx(row["rpm"] * 30.0 / 3.141592653589793, rel=1e-6)
