"""Result records with SI keys suffixed by their unit (for JSON, CSV and reports)."""

from __future__ import annotations

import math

import numpy as np

from ..analysis.pendulum import Summary
from ..config.case import Case

#: CSV columns of a run, the same for every model: each key of
#: :data:`~stickslip.solvers.phases.SAMPLE_UNITS` with its SI unit.
TIMESERIES_COLUMNS = {
    "time": "time_s",
    "table_angle": "table_angle_rad",
    "table_speed": "table_speed_rad_s",
    "bit_angle": "bit_angle_rad",
    "bit_speed": "bit_speed_rad_s",
    "relative_angle": "relative_angle_rad",
    "relative_speed": "relative_speed_rad_s",
    "driving_torque": "driving_torque_Nm",
    "damping_torque": "damping_torque_Nm",
    "friction_torque": "friction_torque_Nm",
    "top_torque": "top_torque_Nm",
    "stuck": "stuck",
}


def case_record(case: Case) -> dict:
    """Inputs and derived constants of a case."""
    pendulum = case.pendulum()
    record = {
        "case": case.name,
        "damping_model": case.damping_model.name,
        "wob_N": case.wob,
        "rotary_speed_rad_s": case.rotary_speed,
        "rotary_speed_rpm": case.rotary_speed * 60.0 / (2.0 * math.pi),
        "bit_radius_m": case.bit_radius,
        "equivalent_bit_radius_m": case.equivalent_radius,
        "mu_static": case.mu_static,
        "mu_kinetic": case.mu_kinetic,
        "inertia_kg_m2": pendulum.inertia,
        "stiffness_N_m_rad": pendulum.stiffness,
        "damping_ratio": pendulum.damping_ratio,
        "damping_coefficient_N_m_s_rad": pendulum.damping,
        "natural_frequency_rad_s": pendulum.natural_frequency,
        "damped_frequency_rad_s": pendulum.damped_frequency,
        "decay_rate_1_s": pendulum.decay_rate,
        "static_torque_N_m": pendulum.static_torque,
        "kinetic_torque_N_m": pendulum.kinetic_torque,
        "break_away_relative_angle_rad": pendulum.break_away_angle(),
        "duration_s": case.duration,
    }
    if case.string is not None:
        record["string_length_m"] = case.string.length
        record["sections"] = [_section_record(s) for s in case.string.sections]
    return record


def _section_record(s) -> dict:
    """One section's metadata; ``contact_diameter_m`` only where the section sets one
    (without it the wall torque's lever arm is the body OD / 2)."""
    out = {
        "name": s.name,
        "length_m": s.length,
        "outer_diameter_m": s.outer_diameter,
        "inner_diameter_m": s.inner_diameter,
    }
    if s.contact_diameter is not None:
        out["contact_diameter_m"] = s.contact_diameter
    out.update(
        {
            "density_kg_m3": s.density,
            "shear_modulus_Pa": s.shear_modulus,
            "torsional_stiffness_N_m_rad": s.torsional_stiffness,
            "real_inertia_kg_m2": s.mass_moment_of_inertia,
        }
    )
    return out


def summary_record(summary: Summary) -> dict:
    """Outcome of a run; values that do not apply are None (JSON null)."""
    coefficients = summary.slip_coefficients
    return {
        "stick_slip": summary.stick_slip,
        "regime": summary.regime,
        "slip_duration_s": summary.slip_duration,
        "stick_duration_s": summary.stick_duration,
        "period_s": summary.period,
        "cycles": summary.cycles,
        "first_stop_time_s": summary.first_stop_time,
        "first_stop_relative_angle_rad": summary.first_stop_relative_angle,
        "max_bit_speed_rad_s": summary.max_bit_speed,
        "min_bit_speed_rad_s": summary.min_bit_speed,
        "limit_cycle_max_bit_speed_rad_s": summary.limit_cycle_max_bit_speed,
        "speed_ratio": summary.speed_ratio,
        "severity": summary.severity,
        "steady_lag_rad": summary.steady_lag,
        "steady_relative_angle_rad": summary.steady_relative_angle,
        "slip_coefficients": None
        if coefficients is None
        else {
            "amplitude_rad": coefficients.amplitude,
            "phase_rad": coefficients.phase,
            "decay_rate_1_s": coefficients.decay_rate,
            "damped_frequency_rad_s": coefficients.damped_frequency,
            "offset_rad": coefficients.offset,
        },
    }


def timeseries_columns(samples: dict) -> dict:
    """Sampled solution renamed to unit-suffixed CSV columns."""
    return {TIMESERIES_COLUMNS[key]: samples[key] for key in TIMESERIES_COLUMNS}


def model_record(model) -> dict:
    """The model, its discretisation, boundaries, friction law and first frequencies; the
    same keys for every model (None where a key does not apply to it)."""
    case = model.case
    record = {
        "model": model.name,
        "friction_law": case.law.name,
        "top": case.top.kind,
        "start": case.start,
        "natural_frequencies_rad_s": [float(w) for w in model.natural_frequencies(3)],
        "equivalent": None,
        "solver": None,
        "elements": None,
        "bha": None,
        "damping_placement": None,
        "cells": None,
        "time_step_s": None,
        "section_length_errors_m": None,
    }
    if model.name == "pendulum":
        record["equivalent"] = case.equivalent if case.inertia is None else "given"
        record["solver"] = "closed form" if model.closed_form else "chain (exact stick, event-driven)"
    if model.name == "lumped":
        chain = model.chain()
        record["elements"] = len(chain.inertias)
        record["bha"] = case.bha
        record["damping_placement"] = "given" if case.chain is not None else case.damping_placement
        record["solver"] = "chain (exact stick, event-driven)"
    if model.name == "distributed":
        ws = model.wave_string()
        record["cells"] = ws.cells
        record["time_step_s"] = ws.time_step
        record["section_length_errors_m"] = ws.length_errors
        record["bha"] = case.bha
        record["solver"] = "method of characteristics"
    return record


