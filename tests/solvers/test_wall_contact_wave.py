"""String-wall contact friction in the distributed wave model (stickslip.solvers.characteristics,
wave_steps.wall_step; the case's wall torques from stickslip.models.contact.wave_wall).

References: the quasi-static closed form of a sticking front (below); the lossless lattice
without contact (a negligible wall torque only re-routes the waves through the nodal path:
the same numbers to rounding); the distributed run with mu_c = 0 (bit for bit the run
without a survey); the soft-string torque and drag of the same case (an independent static
computation, stickslip.physics.torque_drag) for the steady rotating surface torque.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import stickslip as ss
from stickslip.errors import InputError
from stickslip.models import build_model
from stickslip.physics.friction import FrictionLaw
from stickslip.physics.friction.coulomb import CoulombLaw
from stickslip.physics.friction.stribeck import StribeckLaw
from stickslip.physics.geometry import Section
from stickslip.solvers.characteristics import WaveString
from stickslip.solvers.events import BitFriction
from stickslip.testing.contacts import stick_episodes

PIPE = Section("pipe", 1000.0, 0.127, 0.1086)
GJ = PIPE.shear_modulus * PIPE.polar_moment_of_area


def _uniform_wall(ws: WaveString, per_metre: float, law=None) -> WaveString:
    """``ws`` with the wall normal torque ``per_metre`` [N m/m] along its single section."""
    n = sum(ws.cells)
    h = ws.sections[0].length / n
    wall = np.full(n + 1, per_metre * h)
    wall[0], wall[-1] = 0.0, 0.5 * per_metre * h
    return dataclasses.replace(ws, wall=tuple(wall), wall_law=law or CoulombLaw(1.0, 1.0))


def test_a_sticking_front_converges_to_the_quasi_static_closed_form():
    """A string lying on the wall (Coulomb, q = 16 N m/m, static = kinetic), its bit held,
    its top turned from rest at phi = 0.1 rad/s: the rotation reaches down to a front x_f
    below which the string sticks at the wall untwisted; above it T(x) = q (x_f - x), so the
    top angle phi t = q x_f^2 / (2 G I_p) and the top torque is sqrt(2 G I_p q phi t)
    (quasi-static: the front moves at x_f / 2t ~ 17 m/s << c = 3200 m/s, so the inertia
    corrections are ~1e-5). The lattice error is first order in the cell (the front is
    located to a cell): measured -1.42 %, -0.72 %, -0.36 % at 10, 5, 2.5 m; the test asks
    for the halving and 0.5 % at 2.5 m, and the stuck share of the contact nodes within two
    cells of the front's."""
    q, phi, t_end = 16.0, 0.1, 10.0
    exact = math.sqrt(2 * GJ * q * phi * t_end)
    errors = []
    for cell in (10.0, 5.0, 2.5):
        ws = _uniform_wall(WaveString((PIPE,), BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 1e9), phi, cell), q)
        run = ws.simulate(t_end, start="rest", record_step=ws.time_step)
        i = int(np.searchsorted(run.time, t_end)) - 1
        torque = math.sqrt(2 * GJ * q * phi * run.time[i])
        errors.append(run.top_torque[i] / torque - 1.0)
        front_share = 1.0 - torque / q / PIPE.length
        assert abs(run.wall_stuck[i] - front_share) <= 2.0 * cell / PIPE.length
    assert exact > 5000.0
    assert errors[0] < errors[1] < errors[2] < 0.0
    assert abs(errors[1] / errors[0] - 0.5) < 0.1 and abs(errors[2] / errors[1] - 0.5) < 0.1
    assert abs(errors[2]) < 5e-3


