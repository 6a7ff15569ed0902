"""Ritto-type smooth bit-rock friction (Ritto, Soize & Sampaio 2009).

The bit torque as published, per unit weight on bit::

    T_bit(w) = W_B a (tanh(alpha1 w) + alpha2 w / (1 + alpha3 w^2))

(Ritto, Soize & Sampaio 2009, Int. J. Non-Linear Mech. 44, 865-876, the bit-rock
interaction torque; the values a = 0.024 m, alpha1 = 1.91 s/rad, alpha2 = 8.5 s/rad,
alpha3 = 5.47 s^2/rad^2 are those of issue #9). The torque rises steeply from zero
(slope W_B a (alpha1 + alpha2) at rest), peaks just above w = 1 / sqrt(alpha3), where the
hump term peaks (0.54 rad/s for the values above), and weakens towards W_B a at high speed.

The torque arm a [m] is turned into the solvers' coefficient against the normal torque
W_B R_B_bar: mu(w) = (a / R_B_bar) (tanh(alpha1 |w|) + alpha2 |w| / (1 + alpha3 w^2)), so
the law is built knowing R_B_bar = 2 R_B / 3 [m] (the registry's context value
``equivalent_radius``); then mu(w) W_B R_B_bar is the published torque.

The law is smooth through zero (T_bit(0) = 0, no static limit): the bit never truly
sticks, and every solver runs it on its integrated path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import require_nonnegative, require_positive
from .base import register_friction_law


@dataclass(frozen=True)
class RittoFriction:
    """Ritto-type smooth friction torque per WOB (module doc).

    Parameters
    ----------
    equivalent_radius : float
        R_B_bar = 2 R_B / 3 [m], > 0: the radius of the solvers' normal torque W_B R_B_bar.
    torque_arm : float
        a [m], >= 0: the high-speed torque per unit WOB (0.024 m in issue #9).
    alpha1 : float
        Rate of the tanh rise [s/rad], > 0 (1.91).
    alpha2 : float
        Weight of the velocity-weakening hump [s/rad], >= 0 (8.5).
    alpha3 : float
        Decay of the hump [s^2/rad^2], >= 0 (5.47).

    Notes
    -----
    Eq. of the bit-rock torque in Ritto, Soize & Sampaio (2009), "Non-linear dynamics of
    a drill-string with uncertain model of the bit-rock interaction", Int. J. Non-Linear
    Mech. 44(8), 865-876.
    """

    equivalent_radius: float
    torque_arm: float = 0.024
    alpha1: float = 1.91
    alpha2: float = 8.5
    alpha3: float = 5.47
    name = "ritto"

    def __post_init__(self) -> None:
        setf = object.__setattr__
        setf(self, "equivalent_radius", require_positive("friction.equivalent_radius", self.equivalent_radius))
        setf(self, "torque_arm", require_nonnegative("friction.torque_arm", self.torque_arm))
        setf(self, "alpha1", require_positive("friction.alpha1", self.alpha1))
        setf(self, "alpha2", require_nonnegative("friction.alpha2", self.alpha2))
        setf(self, "alpha3", require_nonnegative("friction.alpha3", self.alpha3))

    @property
    def scale(self) -> float:
        """a / R_B_bar [-]: the coefficient's high-speed limit."""
        return self.torque_arm / self.equivalent_radius

    @property
    def mu_static(self) -> float:
        """0 [-]: no static limit (smooth through zero)."""
        return 0.0

    @property
    def mu_kinetic(self) -> float:
        """a / R_B_bar [-], the limit of mu(|w|) at high speed."""
        return self.scale

    @property
    def sticks(self) -> bool:
        """False: smooth through zero, no true sticking."""
        return False

    @property
    def piecewise_linear(self) -> bool:
        return False

    def _shape(self, w):
        """tanh(alpha1 w) + alpha2 w / (1 + alpha3 w^2) [-] (odd in w)."""
        return np.tanh(self.alpha1 * w) + self.alpha2 * w / (1.0 + self.alpha3 * w**2)

    def _shape_slope(self, w):
        """d shape / dw [s/rad] (even in w)."""
        w2 = self.alpha3 * w**2
        return self.alpha1 / np.cosh(self.alpha1 * w) ** 2 + self.alpha2 * (1.0 - w2) / (1.0 + w2) ** 2

    def coefficient(self, speed):
        """mu(|w|) = (a / R_B_bar) shape(|w|) [-] at bit speed ``speed`` [rad/s] (array ok)."""
        return self.scale * self._shape(np.abs(np.asarray(speed, dtype=float)))

    def slope(self, speed):
        """d mu / d|w| [s/rad] (array ok)."""
        return self.scale * self._shape_slope(np.abs(np.asarray(speed, dtype=float)))

    def torque(self, speed, normal_torque: float):
        """Signed torque W_B a shape(w) [N m] for the normal torque W_B R_B_bar [N m]."""
        return normal_torque * self.scale * self._shape(np.asarray(speed, dtype=float))

    def torque_slope(self, speed, normal_torque: float):
        """d torque / d w [N m s/rad]."""
        return normal_torque * self.scale * self._shape_slope(np.asarray(speed, dtype=float))


register_friction_law(
    "ritto",
    RittoFriction,
    [
        ("torque_arm", "length", 0.024, "torque per unit WOB at high speed, a"),
        ("alpha1", "inverse_bit_speed", 1.91, "rate of the tanh rise"),
        ("alpha2", "inverse_bit_speed", 8.5, "weight of the weakening hump"),
        ("alpha3", "inverse_bit_speed_squared", 5.47, "decay of the weakening hump"),
    ],
    context=("equivalent_radius",),
    description="smooth bit-rock torque W a (tanh(a1 w) + a2 w / (1 + a3 w^2)) (Ritto et al. 2009)",
)
