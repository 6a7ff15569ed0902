"""The friction-law protocol, the registry of named laws, and the shared static-limit rules.

A bit friction law tells the solvers two things:

* whether the bit can truly stick (``sticks``: set-valued friction at rest, holding any
  reaction torque up to the break-away limit max(mu_s, mu(0+)) W_B R_B_bar), or the
  friction is smooth through zero (no sticking; the solvers integrate the whole run
  with the signed torque :meth:`FrictionLaw.torque`);
* whether the slip dynamics are piecewise linear (``piecewise_linear``: a constant slip
  coefficient, solved exactly by the event-driven chain solver).

The solvers work with the normal torque W_B R_B_bar [N m] (R_B_bar = 2 R_B / 3, Tang et
al. 2017, Sec. 2) times a dimensionless coefficient mu(|w|). A law published as torque
per WOB (a torque arm [m], e.g. the Ritto-type law) is expressed as mu = arm / R_B_bar and
is built knowing R_B_bar: it declares ``equivalent_radius`` as a *context* value, which
the case supplies (not the case file).

A new law is one file: a frozen class with the members of :class:`FrictionLaw` and a call
to :func:`register_friction_law` naming its case-file keys; or, from Python, a
:class:`~stickslip.physics.friction.user.CallableFriction` around a user mu(w).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from ...errors import InputError, require_finite, require_nonnegative, require_positive
from ...units import KINDS, parse_quantity


@runtime_checkable
class FrictionLaw(Protocol):
    """What a solver needs from a bit friction law (module doc).

    Attributes
    ----------
    name : str
        The law's registry name (or a user label).
    mu_static : float
        Static coefficient mu_s [-] of a law with a static limit; 0 for a smooth law.
    mu_kinetic : float
        High-speed slip coefficient, lim mu(|w|) for |w| -> inf [-]: the constant of a
        Coulomb law, otherwise only a starting guess of the distributed model's Newton
        solves.
    sticks : bool
        True: set-valued friction at rest (true sticking, break-away at
        max(mu_s, mu(0+)) W R). False: smooth through zero, no sticking.
    piecewise_linear : bool
        True: a constant slip coefficient with true sticking (the exact linear solver).

    Notes
    -----
    ``FrictionLaw(name, mu_static, mu_kinetic, decay=1.0, reference_speed=1.0,
    regularisation=0.0, **parameters)`` still builds a named law: it validates the
    arguments as the former dataclass did and calls the registry
    (:func:`friction_law`), passing the law the keys it declares. The returned object is
    a registered law class that satisfies this protocol structurally.
    """

    name: str
    mu_static: float
    mu_kinetic: float

    @property
    def sticks(self) -> bool: ...

    @property
    def piecewise_linear(self) -> bool: ...

    def coefficient(self, speed):
        """mu(|w|) while slipping at bit speed ``speed`` [rad/s] (array ok) [-]."""

    def slope(self, speed):
        """d mu / d|w| at |speed| [s/rad] (array ok)."""

    def torque(self, speed, normal_torque: float):
        """Signed friction torque [N m], positive opposing forward motion, for the
        normal torque W R [N m] (for a sticking law: the slip branch, 0 at rest)."""

    def torque_slope(self, speed, normal_torque: float):
        """d torque / d w [N m s/rad] (for a sticking law: the slip branch)."""

    def __new__(
        cls,
        name: str = "coulomb",
        mu_static: float = 0.8,
        mu_kinetic: float = 0.5,
        decay: float = 1.0,
        reference_speed: float = 1.0,
        regularisation: float = 0.0,
        **parameters,
    ):
        if cls is not FrictionLaw:  # an explicit subclass builds itself
            return super().__new__(cls)
        return named_friction_law(name, mu_static, mu_kinetic, decay, reference_speed, regularisation, **parameters)


@dataclass(frozen=True)
class FrictionParameter:
    """One case-file key of a named law.

    Parameters
    ----------
    name : str
        The key under ``[friction]`` and the factory's keyword.
    kind : str or None
        Unit kind (a key of :data:`stickslip.units.KINDS`, e.g. ``"bit_speed"`` for
        rad/s, ``"length"`` for m) or None for a pure number.
    default : float or None
        Value when the key is absent; None: required.
    description : str
        One line for help texts.
    """

    name: str
    kind: str | None
    default: float | None
    description: str = ""


@dataclass(frozen=True)
class FrictionLawEntry:
    """A registered law: ``factory(**parameters, **context)`` -> a :class:`FrictionLaw`."""

    name: str
    factory: Callable[..., FrictionLaw]
    parameters: tuple[FrictionParameter, ...]
    context: tuple[str, ...]
    description: str

    def __post_init__(self) -> None:
        object.__setattr__(self, "_keys", tuple(p.name for p in self.parameters))
        object.__setattr__(self, "_accepts", frozenset(self._keys + self.context))

    def keys(self) -> tuple[str, ...]:
        """Names of the case-file keys (``parameters``)."""
        return self._keys


_REGISTRY: dict[str, FrictionLawEntry] = {}
#: Context values some law declares (e.g. ``equivalent_radius``): offered to every law,
#: taken by those that declare them, dropped silently by the others.
_CONTEXT: set[str] = set()


def register_friction_law(
    name: str,
    factory: Callable[..., FrictionLaw],
    parameters=(),
    *,
    context=(),
    description: str = "",
) -> FrictionLawEntry:
    """Make ``factory`` available as ``[friction] law = name``.

    Parameters
    ----------
    name : str
        Registry name (case-insensitive; re-registering replaces the entry).
    factory : callable
        ``factory(**values)`` -> a law satisfying :class:`FrictionLaw`, called with every
        declared parameter and context value as a keyword [SI].
    parameters : sequence of FrictionParameter or (name, kind, default[, description])
        The law's case-file keys with their unit kind and default.
    context : sequence of str
        Keywords the case supplies rather than the case file, e.g.
        ``"equivalent_radius"`` (R_B_bar = 2 R_B / 3 [m]) for a law given as torque per WOB.
    description : str
        One line for help texts.
    """
    key = str(name).strip().lower()
    if not key:
        raise InputError("friction.law", name, "a non-empty name")
    if not callable(factory):
        raise InputError("factory", factory, "a callable returning a friction law")
    declared = []
    for p in parameters:
        p = p if isinstance(p, FrictionParameter) else FrictionParameter(*p)
        if p.kind is not None and p.kind not in KINDS:
            raise InputError(f"friction.{p.name} kind", p.kind, "None or one of " + ", ".join(KINDS))
        declared.append(p)
    entry = FrictionLawEntry(key, factory, tuple(declared), tuple(str(c) for c in context), description)
    _REGISTRY[key] = entry
    _CONTEXT.update(entry.context)
    return entry


def friction_laws() -> tuple[str, ...]:
    """Names of the registered friction laws (registration order)."""
    return tuple(_REGISTRY)


def friction_law_entry(name: str) -> FrictionLawEntry:
    """The registry entry of ``name``; InputError listing the registered names if unknown."""
    key = str(name).strip().lower()
    if key not in _REGISTRY:
        raise InputError("friction.law", name, "one of " + ", ".join(_REGISTRY))
    return _REGISTRY[key]


def friction_law(name: str, /, **values) -> FrictionLaw:
    """Build the registered law ``name`` from its keys (defaults for absent ones) [SI].

    Context values (``equivalent_radius`` [m], ...) may be given for any law: a law that
    does not declare one ignores it, so a caller can always pass the case's values.

    Raises
    ------
    InputError
        Unknown law, a key the law does not declare, or a missing required key.
    """
    entry = friction_law_entry(name)
    values = {k: v for k, v in values.items() if k in entry._accepts or k not in _CONTEXT}
    for key, value in values.items():
        if key not in entry._accepts:
            keys = ", ".join(entry.keys() + entry.context) or "none"
            raise InputError(f"friction.{key}", value, f"a key of the {entry.name} law ({keys})")
    kwargs = {}
    for p in entry.parameters:
        value = values.get(p.name, p.default)
        if value is None:
            raise InputError(f"friction.{p.name}", None, f"a value (required by the {entry.name} law)")
        kwargs[p.name] = value
    for c in entry.context:
        if c not in values:
            raise InputError(f"friction.{c}", None, f"a value (the {entry.name} law needs the case's {c})")
        kwargs[c] = values[c]
    return entry.factory(**kwargs)


def friction_law_from_table(table, *, shared=(), **context) -> FrictionLaw:
    """Build the law of a ``[friction]`` table (case file): ``law`` (default ``coulomb``)
    and that law's keys, each parsed with its declared unit kind.

    Parameters
    ----------
    table : mapping
        The table's entries: numbers (SI; pure numbers for kind None) or strings with
        units, e.g. ``{"law": "ritto", "torque_arm": "24 mm", "alpha1": "1.91 s/rad"}``.
    shared : sequence of str
        Keys the table may hold for the rest of the case although the law does not use
        them (e.g. ``("mu_static", "mu_kinetic")``, which the pendulum analysis reads).
    **context
        The case's context values (``equivalent_radius`` [m]); only the ones the law
        declares are passed on.

    Raises
    ------
    InputError
        Unknown law or key (the message lists the law's keys), a missing required key.
    UnitError
        A value with a wrong or unknown unit.
    """
    entry = friction_law_entry(table.get("law", "coulomb"))
    kinds = {p.name: p.kind for p in entry.parameters}
    values = {}
    for key, value in table.items():
        if key == "law" or (key in shared and key not in kinds):
            continue
        if key not in kinds:
            keys = ", ".join(entry.keys()) or "none"
            raise InputError(f"friction.{key}", value, f"a key of the {entry.name} law ({keys})")
        kind = kinds[key]
        field = f"friction.{key}"
        values[key] = require_finite(field, value) if kind is None else parse_quantity(field, value, kind)
    values.update({c: context[c] for c in entry.context if c in context})
    return friction_law(entry.name, **values)


def named_friction_law(
    name: str = "coulomb",
    mu_static: float = 0.8,
    mu_kinetic: float = 0.5,
    decay: float = 1.0,
    reference_speed: float = 1.0,
    regularisation: float = 0.0,
    **parameters,
) -> FrictionLaw:
    """``FrictionLaw(name, mu_static, mu_kinetic, decay, reference_speed, regularisation)``.

    Validates the five classic arguments as before (each, whether or not the law uses
    it: mu_s, mu_k >= 0 [-], decay > 0 [-], reference_speed > 0 [rad/s],
    regularisation >= 0 [rad/s]), then builds the registered law with those of them it
    declares plus ``parameters`` (further declared keys and context values).
    """
    entry = friction_law_entry(name)
    legacy = {
        "mu_static": require_nonnegative("mu_static", mu_static),
        "mu_kinetic": require_nonnegative("mu_kinetic", mu_kinetic),
        "decay": require_positive("friction.decay", decay),
        "reference_speed": require_positive("friction.reference_speed", reference_speed),
        "regularisation": require_nonnegative("friction.regularisation", regularisation),
    }
    values = {k: v for k, v in legacy.items() if k in entry._accepts}
    if not parameters and len(values) == len(entry._accepts):  # a classic law: all keys given
        return entry.factory(**values)
    values.update(parameters)
    return friction_law(entry.name, **values)


class StaticLimitLaw:
    """Shared rules of a law mu(|w|) with a static limit mu_s (the classic laws).

    A subclass is a frozen dataclass with fields ``mu_static``, ``mu_kinetic``,
    ``regularisation`` (eps [rad/s], >= 0) and defines ``coefficient`` and ``slope``. With
    eps = 0 the law is set-valued at rest (true sticking); with eps > 0 it is replaced by
    the smooth ``mu(|w|) tanh(w / eps)`` with no sticking (the approximation of most public
    codes), and the solvers integrate the whole run.
    """

    mu_static: float
    mu_kinetic: float
    regularisation: float

    def _validate(self) -> None:
        setf = object.__setattr__
        setf(self, "mu_static", require_nonnegative("mu_static", self.mu_static))
        setf(self, "mu_kinetic", require_nonnegative("mu_kinetic", self.mu_kinetic))
        setf(self, "regularisation", require_nonnegative("friction.regularisation", self.regularisation))

    @property
    def piecewise_linear(self) -> bool:
        """False: the slip coefficient depends on the speed (Coulomb overrides)."""
        return False

    @property
    def sticks(self) -> bool:
        """True when the law is set-valued at rest (no regularisation)."""
        return self.regularisation == 0.0

    def regularised_torque(self, speed, normal_torque: float):
        """Smooth torque mu(|w|) tanh(w / eps) W R [N m], positive opposing forward motion."""
        return normal_torque * self.coefficient(speed) * np.tanh(np.asarray(speed) / self.regularisation)

    def torque(self, speed, normal_torque: float):
        """Signed torque [N m]: the regularised law for eps > 0, else the slip branch
        sign(w) mu(|w|) W R (0 at rest, where the solvers supply the reaction)."""
        if self.regularisation > 0:
            return self.regularised_torque(speed, normal_torque)
        return np.sign(speed) * (normal_torque * self.coefficient(speed))

    def torque_slope(self, speed, normal_torque: float):
        """d torque / d w [N m s/rad] (regularised: mu' sgn(w) tanh(w/eps) + mu / (eps cosh^2))."""
        w = speed
        eps = self.regularisation
        if eps > 0:
            mu = self.coefficient(w)
            with np.errstate(over="ignore"):  # cosh(|w| / eps)^2 -> inf far from rest: the term is 0
                return normal_torque * (
                    self.slope(w) * np.sign(w) * np.tanh(w / eps) + mu / eps / np.cosh(w / eps) ** 2
                )
        return normal_torque * self.slope(w)


def slip_torque_functions(law: FrictionLaw, normal_torque: float, direction: int):
    """(torque(w), dtorque(w)) of the friction on a slipping bit for an integrator [N m],
    [N m s/rad]: the law's signed torque for a smooth law (no static limit), otherwise
    ``direction * mu(|w|) W R`` of a slip in ``direction`` (+1/-1) and its slope."""
    if not law.sticks:

        def torque(w):
            return law.torque(w, normal_torque)

        def dtorque(w):
            return law.torque_slope(w, normal_torque)

        return torque, dtorque

    def torque(w):
        return direction * normal_torque * law.coefficient(w)

    def dtorque(w):
        slope = normal_torque * law.slope(w)
        return slope * np.sign(w) * direction if w != 0 else slope

    return torque, dtorque
