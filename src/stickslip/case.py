"""A case: string, bit, friction, operating point, damping and simulation settings.

A :class:`Case` holds physical inputs in SI; :meth:`Case.pendulum` builds the solved
system. Either ``string`` (sections, eqs. 1-4) or both ``inertia`` and ``stiffness``
must be given; given J or K override the values computed from the string.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass

from . import critical
from .damping import DampingModel, damping_coefficient, damping_model
from .errors import (InputError, PhysicsWarning, friction_rise_note, overdamped_note, require_finite,
                     require_nonnegative, require_positive)
from .friction import CoulombFriction
from .geometry import DrillString, equivalent_bit_radius
from .pendulum import Pendulum
from .solver import InitialState


@dataclass(frozen=True)
class Case:
    """Inputs of one stick-slip study (SI units).

    Parameters
    ----------
    name : str
        Case name.
    wob : float
        Weight on bit W_B [N], >= 0.
    rotary_speed : float
        Rotary-table speed phi [rad/s], any sign.
    bit_radius : float
        Real bit radius R_B [m], > 0 (friction acts at 2 R_B / 3).
    mu_static, mu_kinetic : float
        Coulomb friction coefficients [-], >= 0.
    string : DrillString, optional
        Sections from the table to the bit.
    inertia, stiffness : float, optional
        Equivalent J [kg m^2] and K_D [N m/rad]; override the string's values.
    damping_ratio : float, optional
        zeta [-], >= 0. Exactly one of damping_ratio and damping_coefficient.
    damping_coefficient : float, optional
        c [N m s/rad], >= 0.
    damping_model : str or DampingModel
        ``paper``, ``absolute`` or ``relative``.
    duration : float
        Simulated time [s], > 0.
    initial_state : InitialState, optional
        Default: release from break-away at t = 0 (eq. 9).
    description : str
        Free text.
    """

    name: str
    wob: float
    rotary_speed: float
    bit_radius: float
    mu_static: float
    mu_kinetic: float
    string: DrillString | None = None
    inertia: float | None = None
    stiffness: float | None = None
    damping_ratio: float | None = None
    damping_coefficient: float | None = None
    damping_model: DampingModel = dataclasses.field(default_factory=lambda: damping_model("paper"))
    duration: float = 60.0
    initial_state: InitialState | None = None
    description: str = ""

    def __post_init__(self) -> None:
        setf = object.__setattr__
        setf(self, "wob", require_nonnegative("wob", self.wob))
        setf(self, "rotary_speed", require_finite("rotary_speed", self.rotary_speed))
        setf(self, "bit_radius", require_positive("bit_radius", self.bit_radius))
        setf(self, "duration", require_positive("duration", self.duration))
        setf(self, "damping_model", damping_model(self.damping_model))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PhysicsWarning)  # warned once below, with context
            friction = CoulombFriction(self.mu_static, self.mu_kinetic)
        setf(self, "mu_static", friction.mu_static)
        setf(self, "mu_kinetic", friction.mu_kinetic)
        for field in ("inertia", "stiffness"):
            if getattr(self, field) is not None:
                setf(self, field, require_positive(field, getattr(self, field)))
        if self.string is None and (self.inertia is None or self.stiffness is None):
            raise InputError("string", None, "a list of sections, or both inertia and stiffness")
        if (self.damping_ratio is None) == (self.damping_coefficient is None):
            raise InputError(
                "damping", (self.damping_ratio, self.damping_coefficient),
                "exactly one of damping_ratio and damping_coefficient",
            )
        if self.damping_ratio is not None:
            setf(self, "damping_ratio", require_nonnegative("damping_ratio", self.damping_ratio))
        else:
            setf(self, "damping_coefficient", require_nonnegative("damping_coefficient", self.damping_coefficient))
        for note in self.warnings():
            warnings.warn(note, PhysicsWarning, stacklevel=3)

    def warnings(self) -> list[str]:
        """Legal but unusual physics, one line each (the CLI prints them)."""
        notes = []
        if self.mu_kinetic > self.mu_static:
            notes.append(friction_rise_note(self.mu_static, self.mu_kinetic))
        if self.zeta >= 1.0:
            notes.append(overdamped_note(self.zeta))
        if self.wob == 0.0:
            notes.append("wob = 0: no bit friction, the bit cannot stick")
        return notes

    # -- derived ---------------------------------------------------------------------
    @property
    def equivalent_inertia(self) -> float:
        """J [kg m^2]: given, or J_r/3 of the string (eq. 1)."""
        return self.inertia if self.inertia is not None else self.string.equivalent_inertia

    @property
    def equivalent_stiffness(self) -> float:
        """K_D [N m/rad]: given, or the series stiffness of the string (eqs. 2-4)."""
        return self.stiffness if self.stiffness is not None else self.string.stiffness

    @property
    def equivalent_radius(self) -> float:
        """R_B_bar = 2 R_B / 3 [m]."""
        return equivalent_bit_radius(self.bit_radius)

    @property
    def damping(self) -> float:
        """c [N m s/rad]: given, or 2 zeta sqrt(K_D J)."""
        if self.damping_coefficient is not None:
            return self.damping_coefficient
        return damping_coefficient(self.damping_ratio, self.equivalent_stiffness, self.equivalent_inertia)

    @property
    def zeta(self) -> float:
        """Damping ratio zeta [-]: given, or c / (2 sqrt(K_D J))."""
        if self.damping_ratio is not None:
            return self.damping_ratio
        return self.damping_coefficient / (2.0 * math.sqrt(self.equivalent_stiffness * self.equivalent_inertia))

    @property
    def friction(self) -> CoulombFriction:
        """The Coulomb law of the bit."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PhysicsWarning)
            return CoulombFriction(self.mu_static, self.mu_kinetic)

    @property
    def static_torque(self) -> float:
        """T_s = mu_s W_B R_B_bar [N m]."""
        return self.friction.static_torque(self.wob, self.equivalent_radius)

    @property
    def kinetic_torque(self) -> float:
        """T_k = mu_k W_B R_B_bar [N m]."""
        return self.friction.kinetic_torque(self.wob, self.equivalent_radius)

    def pendulum(self) -> Pendulum:
        """The 1-DOF system solved by :func:`stickslip.solver.simulate`."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PhysicsWarning)  # Case.warnings() reports these
            return Pendulum(
                inertia=self.equivalent_inertia,
                stiffness=self.equivalent_stiffness,
                damping=self.damping,
                rotary_speed=self.rotary_speed,
                static_torque=self.static_torque,
                kinetic_torque=self.kinetic_torque,
                damping_model=self.damping_model,
            )

    def critical_wob(self) -> float:
        """Critical WOB [N] at this case's rotary speed (see :mod:`stickslip.critical`)."""
        return critical.critical_wob(
            self.equivalent_inertia, self.equivalent_stiffness, self.zeta, self.rotary_speed,
            self.mu_static, self.mu_kinetic, self.equivalent_radius, self.damping_model,
        )

    def critical_rotary_speed(self) -> float:
        """Critical rotary speed [rad/s] at this case's WOB: stick-slip below it."""
        return critical.critical_rotary_speed(
            self.equivalent_inertia, self.equivalent_stiffness, self.zeta, self.wob,
            self.mu_static, self.mu_kinetic, self.equivalent_radius, self.damping_model,
        )

    def replace(self, **changes) -> "Case":
        """A copy with fields changed (validated). ``damping_ratio``/``damping_coefficient``
        replace each other."""
        if "damping_ratio" in changes and changes["damping_ratio"] is not None:
            changes.setdefault("damping_coefficient", None)
        if "damping_coefficient" in changes and changes["damping_coefficient"] is not None:
            changes.setdefault("damping_ratio", None)
        return dataclasses.replace(self, **changes)
