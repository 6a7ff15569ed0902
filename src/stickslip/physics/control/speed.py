"""Prescribed table speed: the table turns at the set point phi whatever the load (Tang
et al. 2017), an infinitely stiff drive with no state and no table degree of freedom."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import LinearController, StateSpace, register_controller


@dataclass(frozen=True)
class PrescribedSpeed(LinearController):
    """w_t = phi; no controller state, no torque limit (it would not be a prescribed speed)."""

    name = "speed"
    kinematic = True
    torque_limit = None
    tracking_time = None

    def state_space(self) -> StateSpace:
        return StateSpace(np.zeros((0, 0)), np.zeros(0), np.zeros(0))


register_controller("speed", lambda top: PrescribedSpeed())
