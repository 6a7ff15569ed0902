"""Top-drive controllers (physics/control): state-space form, registry, validation,
release (holding) state, and the PI with its own integrator against the folded form."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from stickslip.errors import InputError
from stickslip.physics.control import (
    ConstantTorque,
    LinearController,
    PISpeed,
    StateSpace,
    controller_names,
    holding_state,
    motor_torque,
    register_controller,
)
from stickslip.physics.friction import FrictionLaw
from stickslip.physics.topdrive import TopDrive
from stickslip.solvers.events import BitFriction, simulate_chain
from stickslip.systems.chain import Chain, release_state


def test_built_in_controllers_are_registered_and_built_from_the_top_drive():
    assert {"speed", "motor", "pi"} <= set(controller_names())
    assert TopDrive().control.kinematic
    assert TopDrive("motor", 900.0, 40.0, 9000.0).control == ConstantTorque(9000.0)
    pi = TopDrive("pi", 900.0, 10.0, 0.0, 400.0, 900.0, torque_limit=2e4).control
    assert pi == PISpeed(400.0, 900.0, 2e4, 400.0 / 900.0)  # T_t defaults to T_i = kp / ki


def test_pi_state_space_and_saturation():
    """T_m = kp e + ki z, clipped to +-T_max (definition, physics/control/base.py)."""
    pi = PISpeed(400.0, 900.0, torque_limit=1e4)
    ss = pi.state_space()
    assert (ss.A.tolist(), ss.B.tolist(), ss.C.tolist(), ss.D) == ([[0.0]], [1.0], [900.0], 400.0)
    z = np.array([[5.0, 20.0, -20.0]])
    e = np.array([1.0, 1.0, 1.0])
    assert motor_torque(pi, z, e).tolist() == [4900.0, 1e4, -1e4]


@pytest.mark.parametrize(
    ("top", "field"),
    [
        (lambda: TopDrive("pi", 900.0, 0.0, 0.0, 400.0, 900.0, torque_limit=-1.0), "top.torque_limit"),
        (lambda: TopDrive("pi", 900.0, 0.0, 0.0, 400.0, 900.0, "", 1e4, 0.0), "top.tracking_time"),
        (lambda: TopDrive("speed", torque_limit=1e4), "top.torque_limit"),
        (lambda: TopDrive("motor", 900.0, 0.0, 1e4, torque_limit="20 kN*m"), "top.torque_limit"),
        (lambda: TopDrive("pid"), "top.kind"),
    ],
)
def test_bad_controller_input_names_the_field(top, field):
    with pytest.raises(InputError, match=field.replace(".", r"\.")):
        top()


def test_holding_state_delivers_the_torque_at_zero_error():
    """A PI holds T with z = T / k_i (exact); a generic controller by least squares."""
    assert holding_state(PISpeed(400.0, 900.0), 9000.0).tolist() == [10.0]

    @dataclass(frozen=True)
    class Lagged(LinearController):  # a PI with a first-order lag on the integral: z2' = (z1 - z2) / tau
        name = "lagged"

        def state_space(self):
            return StateSpace(np.array([[0.0, 0.0], [2.0, -2.0]]), np.array([1.0, 0.0]), np.array([0.0, 900.0]), 400.0)

    z = holding_state(Lagged(), 9000.0)
    ss = Lagged().state_space()
    assert np.allclose(ss.A @ z, 0.0, atol=1e-12) and float(ss.C @ z) == pytest.approx(9000.0, rel=1e-14)


def test_a_user_controller_is_one_class_and_one_registration():
    """A proportional-only speed controller registered under a new name runs through the
    exact chain solver (no controller state, T_m = kp e)."""

    @dataclass(frozen=True)
    class Proportional(LinearController):
        kp: float = 0.0
        torque_limit: float | None = None
        tracking_time: float | None = None
        name = "p-only"

        def state_space(self):
            return StateSpace(np.zeros((0, 0)), np.zeros(0), np.zeros(0), self.kp, 0.0)

    register_controller("p-only", lambda top: Proportional(top.kp or 0.0))
    top = TopDrive("p-only", 900.0, 10.0, kp=5000.0)
    chain = Chain((300.0,), (900.0,), (0.0,), (30.0,), top, rotary_speed=2.0)
    assert chain.state_size == 4
    friction = BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 1.2e4)
    run = simulate_chain(chain, friction, 20.0, release_state(chain, friction.break_away_torque))
    assert run.phases and run.phases[-1].end == 20.0
    # the same controller passed as an object
    assert TopDrive(inertia=900.0, controller=Proportional(5000.0)).kind == "p-only"


PI3 = Chain(
    (300.0, 150.0, 80.0),
    (900.0, 1200.0, 1500.0),
    (20.0, 10.0, 5.0),
    (0.0, 0.0, 30.0),
    TopDrive("pi", 900.0, 10.0, 0.0, 400.0, 900.0),
    rotary_speed=6.0,
)


def test_pi_with_its_own_integrator_reproduces_the_folded_form():
    """Event times of a 3-node PI chain with Coulomb friction (40 s from release) as
    computed at commit 3078044, where the PI integral was folded into the table angle
    (x_t = -int e): the same ODE with one redundant state (x_t + z constant), so the
    times agree to round-off of the modal decomposition (measured 3e-13 s; 1e-11 s
    allowed)."""
    folded = [
        7.26251357173019,
        8.833842963255492,
        16.122476081566656,
        18.64161727028143,
        25.855260708776363,
        28.402207540406916,
        35.562088497663126,
        37.63009245689483,
        40.0,
    ]
    friction = BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 1.2e4)
    run = simulate_chain(PI3, friction, 40.0, release_state(PI3, friction.break_away_torque))
    assert [ph.kind for ph in run.phases] == ["slip", "stick"] * 4 + ["slip"]
    assert np.allclose([ph.end for ph in run.phases], folded, rtol=0, atol=1e-11)


def test_release_state_holds_the_torque_with_the_integrator():
    """At release the table turns at phi at rest (w_t' = 0), the integrator holds the
    break-away torque plus the table damping's (z = (T_s + c_t phi) / k_i, z' = 0), and
    the string torque is uniform (every spring carries T_s)."""
    friction = BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 1.2e4)
    y = release_state(PI3, friction.break_away_torque)
    m = PI3.size
    assert y.shape == (2 * m + 1,)
    assert y[2 * m] == (friction.break_away_torque + 10.0 * 6.0) / 900.0
    A, b = PI3.matrices("stick")
    rate = A @ y + b
    assert abs(rate[m]) < 1e-12 and rate[2 * m] == 0.0
    row, const = PI3.reaction()
    assert row @ y + const == pytest.approx(friction.break_away_torque, rel=1e-13)


def test_a_chain_state_without_controller_states_is_completed():
    """A 2 m state (the layout before controller states) gets z = -x_t for a PI."""
    y = PI3.full_state(np.arange(8.0) + 1.0)
    assert y.tolist() == [1, 2, 3, 4, 5, 6, 7, 8, -1]


def test_pid_without_derivative_is_the_pi_and_its_filter_stays_at_rest():
    """PIDSpeed(kd = 0) has a second (filter) state with no output weight: the same loop
    as the PI, so event times agree to round-off (1e-11 s), limited or not (the default
    tracking times and the integrator-only back-calculation coincide)."""
    from stickslip.physics.control import PIDSpeed

    friction = BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 1.2e4)
    for limit in (None, 9700.0):
        ends = []
        for top in (
            TopDrive("pi", 900.0, 10.0, 0.0, 400.0, 900.0, torque_limit=limit),
            TopDrive(inertia=900.0, damping=10.0, controller=PIDSpeed(400.0, 900.0, 0.0, 0.05, torque_limit=limit)),
        ):
            chain = Chain(PI3.inertias, PI3.stiffnesses, PI3.spring_damping, PI3.node_damping, top, 6.0)
            run = simulate_chain(chain, friction, 40.0, release_state(chain, friction.break_away_torque))
            ends.append(([(ph.kind, ph.outcome) for ph in run.phases[:-1]], [ph.end for ph in run.phases]))
        # (the last phase may read 'settles' for one, 'horizon' for the other: the settling
        # proof bounds the modal amplitudes, and the PID has one more mode)
        assert ends[0][0] == ends[1][0]
        assert np.allclose(ends[0][1], ends[1][1], rtol=0, atol=1e-11)


def test_pid_with_derivative_holds_the_release_torque_and_respects_its_limit():
    from stickslip.physics.control import PIDSpeed

    friction = BitFriction(FrictionLaw("coulomb", 0.8, 0.5), 1.2e4)
    pid = PIDSpeed(400.0, 900.0, 50.0, 0.05, torque_limit=9700.0)
    chain = Chain(
        PI3.inertias,
        PI3.stiffnesses,
        PI3.spring_damping,
        PI3.node_damping,
        TopDrive("pid", 900.0, 10.0, controller=pid),
        6.0,
    )
    y = release_state(chain, friction.break_away_torque)
    assert chain.state_size == 2 * chain.size + 2
    A, b = chain.matrices("stick")
    assert np.allclose((A @ y + b)[chain.size :], 0.0, atol=1e-12)  # table and controller at rest
    run = simulate_chain(chain, friction, 40.0, y)
    torque = run.motor_torque(np.linspace(0.0, 40.0, 40001))
    assert np.max(np.abs(torque)) <= 9700.0 and np.max(torque) == 9700.0
