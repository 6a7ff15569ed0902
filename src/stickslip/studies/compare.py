"""Side-by-side comparison of the string models on one operating point (``stickslip compare``).

Rows: the pendulum with each equivalent (``tang2017``, ``rigid-bha``, ``first-mode``), the
lumped chain and the distributed string. Each row gives omega_1, the critical WOB
(exact for the Coulomb pendulum under a prescribed speed, bisection on the simulated
outcome otherwise; NaN where it is undefined, sticking only as a transient: the
lossless string's singular limit, :func:`stickslip.models.regimes.lossless_string`),
stick-slip yes/no after the transient, mean period, peak bit speed and severity from
:func:`stickslip.analysis.outcome.summarise` -- the same definitions for every model.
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


#: the error keys of a row, by the run-summary quantity they belong to
ERROR_KEYS = {
    "period": "period_error_s",
    "stick_fraction": "stick_fraction_error",
    "peak_bit_speed": "peak_bit_speed_error_rad_s",
    "severity": "severity_error",
}


def compare_models(
    case: Case,
    critical: bool = True,
    points: int = 6001,
    progress: Progress | None = None,
    converge: bool = False,
    tolerance: float = 0.01,
) -> tuple[list[dict], dict]:
    """(rows, sampled curves by label) for every model applicable to ``case``.

    With ``converge``, the lumped and distributed rows are refined until their run
    quantities (and critical WOB) converge to ``tolerance``
    (:func:`stickslip.studies.convergence.converge`); each row then carries the elements it
    reached, ``converged`` and the discretisation error of each quantity (keys
    :data:`ERROR_KEYS` and ``critical_wob_error_N``; None without ``converge``, 0 for a model
    with nothing to refine). ``progress(done, total)`` is told the fraction done
    (:mod:`stickslip.solvers.progress`): each row an equal share, its runs and bisections
    included.
    """
    from .convergence import ONSET_TRANSIENT, critical_quantity, refinable, run_quantities
    from .convergence import converge as ladder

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
            start, stop = i / len(variants), (i + 1) / len(variants)
            split = start + (stop - start) * _RUN_SHARE if critical else stop
            extra = {"elements": variant.elements, "converged": None, "critical_wob_error_N": None}
            extra |= dict.fromkeys(ERROR_KEYS.values())
            if converge:
                split = start + (stop - start) * 0.5 if critical else stop
                if refinable(variant):
                    found = ladder(variant, run_quantities, tolerance=tolerance, progress=part(progress, start, split))
                    extra["elements"] = found.levels[-1].elements
                    extra["converged"] = found.converged
                    extra |= {key: found[name].error for name, key in ERROR_KEYS.items()}
                    fine = variant.replace(elements=found.levels[-1].elements, element_length=None)
                else:
                    extra["converged"] = True
                    extra |= dict.fromkeys(ERROR_KEYS.values(), 0.0)
                    fine = variant
                model = build_model(fine)
                result = model.simulate()
                wc = None
                if critical:
                    onsets = ladder(
                        variant,
                        lambda c: critical_quantity(c, min(tolerance / 4.0, 2e-3)),
                        tolerance=tolerance,
                        progress=part(progress, split, stop),
                    )
                    onset = onsets["critical_wob"]
                    wc = onset.value
                    if wc is None:  # NaN: sticking only as a transient; inf: no onset found
                        wc = float("nan") if onsets["onset"].value == ONSET_TRANSIENT else float("inf")
                    extra["critical_wob_error_N"] = onset.error
                    extra["converged"] = extra["converged"] and onset.converged
            else:
                model = build_model(variant)
                with reporting(part(progress, start, split)):
                    result = model.simulate()
                wc = model.critical_wob(progress=part(progress, split, stop)) if critical else None
            summary = model.summary(result)
            row = {
                "label": label,
                "model": model.name,
                "natural_frequency_rad_s": float(model.natural_frequencies(1)[0]),
                **run_summary_record(summary),
                "critical_wob_N": wc,
                **extra,
            }
            rows.append(row)
            curves[label] = result.sample(grid)
            if progress is not None:
                progress(stop, 1.0)
    return rows, curves
