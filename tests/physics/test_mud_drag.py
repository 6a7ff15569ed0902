"""Viscous mud drag from the mud's viscosity (physics.damping.couette_drag_per_length) and
its use by the case's sections (config.well.drag_sections).

Reference: the circular Couette flow solved here independently -- u(r) = A r + B / r with
u(r_o) = Omega r_o, u(r_h) = 0 (a 2 x 2 linear solve), the wall shear stress
tau = mu r d(u / r)/dr at r_o and the torque per length 2 pi r_o^2 |tau| (Landau and
Lifshitz, Fluid Mechanics, Sec. 18) -- and its narrow-gap limit 2 pi mu r_o^3 / (r_h - r_o).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import stickslip as ss
from stickslip.config.well import drag_sections
from stickslip.errors import InputError
from stickslip.physics.damping import couette_drag_per_length


def _couette_torque(mu, r_o, r_h, omega):
    A, B = np.linalg.solve([[r_o, 1.0 / r_o], [r_h, 1.0 / r_h]], [omega * r_o, 0.0])
    tau = mu * r_o * (-2.0 * B / r_o**3)  # r d(u/r)/dr = r d(A + B/r^2)/dr
    return 2.0 * math.pi * r_o**2 * abs(tau)


@settings(max_examples=40, deadline=None)
@given(
    mu=st.floats(1e-4, 1.0),
    r_o=st.floats(0.02, 0.12),
    gap=st.floats(1e-3, 0.5),
    omega=st.floats(0.1, 30.0),
)
def test_couette_drag_is_the_flow_between_rotating_cylinders(mu, r_o, gap, omega):
    r_h = r_o * (1.0 + gap)
    c_v = couette_drag_per_length(mu, r_o, r_h)
    assert c_v * omega == pytest.approx(_couette_torque(mu, r_o, r_h, omega), rel=1e-8)


def test_narrow_gap_limit_and_refusals():
    mu, r_o = 0.019, 0.0635
    for gap in (1e-3, 1e-4):
        r_h = r_o * (1 + gap)
        narrow = 2.0 * math.pi * mu * r_o**3 / (r_h - r_o)
        assert couette_drag_per_length(mu, r_o, r_h) == pytest.approx(narrow, rel=2 * gap)
    with pytest.raises(InputError, match="outer diameter"):
        couette_drag_per_length(mu, 0.1, 0.09)
    with pytest.raises(InputError, match="viscosity"):
        couette_drag_per_length(-1.0, 0.05, 0.1)


def test_sections_take_the_mud_drag_where_they_give_none():
    """Volve 15/9-F-5 8.5 in mud: PV = theta_600 - theta_300 = 65 - 46 = 19 cP (the Volve mud
    table, API RP 13D); the hole defaults to the bit diameter (8.5 in)."""
    case = ss.load_case("volve-f5-survey")
    assert drag_sections(case) == tuple(case.string.sections)  # no viscosity: as they are
    muddy = case.replace(mud_viscosity=0.019)
    sections = drag_sections(muddy)
    for s in sections:
        assert s.viscous_damping == pytest.approx(
            couette_drag_per_length(0.019, s.outer_diameter / 2, 8.5 * 0.0254 / 2), rel=1e-12
        )
    first = sections[0]
    assert first.viscous_damping == pytest.approx(1.47e-3, rel=0.01)  # 5 in pipe: 4 pi mu r_o^2 r_h^2 / (r_h^2 - r_o^2)
    given = (dataclasses.replace(case.string.sections[0], viscous_damping=0.5),) + tuple(case.string.sections[1:])
    own = case.replace(string=dataclasses.replace(case.string, sections=given), mud_viscosity=0.019, hole_diameter=0.3)
    assert drag_sections(own)[0].viscous_damping == 0.5  # its own value kept
    assert drag_sections(own)[1].viscous_damping == pytest.approx(
        couette_drag_per_length(0.019, own.string.sections[1].outer_diameter / 2, 0.15)
    )


def test_both_string_models_carry_the_mud_drag():
    """The drag reaches the lumped chain's node dampers and the distributed model's modal
    damping (its Rayleigh estimate grows by int c_v phi^2 / (2 omega m))."""
    from stickslip.models import build_model

    case = ss.load_case("volve-f5").replace(bha="rigid", elements=20)
    muddy = case.replace(mud_viscosity=0.019)
    dry_zeta = build_model(case.replace(model="distributed")).modal_damping(2)
    wet_zeta = build_model(muddy.replace(model="distributed")).modal_damping(2)
    assert np.all(wet_zeta > dry_zeta)
    dry = build_model(case.replace(model="lumped")).chain()
    wet = build_model(muddy.replace(model="lumped")).chain()
    element = case.string.length / 20  # about; each free node carries c_v h of its half elements
    added = np.array(wet.node_damping) - np.array(dry.node_damping)
    assert np.all(added[:-1] > 0.0)
    assert added[0] == pytest.approx(1.47e-3 * element, rel=0.2)
