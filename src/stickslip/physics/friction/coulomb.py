"""Coulomb friction: static and kinetic coefficients (Tang et al. 2017, Sec. 2).

The friction torque is mu * W_B * R_B_bar with R_B_bar = 2 R_B / 3; it resists the bit's
motion in either direction. While the bit is stuck it balances the applied torque up to
the static limit mu_s W_B R_B_bar (set-valued friction, true sticking).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ...errors import PhysicsWarning, friction_rise_note, require_nonnegative
from .base import StaticLimitLaw, register_friction_law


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


@dataclass(frozen=True)
class CoulombLaw(StaticLimitLaw):
    """The paper's law as a :class:`~stickslip.physics.friction.base.FrictionLaw`:
    mu(w) = mu_k while slipping, up to mu_s at rest (Tang et al. 2017, Eq. 2).

    With true sticking the dynamics are piecewise linear and solved exactly.

    Parameters
    ----------
    mu_static, mu_kinetic : float
        mu_s (limit at rest) and mu_k (slip value) [-], >= 0.
    regularisation : float
        eps [rad/s], >= 0; > 0 replaces the law by mu_k tanh(w / eps) (no sticking).
    """

    mu_static: float = 0.8
    mu_kinetic: float = 0.5
    regularisation: float = 0.0
    name = "coulomb"

    def __post_init__(self) -> None:
        self._validate()

    @property
    def piecewise_linear(self) -> bool:
        """True with true sticking: the exact linear solver applies."""
        return self.regularisation == 0.0

    def coefficient(self, speed):
        """mu_k [-] at any bit speed [rad/s] (array ok)."""
        w = np.abs(np.asarray(speed, dtype=float))
        return np.full_like(w, self.mu_kinetic) if w.ndim else self.mu_kinetic + 0.0 * w

    def slope(self, speed):
        """0 [s/rad] (array ok)."""
        w = np.abs(np.asarray(speed, dtype=float))
        return 0.0 * w


register_friction_law(
    "coulomb",
    CoulombLaw,
    [
        ("mu_static", None, 0.8, "static coefficient mu_s"),
        ("mu_kinetic", None, 0.5, "kinetic coefficient mu_k"),
        ("regularisation", "bit_speed", 0.0, "tanh regularisation eps; > 0: no true sticking"),
    ],
    description="Coulomb: mu_k while slipping, up to mu_s at rest (Tang et al. 2017)",
)