def test_stribeck_wall_front_follows_the_static_coefficient():
    """With a Stribeck wall law (mu_s = 1.5, mu_k = 1, reference speed 50 rad/s) the creeping
    string above the front slips at <= phi = 0.1 rad/s, so it carries mu ~ mu(0+) = mu_s (to
    1e-3): the closed form above with q = N r mu_s (N r = 16 N m/m). Compared as the mean
    of top torque / closed form over 8-10 s (the front advancing cell by cell makes a
    sawtooth); the error is first order in the cell: measured -0.96 % at 5 m, -0.49 % at
    2.5 m (Coulomb at mu_s: -0.93 %, -0.47 %)."""
    normal, phi = 16.0, 0.1
    law = StribeckLaw(1.5, 1.0, 1.0, 50.0)
    errors = []
    for cell in (5.0, 2.5):
        ws = WaveString((PIPE,), BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 1e9), phi, cell)
        run = _uniform_wall(ws, normal, law).simulate(10.0, start="rest")
        late = run.time > 8.0
        exact = np.sqrt(2 * GJ * normal * 1.5 * phi * run.time[late])
        errors.append(float(np.mean(run.top_torque[late] / exact)) - 1.0)
    assert errors[0] < errors[1] < 0.0
    assert abs(errors[1] / errors[0] - 0.5) < 0.1
    assert abs(errors[1]) < 6e-3


def test_a_negligible_wall_is_the_lattice_without_contact():
    """Wall torques of 1e-200 N m: every wave passes each node through the nodal path
    (W, T from the arriving waves, re-emitted), which is the plain transport to rounding."""
    ws = WaveString((PIPE,), BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 5000.0), 5.0, 10.0, bit_inertia=2.0)
    plain = ws.simulate(20.0)
    walled = _uniform_wall(ws, 1e-199).simulate(20.0)
    assert np.allclose(walled.bit_speed, plain.bit_speed, rtol=0, atol=1e-9 * np.max(np.abs(plain.bit_speed)))
    assert [(p.kind, p.outcome) for p in walled.phases] == [(p.kind, p.outcome) for p in plain.phases]


def test_zero_contact_friction_reproduces_the_distributed_run_exactly():
    """mu_c = 0 (or no survey) runs the wave string without a wall: bit for bit today's run."""
    base = ss.load_case("volve-f5").replace(model="distributed", duration=20.0, wob=3e5, bha="rigid")
    surveyed = ss.load_case("volve-f5-survey").replace(
        model="distributed", duration=20.0, wob=3e5, bha="rigid", contact_friction=0.0
    )
    assert build_model(surveyed).wave_string().wall is None
    a, b = build_model(base).simulate(), build_model(surveyed).simulate()
    for key in ("bit_speed", "top_torque", "bit_torque", "table_speed"):
        assert np.array_equal(getattr(a, key), getattr(b, key))
    assert build_model(surveyed.replace(contact_friction=0.25)).wave_string().wall is not None


def test_steady_rotation_carries_the_torque_and_drag_surface_torque():
    """Below the critical WOB the string turns steadily: the top torque settles at the bit's
    kinetic torque and damper plus every node's kinetic wall torque, i.e. the soft-string surface
    torque on bottom (stickslip well) less the table's half cell (carried by the drive).
    The wave string's wall torques are summed from the same T&D normal forces, so the sum
    matches to the T&D's discretisation error; the run's settled top torque to 0.1 % (residual oscillation after
    60 s, damped by the string's 5 % damping)."""
    from stickslip.config.well import rotating_normal_force, torque_and_drag

    case = ss.load_case("volve-f5-survey").replace(model="distributed", duration=60.0, wob=5e4, bha="rigid")
    ws = build_model(case).wave_string()
    wall = np.asarray(ws.wall)
    loads = torque_and_drag(case)
    surface = loads.cases["rotating on bottom"].surface_torque
    h = ws.sections[0].length / ws.cells[0]
    top_cell = rotating_normal_force(case, np.array([0.0, h, case.string.length]))[0]
    table_half = 0.5 * case.contact_friction * top_cell * ws.sections[0].outer_diameter / 2.0
    expected = ws.friction.kinetic_torque(1.0) + case.contact_friction * wall.sum()
    # the two sum T&D elements on different grids (the wave cells vs the halved T&D grid):
    # they differ by the T&D's own discretisation error (+-0.025 N m reported), so 1e-5
    assert expected == pytest.approx(surface - table_half, rel=1e-5)
    assert sum(ws.cells) > 300 and h == pytest.approx(10.0, rel=0.01)
    run = build_model(case).simulate()
    late = run.time > 50.0
    assert not np.any(run.stuck_series[late])
    bit_damper = ws.bit_damping * ws.rotary_speed  # the case's bit damper c_b phi
    assert np.mean(run.top_torque[late]) == pytest.approx(expected + bit_damper, rel=1e-3)


