"""The parts of a case, as a user thinks of them; every default is written here once.

A :class:`~stickslip.config.case.Case` is built from these frozen, validated parts, each
the counterpart of case-file tables (:mod:`stickslip.config.casefile`):

=================  ================================  ===========================================
part               case-file tables                  holds
=================  ================================  ===========================================
:class:`Structure` ``[[sections]]``, ``[pendulum]``, the string and BHA: sections, or J and K given
                   ``[chain]``, ``model.bit_inertia`` directly, or a chain; extra bit inertia
:class:`Bit`       ``[bit]``, ``[friction]``         bit radius, inertia and friction law
:class:`~stickslip.physics.topdrive.TopDrive`
                   ``[top]``                         the top boundary (prescribed speed, motor, PI)
:class:`Operation` ``[operation]``                   WOB and rotary speed
:class:`DampingSpec` ``[damping]``                   ratio or coefficient, variant, placement,
                                                     along-string damping
:class:`Modelling` ``[model]``                       string model, equivalent rule, discretisation
:class:`RunSettings` ``[simulation]``, ``[initial]``, duration, start, initial state
                   ``model.start``
:class:`Well`      ``[well]``                        survey, mud density, string-wall friction
=================  ================================  ===========================================

Units SI throughout: N, m, s, kg m^2, N m/rad, N m s/rad, rad/s.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, require_finite, require_nonnegative, require_positive
from ..physics.damping import PAPER, DampingModel, damping_model
from ..physics.friction import FrictionLaw, friction_law_entry
from ..physics.geometry import DrillString, equivalent_bit_radius
from ..physics.inputs import Inputs, Series
from ..physics.survey import Survey
from ..solvers.closed_form import InitialState
from ..systems.chain import Chain, Discretisation

MODELS = ("pendulum", "lumped", "distributed")
EQUIVALENTS = ("tang2017", "rigid-bha", "first-mode")
PLACEMENTS = ("bit", "string")
STARTS = ("release", "rest")


def _word(field: str, value, allowed: tuple[str, ...]) -> str:
    word = str(value).strip().lower()
    if word not in allowed:
        raise InputError(field, value, "one of " + ", ".join(allowed))
    return word


#: input limits far beyond any drilling rig (the largest hook loads are ~1e7 N, table speeds
#: ~30 rad/s) that keep every product of the models finite: 1e308 N or rad/s overflowed to
#: inf and read as "no WOB gives stick-slip" (issue #15)
MAX_WOB = 1e9  # N
MAX_ROTARY_SPEED = 1e4  # rad/s


@dataclass(frozen=True)
class Structure:
    """The drill string as built (``[[sections]]``), or its equivalent given directly.

    Parameters
    ----------
    string : DrillString, optional
        Sections from the table to the bit.
    inertia, stiffness : float, optional
        Equivalent pendulum J [kg m^2] and K_D [N m/rad], > 0; override the string's values.
    chain : Chain, optional
        A lumped chain given directly (inertias, stiffnesses, dampings), top to bit.
    bit_inertia : float
        Extra lumped inertia at the bit [kg m^2], >= 0 (``lumped``, ``distributed``).
    """

    string: DrillString | None = None
    inertia: float | None = None
    stiffness: float | None = None
    chain: Chain | None = None
    bit_inertia: float = 0.0

    def __post_init__(self) -> None:
        setf = object.__setattr__
        setf(self, "bit_inertia", require_nonnegative("bit_inertia", self.bit_inertia))
        for field in ("inertia", "stiffness"):
            if getattr(self, field) is not None:
                setf(self, field, require_positive(field, getattr(self, field)))


@dataclass(frozen=True)
class Bit:
    """The bit and its friction law (``[bit]``, ``[friction]``).

    Parameters
    ----------
    radius : float
        Real bit radius R_B [m], > 0 (friction acts at R_B_bar = 2 R_B / 3).
    mu_static, mu_kinetic : float
        Static and kinetic (high-speed) friction coefficients [-], >= 0.
    law : str
        Friction law name (:class:`~stickslip.physics.friction.FrictionLaw`).
    decay : float
        Stribeck exponent gamma [-], > 0.
    reference_speed : float
        Speed scale v_f [rad/s], > 0.
    regularisation : float
        eps [rad/s], >= 0; 0 means true set-valued sticking.
    parameters : tuple of (str, float)
        The law's own keys beyond these (registered with the law, e.g. the Ritto law's
        ``torque_arm`` [m], ``alpha1`` [s/rad]), in SI.
    custom : FrictionLaw, optional
        A law object used as it is (e.g. a user
        :class:`~stickslip.physics.friction.CallableFriction`); ``law`` is then its name.
    body_inertia : float, optional
        The bit's own inertia [kg m^2], >= 0 (``[bit] inertia``); None: the bit-body
        estimate pi rho R_B^5 where the models need one
        (:func:`~stickslip.physics.bit.bit_end_inertia`).
    """

    radius: float
    mu_static: float
    mu_kinetic: float
    law: str = "coulomb"
    decay: float = 1.0
    reference_speed: float = 1.0
    regularisation: float = 0.0
    parameters: tuple = ()
    custom: FrictionLaw | None = None
    body_inertia: float | None = None

    def __post_init__(self) -> None:
        setf = object.__setattr__
        if self.body_inertia is not None:
            setf(self, "body_inertia", require_nonnegative("bit_body_inertia", self.body_inertia))
        if isinstance(self.parameters, dict):
            setf(self, "parameters", tuple(sorted(self.parameters.items())))
        setf(self, "parameters", tuple((str(k), float(v)) for k, v in self.parameters))
        if self.custom is not None:
            if not isinstance(self.custom, FrictionLaw):
                raise InputError("friction", self.custom, "a friction law object (the FrictionLaw protocol)")
            setf(self, "law", self.custom.name)
        setf(self, "radius", require_positive("bit_radius", self.radius))
        _ = self.friction_law()  # validates the law and its parameters
        setf(self, "law", str(self.law).strip().lower())
        setf(self, "mu_static", require_nonnegative("mu_static", self.mu_static))
        setf(self, "mu_kinetic", require_nonnegative("mu_kinetic", self.mu_kinetic))

    def friction_law(self) -> FrictionLaw:
        """The bit friction law with these coefficients (a law that is built knowing the
        equivalent bit radius R_B_bar = 2 R_B / 3, such as the Ritto law, gets it)."""
        if self.custom is not None:
            return self.custom
        extra = dict(self.parameters)
        if "equivalent_radius" in friction_law_entry(self.law).context:
            extra["equivalent_radius"] = equivalent_bit_radius(self.radius)
        return FrictionLaw(
            self.law, self.mu_static, self.mu_kinetic, self.decay, self.reference_speed, self.regularisation, **extra
        )


@dataclass(frozen=True)
class Operation:
    """The operating point (``[operation]``).

    Parameters
    ----------
    wob : float
        Weight on bit W_B [N], >= 0 (with a WOB series: its value at t = 0).
    rotary_speed : float
        Rotary-table speed (or top-drive set-point) phi [rad/s], any sign (with a speed
        series: its value at t = 0).
    rotary_speed_series, wob_series : Series, optional
        Time-varying phi(t) [rad/s] and W(t) [N] (:mod:`stickslip.physics.inputs`):
        knots (piecewise linear, steps allowed) or a function of time.
    """

    wob: float
    rotary_speed: float
    rotary_speed_series: Series | None = None
    wob_series: Series | None = None

    def __post_init__(self) -> None:
        setf = object.__setattr__
        for name in ("rotary_speed_series", "wob_series"):
            series = getattr(self, name)
            if series is not None and not isinstance(series, Series):
                raise InputError(name, series, "a Series (knots or a function of time) or None")
        setf(self, "wob", require_nonnegative("wob", self.wob))
        setf(self, "rotary_speed", require_finite("rotary_speed", self.rotary_speed))
        if self.wob > MAX_WOB:  # beyond any rig by orders of magnitude; 1e308 overflowed the runs
            raise InputError("wob", self.wob, f"a weight on bit of at most {MAX_WOB:.0e} N (100 000 t)")
        if abs(self.rotary_speed) > MAX_ROTARY_SPEED:
            raise InputError(
                "rotary_speed",
                self.rotary_speed,
                f"a rotary speed of at most {MAX_ROTARY_SPEED:.0e} rad/s (95 493 rpm)",
            )
        # with a series the scalar is its value at t = 0 (the start); a different scalar is
        # refused rather than silently overridden (Case.replace sets it from a new series)
        for scalar, name in (("rotary_speed", "rotary_speed_series"), ("wob", "wob_series")):
            series = getattr(self, name)
            if series is not None and float(series.value(0.0)) != getattr(self, scalar):
                raise InputError(
                    scalar,
                    getattr(self, scalar),
                    f"the value of {name} at t = 0 ({float(series.value(0.0)):.10g}), or no {name}",
                )
        if self.wob_series is not None and self.wob_series.piecewise_linear and np.any(self.wob_series.values < 0):
            raise InputError("wob_series", self.wob_series.values.tolist(), "weights on bit >= 0 [N]")

    def inputs(self, equivalent_radius: float) -> Inputs | None:
        """The time-varying inputs for the solvers, None if both inputs are constant scalars."""
        if self.rotary_speed_series is None and self.wob_series is None:
            return None
        return Inputs(self.rotary_speed_series, self.wob_series, equivalent_radius)


@dataclass(frozen=True)
class DampingSpec:
    """How the string loses energy (``[damping]``).

    Exactly one of ``ratio`` and ``coefficient`` is given (checked by the case, which
    lets a direct chain carry its own dampers).

    Parameters
    ----------
    ratio : float, optional
        Damping ratio zeta [-], >= 0.
    coefficient : float, optional
        Damping coefficient c [N m s/rad], >= 0.
    model : str or DampingModel
        Variant ``paper``, ``absolute`` or ``relative`` (:mod:`stickslip.physics.damping`).
    placement : str
        ``bit`` or ``string`` for models built from a damping ratio (:mod:`stickslip.models`).
    string_ratio : float
        Along-string (material/structural) damping of the ``lumped`` and ``distributed``
        models [-], >= 0: stiffness-proportional (Kelvin-Voigt) damping whose modal damping
        ratio is ``string_ratio`` at ``string_frequency`` and grows linearly with the mode's
        frequency, zeta_n = string_ratio * omega_n / string_frequency. Default 0.05 at
        100 rad/s (a few per cent on the higher torsional modes, as for a string in mud;
        mode 1 of a long string at ~1-2 rad/s gains only ~0.001). 0 is the exactly lossless
        string between its ends: the singular limit, in which the higher modes ring on and
        stick-slip can be a chaotic transient rather than a cycle; its critical WOB is
        reported as undefined, transient only (``stickslip.models.regimes.lossless_string``).
        The pendulum ignores it.
    string_frequency : float
        omega_s [rad/s], > 0, at which the along-string damping ratio is ``string_ratio``.
    """

    ratio: float | None = None
    coefficient: float | None = None
    model: DampingModel = PAPER
    placement: str = "bit"
    string_ratio: float = 0.05
    string_frequency: float = 100.0

    def __post_init__(self) -> None:
        setf = object.__setattr__
        setf(self, "placement", _word("damping_placement", self.placement, PLACEMENTS))
        setf(self, "model", damping_model(self.model))
        if self.ratio is not None:
            setf(self, "ratio", require_nonnegative("damping_ratio", self.ratio))
        if self.coefficient is not None:
            setf(self, "coefficient", require_nonnegative("damping_coefficient", self.coefficient))
        setf(self, "string_ratio", require_nonnegative("string_damping_ratio", self.string_ratio))
        setf(self, "string_frequency", require_positive("string_damping_frequency", self.string_frequency))

    @property
    def string_beta(self) -> float:
        """Stiffness-proportional coefficient beta = 2 zeta_s / omega_s [s]: the dashpot in
        parallel with a spring of stiffness k is beta k (modal ratio beta omega_n / 2)."""
        return 2.0 * self.string_ratio / self.string_frequency


@dataclass(frozen=True)
class Modelling:
    """Which string model and how it is discretised (``[model]``).

    Parameters
    ----------
    kind : str
        ``pendulum`` (default), ``lumped`` or ``distributed`` (:mod:`stickslip.models`).
    equivalent : str
        Pendulum from a string: ``tang2017`` (J_r/3, eq. 1), ``rigid-bha`` (J_BHA + J_pipe/3,
        K of the pipe) or ``first-mode`` (K_D, J = K_D / omega_1^2 of the distributed string).
    elements : int, optional
        Lumped element count (distributed: cells over the string), >= 1.
    element_length : float, optional
        Lumped element / distributed cell length [m], > 0 (distributed default 10 m).
    bha : str
        ``discretised`` or ``rigid`` (BHA sections lumped on the bit).
    """

    kind: str = "pendulum"
    equivalent: str = "tang2017"
    elements: int | None = None
    element_length: float | None = None
    bha: str = "discretised"

    def __post_init__(self) -> None:
        setf = object.__setattr__
        setf(self, "kind", _word("model", self.kind, MODELS))
        setf(self, "equivalent", _word("equivalent", self.equivalent, EQUIVALENTS))
        disc = Discretisation(self.elements, self.element_length, self.bha)  # validates
        setf(self, "bha", disc.bha)
        setf(self, "elements", disc.elements)
        setf(self, "element_length", disc.element_length)


@dataclass(frozen=True)
class RunSettings:
    """How a run starts and how long it lasts (``[simulation]``, ``[initial]``, ``model.start``).

    Parameters
    ----------
    duration : float
        Simulated time [s], > 0.
    start : str
        ``release`` (bit stuck at break-away, string winding steadily) or ``rest``.
    initial_state : InitialState, optional
        Pendulum start (default: release from break-away at t = 0, eq. 9).
    """

    duration: float = 60.0
    start: str = "release"
    initial_state: InitialState | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _word("start", self.start, STARTS))
        object.__setattr__(self, "duration", require_positive("duration", self.duration))
        if self.initial_state is not None and not isinstance(self.initial_state, InitialState):
            # a string or tuple was accepted and failed at the run (AttributeError)
            raise InputError("initial_state", self.initial_state, "an InitialState(relative_angle, bit_speed) or None")


#: Densest mud a case takes [kg/m^3] (3.0 s.g.; weighted drilling fluids reach ~2.6 s.g.).
MAX_MUD_DENSITY = 3000.0


@dataclass(frozen=True)
class Well:
    """The hole the string turns in (``[well]``): its survey, the mud, the wall friction.

    Parameters
    ----------
    survey : Survey, optional
        Directional survey (:mod:`stickslip.physics.survey`); None: a vertical hole.
    mud_density : float
        Mud density rho_mud [kg/m^3], 0 to :data:`MAX_MUD_DENSITY` (0: in air or gas, no
        buoyancy; the heaviest weighted muds are ~2.6 s.g., and a mud as dense as the pipe
        would float it).
    contact_friction : float
        String-wall friction factor mu_c [-], >= 0 (soft-string torque and drag,
        :mod:`stickslip.physics.torque_drag`; the kinetic wall friction of the dynamic
        models); 0: no wall friction.
    contact_static_friction : float, optional
        Static wall friction mu_c,s [-] >= mu_c: the break-away limit of a string node
        stuck at the wall (default: = mu_c, Coulomb with one coefficient).
    contact_stribeck_speed : float, optional
        Stribeck speed v_s [rad/s] > 0 of the wall law mu(w) = mu_c + (mu_c,s - mu_c)
        exp(-|w| / v_s) (both models); None: Coulomb (static mu_c,s, kinetic mu_c).
    mud_viscosity : float
        Mud viscosity mu_m [Pa s], >= 0 (Newtonian, laminar): with it every section that
        gives no ``viscous_damping`` gets the Couette drag of the pipe turning in the hole,
        :func:`~stickslip.physics.damping.couette_drag_per_length`; 0: none.
    hole_diameter : float, optional
        Hole (or casing inner) diameter for that drag [m] (default: the bit diameter).
    """

    survey: Survey | None = None
    mud_density: float = 0.0
    contact_friction: float = 0.0
    contact_static_friction: float | None = None
    contact_stribeck_speed: float | None = None
    mud_viscosity: float = 0.0
    hole_diameter: float | None = None

    def __post_init__(self) -> None:
        if self.survey is not None and not isinstance(self.survey, Survey):
            raise InputError("survey", self.survey, "a Survey (md, inclination, azimuth) or None")
        mud = require_nonnegative("mud_density", self.mud_density)
        if mud > MAX_MUD_DENSITY:
            raise InputError(
                "mud_density",
                self.mud_density,
                f"at most {MAX_MUD_DENSITY:g} kg/m^3 (3.0 s.g.: drilling fluids run from 0, air, to ~2.6 s.g.)",
            )
        object.__setattr__(self, "mud_density", mud)
        object.__setattr__(self, "contact_friction", require_nonnegative("contact_friction", self.contact_friction))
        if self.contact_static_friction is not None:
            static = require_nonnegative("contact_static_friction", self.contact_static_friction)
            if static < self.contact_friction:
                raise InputError("contact_static_friction", static, f">= contact_friction = {self.contact_friction}")
            object.__setattr__(self, "contact_static_friction", static)
        if self.contact_stribeck_speed is not None:
            object.__setattr__(
                self, "contact_stribeck_speed", require_positive("contact_stribeck_speed", self.contact_stribeck_speed)
            )
        object.__setattr__(self, "mud_viscosity", require_nonnegative("mud_viscosity", self.mud_viscosity))
        if self.hole_diameter is not None:
            object.__setattr__(self, "hole_diameter", require_positive("hole_diameter", self.hole_diameter))


#: Flat names of the case (``Case.wob``, ``case.replace(wob=...)``, CLI flags, sweep
#: parameters) -> (part field of the case, attribute of the part).
FLAT_FIELDS: dict[str, tuple[str, str]] = {
    "string": ("structure", "string"),
    "inertia": ("structure", "inertia"),
    "stiffness": ("structure", "stiffness"),
    "chain": ("structure", "chain"),
    "bit_inertia": ("structure", "bit_inertia"),
    "bit_radius": ("bit", "radius"),
    "mu_static": ("bit", "mu_static"),
    "mu_kinetic": ("bit", "mu_kinetic"),
    "friction_law": ("bit", "law"),
    "friction_decay": ("bit", "decay"),
    "friction_reference_speed": ("bit", "reference_speed"),
    "friction_regularisation": ("bit", "regularisation"),
    "friction_parameters": ("bit", "parameters"),
    "custom_friction": ("bit", "custom"),
    "bit_body_inertia": ("bit", "body_inertia"),
    "wob": ("operation", "wob"),
    "rotary_speed": ("operation", "rotary_speed"),
    "rotary_speed_series": ("operation", "rotary_speed_series"),
    "wob_series": ("operation", "wob_series"),
    "damping_ratio": ("damping_spec", "ratio"),
    "damping_coefficient": ("damping_spec", "coefficient"),
    "damping_model": ("damping_spec", "model"),
    "damping_placement": ("damping_spec", "placement"),
    "string_damping_ratio": ("damping_spec", "string_ratio"),
    "string_damping_frequency": ("damping_spec", "string_frequency"),
    "model": ("modelling", "kind"),
    "equivalent": ("modelling", "equivalent"),
    "elements": ("modelling", "elements"),
    "element_length": ("modelling", "element_length"),
    "bha": ("modelling", "bha"),
    "duration": ("run", "duration"),
    "start": ("run", "start"),
    "initial_state": ("run", "initial_state"),
    "survey": ("well", "survey"),
    "mud_density": ("well", "mud_density"),
    "contact_friction": ("well", "contact_friction"),
    "contact_static_friction": ("well", "contact_static_friction"),
    "contact_stribeck_speed": ("well", "contact_stribeck_speed"),
    "mud_viscosity": ("well", "mud_viscosity"),
    "hole_diameter": ("well", "hole_diameter"),
}

PART_TYPES = {
    "structure": Structure,
    "bit": Bit,
    "operation": Operation,
    "damping_spec": DampingSpec,
    "modelling": Modelling,
    "run": RunSettings,
    "well": Well,
}


def part_defaults(part: str) -> dict:
    """The defaults of a part's fields (the one place they are written)."""
    out = {}
    for f in dataclasses.fields(PART_TYPES[part]):
        if f.default is not dataclasses.MISSING:
            out[f.name] = f.default
    return out
