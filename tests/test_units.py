"""Units at the boundary (pint): field units in, SI out."""

import math

import pytest

from stickslip.units import parse_quantity


@pytest.mark.parametrize(
    "value,kind,si",
    [
        ("160 kN", "force", 160e3),
        ("36 klbf", "force", 36e3 * 4.4482216152605),  # 1 lbf = 4.4482216152605 N (exact def.)
        ("100 rpm", "angular_speed", 100 * 2 * math.pi / 60),
        (100, "angular_speed", 100 * 2 * math.pi / 60),  # bare rotary speed: rpm
        ("100", "angular_speed", 100 * 2 * math.pi / 60),
        ("10.47 rad/s", "angular_speed", 10.47),
        ("8.5 in", "length", 8.5 * 0.0254),  # 1 in = 0.0254 m (exact def.)
        ("9843 ft", "length", 9843 * 0.3048),
        ("108 mm", "length", 0.108),
        (2800, "length", 2800.0),
        ("80 GPa", "pressure", 80e9),
        ("7850 kg/m^3", "density", 7850.0),
        ("2 min", "time", 120.0),
        ("124.7 kg*m^2", "inertia", 124.7),
        ("335.6 N*m/rad", "stiffness", 335.6),
        ("90 deg", "angle", math.pi / 2),
    ],
)
def test_parse(value, kind, si):
    assert parse_quantity("f", value, kind) == pytest.approx(si, rel=1e-12)
