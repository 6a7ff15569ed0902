"""Bit friction: Coulomb law with static and kinetic coefficients (Tang et al. 2017, Sec. 2).

The friction torque is mu * W_B * R_B_bar with R_B_bar = 2 R_B / 3; it resists the bit's
motion in either direction. While the bit is stuck it balances the applied torque up to
the static limit mu_s W_B R_B_bar (set-valued friction, true sticking).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, PhysicsWarning, friction_rise_note, require_nonnegative, require_positive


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


FRICTION_LAWS = ("coulomb", "stribeck", "tanh")


@dataclass(frozen=True)
class FrictionLaw:
    """Speed-dependent bit friction coefficient with a static limit (true sticking).

    While slipping at speed w the friction torque is ``mu(|w|) W_B R_B_bar``, opposing w:

    ``coulomb``
        mu(w) = mu_k (the paper's law; piecewise linear dynamics, solved exactly).
    ``stribeck``
        mu(w) = mu_k + (mu_s - mu_k) exp(-decay |w| / reference_speed), the exponential
        Stribeck decay of Navarro-Lopez & Cortes (2007), gamma_b = ``decay``, v_f =
        ``reference_speed``.
    ``tanh``
        mu(w) = mu_k + (mu_s - mu_k) (1 - tanh(|w| / reference_speed)): a smooth
        velocity-weakening curve of the kind fitted to field torque-speed data.

    A bit at rest holds any torque up to mu_s W_B R_B_bar (set-valued friction) and breaks
    away on the reaction torque. With ``regularisation`` eps > 0 [rad/s] the law is
    replaced by the smooth ``mu(|w|) tanh(w / eps)`` with no sticking at all (the
    approximation used by most public codes); its error against true sticking is
    measured in the tests and the README.

    Parameters
    ----------
    name : str
        ``coulomb``, ``stribeck`` or ``tanh``.
    mu_static, mu_kinetic : float
        mu_s (limit at rest) and mu_k (high-speed value) [-], >= 0.
    decay : float
        Stribeck exponent gamma [-], > 0 (``stribeck`` only).
    reference_speed : float
        Speed scale v_f [rad/s], > 0 (``stribeck``, ``tanh``).
    regularisation : float
        eps [rad/s], >= 0; 0 (default) means true set-valued sticking.
    """

    name: str = "coulomb"
    mu_static: float = 0.8
    mu_kinetic: float = 0.5
    decay: float = 1.0
    reference_speed: float = 1.0
    regularisation: float = 0.0

    def __post_init__(self) -> None:
        setf = object.__setattr__
        name = str(self.name).strip().lower()
        if name not in FRICTION_LAWS:
            raise InputError("friction.law", self.name, "one of " + ", ".join(FRICTION_LAWS))
        setf(self, "name", name)
        setf(self, "mu_static", require_nonnegative("mu_static", self.mu_static))
        setf(self, "mu_kinetic", require_nonnegative("mu_kinetic", self.mu_kinetic))
        setf(self, "decay", require_positive("friction.decay", self.decay))
        setf(self, "reference_speed", require_positive("friction.reference_speed", self.reference_speed))
        setf(self, "regularisation", require_nonnegative("friction.regularisation", self.regularisation))

    @property
    def piecewise_linear(self) -> bool:
        """True for the Coulomb law with true sticking: the exact linear solver applies."""
        return self.name == "coulomb" and self.regularisation == 0.0

    @property
    def sticks(self) -> bool:
        """True when the law is set-valued at rest (no regularisation)."""
        return self.regularisation == 0.0

    def coefficient(self, speed):
        """mu(|w|) while slipping at bit speed ``speed`` [rad/s] (array ok) [-]."""
        w = np.abs(np.asarray(speed, dtype=float))
        drop = self.mu_static - self.mu_kinetic
        if self.name == "coulomb":
            return np.full_like(w, self.mu_kinetic) if w.ndim else self.mu_kinetic + 0.0 * w
        if self.name == "stribeck":
            return self.mu_kinetic + drop * np.exp(-self.decay * w / self.reference_speed)
        return self.mu_kinetic + drop * (1.0 - np.tanh(w / self.reference_speed))

    def slope(self, speed):
        """d mu / d|w| while slipping [s/rad] (array ok)."""
        w = np.abs(np.asarray(speed, dtype=float))
        drop = self.mu_static - self.mu_kinetic
        if self.name == "coulomb":
            return 0.0 * w
        if self.name == "stribeck":
            rate = self.decay / self.reference_speed
            return -drop * rate * np.exp(-rate * w)
        return -drop / self.reference_speed / np.cosh(w / self.reference_speed) ** 2

    def regularised_torque(self, speed, normal_torque: float):
        """Smooth torque mu(|w|) tanh(w / eps) W R [N m], positive opposing forward motion."""
        return normal_torque * self.coefficient(speed) * np.tanh(np.asarray(speed) / self.regularisation)
