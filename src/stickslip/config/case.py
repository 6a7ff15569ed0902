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

from ..errors import (
    InputError,
    PhysicsWarning,
    friction_rise_note,
    overdamped_note,
    quiet_physics,
    require_finite,
    require_nonnegative,
    require_positive,
)
from ..physics import critical
from ..physics.damping import DampingModel, damping_coefficient, damping_model
from ..physics.friction import CoulombFriction, FrictionLaw
from ..physics.geometry import DrillString, equivalent_bit_radius
from ..physics.topdrive import PRESCRIBED, TopDrive
from ..solvers.closed_form import InitialState
from ..systems.chain import Chain, Discretisation
from ..systems.pendulum import Pendulum

MODELS = ("pendulum", "lumped", "distributed")
EQUIVALENTS = ("tang2017", "rigid-bha", "first-mode")
PLACEMENTS = ("bit", "string")
STARTS = ("release", "rest")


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
    model : str
        ``pendulum`` (default), ``lumped`` or ``distributed`` (:mod:`stickslip.models`).
    equivalent : str
        Pendulum from a string: ``tang2017`` (J_r/3, eq. 1), ``rigid-bha`` (J_BHA +
        J_pipe/3, K of the pipe) or ``first-mode`` (K_D, J = K_D / omega_1^2 of the
        distributed string).
    elements, element_length, bha
        Discretisation of the string for ``lumped`` (element count or length [m]) and
        ``distributed`` (cell length [m], default 10 m); ``bha`` ``discretised`` or ``rigid``.
    chain : Chain, optional
        A lumped chain given directly (inertias, stiffnesses, dampings).
    top : TopDrive
        Top boundary (default: prescribed speed).
    friction_law, friction_decay, friction_reference_speed, friction_regularisation
        Bit friction law (:class:`~stickslip.physics.friction.FrictionLaw`).
    damping_placement : str
        For ``lumped``/``distributed`` built from a damping ratio: ``bit`` (default; the
        pendulum's c as a damper on the bit) or ``string`` (stiffness-proportional
        material damping giving zeta on the first mode; ``lumped`` only).
    bit_inertia : float
        Extra lumped inertia at the bit [kg m^2] (``lumped``, ``distributed``).
    start : str
        ``release`` (default: bit stuck at break-away, string winding steadily) or
        ``rest`` (everything at rest, table starting at phi) for ``lumped``/``distributed``
        and the pendulum run through the chain solver.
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
    model: str = "pendulum"
    equivalent: str = "tang2017"
    elements: int | None = None
    element_length: float | None = None
    bha: str = "discretised"
    chain: Chain | None = None
    top: TopDrive = PRESCRIBED
    friction_law: str = "coulomb"
    friction_decay: float = 1.0
    friction_reference_speed: float = 1.0
    friction_regularisation: float = 0.0
    damping_placement: str = "bit"
    bit_inertia: float = 0.0
    start: str = "release"

    def __post_init__(self) -> None:
        setf = object.__setattr__
        for field, allowed in (
            ("model", MODELS),
            ("equivalent", EQUIVALENTS),
            ("damping_placement", PLACEMENTS),
            ("start", STARTS),
        ):
            value = str(getattr(self, field)).strip().lower()
            if value not in allowed:
                raise InputError(field, getattr(self, field), "one of " + ", ".join(allowed))
            setf(self, field, value)
        Discretisation(self.elements, self.element_length, self.bha)  # validates
        setf(self, "bha", str(self.bha).strip().lower())
        if self.elements is not None:
            setf(self, "elements", int(self.elements))
        setf(self, "bit_inertia", require_nonnegative("bit_inertia", self.bit_inertia))
        if not isinstance(self.top, TopDrive):
            raise InputError("top", self.top, "a TopDrive")
        _ = self.law  # validates the friction law parameters
        setf(self, "wob", require_nonnegative("wob", self.wob))
        setf(self, "rotary_speed", require_finite("rotary_speed", self.rotary_speed))
        setf(self, "bit_radius", require_positive("bit_radius", self.bit_radius))
        setf(self, "duration", require_positive("duration", self.duration))
        setf(self, "damping_model", damping_model(self.damping_model))
        with quiet_physics():  # warned once below, with context
            friction = CoulombFriction(self.mu_static, self.mu_kinetic)
        setf(self, "mu_static", friction.mu_static)
        setf(self, "mu_kinetic", friction.mu_kinetic)
        for field in ("inertia", "stiffness"):
            if getattr(self, field) is not None:
                setf(self, field, require_positive(field, getattr(self, field)))
        if self.string is None and self.chain is None and (self.inertia is None or self.stiffness is None):
            raise InputError("string", None, "a list of sections, or both inertia and stiffness")
        if self.chain is not None and self.damping_ratio is None and self.damping_coefficient is None:
            setf(self, "damping_ratio", 0.0)  # a direct chain carries its own dampers
        if (self.damping_ratio is None) == (self.damping_coefficient is None):
            raise InputError(
                "damping",
                (self.damping_ratio, self.damping_coefficient),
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
        """J [kg m^2]: given, or from the string by the ``equivalent`` rule (eq. 1 default)."""
        if self.inertia is not None:
            return self.inertia
        return self.equivalent_pendulum(self.equivalent)[0]

    @property
    def equivalent_stiffness(self) -> float:
        """K_D [N m/rad]: given, or from the string by the ``equivalent`` rule (eqs. 2-4)."""
        if self.stiffness is not None:
            return self.stiffness
        return self.equivalent_pendulum(self.equivalent)[1]

    def equivalent_pendulum(self, rule: str) -> tuple[float, float]:
        """(J, K) of the 1-DOF equivalent of the string (or direct chain) by ``rule``."""
        from ..systems.modes import first_frequency

        if self.string is None:
            if self.chain is None:
                raise InputError("equivalent", rule, "a string of sections (J and K are given directly)")
            stiffness = 1.0 / sum(1.0 / k for k in self.chain.stiffnesses)
            omega = self.chain.natural_frequencies(1)[0][0]
            return float(stiffness / omega**2), stiffness
        if rule == "tang2017":
            return self.string.equivalent_inertia, self.string.stiffness
        if rule == "rigid-bha":
            return self.string.rigid_bha_pendulum
        if rule == "first-mode":
            omega = first_frequency(self.string.sections, self.bit_inertia)
            return self.string.stiffness / omega**2, self.string.stiffness
        raise InputError("equivalent", rule, "one of " + ", ".join(EQUIVALENTS))

    @property
    def law(self) -> FrictionLaw:
        """The bit friction law with this case's coefficients."""
        return FrictionLaw(
            self.friction_law,
            self.mu_static,
            self.mu_kinetic,
            self.friction_decay,
            self.friction_reference_speed,
            self.friction_regularisation,
        )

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
        with quiet_physics():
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
        """The 1-DOF system solved by :func:`stickslip.solvers.closed_form.simulate`."""
        with quiet_physics():  # Case.warnings() reports these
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
        """Critical WOB [N] at this case's rotary speed (see :mod:`stickslip.physics.critical`)."""
        return critical.critical_wob(
            self.equivalent_inertia,
            self.equivalent_stiffness,
            self.zeta,
            self.rotary_speed,
            self.mu_static,
            self.mu_kinetic,
            self.equivalent_radius,
            self.damping_model,
        )

    def critical_rotary_speed(self) -> float:
        """Critical rotary speed [rad/s] at this case's WOB: stick-slip below it."""
        return critical.critical_rotary_speed(
            self.equivalent_inertia,
            self.equivalent_stiffness,
            self.zeta,
            self.wob,
            self.mu_static,
            self.mu_kinetic,
            self.equivalent_radius,
            self.damping_model,
        )

    def replace(self, **changes) -> Case:
        """A copy with fields changed (validated). ``damping_ratio``/``damping_coefficient``
        replace each other."""
        if "damping_ratio" in changes and changes["damping_ratio"] is not None:
            changes.setdefault("damping_coefficient", None)
        if "damping_coefficient" in changes and changes["damping_coefficient"] is not None:
            changes.setdefault("damping_ratio", None)
        return dataclasses.replace(self, **changes)
