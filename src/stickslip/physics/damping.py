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
