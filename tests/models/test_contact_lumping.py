"""The wall contact torques put on the lumped chain's nodes (stickslip.models.contact).

Reference: the static soft-string torque profile M(s) of the case in steady rotation on
bottom (stickslip.config.well.torque_and_drag, its own element grid: section boundaries,
survey stations, 5 m elements), independent of the chain's elements. Lumping each element's
mu_c N r half on each end node (module doc) means a node at s_i carries (M(s_{i-1}) -
M(s_{i+1})) / 2 (s_{-1} = 0, the table), and the bit node (M(s_{n-1}) + M(s_n)) / 2 -
T_on_bit (with a rigid BHA, s_n is the BHA's top and M(s_n) includes the whole BHA's
contact, which goes on the bit node). The chain's N comes from a different grid than the
profile's, so they agree to the T&D's discretisation (the Richardson estimates `stickslip
well` reports are ~0.03 N m on 16.6 kN m) plus the profile's linear interpolation between
its own 5 m points at the chain's element ends: measured 7.5e-7 of the surface torque per
node and 4.5e-6 for the chain's total, so the tolerance is 2e-5. A 10 % shift of the halves
between the two end nodes moves a node by ~3e-3 of the surface torque; the rigid BHA's
contact taken at one radius (its middle's, the heavy-weight pipe's 2.5 in instead of each
section's: the bug this test was written on) moved the bit node by 1.1e-2.
"""

import numpy as np
import pytest

import stickslip as ss
from stickslip.config.well import torque_and_drag
from stickslip.models import build_model
from stickslip.models.contact import element_boundaries, node_contact_torques


@pytest.mark.parametrize("bha", ["discretised", "rigid"])
def test_node_torques_are_the_halves_of_the_torque_and_drag_profile(bha):
    case = ss.load_case("volve-f5-survey").replace(model="lumped", elements=30, bha=bha)
    model = build_model(case)
    string_nodes, bit_node = node_contact_torques(model)
    loads = torque_and_drag(case).cases["rotating on bottom"]
    tob = case.kinetic_torque

    def profile(s):
        return np.interp(s, loads.md, loads.torque)

    ends = element_boundaries(model)
    nodes = len(model.node_depths())  # the meshed ends: string nodes, then the bit node
    m = profile(ends)
    expect = 0.5 * (m[: nodes - 1] - m[2 : nodes + 1])
    expect_bit = 0.5 * (m[nodes - 1] + m[nodes]) - tob  # with a rigid BHA m[nodes] includes its contact
    if bha == "rigid":
        assert ends.size == nodes + 2 and ends[-1] == pytest.approx(case.string.length)
    scale = loads.surface_torque
    assert np.max(np.abs(string_nodes - expect)) < 2e-5 * scale
    assert abs(bit_node - expect_bit) < 2e-5 * scale
    # the whole chain's wall torque: all of the T&D's but the table's half of element 0
    total = string_nodes.sum() + bit_node
    assert total == pytest.approx(0.5 * (m[0] + m[1]) - tob, abs=2e-5 * scale)
    assert np.all(string_nodes >= 0.0) and bit_node > 0.0
