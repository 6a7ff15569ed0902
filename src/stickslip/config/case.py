"""A case: one stick-slip study, built from the parts a user thinks in.

A :class:`Case` is a frozen set of parts (:mod:`stickslip.config.parts`): the string and
BHA (``structure``), the bit and its friction (``bit``), the top drive (``top``), the
operating point (``operation``), the damping (``damping_spec``), the string model and its
discretisation (``modelling``), the run settings (``run``) and the hole (``well``). Every part validates
itself; the case checks what involves several parts. For convenience every input is also
readable by its flat name (``case.wob``, ``case.mu_static``, ``case.model``: the names of
:data:`~stickslip.config.parts.FLAT_FIELDS`), and :meth:`Case.replace` and
:meth:`Case.from_values` take flat names too. :meth:`Case.pendulum` builds the solved
system. Either ``structure.string`` (sections, eqs. 1-4), a direct chain, or both
``inertia`` and ``stiffness`` must be given; given J or K override the string's values.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import operator
import warnings
from dataclasses import dataclass

from ..errors import InputError, PhysicsWarning, UnknownInputError, friction_rise_note, overdamped_note, quiet_physics
from ..physics import critical
from ..physics.damping import damping_coefficient
from ..physics.friction import CoulombFriction, FrictionLaw
from ..physics.geometry import equivalent_bit_radius
from ..physics.topdrive import PRESCRIBED, TopDrive
from ..systems.pendulum import Pendulum
from .parts import (
    EQUIVALENTS,
    FLAT_FIELDS,
    MODELS,
    PART_TYPES,
    PLACEMENTS,
    STARTS,
    Bit,
    DampingSpec,
    Modelling,
    Operation,
    RunSettings,
    Structure,
    Well,
)

__all__ = ["EQUIVALENTS", "MODELS", "PLACEMENTS", "STARTS", "Case"]


@dataclass(frozen=True)
class Case:
    """Inputs of one stick-slip study (SI units), as parts (module doc).

    Parameters
    ----------
    name : str
        Case name.
    structure : Structure
        String and BHA: sections, or J and K given directly, or a chain; bit inertia.
    bit : Bit
        Bit radius and friction law.
    operation : Operation
        WOB [N] and rotary speed [rad/s].
    damping_spec : DampingSpec
        Damping ratio or coefficient, variant and placement.
    top : TopDrive
        Top boundary (default: prescribed speed).
    modelling : Modelling
        String model, equivalent rule and discretisation.
    run : RunSettings
        Duration [s], start and initial state.
    description : str
        Free text.
    well : Well
        Survey, mud density and string-wall friction (default: a vertical hole in air,
        no wall friction: the torsional models as they were).
    """

    name: str
    structure: Structure
    bit: Bit
    operation: Operation
    damping_spec: DampingSpec = DampingSpec()
    top: TopDrive = PRESCRIBED
    modelling: Modelling = Modelling()
    run: RunSettings = RunSettings()
    description: str = ""
    well: Well = Well()

    def __post_init__(self) -> None:
        for field, kind in (
            ("structure", Structure),
            ("bit", Bit),
            ("operation", Operation),
            ("damping_spec", DampingSpec),
            ("modelling", Modelling),
            ("run", RunSettings),
            ("top", TopDrive),
            ("well", Well),
        ):
            if not isinstance(getattr(self, field), kind):
                raise InputError(field, getattr(self, field), f"a {kind.__name__}")
        structure = self.structure
        if (
            structure.string is None
            and structure.chain is None
            and (structure.inertia is None or structure.stiffness is None)
        ):
            raise InputError("string", None, "a list of sections, or both inertia and stiffness")
        damping = self.damping_spec
        if structure.chain is not None and damping.ratio is None and damping.coefficient is None:
            # a direct chain carries its own dampers
            object.__setattr__(self, "damping_spec", dataclasses.replace(damping, ratio=0.0))
            damping = self.damping_spec
        if (damping.ratio is None) == (damping.coefficient is None):
            raise InputError(
                "damping",
                (damping.ratio, damping.coefficient),
                "exactly one of damping_ratio and damping_coefficient",
            )
        for note in self.warnings():
            warnings.warn(note, PhysicsWarning, stacklevel=3)

    @classmethod
    def from_values(cls, name: str, *, top: TopDrive = PRESCRIBED, description: str = "", **values) -> Case:
        """A case from flat names (those of :data:`~stickslip.config.parts.FLAT_FIELDS`),
        e.g. ``Case.from_values("x", wob=160e3, rotary_speed=10.47, bit_radius=0.108,
        mu_static=0.8, mu_kinetic=0.5, inertia=124.7, stiffness=335.6, damping_ratio=0.1)``;
        parts not named take their defaults."""
        parts: dict[str, dict] = {}
        for key, value in values.items():
            if key not in FLAT_FIELDS:
                raise TypeError(f"Case.from_values() got an unexpected keyword argument {key!r}")
            part, attr = FLAT_FIELDS[key]
            parts.setdefault(part, {})[attr] = value
        for required, names in (("bit", ("radius", "mu_static", "mu_kinetic")), ("operation", ("wob", "rotary_speed"))):
            for attr in names:
                if attr not in parts.get(required, {}):
                    flat = next(k for k, v in FLAT_FIELDS.items() if v == (required, attr))
                    raise TypeError(f"Case.from_values() missing required keyword argument {flat!r}")
        built = {part: PART_TYPES[part](**attrs) for part, attrs in parts.items()}
        built.setdefault("structure", Structure())
        return cls(name=name, top=top, description=description, **built)

    def warnings(self) -> list[str]:
        """Legal but unusual physics, one line each (the CLI prints them)."""
        notes = []
        if self.mu_kinetic > self.mu_static:
            notes.append(friction_rise_note(self.mu_static, self.mu_kinetic))
        if self.zeta >= 1.0:
            notes.append(overdamped_note(self.zeta))
        if self.wob == 0.0:
            notes.append("wob = 0: no bit friction, the bit cannot stick")
        if self.contact_friction > 0.0 and self.survey is not None and self.model not in ("lumped", "distributed"):
            notes.append(
                f"the {self.model} model has no string-wall contact friction: the survey enters only "
                "`stickslip well`; model = lumped or distributed carries it"
            )
        if self.survey is not None and self.survey.md[0] > 0.0 and self.survey.inclination[0] > 0.0:
            notes.append(
                f"the survey's first station (MD {self.survey.md[0]:g} m) is inclined "
                f"({math.degrees(self.survey.inclination[0]):.3g} deg) with no tie-in above it: the hole from "
                "MD 0 is taken straight in its direction (add a station at MD 0)"
            )
        if self.survey is not None and self.string is not None:
            td = self.survey.total_depth
            if self.string.length > td * (1 + 1e-6):  # physics.survey.check_depth's margin
                notes.append(
                    f"the string runs below the survey TD ({td:.2f} m MD): the hole below TD is taken "
                    "straight on in the last station's direction (`stickslip well` gives the depths)"
                )
        return notes

    # -- derived ---------------------------------------------------------------------
    @property
    def equivalent_inertia(self) -> float:
        """J [kg m^2]: given, or from the string by the ``equivalent`` rule (eq. 1 default)."""
        if self.inertia is not None:
            return self.inertia
        return self._own_equivalent[0]

    @property
    def equivalent_stiffness(self) -> float:
        """K_D [N m/rad]: given, or from the string by the ``equivalent`` rule (eqs. 2-4)."""
        if self.stiffness is not None:
            return self.stiffness
        return self._own_equivalent[1]

    @functools.cached_property
    def _own_equivalent(self) -> tuple[float, float]:
        # (J, K) by the case's own rule, computed once: the case is frozen
        return self.equivalent_pendulum(self.equivalent)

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
    def inputs(self):
        """Time-varying phi(t), W(t) (:class:`~stickslip.physics.inputs.Inputs`), or None."""
        return self.operation.inputs(self.equivalent_radius)

    @property
    def law(self) -> FrictionLaw:
        """The bit friction law with this case's coefficients."""
        return self.bit.friction_law()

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

    def flat_values(self) -> dict:
        """The case as plain data under its flat names (nested dataclasses as dicts), the
        form of the case in fingerprints and dataset metadata."""
        out = {"name": self.name}
        for key in FLAT_FIELDS:
            out[key] = getattr(self, key)
        out["top"] = self.top
        out["description"] = self.description
        return {k: dataclasses.asdict(v) if dataclasses.is_dataclass(v) else v for k, v in out.items()}

    def replace(self, **changes) -> Case:
        """A copy with inputs changed (validated), by flat name (``wob``, ``mu_static``,
        ``model``, ...) or by part (``bit=Bit(...)``, ``top=TopDrive(...)``).
        ``damping_ratio``/``damping_coefficient`` replace each other.

        Raises
        ------
        InputError
            A value that is not allowed (the part's validation), or
            :class:`~stickslip.errors.UnknownInputError` (also a ``TypeError``) for a name
            that is no input (``initial=...``: the start is ``initial_state``)."""
        if "damping_ratio" in changes and changes["damping_ratio"] is not None:
            changes.setdefault("damping_coefficient", None)
        if "damping_coefficient" in changes and changes["damping_coefficient"] is not None:
            changes.setdefault("damping_ratio", None)
        for scalar, name in (("rotary_speed", "rotary_speed_series"), ("wob", "wob_series")):
            if changes.get(name) is not None:  # a new series sets its start value
                changes.setdefault(scalar, float(changes[name].value(0.0)))
        direct = {}
        parts: dict[str, dict] = {}
        own = {f.name for f in dataclasses.fields(self)}
        for key, value in changes.items():
            if key in FLAT_FIELDS:
                part, attr = FLAT_FIELDS[key]
                parts.setdefault(part, {})[attr] = value
            elif key in own:
                direct[key] = value
            else:
                import difflib

                close = ["initial_state"] if key.startswith("initial") else []
                close = close or difflib.get_close_matches(key, [*FLAT_FIELDS, *own], n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise UnknownInputError(
                    key, value, f"a known input of Case.replace: a flat name or a part{hint}; see Case.replace's doc"
                )
        for part, attrs in parts.items():
            base = direct.get(part, getattr(self, part))
            direct[part] = dataclasses.replace(base, **attrs)
        return dataclasses.replace(self, **direct)


def _flat(part: str, attr: str, flat: str) -> property:
    # attrgetter resolves the dotted path in C: a flat read costs what a field read did
    return property(
        operator.attrgetter(f"{part}.{attr}"),
        doc=f"``{part}.{attr}``: read by its flat name (:mod:`stickslip.config.parts`).",
    )


for _flat_name, (_part, _attr) in FLAT_FIELDS.items():
    setattr(Case, _flat_name, _flat(_part, _attr, _flat_name))
del _flat_name, _part, _attr
