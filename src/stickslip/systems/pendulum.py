"""The 1-DOF torsional pendulum of Tang et al. (2017) with its bit friction (eqs. 5-9).

State is written relative to the rotary table, whose angle is phi*t (0 at t = 0):
``x = th_B - phi t`` is the relative angle th_Br [rad] (negative: the bit lags) and
``v = th_B'`` the bit speed [rad/s]. Torques are positive in the table's forward
direction [N m].

Slip (bit speed v != 0, direction s = sign(v)), every damping variant::

    J x'' + c x' + K x = (c_r - c) phi - s T_k        (eq. 5 with the sign resolved)

with c_r = c for damping on the relative speed and 0 for absolute damping, so the slip
phase is the damped oscillation about x_eq = ((c_r - c) phi - s T_k) / K (eq. 6).
Stick (v = 0): x decreases at the table speed; the torque on the stuck bit is
``T = -K x + c_s phi`` (c_s = c only for the ``relative`` variant) and the bit breaks
away in direction s once s T >= T_s (eq. 9) and slipping that way would accelerate it.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

from ..errors import PhysicsWarning, overdamped_note, require_finite, require_nonnegative, require_positive
from ..physics.damping import PAPER, DampingModel, damping_model
from ..physics.oscillator import FreeOscillator


@dataclass(frozen=True)
class Pendulum:
    """Equivalent torsional pendulum with Coulomb bit friction and a prescribed table speed.

    Parameters
    ----------
    inertia : float
        Equivalent inertia J [kg m^2], > 0 (eq. 1).
    stiffness : float
        Torsional stiffness K_D [N m/rad], > 0 (eqs. 2-4).
    damping : float
        Viscous damping coefficient c [N m s/rad], >= 0.
    rotary_speed : float
        Rotary-table speed phi [rad/s], any sign (negative: table turns backwards).
    static_torque : float
        Static friction limit T_s = mu_s W_B R_B_bar [N m], >= 0.
    kinetic_torque : float
        Kinetic friction torque T_k = mu_k W_B R_B_bar [N m], >= 0.
    damping_model : DampingModel or str
        ``paper`` (default), ``absolute`` or ``relative``; see :mod:`stickslip.physics.damping`.
    """

    inertia: float
    stiffness: float
    damping: float
    rotary_speed: float
    static_torque: float
    kinetic_torque: float
    damping_model: DampingModel = PAPER

    def __post_init__(self) -> None:
        setf = object.__setattr__
        setf(self, "inertia", require_positive("inertia", self.inertia))
        setf(self, "stiffness", require_positive("stiffness", self.stiffness))
        setf(self, "damping", require_nonnegative("damping", self.damping))
        setf(self, "rotary_speed", require_finite("rotary_speed", self.rotary_speed))
        setf(self, "static_torque", require_nonnegative("static_torque", self.static_torque))
        setf(self, "kinetic_torque", require_nonnegative("kinetic_torque", self.kinetic_torque))
        setf(self, "damping_model", damping_model(self.damping_model))
        if self.damping_ratio >= 1.0:
            warnings.warn(overdamped_note(self.damping_ratio), PhysicsWarning, stacklevel=3)

    # -- derived constants -------------------------------------------------------------
    @property
    def natural_frequency(self) -> float:
        """omega_n = sqrt(K_D / J) [rad/s]."""
        return math.sqrt(self.stiffness / self.inertia)

    @property
    def damping_ratio(self) -> float:
        """zeta = c / (2 sqrt(K_D J)) [-]."""
        return self.damping / (2.0 * math.sqrt(self.stiffness * self.inertia))

    @property
    def decay_rate(self) -> float:
        """sigma = zeta omega_n = c / (2 J) [1/s] (0.164 in eqs. 10-14)."""
        return self.damping / (2.0 * self.inertia)

    @property
    def damped_frequency(self) -> float:
        """omega_d = omega_n sqrt(1 - zeta^2) [rad/s] (1.63 in eqs. 10-14); 0 if zeta >= 1."""
        return self.oscillator.damped_frequency

    @property
    def oscillator(self) -> FreeOscillator:
        """Free response of the slip phase."""
        return FreeOscillator(self.decay_rate, self.natural_frequency)

    @property
    def slip_damping(self) -> float:
        """c_r: coefficient of phi in the slip damping torque c (v - phi) [N m s/rad]."""
        return self.damping if self.damping_model.slip_relative else 0.0

    @property
    def stick_damping(self) -> float:
        """c_s: coefficient of phi in the torque on a stuck bit [N m s/rad]."""
        return self.damping if self.damping_model.stick_includes_damping else 0.0

    # -- phase laws --------------------------------------------------------------------
    def slip_equilibrium(self, direction):
        """Centre x_eq of the slip oscillation for bit direction +1/-1 [rad] (offset of eq. 6).

        ``direction`` may be an array of +1/-1.
        """
        return (
            (self.slip_damping - self.damping) * self.rotary_speed - direction * self.kinetic_torque
        ) / self.stiffness

    def stuck_torque(self, relative_angle: float) -> float:
        """Torque the string applies to a stuck bit, -K x + c_s phi [N m]."""
        return -self.stiffness * relative_angle + self.stick_damping * self.rotary_speed

    def slip_torque_at_rest(self, relative_angle: float) -> float:
        """String torque on a bit at v = 0 as seen by the slip law, -K x + c_r phi [N m]."""
        return -self.stiffness * relative_angle + self.slip_damping * self.rotary_speed

    def breaks_away(self, relative_angle: float, direction: int) -> bool:
        """True if a bit at rest at ``relative_angle`` starts slipping in ``direction``.

        Needs the static limit reached (s T >= T_s, eq. 9) and a slip acceleration in that
        direction (s (-K x + c_r phi) > T_k), so friction never drives the bit.
        """
        return (
            direction * self.stuck_torque(relative_angle) >= self.static_torque
            and direction * self.slip_torque_at_rest(relative_angle) > self.kinetic_torque
        )

    def release_direction(self, relative_angle: float) -> int:
        """+1 or -1 if a bit at rest breaks away that way, 0 if it stays stuck."""
        for direction in (1, -1):
            if self.breaks_away(relative_angle, direction):
                return direction
        return 0

    def break_away_angle(self) -> float:
        """Relative angle at which a stuck bit breaks away (eq. 9: -T_s/K_D for paper) [rad].

        The bit is wound up in the table's direction (forward when phi = 0).
        """
        direction = -1.0 if self.rotary_speed < 0 else 1.0
        x_static = (self.stick_damping * self.rotary_speed - direction * self.static_torque) / self.stiffness
        x_kinetic = (self.slip_damping * self.rotary_speed - direction * self.kinetic_torque) / self.stiffness
        # both conditions hold from the more wound-up of the two angles on
        return min(x_static, x_kinetic) if direction > 0 else max(x_static, x_kinetic)

    def steady_relative_angle(self) -> float:
        """Relative angle of steady sliding at the table speed [rad]; 0 if phi = 0."""
        if self.rotary_speed == 0.0:
            return 0.0
        return self.slip_equilibrium(1 if self.rotary_speed > 0 else -1)
