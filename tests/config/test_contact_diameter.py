"""A section's contact diameter (tool joints touching the wall) in the torque and drag and
the dynamic models' wall friction.

References: the straight inclined hole's closed form (soft string, Johancsik et al. 1984:
N = w_b L sin I, rotating M = mu N r, exact in the element balance, so 1e-12 is rounding
over ~300 elements); the tool-joint OD of the table itself (exact: a unit conversion);
without a contact diameter every number is today's bit for bit (the default is the body's
OD, the value the code used before); the lumped chain's and the distributed lattice's node
torques are mu N r with N independent of r, so on a node whose elements are all drill pipe
they scale by exactly D_c / OD (to rounding, 1e-12).
"""

import dataclasses
import math
import tomllib

import numpy as np
import pytest

import stickslip as ss
from stickslip.config.casefile import case_from_dict, case_toml
from stickslip.config.well import torque_and_drag
from stickslip.errors import InputError
from stickslip.io.components import case_file_dict, parse_component_table
from stickslip.models import build_model
from stickslip.models.contact import element_boundaries, node_contact_torques

IN = 0.0254
OD, ID, TJ = 5 * IN, 4.276 * IN, 6.625 * IN
G = 9.80665  # standard gravity [m/s^2], the T&D's


def _case(inc_deg=40.0, length=3000.0, contact=None, **well):
    section = {"name": "Drill pipe", "length": length, "outer_diameter": OD, "inner_diameter": ID}
    if contact is not None:
        section["contact_diameter"] = contact
    return case_from_dict(
        {
            "sections": [section],
            "bit": {"diameter": 8.5 * IN},
            "friction": {"mu_static": 0.8, "mu_kinetic": 0.5},
            "operation": {"wob": 1e5, "rotary_speed": 30.0},  # rpm: stick-slip on 1200 m
            "model": {"kind": "lumped", "elements": 4},
            "damping": {"ratio": 0.1},
            "well": {
                "mud_density": 1200.0,
                "contact_friction": 0.25,
                "survey": {"md": [0.0, length], "inclination": [inc_deg, inc_deg], "azimuth": [0.0, 0.0]},
                **well,
            },
        }
    )


def test_straight_inclined_hole_rotating_off_bottom_torque_closed_form():
    inc, length, mu = math.radians(40.0), 3000.0, 0.25
    w_b = (7850.0 - 1200.0) * math.pi / 4 * (OD**2 - ID**2) * G  # buoyed weight [N/m]
    loads = torque_and_drag(_case(contact=TJ))
    off = loads.cases["rotating off bottom"]
    assert off.surface_torque == pytest.approx(mu * w_b * length * math.sin(inc) * TJ / 2, rel=1e-12)
    # the radius enters the torque only: hookload and normal force as on the body OD
    body = torque_and_drag(_case()).cases["rotating off bottom"]
    assert off.hookload == pytest.approx(w_b * length * math.cos(inc), rel=1e-12)
    assert np.array_equal(off.normal_force, body.normal_force) and off.hookload == body.hookload
    assert body.surface_torque == pytest.approx(mu * w_b * length * math.sin(inc) * OD / 2, rel=1e-12)


def test_default_is_the_body_od_bit_for_bit():
    """Absent, and given equal to the OD: the same T&D and the same lumped run's events."""
    absent, given = _case(30.0, 1200.0), _case(30.0, 1200.0, contact=OD)
    assert given.string.sections[0].contact_diameter == OD and absent.string.sections[0].contact_diameter is None
    a, b = torque_and_drag(absent).summary(), torque_and_drag(given).summary()
    assert a == b
    runs = [build_model(c).simulate(10.0) for c in (absent, given)]
    phases = [[(p.kind, p.start, p.end) for p in run.phases] for run in runs]
    assert phases[0] == phases[1] and len(phases[0]) > 10  # it sticks and slips: events to compare
    t = np.linspace(0.0, 10.0, 101)
    assert np.array_equal(runs[0].sample(t)["bit_speed"], runs[1].sample(t)["bit_speed"])


