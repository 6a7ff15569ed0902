"""stickslip: torsional stick-slip vibration of oil-well drill strings.

Exact event-driven solutions of the Tang et al. (2017) torsional pendulum, critical
weight on bit and rotary speed from the analytic onset condition, lumped and
distributed string models, operating maps (:func:`sweep`), Monte Carlo risk
(:func:`risk`), analysis and reports.

The public names are loaded on first use (PEP 562): ``import stickslip`` costs little, so
the ``stickslip`` command starts fast, and ``stickslip.simulate``, ``from stickslip
import Case``, ``dir(stickslip)`` work as if everything had been imported up front.
"""

from __future__ import annotations

import importlib

#: public name -> the module that defines it
_PUBLIC = {
    "__version__": "._version",
    "SlipCoefficients": ".analysis.pendulum",
    "Summary": ".analysis.pendulum",
    "analyse": ".analysis.pendulum",
    "limit_cycle": ".analysis.pendulum",
    "slip_coefficients": ".analysis.pendulum",
    "Case": ".config.case",
    "builtin_cases": ".config.casefile",
    "load_case": ".config.casefile",
    "CaseFileError": ".errors",
    "InputError": ".errors",
    "PhysicsWarning": ".errors",
    "SolverError": ".errors",
    "UnitError": ".errors",
    "critical_friction_drop_number": ".physics.critical",
    "critical_rotary_speed": ".physics.critical",
    "critical_wob": ".physics.critical",
    "ABSOLUTE": ".physics.damping",
    "DAMPING_MODELS": ".physics.damping",
    "PAPER": ".physics.damping",
    "RELATIVE": ".physics.damping",
    "DampingModel": ".physics.damping",
    "CoulombFriction": ".physics.friction",
    "DrillString": ".physics.geometry",
    "Section": ".physics.geometry",
    "equivalent_bit_radius": ".physics.geometry",
    "polar_moment_of_area": ".physics.geometry",
    "InitialState": ".solvers.closed_form",
    "Phase": ".solvers.closed_form",
    "Solution": ".solvers.closed_form",
    "simulate": ".solvers.closed_form",
    "risk": ".studies.montecarlo",
    "sweep": ".studies.sweeps",
    "Pendulum": ".systems.pendulum",
}

#: subpackages and modules reachable as attributes (``stickslip.units.RPM``)
_SUBMODULES = (
    "analysis",
    "cli",
    "config",
    "errors",
    "io",
    "models",
    "physics",
    "plotting",
    "solvers",
    "studies",
    "systems",
    "testing",
    "units",
    "validation",
)


def __getattr__(name: str):
    if name in _PUBLIC:
        value = getattr(importlib.import_module(_PUBLIC[name], __name__), name)
    elif name in _SUBMODULES:
        value = importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value  # later look-ups bypass this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__) | set(_SUBMODULES))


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
