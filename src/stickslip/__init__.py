"""stickslip: torsional stick-slip vibration of oil-well drill strings.

Exact event-driven solutions of the Tang et al. (2017) torsional pendulum, critical
weight on bit and rotary speed from the analytic onset condition, lumped and
distributed string models, operating maps (:func:`sweep`), Monte Carlo risk
(:func:`risk`), analysis and reports.
"""

from .analysis import SlipCoefficients, Summary, analyse, limit_cycle, slip_coefficients
from .case import Case
from .casefile import builtin_cases, load_case
from .critical import critical_friction_drop_number, critical_rotary_speed, critical_wob
from .damping import ABSOLUTE, DAMPING_MODELS, PAPER, RELATIVE, DampingModel
from .errors import CaseFileError, InputError, PhysicsWarning, SolverError, UnitError
from .friction import CoulombFriction
from .geometry import DrillString, Section, equivalent_bit_radius, polar_moment_of_area
from .pendulum import Pendulum
from .solver import InitialState, Phase, Solution, simulate
from .montecarlo import risk
from .sweeps import sweep

__version__ = "0.1.0"

__all__ = [
    "ABSOLUTE", "DAMPING_MODELS", "PAPER", "RELATIVE", "Case", "CaseFileError", "CoulombFriction",
    "DampingModel", "DrillString", "InitialState", "InputError", "Pendulum", "Phase", "PhysicsWarning",
    "Section", "SlipCoefficients", "Solution", "SolverError", "Summary", "UnitError", "analyse",
    "builtin_cases", "critical_friction_drop_number", "critical_rotary_speed", "critical_wob",
    "equivalent_bit_radius", "limit_cycle", "load_case", "polar_moment_of_area", "risk", "simulate", "slip_coefficients", "sweep",
]
