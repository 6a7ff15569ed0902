"""Distributed string (method of characteristics): wave travel, reflections, convergence."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from stickslip.config.casefile import load_case
from stickslip.models import build_model
from stickslip.physics.friction import FrictionLaw
from stickslip.physics.geometry import Section
from stickslip.physics.topdrive import TopDrive
from stickslip.solvers.characteristics import WaveString
from stickslip.solvers.events import BitFriction

PIPE = Section("pipe", 3000.0, 0.127, 0.1086)
C = math.sqrt(PIPE.shear_modulus / PIPE.density)
Z = PIPE.polar_moment_of_area * math.sqrt(PIPE.shear_modulus * PIPE.density)


def _free(normal_torque=0.0, mu=(0.8, 0.5)):
    return BitFriction(FrictionLaw("coulomb", *mu), normal_torque)


def test_torque_step_reaches_free_bit_after_L_over_c_and_doubles_the_speed():
    """Massless motor torque step T at the top: the wave W = T/Z reaches the free end at
    t = L/c, where the speed doubles (torque reflection -1); back at the top after 2L/c the
    table speed goes from T/Z to 3T/Z (d'Alembert solution of the wave equation)."""
    T = 1000.0
    ws = WaveString((PIPE,), _free(), 0.0, 10.0, TopDrive("motor", 0.0, 0.0, T))
    run = ws.simulate(2.5 * PIPE.length / C, start="rest", record_step=ws.time_step)
    t, bit, top = run.time, run.bit_speed, run.table_speed
    arrival = PIPE.length / C
    assert np.all(bit[t < arrival - 1.5 * ws.time_step] == 0.0)
    assert np.allclose(
        bit[(t > arrival + 1.5 * ws.time_step) & (t < 3 * arrival - 1.5 * ws.time_step)], 2 * T / Z, rtol=1e-12
    )
    assert np.allclose(top[t < 2 * arrival - 1.5 * ws.time_step], T / Z, rtol=1e-12)
    assert np.allclose(top[(t > 2 * arrival + 1.5 * ws.time_step)], 3 * T / Z, rtol=1e-12)


def test_torque_doubles_at_a_stuck_bit():
    """At a fixed (stuck) end the torque wave reflects with +1: the bit torque is 2T."""
    T = 1000.0
    ws = WaveString((PIPE,), _free(1e9), 0.0, 10.0, TopDrive("motor", 0.0, 0.0, T))
    run = ws.simulate(1.5 * PIPE.length / C, start="rest", record_step=ws.time_step)
    after = run.time > PIPE.length / C + 1.5 * ws.time_step
    assert np.allclose(run.bit_torque[after], 2 * T, rtol=1e-12)
    assert np.all(run.bit_speed == 0.0)


def test_impedance_change_transmits_as_theory_says():
    """Pipe into collars: transmitted torque 2 Z_2 / (Z_1 + Z_2) of the incident wave, so
    the free bit first moves at 4 T / (Z_1 + Z_2)."""
    collar = Section("collar", 600.0, 0.1651, 0.0572)
    Z2 = collar.polar_moment_of_area * math.sqrt(collar.shear_modulus * collar.density)
    T = 1000.0
    ws = WaveString((PIPE, collar), _free(), 0.0, 10.0, TopDrive("motor", 0.0, 0.0, T))
    run = ws.simulate((PIPE.length + collar.length) / C * 1.2, start="rest", record_step=ws.time_step)
    arrival = (PIPE.length + collar.length) / C
    window = (run.time > arrival + 1.5 * ws.time_step) & (run.time < arrival + 0.1)
    # torque transmission 2 Z2 / (Z1 + Z2): the collar wave carries 2 Z2 T / (Z1 + Z2) and
    # speed 2 T / (Z1 + Z2); the free end doubles the speed
    transmitted_speed = 2 * T / (Z + Z2)
    assert np.allclose(run.bit_speed[window], 2 * transmitted_speed, rtol=1e-12)


def test_exact_on_the_lattice_when_lengths_are_whole_cells():
    """Table 1 string (2800 m + 200 m) at 10 m and 5 m cells with a massless Coulomb bit on
    the lossless string: identical events (the transport is exact and the massless bit
    algebraic)."""
    case = load_case("tang2017")

    def run(cell):
        ws = build_model(case.replace(model="distributed", element_length=cell)).wave_string()
        return dataclasses.replace(ws, bit_inertia=0.0, string_damping=0.0).simulate(30.0)

    runs = [run(cell) for cell in (10.0, 5.0)]
    a = [ph.end for ph in runs[0].phases[:-1]]
    b = [ph.end for ph in runs[1].phases[:-1]]
    assert len(a) == len(b) and np.allclose(a, b, rtol=0, atol=1e-9)


def test_the_bit_body_on_a_damped_string_converges():
    """The default discretised BHA carries the bit body (0.362 kg m^2 for the 108 mm bit),
    integrated in sub-steps, on a string with Kelvin-Voigt damping beta = 1e-3 s (5 % at
    100 rad/s): no longer exact on the lattice, but the stick/slip events converge as the
    cell shrinks (measured largest differences from 0.625 m cells: 0.64, 0.37, 0.40 and
    0.05 ms at 10, 5, 2.5 and 1.25 m). Allowed here: 1 ms from the 1.25 m cells. (On the
    lossless string the bit body's high-frequency ringing never dies, and the events jump
    once the cells resolve it: the singular limit.)"""
    case = load_case("tang2017").replace(model="distributed")
    events = {}
    for cell in (10.0, 5.0, 2.5, 1.25):
        ws = build_model(case.replace(element_length=cell)).wave_string()
        run = dataclasses.replace(ws, string_damping=1e-3).simulate(15.0)
        events[cell] = np.array([ph.end for ph in run.phases[:-1]])
    assert all(len(events[c]) == 6 for c in events)
    errors = [np.max(np.abs(events[c] - events[1.25])) for c in (10.0, 5.0, 2.5)]
    assert max(errors) < 1e-3


def test_period_and_peak_converge_when_cells_do_not_fit():
    """Sections of 2793.75 m and 206.25 m: whole numbers of 1.25 m cells (the reference)
    but not of 40, 10 or 2.5 m cells, which round each section by up to half a cell. The
    error of the stick-slip period and peak then follows the length rounding dL (about
    1.4e-3 s per metre here) and vanishes with it: the scheme has no other error of that
    size (rigid BHA on a trapezoidal bit, second order in dt: the 1.25 m reference and 0.625 m
    cells, both fitting, differ by 7e-7 s in period and 2e-6 rad/s in peak, measured)."""
    from stickslip.physics.geometry import DrillString

    case = load_case(
        "tang2017", ["friction.law=stribeck", "friction.reference_speed=2", "model.bha=rigid", "model.kind=distributed"]
    )
    pipe = Section("pipe", 2793.75, 0.127, 0.1086)
    collars = Section("collars", 206.25, 0.1651, 0.0572, bha=True)
    case = case.replace(string=DrillString((pipe, collars)))

    def outcome(cell):
        # the solver's own convergence: the last break-away-to-break-away interval of the run
        # (a 40 s run is too short for the outcome rule to confirm the cycle's recurrence)
        model = build_model(case.replace(element_length=cell))
        run = model.simulate(40.0)
        breaks = [ph.end for ph in run.phases if ph.kind == "stick" and ph.outcome == "break-away"]
        s = model.summary(run)
        return breaks[-1] - breaks[-2], s.max_bit_speed, abs(model.wave_string().length_errors[0])

    ref_period, ref_peak, ref_dl = outcome(1.25)
    assert ref_dl < 1e-9
    for cell in (40.0, 10.0, 2.5):
        period, peak, dl = outcome(cell)
        assert 0.0 < dl <= cell / 2 + 1e-9
        assert abs(period - ref_period) < 3e-3 * dl
        assert abs(peak - ref_peak) < 3e-2 * dl


def test_distributed_matches_a_fine_lumped_chain():
    """Independent methods on one string: the rigid-BHA distributed model (5 m cells) and
    lumped chains of 60 and 120 elements, Stribeck bit. The first stick/slip events
    (3.847, 5.222, 9.122, 10.768 s) and the first-cycle peak bit speed (26.92 rad/s) agree,
    the chain converging towards the wave model as it is refined. (Later cycles are
    irregular -- the string has many modes -- so mean periods are not compared.)"""
    # both models lossless along the string (the wave model has no string damping)
    case = load_case(
        "tang2017",
        ["friction.law=stribeck", "friction.reference_speed=2", "model.bha=rigid", "damping.string_ratio=0"],
    )
    out = {}
    for label, kind, extra in (
        ("wave", "distributed", {"element_length": 5.0}),
        ("60", "lumped", {"elements": 60}),
        ("120", "lumped", {"elements": 120}),
    ):
        run = build_model(case.replace(model=kind, **extra)).simulate(12.0)
        events = np.array([ph.end for ph in run.phases if ph.end - ph.start > 0][:4])
        peak = run.sample(np.linspace(0.0, events[2], 20001))["bit_speed"].max()
        out[label] = (events, peak)
    wave_events, wave_peak = out["wave"]
    for label, tol in (("60", 1e-2), ("120", 5e-3)):
        events, peak = out[label]
        assert np.allclose(events, wave_events, rtol=0, atol=tol)
        assert peak == pytest.approx(wave_peak, rel=1e-3)
    assert np.max(np.abs(out["120"][0] - wave_events)) < np.max(np.abs(out["60"][0] - wave_events))