def run_summary_record(summary) -> dict:
    """A :class:`~stickslip.analysis.outcome.RunSummary` with unit-suffixed keys."""
    return {
        "stick_slip": summary.stick_slip,
        "regime": summary.regime,
        "period_s": summary.period,
        "slip_duration_s": summary.slip_duration,
        "stick_duration_s": summary.stick_duration,
        "stick_fraction": summary.stick_fraction,
        "cycles": summary.cycles,
        "max_bit_speed_rad_s": summary.max_bit_speed,
        "min_bit_speed_rad_s": summary.min_bit_speed,
        "peak_bit_speed_rad_s": summary.peak_bit_speed,
        "speed_ratio": summary.speed_ratio,
        "severity": summary.severity,
        "window_start_s": summary.window_start,
    }


def equivalents_record(case) -> list[dict]:
    """J, K, omega_n and the exact critical WOB of each equivalent-pendulum rule."""
    from ..config.case import EQUIVALENTS
    from ..errors import quiet_physics

    rows = []
    for rule in EQUIVALENTS:
        with quiet_physics():  # a derived figure of the case: its model's notes are the case's
            variant = case.replace(equivalent=rule, inertia=None, stiffness=None, model="pendulum")
        J, K = variant.equivalent_inertia, variant.equivalent_stiffness
        rows.append(
            {
                "equivalent": rule,
                "inertia_kg_m2": J,
                "stiffness_N_m_rad": K,
                "natural_frequency_rad_s": math.sqrt(K / J),
                "critical_wob_N": variant.critical_wob(),
            }
        )
    return rows


#: Outcome keys of :func:`run_record`, the same for every model.
OUTCOME_KEYS = (
    "stick_slip",
    "regime",
    "slip_duration_s",
    "stick_duration_s",
    "period_s",
    "cycles",
    "stick_fraction",
    "first_stop_time_s",
    "first_stop_relative_angle_rad",
    "max_bit_speed_rad_s",
    "min_bit_speed_rad_s",
    "peak_bit_speed_rad_s",
    "limit_cycle_max_bit_speed_rad_s",
    "speed_ratio",
    "severity",
    "steady_lag_rad",
    "steady_relative_angle_rad",
    "slip_coefficients",
    "window_start_s",
    "critical_wob_N",
    "summary",
)


def _first_stop(run) -> tuple[float | None, float | None]:
    """Time [s] and relative angle [rad] of the first bit stop of any model's run."""
    for phase in run.phases:
        if phase.kind == "slip" and phase.outcome == "stop":
            return float(phase.end), float(run.sample([phase.end])["relative_angle"][0])
    return None, None


def run_record(model, run, window=None) -> dict:
    """Everything ``stickslip run --json`` prints about a run: the case, the model and the
    outcome, with the same keys for every model (None, JSON null, where a value does not
    apply or is not known).

    The exact pendulum (Coulomb friction, prescribed speed) is summarised exactly from its
    events (:func:`stickslip.analysis.pendulum.analyse`; ``summary = "exact"``), every
    other run over the window of :mod:`stickslip.analysis.outcome` (``summary =
    "window"``); ``stick_fraction``, ``peak_bit_speed`` and ``window_start`` are those of
    the window for every model. ``critical_wob_N`` is the exact onset where a closed form
    exists, None otherwise (``stickslip critical`` bisects the simulated models).
    ``window`` is the run's :meth:`summary`, if already computed.
    """
    from ..analysis.pendulum import analyse

    case = model.case
    window = model.summary(run) if window is None else window
    outcome = dict.fromkeys(OUTCOME_KEYS)
    outcome.update(
        stick_fraction=window.stick_fraction,
        peak_bit_speed_rad_s=window.peak_bit_speed,
        window_start_s=window.window_start,
    )
    exact = model.name == "pendulum" and model.closed_form
    if exact:
        outcome.update(summary_record(analyse(run)), summary="exact", critical_wob_N=case.critical_wob())
    else:
        outcome.update({k: v for k, v in run_summary_record(window).items() if k in outcome})
        first_time, first_angle = _first_stop(run)
        end = run.sample([run.duration])
        steady = window.regime == "steady"
        limit_cycle_max = None
        if window.cycles >= 2:
            breaks = [ph.end for ph in run.phases if ph.kind == "stick" and ph.outcome == "break-away"]
            t = np.linspace(breaks[-2], breaks[-1], 4001)
            limit_cycle_max = float(np.max(run.sample(t)["bit_speed"]))
        outcome.update(
            summary="window",
            first_stop_time_s=first_time,
            first_stop_relative_angle_rad=first_angle,
            limit_cycle_max_bit_speed_rad_s=limit_cycle_max,
            steady_lag_rad=-float(end["relative_angle"][0]) if steady else None,
            steady_relative_angle_rad=float(end["relative_angle"][0]) if steady else None,
        )
    return {**case_record(case), **model_record(model), **outcome}
