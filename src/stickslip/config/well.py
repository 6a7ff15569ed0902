"""The case's string in its hole: the well path and the static torque and drag.

Joins a case's sections (:class:`~stickslip.physics.geometry.DrillString`) and its
``[well]`` (:class:`~stickslip.config.parts.Well`: survey, mud density, wall friction) into
the soft-string model of :mod:`stickslip.physics.torque_drag`:

* the string hangs from MD 0 with the bit face at MD = the sum of the section lengths
  (:func:`~stickslip.physics.survey.check_depth` reports a string shorter than the survey
  TD, and one longer, whose extra length is taken straight on below the last station);
  without a survey the hole is vertical;
* each section's buoyed weight per metre is (rho - rho_mud) A g on its body annulus, its
  contact radius r [m] the section's ``contact_diameter`` / 2 (the tool joints', which touch
  the wall; the component importer fills it from a table's tool-joint OD), without one its
  outer radius (:attr:`~stickslip.physics.geometry.Section.contact_radius`); the radius
  enters the torque only (M_t = M_b + mu N r), not N, the drag or the weight;
* the elements are the union of the section boundaries and the survey stations, cut to
  ``max_length`` (default 10 m), then every element halved; the numbers reported are those
  of the halved grid, with the discretisation error estimated by Richardson's rule from
  the two (the scheme is second order: |coarse - fine| / 3);
* on bottom the bit carries the case's WOB and the torque on bit T_k = mu_k W R_bar (the
  Coulomb bit in steady rotation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..physics.survey import DepthCheck, Survey, WellPath, check_depth, extended
from ..physics.torque_drag import LOAD_CASES, StringLoads, TorqueDrag, buoyed_weight_per_length, refine_grid

DEFAULT_ELEMENT = 10.0  # [m]
#: Shortest T&D element [m]: the balance runs element by element (0.1 m: ~3e4 elements on
#: a 3 km string, ~1 s; the scheme is second order, so 1 m is already within ~1e-8).
MIN_ELEMENT = 0.1


def section_boundaries(case) -> np.ndarray:
    """MD of the section boundaries [m], 0 at the top, the bit last."""
    return np.concatenate([[0.0], np.cumsum([s.length for s in case.string.sections])])


def hole(case) -> tuple[Survey, DepthCheck]:
    """The case's survey (vertical to the bit without one) extended to the bit if the
    string is longer, and the depth check (module doc)."""
    length = case.string.length
    survey = case.well.survey
    if survey is None:
        survey = Survey((0.0, length), (0.0, 0.0), (0.0, 0.0))
    check = check_depth(survey, length)
    return extended(survey, length), check


def string_loads(case, grid: np.ndarray) -> StringLoads:
    """Buoyed weight, contact radius and wall friction of the elements between ``grid`` depths."""
    bounds = section_boundaries(case)
    middle = 0.5 * (grid[:-1] + grid[1:])
    index = np.clip(np.searchsorted(bounds, middle, side="right") - 1, 0, len(case.string.sections) - 1)
    sections = case.string.sections
    weight = np.array(
        [
            buoyed_weight_per_length(
                s.density, math.pi / 4 * (s.outer_diameter**2 - s.inner_diameter**2), case.mud_density
            )
            for s in sections
        ]
    )[index]
    radius = np.array([s.contact_radius for s in sections])[index]
    return StringLoads(grid, weight, radius, case.contact_friction)


def element_grid(case, survey: Survey, max_length: float) -> np.ndarray:
    """Section boundaries and the survey stations above the bit, cut to ``max_length``."""
    bounds = section_boundaries(case)
    stations = np.asarray(survey.md)
    stations = stations[(stations > 0.0) & (stations < bounds[-1])]
    return refine_grid(bounds, stations, max_length=max_length)


@dataclass(frozen=True)
class WellLoads:
    """Static torque and drag of a case (module doc).

    Attributes
    ----------
    path : WellPath
        The minimum-curvature path (extended to the bit if needed).
    check : DepthCheck
        String length against the survey TD.
    cases : dict of str -> TorqueDrag
        The four load cases (:data:`~stickslip.physics.torque_drag.LOAD_CASES`).
    errors : dict of str -> (float, float)
        Estimated discretisation error of each case's hookload [N] and surface torque [N m].
    torque_on_bit : float
        [N m].
    max_length : float
        Longest element of the reported (halved) grid [m].
    """

    path: WellPath
    check: DepthCheck
    cases: dict = field(repr=False)
    errors: dict = field(repr=False)
    torque_on_bit: float = 0.0
    max_length: float = DEFAULT_ELEMENT
    surveyed: bool = True

    def summary(self) -> dict:
        """Plain numbers (SI keys with units) for reports and JSON."""
        out = {
            "survey": "given" if self.surveyed else "none (vertical hole)",
            "survey_td_m": self.check.total_depth if self.surveyed else None,
            "bit_depth_m": self.check.string_length,
            "bit_tvd_m": float(self.path.at([self.check.string_length])["tvd"][0]),
            "string_below_survey_m": self.check.extension,
            "depth_note": self.check.note,
            "max_inclination_deg": math.degrees(float(np.max(self.path.inclination))),
            "max_dogleg_severity_deg_30m": math.degrees(float(np.max(self.path.dogleg_severity))) * 30.0,
            "torque_on_bit_Nm": self.torque_on_bit,
            "element_length_m": self.max_length,
        }
        for name, result in self.cases.items():
            key = name.replace(" ", "_")
            herr, terr = self.errors[name]
            out[f"hookload_{key}_N"] = result.hookload
            out[f"hookload_{key}_error_N"] = herr
            if LOAD_CASES[name][1]:
                out[f"surface_torque_{key}_Nm"] = result.surface_torque
                out[f"surface_torque_{key}_error_Nm"] = terr
        rotating = self.cases["rotating on bottom"]
        out["max_normal_force_per_length_N_m"] = float(np.max(rotating.normal_force_per_length))
        return out


def torque_and_drag(case, max_length: float = DEFAULT_ELEMENT) -> WellLoads:
    """The four static load cases of ``case`` (module doc), with their error estimates;
    ``max_length`` [m] at least :data:`MIN_ELEMENT`."""
    from ..errors import InputError
    from ..physics import torque_drag as td

    if not (isinstance(max_length, (int, float)) and math.isfinite(max_length) and max_length >= MIN_ELEMENT):
        raise InputError("max_length", max_length, f"an element length >= {MIN_ELEMENT:g} m (finite)")

    survey, check = hole(case)
    path = survey.path()
    tob = case.kinetic_torque

    def solve(grid):
        loads = string_loads(case, grid)
        return {name: td.torque_and_drag(path, loads, name, wob=case.wob, torque_on_bit=tob) for name in LOAD_CASES}

    grid = element_grid(case, survey, max_length)
    halved = np.sort(np.concatenate([grid, 0.5 * (grid[:-1] + grid[1:])]))
    coarse = solve(grid)
    fine = solve(halved)
    errors = {
        name: (
            abs(coarse[name].hookload - fine[name].hookload) / 3.0,
            abs(coarse[name].surface_torque - fine[name].surface_torque) / 3.0,
        )
        for name in LOAD_CASES
    }
    return WellLoads(path, check, fine, errors, tob, max_length / 2.0, case.well.survey is not None)


def rotating_normal_force(case, boundaries: np.ndarray, on_bottom: bool = True) -> np.ndarray:
    """Wall contact force N [N] on each interval between ``boundaries`` (MD from the top,
    e.g. a lumped chain's element ends) in steady rotation, summed from T&D elements no
    longer than :data:`DEFAULT_ELEMENT` that respect those boundaries."""
    from ..physics import torque_drag as td

    survey, _ = hole(case)
    path = survey.path()
    grid = refine_grid(element_grid(case, survey, DEFAULT_ELEMENT), boundaries, max_length=DEFAULT_ELEMENT)
    loads = string_loads(case, grid)
    name = "rotating on bottom" if on_bottom else "rotating off bottom"
    result: TorqueDrag = td.torque_and_drag(path, loads, name, wob=case.wob, torque_on_bit=case.kinetic_torque)
    owner = np.clip(np.searchsorted(boundaries, 0.5 * (grid[:-1] + grid[1:]), side="right") - 1, 0, len(boundaries) - 2)
    return np.bincount(owner, weights=result.normal_force, minlength=len(boundaries) - 1)


def drag_sections(case) -> tuple:
    """The case's sections with their mud drag (``viscous_damping`` [N m s/rad per m]): a
    section's own value where it gives one (> 0), else with ``[well] mud_viscosity`` > 0
    the laminar Couette drag of the section turning in the hole
    (:func:`~stickslip.physics.damping.couette_drag_per_length`; hole: ``hole_diameter``,
    default the bit diameter), on the body's outer radius (not the tool joints'
    ``contact_diameter``: the joints are a few % of the length). Without a mud viscosity:
    the sections as they are."""
    import dataclasses

    from ..physics.damping import couette_drag_per_length

    sections = tuple(case.string.sections)
    if case.mud_viscosity == 0.0:
        return sections
    hole = case.hole_diameter if case.hole_diameter is not None else 2.0 * case.bit_radius
    return tuple(
        s
        if s.viscous_damping > 0.0
        else dataclasses.replace(
            s, viscous_damping=couette_drag_per_length(case.mud_viscosity, s.outer_diameter / 2.0, hole / 2.0)
        )
        for s in sections
    )
