"""Damping variants of the 1-DOF model and the damping coefficient from a damping ratio.

The paper's eq. 5 prints absolute damping ``c th'`` but its solution eq. 6 (particular
solution ``phi t - mu_k W_B R_B/K_D``) holds only for damping on the relative speed
``c (th' - phi)``; its stick phase then ends on the spring torque alone (eq. 9 and the
27.5 rad threshold in Sec. 3). The variants:

``paper``
    relative damping c (th' - phi) while slipping; a stuck bit breaks away when the
    spring torque K_D |th_Br| reaches the static limit (damping ignored in stick).
    Reproduces every number in Tang et al. (2017).
``absolute``
    damping c th' on the bit's absolute speed (mud drag on the bit), in both phases.
    Self-consistent; a stuck bit feels the spring torque only.
``relative``
    damping c (th' - phi) in both phases (material damping of the string): a stuck bit
    feels the spring torque plus c phi. Self-consistent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InputError


@dataclass(frozen=True)
class DampingModel:
    """Where the viscous damping acts.

    Parameters
    ----------
    name : str
        ``"paper"``, ``"absolute"`` or ``"relative"``.
    slip_relative : bool
        In slip the damping torque is c (th' - phi) if True, c th' if False.
    stick_includes_damping : bool
        While stuck the torque on the bit includes the damping torque c phi.
    description : str
        One line for help texts and reports.
    """

    name: str
    slip_relative: bool
    stick_includes_damping: bool
    description: str


PAPER = DampingModel(
    "paper",
    True,
    False,
    "relative damping c(th'-phi) in slip, break-away on spring torque (Tang et al. 2017)",
)
ABSOLUTE = DampingModel("absolute", False, False, "absolute damping c*th' (drag on the bit) in both phases")
RELATIVE = DampingModel("relative", True, True, "relative damping c(th'-phi) in both phases")

DAMPING_MODELS: dict[str, DampingModel] = {m.name: m for m in (PAPER, ABSOLUTE, RELATIVE)}


def damping_model(name: str | DampingModel) -> DampingModel:
    """Look up a damping variant by name (``paper``, ``absolute``, ``relative``)."""
    if isinstance(name, DampingModel):
        return name
    key = str(name).strip().lower()
    if key not in DAMPING_MODELS:
        raise InputError("damping_model", name, "one of " + ", ".join(DAMPING_MODELS))
    return DAMPING_MODELS[key]


def damping_coefficient(damping_ratio: float, stiffness: float, inertia: float) -> float:
    """c = 2 zeta sqrt(K J) [N m s/rad] (paper: zeta = c / (2 J sqrt(K/J)))."""
    return 2.0 * damping_ratio * math.sqrt(stiffness * inertia)


def couette_drag_per_length(viscosity: float, pipe_radius: float, hole_radius: float) -> float:
    """Viscous mud drag on a pipe turning in its hole, per unit length [N m s/rad per m].

    c_v = 4 pi mu r_o^2 r_h^2 / (r_h^2 - r_o^2): the torque per unit length and unit
    angular speed on a cylinder of radius r_o turning concentrically in a stationary one of
    radius r_h filled with a Newtonian fluid of viscosity mu in laminar (circular Couette)
    flow, u_theta = A r + B / r (Landau and Lifshitz, *Fluid Mechanics*, 2nd ed., 1987,
    Sec. 18, flow between rotating cylinders). Narrow gap: 2 pi mu r_o^3 / (r_h - r_o).

    Parameters
    ----------
    viscosity : float
        mu [Pa s], >= 0 (for a drilling mud its plastic viscosity PV = theta_600 -
        theta_300 [cP] from the viscometer dial readings, API RP 13D; the yield stress's
        constant torque is not included, so the drag is a lower bound).
    pipe_radius, hole_radius : float
        r_o < r_h [m].

    Notes
    -----
    Laminar while the Taylor number stays below its critical value (~1700 for a narrow gap,
    Ta = (rho Omega r_o / mu)^2 (r_h - r_o)^3 / r_o); above it Taylor vortices raise the
    drag. The pipe's eccentricity in a deviated hole (it lies on the low side) is not
    modelled.
    """
    if not (math.isfinite(viscosity) and viscosity >= 0.0):
        raise InputError("mud_viscosity", viscosity, "a viscosity >= 0 [Pa s]")
    if not (0.0 < pipe_radius < hole_radius and math.isfinite(hole_radius)):
        raise InputError("hole_diameter", 2.0 * hole_radius, f"> the pipe's outer diameter {2.0 * pipe_radius:.4g} m")
    return 4.0 * math.pi * viscosity * pipe_radius**2 * hole_radius**2 / (hole_radius**2 - pipe_radius**2)
