"""PID speed controller with a filtered derivative: the example of a controller with two
states, written as one file.

T_m = k_p e + k_i int e dt + k_d (d/dt) e_f, the derivative taken on the speed error
low-pass filtered with the time constant T_f, D(s) = k_d s / (1 + T_f s) (Astrom &
Hagglund 2006, *Advanced PID Control*, Sec. 3.3, eq. 3.14). With z_1 = int e dt and
z_2 the filtered error (z_2' = (e - z_2) / T_f), k_d s / (1 + T_f s) e = (k_d / T_f)(e - z_2),
so in the state-space form of :mod:`.base`::

    A_c = [[0, 0], [0, -1/T_f]],  B_c = [1, 1/T_f],  C = [k_i, -k_d/T_f],  D = k_p + k_d/T_f

Anti-windup by back-calculation on the integrator only, L = [1 / (k_i T_t), 0], with
T_t = sqrt(T_i T_d) = sqrt(k_d / k_i) by default (Astrom & Hagglund 2006, Sec. 3.5).
Pass it to a drive as ``TopDrive(inertia=..., damping=..., controller=PIDSpeed(...))``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import require_nonnegative, require_positive
from .base import LinearController, StateSpace, check_limits


@dataclass(frozen=True)
class PIDSpeed(LinearController):
    """PID speed controller with a filtered derivative (module doc).

    Parameters
    ----------
    kp : float
        Proportional gain k_p [N m s/rad], >= 0.
    ki : float
        Integral gain k_i [N m/rad], > 0.
    kd : float
        Derivative gain k_d [N m s^2/rad], >= 0.
    filter_time : float
        Derivative filter time constant T_f [s], > 0.
    torque_limit : float, optional
        T_max [N m] > 0; None: unlimited.
    tracking_time : float, optional
        Back-calculation tracking time T_t [s] > 0; default sqrt(k_d / k_i) (or k_p / k_i
        without a derivative).
    """

    kp: float = 0.0
    ki: float = 1.0
    kd: float = 0.0
    filter_time: float = 0.01
    torque_limit: float | None = None
    tracking_time: float | None = None

    name = "pid"

    def __post_init__(self) -> None:
        setf = object.__setattr__
        setf(self, "kp", require_nonnegative("top.kp", self.kp))
        setf(self, "ki", require_positive("top.ki", self.ki))
        setf(self, "kd", require_nonnegative("top.kd", self.kd))
        setf(self, "filter_time", require_positive("top.filter_time", self.filter_time))
        default = math.sqrt(self.kd / self.ki) if self.kd > 0 else (self.kp / self.ki if self.kp > 0 else 1.0)
        limit, tracking = check_limits("top", self.torque_limit, self.tracking_time, default)
        setf(self, "torque_limit", limit)
        setf(self, "tracking_time", tracking)

    def state_space(self) -> StateSpace:
        rate = 1.0 / self.filter_time
        return StateSpace(
            np.array([[0.0, 0.0], [0.0, -rate]]),
            np.array([1.0, rate]),
            np.array([self.ki, -self.kd * rate]),
            self.kp + self.kd * rate,
            0.0,
        )

    def tracking_gain(self) -> np.ndarray:
        """L = [1 / (k_i T_t), 0]: back-calculation on the integrator only (module doc)."""
        return np.array([1.0 / (self.ki * self.tracking_time), 0.0])

    def holding_state(self, torque: float) -> np.ndarray:
        """z = [torque / k_i, 0]: the integral delivers the torque, the filter at rest."""
        return np.array([torque / self.ki, 0.0])
