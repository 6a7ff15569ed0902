"""Constant motor torque on the table inertia: J_t w_t' = T_m - c_t w_t - T_string
(Navarro-Lopez & Cortes 2007, J. Sound Vib. 307, 152-171). No controller state."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import require_finite
from .base import LinearController, StateSpace, check_limits, register_controller


@dataclass(frozen=True)
class ConstantTorque(LinearController):
    """T_m = torque [N m], clipped to |T_m| <= torque_limit [N m] if one is given."""

    torque: float = 0.0
    torque_limit: float | None = None
    tracking_time: float | None = None

    name = "motor"

    def __post_init__(self) -> None:
        object.__setattr__(self, "torque", require_finite("top.torque", self.torque))
        limit, tracking = check_limits("top", self.torque_limit, self.tracking_time, 1.0)
        object.__setattr__(self, "torque_limit", limit)
        object.__setattr__(self, "tracking_time", tracking)

    def state_space(self) -> StateSpace:
        return StateSpace(np.zeros((0, 0)), np.zeros(0), np.zeros(0), 0.0, self.torque)


register_controller("motor", lambda top: ConstantTorque(top.torque, top.torque_limit, top.tracking_time))