def test_wall_contact_refusals():
    ws = WaveString((PIPE,), BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 5000.0), 5.0, 10.0)
    n = sum(ws.cells) + 1
    with pytest.raises(InputError, match="one per node"):
        dataclasses.replace(ws, wall=(0.0, 1.0), wall_law=CoulombLaw(0.3, 0.3))
    with pytest.raises(InputError, match="carried by the drive"):
        dataclasses.replace(ws, wall=(1.0,) * n, wall_law=CoulombLaw(0.3, 0.3))
    with pytest.raises(InputError, match="mu_kinetic"):
        dataclasses.replace(ws, wall=(0.0,) + (1.0,) * (n - 1), wall_law=CoulombLaw(0.2, 0.3))
    with pytest.raises(InputError, match="finer cell"):  # a steep Stribeck drop against a light cell
        dataclasses.replace(ws, wall=(0.0,) + (1e6,) * (n - 1), wall_law=StribeckLaw(0.4, 0.2, 1.0, 0.01))


def test_compiled_wall_loop_equals_the_interpreted_source():
    """The wall step and the bit's wall share (Stribeck wall on a Stribeck bit with inertia,
    damped string) in the compiled loop give the interpreted Python source's numbers."""
    from stickslip.solvers import wave_steps

    law = FrictionLaw("stribeck", 0.8, 0.5, decay=1.0, reference_speed=2.0)
    short = Section("pipe", 300.0, 0.127, 0.1086)
    ws = WaveString((short,), BitFriction(law, 2000.0), 5.0, 10.0, bit_inertia=5.0, string_damping=2e-3)
    n = sum(ws.cells)
    wall = np.full(n + 1, 40.0)
    wall[0] = 0.0
    ws = dataclasses.replace(ws, wall=tuple(wall), wall_law=StribeckLaw(0.4, 0.25, 1.0, 1.0))
    compiled = ws.simulate(3.0)
    original = wave_steps.steps
    try:
        wave_steps.steps = wave_steps.interpreted_steps(law)
        interpreted = ws.simulate(3.0)
    finally:
        wave_steps.steps = original
    assert any(p.kind == "stick" for p in compiled.phases)
    assert 0.0 < np.max(compiled.wall_stuck) and np.min(compiled.wall_stuck) < 1.0  # the wall sticks too
    assert len(compiled.phases) == len(interpreted.phases)
    assert np.max(np.abs(compiled.bit_speed - interpreted.bit_speed)) < 1e-9
    assert np.max(np.abs(compiled.wall_stuck - interpreted.wall_stuck)) < 1e-12


def test_distributed_wall_contact_agrees_with_the_lumped_exact_solver():
    """Volve 15/9-F-5 in its hole, rigid BHA, 200 kN, 100 rpm: the distributed model at 2.5 m
    cells and the lumped exact many-contact solver at 40 elements (independent methods: the
    wave lattice with junction friction against exact affine phases with node events) find
    the same stick-slip with the lower string sticking at the wall. Measured: stick starts
    within 0.032 s and stick durations within 0.025 s over 36 s (the test runs 25 s); the lumped chain's own
    discretisation error there (40 -> 80 elements) is up to 0.043 s, and at 80 elements it
    is within 0.011 s of the 2.5 m distributed run, so the tolerance is 0.06 s (about
    1 % of the 5.3 s cycle)."""
    base = ss.load_case("volve-f5-survey").replace(duration=25.0, wob=2e5, bha="rigid")
    wave = build_model(base.replace(model="distributed", element_length=2.5)).simulate()
    chain = build_model(base.replace(model="lumped", elements=40)).simulate()
    a, b = stick_episodes(wave.phases), stick_episodes(chain.phases)
    assert len(a) == len(b) >= 5
    assert np.max(np.abs(a[:, 0] - b[:, 0])) < 0.06
    assert np.max(np.abs((a[:-1, 1] - a[:-1, 0]) - (b[:-1, 1] - b[:-1, 0]))) < 0.06
    assert 0.2 < np.max(wave.wall_stuck) < 1.0  # part of the string sticks at the wall
