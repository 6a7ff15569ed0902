"""Bit friction: Coulomb law with static and kinetic coefficients (Tang et al. 2017, Sec. 2).

The friction torque is mu * W_B * R_B_bar with R_B_bar = 2 R_B / 3; it resists the bit's
motion in either direction. While the bit is stuck it balances the applied torque up to
the static limit mu_s W_B R_B_bar (set-valued friction, true sticking).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

from .errors import PhysicsWarning, friction_rise_note, require_nonnegative


@dataclass(frozen=True)
class CoulombFriction:
    """Static/kinetic Coulomb friction.

    Parameters
    ----------
    mu_static : float
        Static coefficient mu_s [-], >= 0.
    mu_kinetic : float
        Kinetic coefficient mu_k [-], >= 0. mu_k > mu_s is allowed with a warning.
    """

    mu_static: float
    mu_kinetic: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "mu_static", require_nonnegative("mu_static", self.mu_static))
        object.__setattr__(self, "mu_kinetic", require_nonnegative("mu_kinetic", self.mu_kinetic))
        if self.mu_kinetic > self.mu_static:
            warnings.warn(friction_rise_note(self.mu_static, self.mu_kinetic), PhysicsWarning, stacklevel=3)

    def static_torque(self, wob: float, equivalent_radius: float) -> float:
        """Static (break-away) limit mu_s W_B R_B_bar [N m]."""
        return self.mu_static * wob * equivalent_radius

    def kinetic_torque(self, wob: float, equivalent_radius: float) -> float:
        """Kinetic friction torque mu_k W_B R_B_bar [N m], opposing the bit speed."""
        return self.mu_kinetic * wob * equivalent_radius
