"""The distributed string model: the torsional wave equation along the sections.

The bit end (:func:`~stickslip.physics.bit.bit_end_inertia`, the rule the lumped chain
shares): a rigid BHA is lumped on the bit (its inertia plus ``model.bit_inertia`` plus a
given ``[bit] inertia``); a discretised BHA's bit carries the bit body (the case's
``[bit] inertia``, else the estimate pi rho R_B^5) plus ``model.bit_inertia``, so a
velocity-weakening law never meets a massless wave end; the solver refuses a setup whose
weakening slope the bit cannot resolve
(:func:`~stickslip.solvers.characteristics.bit_resolution`).

Along-string damping (``[damping] string_ratio`` at ``string_frequency``): the sections get
the stiffness-proportional coefficient beta = 2 zeta_s / omega_s [s], so mode n is damped
by beta omega_n / 2 (plus the bit damper and the mud's ``viscous_damping``,
:meth:`DistributedModel.modal_damping`).

Discretisation: ``element_length`` (or ``elements`` over the modelled length) is the cell;
every section is rounded to whole cells (|dL| <= cell / 2, reported by
:attr:`~stickslip.solvers.characteristics.WaveString.length_errors`), so any cell is valid
and :func:`refine` halves it for a convergence study.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np

from ..config.case import Case
from ..config.well import drag_sections
from ..errors import InputError, PhysicsWarning, require_positive
from ..physics.bit import bit_end_inertia
from ..solvers.characteristics import WaveString, weakening_slope
from ..systems.modes import distributed_frequencies, distributed_mode_shape, first_frequency
from .base import BaseModel, bit_friction, register_model, top_drive, top_impedance
from .resources import check_run

LOSSLESS_WEAKENING_NOTE = (
    "lossless string (damping.string_ratio = 0, the singular limit) with a velocity-weakening bit: the bit "
    "reflects waves with a gain above 1 at every frequency the grid carries, so the run chatters at the grid "
    "scale and does not converge; set damping.string_ratio > 0 (default 0.05)"
)
DEFAULT_CELL = 10.0  # m, distributed cell length when the case gives neither cells nor a length


class DistributedModel(BaseModel):
    """Torsional wave equation along the sections (method of characteristics)."""

    name = "distributed"

    def wave_string(self) -> WaveString:
        c = self.case
        if c.string is None:
            raise InputError("model", "distributed", "[[sections]] in the case file")
        if c.damping_placement == "string":
            raise InputError("damping.placement", "string", "'bit' for the distributed model (lossless sections)")
        flags = c.string.bha_flags
        rigid = c.bha == "rigid"
        sections = [s for s, f in zip(drag_sections(c), flags) if not (rigid and f)]
        if not sections:
            raise InputError("bha", "rigid", "at least one section above the BHA")
        lumped = sum(s.mass_moment_of_inertia for s, f in zip(c.string.sections, flags) if rigid and f)
        bit = lumped + bit_end_inertia(rigid, c.bit_radius, c.bit_inertia, c.bit_body_inertia)
        omega_1 = first_frequency(tuple(sections), bit)
        top = top_drive(c, top_impedance(c), omega_1)
        if c.elements is not None:
            cell = sum(s.length for s in sections) / c.elements
        else:
            cell = c.element_length or DEFAULT_CELL
        ws = WaveString(
            tuple(sections), bit_friction(c), c.rotary_speed, cell, top, c.damping, bit, c.inputs, string_beta(c)
        )
        from .contact import wall_law, wave_wall  # string-wall friction ([well])

        wall = wave_wall(self, ws)
        if wall is None:
            return ws
        return dataclasses.replace(ws, wall=wall, wall_law=wall_law(c))

    @property
    def cell(self) -> float:
        """The cell length of this case [m] (``elements`` or ``element_length``, default 10 m)."""
        return self.wave_string().cell

    def natural_frequencies(self, count: int = 5) -> np.ndarray:
        ws = self.wave_string()
        return distributed_frequencies(ws.sections, count, ws.bit_inertia)

    def simulate(self, duration: float | None = None):
        check_run(self, self._run_time(duration))  # resource estimate (models.resources)
        ws = self.wave_string()
        if ws.string_damping == 0.0 and float(np.max(weakening_slope(ws.friction.law))) > 0.0:
            warnings.warn(LOSSLESS_WEAKENING_NOTE, PhysicsWarning, stacklevel=2)
        return ws.simulate(self._run_time(duration), self.case.start)

    def modal_damping(self, count: int = 5) -> np.ndarray:
        """Damping ratio of each of the first ``count`` modes (table fixed, bit free) [-]:
        zeta_n = beta omega_n / 2 + (int c_v phi^2 dx + c_b phi(L)^2) / (2 omega_n m_n),
        m_n = int rho I_p phi^2 dx + J_b phi(L)^2 over the exact mode shape phi. The
        Kelvin-Voigt part is exact (stiffness-proportional damping keeps the modes); the
        mud's drag and the bit damper are the first-order (Rayleigh) estimate, exact for a
        uniform drag c_v / (rho I_p) (c_v / (2 rho I_p omega_n)) and good while they are light."""
        ws = self.wave_string()
        omegas = distributed_frequencies(ws.sections, count, ws.bit_inertia)
        total = sum(s.length for s in ws.sections)
        points = 4001
        counts = [max(2, int(points * s.length / total)) for s in ws.sections]
        zetas = []
        for omega in omegas:
            _, shape = distributed_mode_shape(ws.sections, omega, points)
            mass, drag, start = ws.bit_inertia, ws.bit_damping, 0
            for section, n in zip(ws.sections, counts):
                phi2 = shape[start : start + n] ** 2
                start += n
                integral = float(np.trapezoid(phi2, dx=section.length / (n - 1)))
                mass += section.density * section.polar_moment_of_area * integral
                drag += section.viscous_damping * integral
            zetas.append(ws.string_damping * omega / 2.0 + drag / (2.0 * omega * mass))
        return np.array(zetas)

    def steady_chain(self):
        """A lumped chain of the same case: its linearised steady rotation stands in for the
        wave string's (the chain's modes converge to the string's under refinement)."""
        from .lumped import LumpedModel

        return LumpedModel(self.case).chain()

    def mode_shapes(self, count: int = 5):
        """Exact mode shapes of the sectioned continuous string along its depth."""
        ws = self.wave_string()
        omegas = distributed_frequencies(ws.sections, count, ws.bit_inertia)
        return omegas, [distributed_mode_shape(ws.sections, w) for w in omegas]


def string_beta(case: Case) -> float:
    """beta = 2 zeta_s / omega_s [s] of the case's along-string damping (0: lossless)."""
    return case.damping_spec.string_beta


def refine(case: Case, factor: float = 2.0) -> Case:
    """The case with the distributed cell divided by ``factor`` (> 0), as ``element_length``
    (``elements`` cleared): valid for every case, each section rounded to whole cells of
    the new length (module doc)."""
    factor = require_positive("factor", factor)
    cell = DistributedModel(case).cell
    return case.replace(elements=None, element_length=cell / factor)


register_model("distributed", DistributedModel)
