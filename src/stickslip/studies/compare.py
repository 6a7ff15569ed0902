"""Side-by-side comparison of the string models on one operating point (``stickslip compare``).

Rows: the pendulum with each equivalent (``tang2017``, ``rigid-bha``, ``first-mode``), the
lumped chain and the distributed string. Each row gives omega_1, the critical WOB
(exact for the Coulomb pendulum under a prescribed speed, bisection on the simulated
outcome otherwise), stick-slip yes/no after the transient, mean period, peak bit speed
and severity from :func:`stickslip.analysis.outcome.summarise` -- the same definitions for every
model.
"""

from __future__ import annotations

import numpy as np

from ..config.case import EQUIVALENTS, Case
from ..errors import quiet_physics
from ..io.records import run_summary_record
from ..models import build_model


def compare_models(case: Case, critical: bool = True, points: int = 6001) -> tuple[list[dict], dict]:
    """(rows, sampled curves by label) for every model applicable to ``case``."""
    variants = []
    if case.string is not None and case.inertia is None and case.stiffness is None:
        variants += [(f"pendulum ({rule})", case.replace(model="pendulum", equivalent=rule)) for rule in EQUIVALENTS]
    else:
        variants.append(("pendulum", case.replace(model="pendulum")))
    if case.string is not None or case.chain is not None:
        variants.append(("lumped", case.replace(model="lumped")))
    if case.string is not None:
        variants.append(("distributed", case.replace(model="distributed")))
    rows, curves = [], {}
    grid = np.linspace(0.0, case.duration, points)
    with quiet_physics():
        for label, variant in variants:
            model = build_model(variant)
            result = model.simulate()
            summary = model.summary(result)
            row = {
                "label": label,
                "model": model.name,
                "natural_frequency_rad_s": float(model.natural_frequencies(1)[0]),
                **run_summary_record(summary),
                "critical_wob_N": model.critical_wob() if critical else None,
            }
            rows.append(row)
            curves[label] = result.sample(grid)
    return rows, curves
