"""Exponential Stribeck friction (Navarro-Lopez & Cortes 2007)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import require_positive
from .base import StaticLimitLaw, register_friction_law


@dataclass(frozen=True)
class StribeckLaw(StaticLimitLaw):
    """mu(w) = mu_k + (mu_s - mu_k) exp(-decay |w| / reference_speed), true sticking at mu_s.

    The exponential Stribeck decay of Navarro-Lopez & Cortes (2007), gamma_b = ``decay``,
    v_f = ``reference_speed``.

    Parameters
    ----------
    mu_static, mu_kinetic : float
        mu_s (limit at rest) and mu_k (high-speed value) [-], >= 0.
    decay : float
        Stribeck exponent gamma [-], > 0.
    reference_speed : float
        Speed scale v_f [rad/s], > 0.
    regularisation : float
        eps [rad/s], >= 0; > 0: the smooth mu(|w|) tanh(w / eps), no sticking.
    """

    mu_static: float = 0.8
    mu_kinetic: float = 0.5
    decay: float = 1.0
    reference_speed: float = 1.0
    regularisation: float = 0.0
    name = "stribeck"

    def __post_init__(self) -> None:
        self._validate()
        object.__setattr__(self, "decay", require_positive("friction.decay", self.decay))
        object.__setattr__(self, "reference_speed", require_positive("friction.reference_speed", self.reference_speed))

    def coefficient(self, speed):
        """mu(|w|) [-] at bit speed ``speed`` [rad/s] (array ok)."""
        w = np.abs(np.asarray(speed, dtype=float))
        drop = self.mu_static - self.mu_kinetic
        return self.mu_kinetic + drop * np.exp(-self.decay * w / self.reference_speed)

    def slope(self, speed):
        """d mu / d|w| [s/rad] (array ok)."""
        w = np.abs(np.asarray(speed, dtype=float))
        drop = self.mu_static - self.mu_kinetic
        rate = self.decay / self.reference_speed
        return -drop * rate * np.exp(-rate * w)


register_friction_law(
    "stribeck",
    StribeckLaw,
    [
        ("mu_static", None, 0.8, "static coefficient mu_s"),
        ("mu_kinetic", None, 0.5, "high-speed coefficient mu_k"),
        ("decay", None, 1.0, "Stribeck exponent gamma"),
        ("reference_speed", "bit_speed", 1.0, "Stribeck speed v_f"),
        ("regularisation", "bit_speed", 0.0, "tanh regularisation eps; > 0: no true sticking"),
    ],
    description="exponential Stribeck decay from mu_s to mu_k (Navarro-Lopez & Cortes 2007)",
)
