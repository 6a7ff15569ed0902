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
from ..solvers.progress import Progress, part, reporting

#: share of a model's run in its row's work when its critical WOB is bisected (~11 runs)
_RUN_SHARE = 1.0 / 12.0


def compare_models(
    case: Case, critical: bool = True, points: int = 6001, progress: Progress | None = None
) -> tuple[list[dict], dict]:
    """(rows, sampled curves by label) for every model applicable to ``case``.

    ``progress(done, total)`` is told the fraction done (:mod:`stickslip.solvers.progress`):
    each row an equal share, its run and its bisection included.
    """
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
        for i, (label, variant) in enumerate(variants):
            model = build_model(variant)
            start, stop = i / len(variants), (i + 1) / len(variants)
            split = start + (stop - start) * _RUN_SHARE if critical else stop
            with reporting(part(progress, start, split)):
                result = model.simulate()
            summary = model.summary(result)
            row = {
                "label": label,
                "model": model.name,
                "natural_frequency_rad_s": float(model.natural_frequencies(1)[0]),
                **run_summary_record(summary),
                "critical_wob_N": model.critical_wob(progress=part(progress, split, stop)) if critical else None,
            }
            rows.append(row)
            curves[label] = result.sample(grid)
            if progress is not None:
                progress(stop, 1.0)
    return rows, curves
