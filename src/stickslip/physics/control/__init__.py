"""Top-drive controllers: a protocol with a registry, one file per controller.

``speed`` (:mod:`.speed`, prescribed table speed), ``motor`` (:mod:`.motor`, constant
torque), ``pi`` (:mod:`.pi`, PI speed controller with soft-torque tuning), and
:class:`~.pid.PIDSpeed` (:mod:`.pid`, two states, passed as an object); the protocol,
the state-space form, saturation and anti-windup are in :mod:`.base`.
"""

from .base import (
    Controller,
    LinearController,
    StateSpace,
    commanded_torque,
    controller_factory,
    controller_names,
    holding_state,
    motor_torque,
    register_controller,
    state_size,
    tracking_gain,
)
from .motor import ConstantTorque
from .pi import PISpeed, soft_torque_gains
from .pid import PIDSpeed
from .speed import PrescribedSpeed

__all__ = [
    "ConstantTorque",
    "Controller",
    "LinearController",
    "PIDSpeed",
    "PISpeed",
    "PrescribedSpeed",
    "StateSpace",
    "commanded_torque",
    "controller_factory",
    "controller_names",
    "holding_state",
    "motor_torque",
    "register_controller",
    "soft_torque_gains",
    "state_size",
    "tracking_gain",
]
