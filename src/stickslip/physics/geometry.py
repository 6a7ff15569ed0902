"""Drill-string geometry and the equivalent torsional pendulum (Tang et al. 2017, eqs. 1-4).

All quantities SI: lengths [m], diameters [m], density [kg/m^3], shear modulus [Pa],
inertia [kg m^2], torsional stiffness [N m/rad].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InputError, require_nonnegative, require_positive


def polar_moment_of_area(outer_diameter: float, inner_diameter: float) -> float:
    """Polar second moment of area of a tube, I_p = pi (D^4 - d^4) / 32 [m^4].

    Parameters
    ----------
    outer_diameter : float
        Outer diameter D [m].
    inner_diameter : float
        Inner diameter d [m], 0 for a solid bar.
    """
    return math.pi * (outer_diameter**4 - inner_diameter**4) / 32.0


@dataclass(frozen=True)
class Section:
    """One uniform tubular section of the string (drill pipe, heavy-weight pipe, collars).

    Parameters
    ----------
    name : str
        Label, e.g. ``"drill pipe"``.
    length : float
        Section length [m], > 0.
    outer_diameter : float
        Outer diameter [m], > 0.
    inner_diameter : float
        Inner diameter [m], 0 <= d < D.
    density : float
        Material density [kg/m^3], > 0 (steel 7850).
    shear_modulus : float
        Shear modulus G [Pa], > 0 (steel 8.0e10).
    bha : bool, optional
        True if the section belongs to the bottom-hole assembly (for the rigid-BHA
        models). If no section of a string says, every section below the first is BHA.
    viscous_damping : float
        Viscous drag of the mud on the rotating section, per metre of string
        [N m s/rad per m], >= 0 (default 0): a torque -c_v L_e w on each length L_e
        rotating at w (``lumped``, ``distributed``).
    contact_diameter : float or None
        Diameter that touches the wall [m], >= ``outer_diameter`` (default None: the
        body's OD). On drill pipe and heavy-weight pipe the tool joints touch the wall
        (5-in pipe on 6.625-in joints), so the wall torque mu N r of the torque and drag
        and of the dynamic models' contact friction takes r = ``contact_diameter`` / 2
        (:attr:`contact_radius`). The mud drag, the hydraulics, the weight and the
        buoyancy keep the body (``outer_diameter``, ``inner_diameter``).
    """

    name: str
    length: float
    outer_diameter: float
    inner_diameter: float
    density: float = 7850.0
    shear_modulus: float = 8.0e10
    bha: bool | None = None
    viscous_damping: float = 0.0
    contact_diameter: float | None = None

    def __post_init__(self) -> None:
        label = f"section '{self.name}'"
        object.__setattr__(
            self, "viscous_damping", require_nonnegative(f"{label} viscous_damping", self.viscous_damping)
        )
        for field in ("length", "outer_diameter", "density", "shear_modulus"):
            object.__setattr__(self, field, require_positive(f"{label} {field}", getattr(self, field)))
        inner = self.inner_diameter
        try:
            inner = float(inner)
        except (TypeError, ValueError):
            raise InputError(f"{label} inner_diameter", inner, "a finite number >= 0") from None
        if not math.isfinite(inner) or inner < 0.0:
            raise InputError(f"{label} inner_diameter", inner, "a finite number >= 0")
        if inner >= self.outer_diameter:
            raise InputError(
                f"{label} inner_diameter",
                inner,
                f"less than the outer diameter ({self.outer_diameter} m)",
            )
        object.__setattr__(self, "inner_diameter", inner)
        if self.contact_diameter is not None:
            contact = require_positive(f"{label} contact_diameter", self.contact_diameter)
            if contact < self.outer_diameter:
                raise InputError(
                    f"{label} contact_diameter",
                    contact,
                    f"at least the outer diameter ({self.outer_diameter} m): the tool joints' OD, or leave it out",
                )
            object.__setattr__(self, "contact_diameter", contact)

    @property
    def contact_radius(self) -> float:
        """Lever arm of the wall contact force r [m]: ``contact_diameter`` / 2, without one
        the outer radius ``outer_diameter`` / 2."""
        diameter = self.outer_diameter if self.contact_diameter is None else self.contact_diameter
        return diameter / 2.0

    @property
    def polar_moment_of_area(self) -> float:
        """I_p [m^4]."""
        return polar_moment_of_area(self.outer_diameter, self.inner_diameter)

    @property
    def mass_moment_of_inertia(self) -> float:
        """Real polar mass moment of inertia J_r = rho I_p L [kg m^2]."""
        return self.density * self.polar_moment_of_area * self.length

    @property
    def torsional_stiffness(self) -> float:
        """K = G I_p / L [N m/rad] (eqs. 3-4)."""
        return self.shear_modulus * self.polar_moment_of_area / self.length

    @property
    def wave_speed(self) -> float:
        """Torsional wave speed c = sqrt(G / rho) [m/s]."""
        return math.sqrt(self.shear_modulus / self.density)

    @property
    def impedance(self) -> float:
        """Characteristic impedance Z = I_p sqrt(G rho) [N m s/rad]."""
        return self.polar_moment_of_area * math.sqrt(self.shear_modulus * self.density)


@dataclass(frozen=True)
class DrillString:
    """A string of sections, listed from the rotary table down to the bit."""

    sections: tuple[Section, ...]

    def __post_init__(self) -> None:
        sections = tuple(self.sections)
        if not sections:
            raise InputError("string.sections", [], "at least one section")
        object.__setattr__(self, "sections", sections)

    @property
    def length(self) -> float:
        """Total length L_D [m]."""
        return sum(s.length for s in self.sections)

    @property
    def real_inertia(self) -> float:
        """Sum of the sections' real mass moments of inertia J_r [kg m^2]."""
        return sum(s.mass_moment_of_inertia for s in self.sections)

    @property
    def equivalent_inertia(self) -> float:
        """Equivalent inertia J = J_r / 3 [kg m^2] (eq. 1, generalised to n sections)."""
        return equivalent_inertia(self.sections)

    @property
    def stiffness(self) -> float:
        """Series torsional stiffness K_D [N m/rad] (eqs. 2-4, n sections)."""
        return series_stiffness(self.sections)

    @property
    def bha_flags(self) -> list[bool]:
        """Which sections are BHA: as flagged, else every section below the first."""
        if any(s.bha is not None for s in self.sections):
            return [bool(s.bha) for s in self.sections]
        return [i > 0 for i in range(len(self.sections))]

    @property
    def rigid_bha_pendulum(self) -> tuple[float, float]:
        """(J, K) with a rigid BHA: J = J_BHA + J_pipe / 3, K = series stiffness of the pipe."""
        flags = self.bha_flags
        pipe = [s for s, f in zip(self.sections, flags) if not f]
        if not pipe:
            raise InputError("equivalent", "rigid-bha", "a string with at least one non-BHA section")
        bha_inertia = sum(s.mass_moment_of_inertia for s, f in zip(self.sections, flags) if f)
        return bha_inertia + equivalent_inertia(pipe), series_stiffness(pipe)


def equivalent_inertia(sections) -> float:
    """Tang et al. (2017) eq. 1: J = J_r/3 = sum(pi rho L (D^4-d^4)) / 96 [kg m^2]."""
    return sum(s.mass_moment_of_inertia for s in sections) / 3.0


def series_stiffness(sections) -> float:
    """Eqs. 2-4: springs in series, 1/K_D = sum(1/K_i), K_i = G_i I_p,i / L_i [N m/rad]."""
    return 1.0 / sum(1.0 / s.torsional_stiffness for s in sections)


def equivalent_bit_radius(bit_radius: float) -> float:
    """Equivalent friction radius 2 R_B / 3 for uniform pressure on a flat bit face [m]."""
    return 2.0 * bit_radius / 3.0
