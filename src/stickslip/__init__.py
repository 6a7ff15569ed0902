"""stickslip: torsional stick-slip vibration of oil-well drill strings.

Exact event-driven solutions of the Tang et al. (2017) torsional pendulum, critical
weight on bit and rotary speed from the analytic onset condition, lumped and
distributed string models, operating maps (:func:`sweep`), Monte Carlo risk
(:func:`risk`), analysis and reports.
"""

from ._version import __version__
from .analysis.pendulum import SlipCoefficients, Summary, analyse, limit_cycle, slip_coefficients
from .config.case import Case
from .config.casefile import builtin_cases, load_case
from .errors import CaseFileError, InputError, PhysicsWarning, SolverError, UnitError
from .physics.critical import critical_friction_drop_number, critical_rotary_speed, critical_wob
from .physics.damping import ABSOLUTE, DAMPING_MODELS, PAPER, RELATIVE, DampingModel
from .physics.friction import CoulombFriction
from .physics.geometry import DrillString, Section, equivalent_bit_radius, polar_moment_of_area
from .solvers.closed_form import InitialState, Phase, Solution, simulate
from .studies.montecarlo import risk
from .studies.sweeps import sweep
from .systems.pendulum import Pendulum

__all__ = [
    "__version__",
    "ABSOLUTE",
    "DAMPING_MODELS",
    "PAPER",
    "RELATIVE",
    "Case",
    "CaseFileError",
    "CoulombFriction",
    "DampingModel",
    "DrillString",
    "InitialState",
    "InputError",
    "Pendulum",
    "Phase",
    "PhysicsWarning",
    "Section",
    "SlipCoefficients",
    "Solution",
    "SolverError",
    "Summary",
    "UnitError",
    "analyse",
    "builtin_cases",
    "critical_friction_drop_number",
    "critical_rotary_speed",
    "critical_wob",
    "equivalent_bit_radius",
    "limit_cycle",
    "load_case",
    "polar_moment_of_area",
    "risk",
    "simulate",
    "slip_coefficients",
    "sweep",
]
