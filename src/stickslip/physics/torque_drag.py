"""Soft-string torque and drag along a survey (Johancsik, Friesen & Dawson 1984), with buoyancy.

The string is a cable lying on the wall of the hole (no bending stiffness, no buckling):
each element between depths s_t < s_b (MD, down the hole) carries the axial force F
(tension positive; the effective, buoyed force) at its ends, F_t at the top and F_b at the
bottom, its buoyed weight w dL and a wall contact force N. Johancsik et al. (1984), SPE
11380-PA, eqs. 1-3, balance an element with the average tension; here the balance is written
exactly for the element as the chord between its end tangents t_1, t_2 (unit vectors of the
minimum-curvature path, :mod:`stickslip.physics.survey`), with the mean direction
t_m = (t_1 + t_2)/|t_1 + t_2| and the dogleg beta between t_1 and t_2. Since
F_b t_2 - F_t t_1 = F_m (t_2 - t_1) + (F_b - F_t)/2 (t_1 + t_2) with F_m = (F_t + F_b)/2, and
t_2 - t_1 is normal to t_m:

    N = | F_m (t_2 - t_1) + w dL (z - (z . t_m) t_m) |                    (normal, z = down)
    F_t = F_b + w dz + s mu N / cos(beta / 2)                            (axial)
    M_t = M_b + mu N r                                                   (torque, rotating)

where dz is the element's exact vertical drop on its arcs (the chord balance gives
w dL (z . t_m) / cos(beta/2), which differs from it by O(beta^2); with dz the frictionless
string hangs exactly hydrostatically), s = +1 pulling out of hole (friction opposes the
upward motion), s = -1 running in, s = 0 rotating (Johancsik's assumption: with the pipe
turning, the whole friction force is tangential, so none acts axially); r is the contact
radius [m] (the section's ``contact_diameter`` / 2, the tool joints' on drill pipe, else
its outer radius: :attr:`~stickslip.physics.geometry.Section.contact_radius`) and mu the
string-wall friction factor. In the Johancsik scalar form this is
N = sqrt((F dA sin I)^2 + (F dI - w dL sin I)^2): tension pulls the pipe to the inside of a
build (high side) while the weight pulls it down, so they subtract where the hole builds
and add where it drops. The axial equation is implicit in F_m; it is solved per element
by a fixed-point iteration to rounding (a contraction: mu tan(beta/2) < 1 for any
sensible element). For a straight element (beta = 0) the
balance is exact: N = w dL sin I, F_t = F_b + w dL (cos I + s mu sin I); without friction
F_t = F_b + w dz exactly. For an arc the scheme is second order in dL: on a weightless arc
F_t / F_b = (1 + mu tan(beta/2)) / (1 - mu tan(beta/2)) per element, the capstan
exp(mu beta) to O(beta^3) (tests: closed forms for a straight inclined and a
constant-curvature well, and against an independent solve_ivp integration of the
continuous soft-string equations).

Buoyancy: an open-ended tube full of mud and immersed in it weighs, per metre,
w = (rho_s - rho_mud) A g with A the body annulus (Archimedes on the steel volume;
equivalently w = w_air (1 - rho_mud / rho_s), the buoyancy factor); rho_s is the section's
density (for an imported table: its linear weight on the annulus, so w_air is exact).

Load cases (:func:`torque_and_drag`): at the bit F_b = -WOB (on bottom) or 0 (off bottom),
M_b = the torque on bit (on bottom) or 0. The hookload is F at the surface (MD 0), not
counting the travelling block; the surface torque is M there.

Units: SI (m, N, N m, kg/m^3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .survey import WellPath

GRAVITY = 9.80665  # standard gravity [m/s^2]

#: Load cases: name -> (axial friction sign s, rotating?, on bottom?)
LOAD_CASES = {
    "rotating on bottom": (0, True, True),
    "rotating off bottom": (0, True, False),
    "pulling out": (1, False, False),
    "running in": (-1, False, False),
}


def buoyed_weight_per_length(density: float, area: float, mud_density: float) -> float:
    """Buoyed weight per metre w = (rho_s - rho_mud) A g [N/m] (module doc).

    Parameters
    ----------
    density : float
        Pipe density rho_s [kg/m^3].
    area : float
        Body annulus area A [m^2].
    mud_density : float
        Mud density rho_mud [kg/m^3], >= 0.
    """
    return (density - mud_density) * area * GRAVITY


def buoyancy_factor(density: float, mud_density: float) -> float:
    """BF = 1 - rho_mud / rho_s [-]: buoyed weight / weight in air."""
    return 1.0 - mud_density / density


@dataclass(frozen=True)
class StringLoads:
    """The string along the hole, as torque and drag needs it (element by element).

    Parameters
    ----------
    md : ndarray
        Element boundaries [m] from the top (0) to the bit, strictly increasing.
    weight : ndarray
        Buoyed weight per metre of each element w [N/m] (may be < 0 in a heavy mud).
    radius : ndarray
        Contact radius of each element r [m], > 0.
    friction : ndarray
        String-wall friction factor of each element mu [-], >= 0.
    """

    md: np.ndarray
    weight: np.ndarray
    radius: np.ndarray
    friction: np.ndarray

    def __post_init__(self) -> None:
        md = np.asarray(self.md, dtype=float)
        n = md.size - 1
        if n < 1 or np.any(np.diff(md) <= 0.0) or md[0] < 0.0:
            raise InputError("md", md.tolist()[:5], "element boundaries >= 0, strictly increasing")
        arrays = {}
        for name in ("weight", "radius", "friction"):
            a = np.broadcast_to(np.asarray(getattr(self, name), dtype=float), (n,)).copy()
            if not np.all(np.isfinite(a)):
                raise InputError(name, a.tolist()[:5], "finite numbers")
            arrays[name] = a
        if np.any(arrays["radius"] <= 0.0):
            raise InputError("radius", arrays["radius"].tolist()[:5], "contact radii > 0 [m]")
        if np.any(arrays["friction"] < 0.0):
            raise InputError("friction", arrays["friction"].tolist()[:5], "friction factors >= 0")
        object.__setattr__(self, "md", md)
        for name, a in arrays.items():
            object.__setattr__(self, name, a)


@dataclass(frozen=True)
class TorqueDrag:
    """Torque and drag of one load case.

    Attributes
    ----------
    case : str
        The load case (:data:`LOAD_CASES`).
    md : ndarray
        Element boundaries [m], top to bit.
    axial_force : ndarray
        F at the boundaries [N] (tension positive; effective force).
    torque : ndarray
        M at the boundaries [N m] (0 when not rotating).
    normal_force : ndarray
        Wall contact force of each element N [N].
    """

    case: str
    md: np.ndarray
    axial_force: np.ndarray
    torque: np.ndarray
    normal_force: np.ndarray

    @property
    def hookload(self) -> float:
        """Axial force at the surface [N] (no block weight)."""
        return float(self.axial_force[0])

    @property
    def surface_torque(self) -> float:
        """Torque at the surface [N m]."""
        return float(self.torque[0])

    @property
    def normal_force_per_length(self) -> np.ndarray:
        """N / dL of each element [N/m]."""
        return self.normal_force / np.diff(self.md)


def _element_geometry(path: WellPath, md: np.ndarray):
    state = path.at(md)
    t = state["tangent"]
    drop = np.diff(state["tvd"])  # exact vertical drop of each element on its arcs
    t1, t2 = t[:-1], t[1:]
    chord = t2 - t1
    mean = t1 + t2
    mean /= np.linalg.norm(mean, axis=1, keepdims=True)
    half = 0.5 * np.linalg.norm(chord, axis=1)  # sin(beta / 2)
    cos_half = np.sqrt(np.clip(1.0 - half**2, 0.0, 1.0))
    down = np.array([0.0, 0.0, 1.0])
    vertical = mean[:, 2]  # z . t_m
    across = down[None, :] - vertical[:, None] * mean  # z - (z . t_m) t_m
    return chord, across, drop, cos_half


def torque_and_drag(
    path: WellPath,
    loads: StringLoads,
    case: str = "rotating off bottom",
    *,
    wob: float = 0.0,
    torque_on_bit: float = 0.0,
    bit_force: float | None = None,
    tolerance: float = 1e-13,
) -> TorqueDrag:
    """Soft-string axial force, contact force and torque for one load case (module doc).

    Parameters
    ----------
    path : WellPath
        The hole (its survey must reach the bit: extend it first, :func:`survey.extended`).
    loads : StringLoads
        The string's elements.
    case : str
        ``rotating on bottom``, ``rotating off bottom``, ``pulling out``, ``running in``.
    wob : float
        Weight on bit [N], >= 0 (on-bottom cases).
    torque_on_bit : float
        Torque on bit [N m] (on-bottom rotating).
    bit_force : float, optional
        The axial force at the bit [N] (tension positive), instead of -WOB / 0: e.g. an
        overpull on a stuck bit.
    tolerance : float
        Relative change of F_t that ends an element's fixed-point iteration.

    Raises
    ------
    InputError
        Unknown case, a string deeper than the survey, or an iteration that does not
        contract (an element with mu tan(beta/2) >= 1: use shorter elements).
    """
    if case not in LOAD_CASES:
        raise InputError("load case", case, "one of " + ", ".join(LOAD_CASES))
    sign, rotating, on_bottom = LOAD_CASES[case]
    if loads.md[-1] > path.total_depth * (1 + 1e-12):
        raise InputError(
            "string length", float(loads.md[-1]), f"at most the survey TD {path.total_depth:.6g} m (extend the survey)"
        )
    if wob < 0.0:
        raise InputError("wob", wob, "a weight on bit >= 0 [N]")
    chord, across, drop, cos_half = _element_geometry(path, loads.md)
    length = np.diff(loads.md)
    n = length.size
    gravity = loads.weight * length
    if sign and np.any(loads.friction * np.sqrt(np.clip(1.0 - cos_half**2, 0.0, 1.0)) >= cos_half):
        raise InputError("element length", float(length.max()), "shorter elements (mu tan(beta/2) < 1 in each)")
    force = [0.0] * (n + 1)
    torque = [0.0] * (n + 1)
    normal = [0.0] * n
    if bit_force is not None:
        force[n] = float(bit_force)
    else:
        force[n] = -float(wob) if on_bottom else 0.0
    torque[n] = float(torque_on_bit) if (on_bottom and rotating) else 0.0
    # plain floats in the loop: it runs element by element, bit to surface
    cx, cy, cz = (chord[:, k].tolist() for k in range(3))
    lx, ly, lz = ((gravity * across[:, k]).tolist() for k in range(3))
    axial_list = (loads.weight * drop).tolist()  # w dz: exact on the arcs
    cosine = cos_half.tolist()
    mu = loads.friction.tolist()
    radius = loads.radius.tolist()
    sqrt = math.sqrt
    for i in range(n - 1, -1, -1):
        f_b = force[i + 1]
        axial = axial_list[i]
        c = cosine[i]
        f_t = f_b + axial
        scale = tolerance * max(abs(f_b), abs(axial), 1.0)
        for _ in range(200):
            m = 0.5 * (f_t + f_b)
            contact = sqrt((m * cx[i] + lx[i]) ** 2 + (m * cy[i] + ly[i]) ** 2 + (m * cz[i] + lz[i]) ** 2)
            new = f_b + axial + sign * mu[i] * contact / c
            done = abs(new - f_t) <= max(scale, tolerance * abs(new))
            f_t = new
            if done or not sign:
                break
        m = 0.5 * (f_t + f_b)
        contact = sqrt((m * cx[i] + lx[i]) ** 2 + (m * cy[i] + ly[i]) ** 2 + (m * cz[i] + lz[i]) ** 2)
        normal[i] = contact
        force[i] = f_t
        if rotating:
            torque[i] = torque[i + 1] + mu[i] * contact * radius[i]
    force, torque, normal = np.array(force), np.array(torque), np.array(normal)
    return TorqueDrag(case, loads.md.copy(), force, torque, normal)


def refine_grid(*boundaries, max_length: float) -> np.ndarray:
    """The union of several sets of depths [m], then cut so no element is longer than
    ``max_length`` (equal parts within each gap)."""
    points = np.unique(np.concatenate([np.asarray(b, dtype=float).ravel() for b in boundaries]))
    if points.size < 2:
        return points
    a, b = points[:-1], points[1:]
    parts = np.maximum(1, np.ceil((b - a) / max_length - 1e-9)).astype(int)
    # each gap as np.linspace(a, b, parts + 1)[1:] computes it (k * step + a, the end exactly
    # b), for all gaps at once
    gap = np.repeat(np.arange(a.size), parts)
    k = np.arange(gap.size) - np.repeat(np.cumsum(parts) - parts, parts) + 1
    inner = k * ((b - a) / parts)[gap] + a[gap]
    inner[np.cumsum(parts) - 1] = b
    return np.concatenate([points[:1], inner])
