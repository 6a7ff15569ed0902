"""``sections.N.contact_diameter`` as a study parameter (map / sweep axis) and in ``show``.

References: the straight inclined hole's closed form (soft string, Johancsik et al. 1984:
N = w_b L sin I independent of the lever arm, rotating off bottom M = mu N D_c / 2, so the
surface torque is proportional to D_c; exact in the element balance, 1e-12 is rounding
over ~300 elements, as in tests/config/test_contact_diameter.py); the refusal is
Section's own (a contact diameter below the body OD).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from stickslip.config.casefile import case_from_dict, case_toml
from stickslip.config.well import torque_and_drag
from stickslip.errors import InputError
from stickslip.io.records import case_record
from stickslip.studies.parameters import parameter
from stickslip.studies.sweeps import parse_axis, sweep

IN = 0.0254
OD, ID, TJ = 5 * IN, 4.276 * IN, 6.625 * IN
G = 9.80665  # standard gravity [m/s^2], the T&D's


def _case(inc_deg=40.0, length=3000.0, contact=None, model="lumped"):
    section = {"name": "Drill pipe", "length": length, "outer_diameter": OD, "inner_diameter": ID}
    if contact is not None:
        section["contact_diameter"] = contact
    return case_from_dict(
        {
            "sections": [section],
            "bit": {"diameter": 8.5 * IN},
            "friction": {"mu_static": 0.8, "mu_kinetic": 0.5},
            "operation": {"wob": 1e5, "rotary_speed": 30.0},
            "model": {"kind": model, "elements": 4},
            "damping": {"ratio": 0.1},
            "simulation": {"duration": 4.0},
            "well": {
                "mud_density": 1200.0,
                "contact_friction": 0.25,
                "survey": {"md": [0.0, length], "inclination": [inc_deg, inc_deg], "azimuth": [0.0, 0.0]},
            },
        }
    )


def test_axis_over_the_contact_diameter_scales_the_off_bottom_torque():
    """An axis of sections.1.contact_diameter (mm, as a case file's lengths): each value set
    on the case gives the straight hole's closed-form off-bottom torque mu w_b L sin I D_c/2."""
    axis = parse_axis("sections.1.contact_diameter=127mm:190.5mm:3")
    assert axis.name == "sections.1.contact_diameter" and axis.parameter.unit == "mm"
    assert np.allclose(axis.values, [0.127, 0.15875, 0.1905], rtol=1e-15)  # unit conversion, exact to rounding
    inc, length, mu = math.radians(40.0), 3000.0, 0.25
    w_b = (7850.0 - 1200.0) * math.pi / 4 * (OD**2 - ID**2) * G  # buoyed weight [N/m]
    base = _case()
    torques = []
    for value in axis.values:
        case = axis.parameter.apply(base, float(value))
        assert case.string.sections[0].contact_diameter == value
        torques.append(torque_and_drag(case).cases["rotating off bottom"].surface_torque)
    expected = [mu * w_b * length * math.sin(inc) * d / 2 for d in axis.values]
    assert torques == pytest.approx(expected, rel=1e-12)
    assert torques[2] / torques[0] == pytest.approx(1.5, rel=1e-12)  # 190.5 / 127 mm


def test_contact_diameter_below_the_od_refused_as_a_parameter():
    with pytest.raises(InputError, match="contact_diameter.*at least the outer diameter") as info:
        parameter("sections.1.contact_diameter").apply(_case(), 0.1)  # 100 mm < the 127 mm OD
    assert "\n" not in str(info.value)


def test_sweep_over_the_contact_diameter_runs_every_point():
    """The sweep machinery takes the axis (two lumped points, 4 s simulated): every point
    ok (the torque scaling itself is the test above's closed form)."""
    data = sweep(_case(30.0, 1200.0), "sections.1.contact_diameter=127mm,190.5mm", workers=1)
    assert list(data["status"].values) == [0, 0]  # 0 = "ok"
    assert np.all(np.isfinite(data["severity"].values))


def test_map_refuses_a_contact_diameter_below_the_od_in_one_line(tmp_path):
    path = tmp_path / "pipe.toml"
    path.write_text(case_toml(_case(30.0, 1200.0)))
    args = ["map", str(path), "--x", "sections.1.contact_diameter=100mm,130mm", "--no-plots", "--quiet"]
    shown = subprocess.run(
        [sys.executable, "-m", "stickslip", *args, "--workers", "1", "--out", str(tmp_path / "m")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert shown.returncode != 0
    assert "contact_diameter" in shown.stderr and "at least the outer diameter" in shown.stderr
    assert len(shown.stderr.strip().splitlines()) == 1, shown.stderr


def test_show_lists_the_contact_diameter_only_where_set(tmp_path):
    given, absent = tmp_path / "joints.toml", tmp_path / "body.toml"
    given.write_text(case_toml(_case(contact=TJ)))
    absent.write_text(case_toml(_case()))
    text = subprocess.run(
        [sys.executable, "-m", "stickslip", "show", str(given)], capture_output=True, text=True, timeout=120
    )
    assert text.returncode == 0, text.stderr
    assert "contact OD [mm]" in text.stdout and f"{TJ * 1e3:g}" in text.stdout
    plain = subprocess.run(
        [sys.executable, "-m", "stickslip", "show", str(absent)], capture_output=True, text=True, timeout=120
    )
    assert plain.returncode == 0 and "contact OD" not in plain.stdout
    assert case_record(_case(contact=TJ))["sections"][0]["contact_diameter_m"] == TJ
    assert "contact_diameter_m" not in case_record(_case())["sections"][0]
    record = json.loads(
        subprocess.run(
            [sys.executable, "-m", "stickslip", "show", str(given), "--json"], capture_output=True, text=True
        ).stdout
    )
    assert record["sections"][0]["contact_diameter_m"] == TJ
