"""Bit friction laws: one protocol, a registry of named laws, user callables.

* :mod:`.base` -- the :class:`FrictionLaw` protocol (what a solver needs), the registry
  (:func:`register_friction_law`, :func:`friction_laws`, :func:`friction_law`,
  :func:`friction_law_from_table` for a case file's ``[friction]`` table) and the shared
  rules of laws with a static limit;
* one file per law: :mod:`.coulomb` (the paper's law, Tang et al. 2017, and the
  :class:`CoulombFriction` pair of the pendulum), :mod:`.stribeck`, :mod:`.tanh`,
  :mod:`.ritto` (the smooth Ritto-type bit-rock torque);
* :mod:`.user` -- :class:`CallableFriction`, a law from a user mu(w).

``FrictionLaw(name, mu_static, mu_kinetic, decay=1.0, reference_speed=1.0,
regularisation=0.0)`` builds a registered law by name, as before.
"""

from .base import (
    FrictionLaw,
    FrictionLawEntry,
    FrictionParameter,
    StaticLimitLaw,
    friction_law,
    friction_law_entry,
    friction_law_from_table,
    friction_laws,
    named_friction_law,
    register_friction_law,
    slip_torque_functions,
)
from .coulomb import CoulombFriction, CoulombLaw
from .ritto import RittoFriction
from .stribeck import StribeckLaw
from .tanh import TanhLaw
from .user import CallableFriction

__all__ = [
    "CallableFriction",
    "CoulombFriction",
    "CoulombLaw",
    "FrictionLaw",
    "FrictionLawEntry",
    "FrictionParameter",
    "RittoFriction",
    "StaticLimitLaw",
    "StribeckLaw",
    "TanhLaw",
    "friction_law",
    "friction_law_entry",
    "friction_law_from_table",
    "friction_laws",
    "named_friction_law",
    "register_friction_law",
    "slip_torque_functions",
]