@pytest.mark.parametrize(
    ("value", "match"),
    [(4.9 * IN, "at least the outer diameter"), (0.0, "greater than zero"), (-1.0, "greater than zero")],
)
def test_contact_diameter_below_the_od_refused(value, match):
    with pytest.raises(InputError, match=match) as info:
        ss.Section("Drill pipe", 10.0, OD, ID, contact_diameter=value)
    assert "contact_diameter" in info.value.field
    with pytest.raises(InputError, match="contact_diameter"):
        _case(contact=value)


def test_case_file_reads_units_and_round_trips():
    case = _case(contact="6.625 in")
    assert case.string.sections[0].contact_diameter == pytest.approx(TJ, rel=1e-15)
    assert case.string.sections[0].contact_radius == pytest.approx(TJ / 2, rel=1e-15)
    assert case_from_dict(tomllib.loads(case_toml(case))) == case
    assert "contact_diameter" not in case_toml(_case())  # the default is not written


def test_importer_fills_it_from_the_tool_joints():
    text = """Component,Length (ft),OD (in),ID (in),Density (sg),TJ OD (in),TJ ID (in),Tool joint fraction (%)
Drill pipe,9000,5,4.276,7.85,6.625,3.25,5
Collar,300,6.5,2.8125,7.85,,,
Bit,1,8.5,,7.85,,,
"""
    table = parse_component_table(text)
    dp, collar = table.sections()
    assert dp.contact_diameter == pytest.approx(TJ, rel=1e-15) and collar.contact_diameter is None
    rows = table.case_tables()["sections"]
    assert rows[0]["contact_diameter"] == dp.contact_diameter and "contact_diameter" not in rows[1]
    case = case_from_dict(case_file_dict(table, "imported"))  # the imported case file keeps it
    assert case.string.sections == (dp, collar)


def _dp_nodes(model, n_nodes):
    """Indices of the string nodes whose two elements are both drill pipe."""
    ends = element_boundaries(model)
    dp = model.case.string.sections[0].length
    return [i for i in range(n_nodes) if ends[i + 2] <= dp * (1 - 1e-12)]


def test_lumped_and_distributed_wall_torques_take_the_contact_radius():
    base = ss.load_case("volve-f5-survey", ["model.kind=lumped", "model.elements=30"])
    sections = list(base.string.sections)
    assert sections[0].name == "Drillpipe" and sections[0].outer_diameter == pytest.approx(OD, rel=1e-15)
    sections[0] = dataclasses.replace(sections[0], contact_diameter=TJ)
    joints = base.replace(string=dataclasses.replace(base.string, sections=tuple(sections)))
    ratio = TJ / OD  # 1.325
    old_nodes, old_bit = node_contact_torques(build_model(base))
    model = build_model(joints)
    new_nodes, new_bit = node_contact_torques(model)
    dp = _dp_nodes(model, len(new_nodes))
    assert len(dp) > 10
    assert np.allclose(new_nodes[dp], ratio * old_nodes[dp], rtol=1e-12, atol=0)
    assert new_bit == old_bit  # the BHA has no contact diameter
    # the nodes carry the halves of the T&D profile with the new radius (test_contact_lumping's check)
    loads = torque_and_drag(joints).cases["rotating on bottom"]
    m = np.interp(element_boundaries(model), loads.md, loads.torque)
    n = len(model.node_depths())
    scale = loads.surface_torque
    assert np.max(np.abs(new_nodes - 0.5 * (m[: n - 1] - m[2 : n + 1]))) < 2e-5 * scale
    assert abs(new_nodes.sum() + new_bit - (0.5 * (m[0] + m[1]) - joints.kinetic_torque)) < 2e-5 * scale
    # the distributed model's lattice nodes: same scaling where both cells are drill pipe
    old_ws = build_model(base.replace(model="distributed")).wave_string()
    new_ws = build_model(joints.replace(model="distributed")).wave_string()
    dp_cells = old_ws.cells[0]
    old_wall, new_wall = np.array(old_ws.wall), np.array(new_ws.wall)
    inner = slice(1, dp_cells)  # node j joins cells j-1 and j, both drill pipe
    assert dp_cells > 10
    assert np.allclose(new_wall[inner], ratio * old_wall[inner], rtol=1e-12, atol=0)
    assert new_wall[-1] == old_wall[-1]
