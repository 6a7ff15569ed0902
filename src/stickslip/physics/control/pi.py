"""PI speed controller of a top drive, with its own integrator state, and soft-torque tuning.

T_m = k_p (phi - w_t) + k_i z,  z' = phi - w_t  (z = int (phi - w_t) dt, the integral of
the speed error) [N m]; state-space form A_c = 0, B_c = 1, C = k_i, D = k_p
(:mod:`.base`). With a torque limit the integrator is kept from winding up by
back-calculation with the tracking time T_t = k_p / k_i = T_i by default (Astrom &
Hagglund 2006, Sec. 3.5).

Soft-torque tuning (Kyllingstad & Nessjoen 2009, SPE/IADC 119660; Dwars 2015, SPE/IADC
173037): k_p = Z = I_p sqrt(G rho), the characteristic impedance of the top section
[N m s/rad], and k_i = omega_s^2 J_t [N m/rad], omega_s the first natural frequency of
the string (:func:`soft_torque_gains`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import InputError, require_nonnegative
from .base import LinearController, StateSpace, check_limits, register_controller


def soft_torque_gains(impedance: float, frequency: float, inertia: float) -> tuple[float, float]:
    """(k_p, k_i) = (Z, omega_s^2 J_t) of soft-torque tuning (module doc).

    Parameters
    ----------
    impedance : float
        Characteristic impedance Z of the top section [N m s/rad].
    frequency : float
        First natural frequency omega_s of the string [rad/s].
    inertia : float
        Top-drive inertia J_t [kg m^2].
    """
    return impedance, frequency**2 * inertia


@dataclass(frozen=True)
class PISpeed(LinearController):
    """PI speed controller (module doc).

    Parameters
    ----------
    kp : float
        Proportional gain k_p [N m s/rad], >= 0.
    ki : float
        Integral gain k_i [N m/rad], >= 0.
    torque_limit : float, optional
        T_max [N m] > 0; None: unlimited.
    tracking_time : float, optional
        Back-calculation tracking time T_t [s] > 0; default k_p / k_i (or 1 s).
    """

    kp: float = 0.0
    ki: float = 0.0
    torque_limit: float | None = None
    tracking_time: float | None = None

    name = "pi"

    def __post_init__(self) -> None:
        kp = require_nonnegative("top.kp", self.kp)
        ki = require_nonnegative("top.ki", self.ki)
        object.__setattr__(self, "kp", kp)
        object.__setattr__(self, "ki", ki)
        default = kp / ki if kp > 0 and ki > 0 else 1.0
        limit, tracking = check_limits("top", self.torque_limit, self.tracking_time, default)
        object.__setattr__(self, "torque_limit", limit)
        object.__setattr__(self, "tracking_time", tracking)

    def state_space(self) -> StateSpace:
        return StateSpace(np.zeros((1, 1)), np.ones(1), np.array([self.ki]), self.kp, 0.0)

    def holding_state(self, torque: float) -> np.ndarray:
        """z = torque / k_i [rad]: the integral that delivers ``torque`` at zero error."""
        return np.array([torque / self.ki]) if self.ki else np.zeros(1)


def _from_top(top) -> PISpeed:
    if top.kp is None or top.ki is None:
        raise InputError("top.tuning", top.tuning, "soft-torque gains computed first (TopDrive.tuned)")
    return PISpeed(top.kp, top.ki, top.torque_limit, top.tracking_time)


register_controller("pi", _from_top)
