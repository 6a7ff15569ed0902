"""Run settings that the front ends (CLI, studies) share with the models, defined once.

* :data:`CRITICAL_RTOL`, :data:`MAX_CRITICAL_WOB`: relative tolerance and upper limit of
  the bisected critical WOB (:func:`stickslip.models.base.bisect_critical_wob`), reported
  with its results.
* :func:`sampling_step`: the default sampling step of a simulated run's series.
* :func:`uses_closed_form`: whether a model's runs are the exact closed-form pendulum
  (:mod:`stickslip.solvers.closed_form`, with its own summary and exact onset).
"""

from __future__ import annotations

#: Relative tolerance of the critical WOB found by bisection on the simulated outcome [-].
CRITICAL_RTOL = 2e-3

#: Highest WOB the bisection tries before it reports no critical WOB (inf) [N].
MAX_CRITICAL_WOB = 1e8

#: Longest default sampling step of a run's series [s].
MAX_SAMPLING_STEP = 0.005

#: Samples per first natural period at least [-].
SAMPLES_PER_PERIOD = 200


def sampling_step(model) -> float:
    """Default sampling step [s] of a run's series: min(5 ms, T_1 / 200).

    Parameters
    ----------
    model : Model
        A string model; its ``first_period`` T_1 [s] (2 pi / omega_1, string fixed at the
        table, bit free) sets the step, so every period is drawn with 200 points or more.
    """
    return min(MAX_SAMPLING_STEP, model.first_period / SAMPLES_PER_PERIOD)


def uses_closed_form(model) -> bool:
    """True when ``model`` runs the closed-form pendulum (Coulomb friction under a prescribed
    table speed, Tang et al. 2017 eqs. 9-12): its runs are a
    :class:`~stickslip.solvers.closed_form.Solution` and its critical WOB is exact."""
    return model.name == "pendulum" and bool(getattr(model, "closed_form", False))
