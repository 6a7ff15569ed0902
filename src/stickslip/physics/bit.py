"""The bit as a body: the inertia the bit end of a string model carries.

A wave model or a chain whose BHA is discretised has no concentrated mass at the bit
unless one is given; a velocity-weakening law at a massless end of a wave equation is
ill-posed once its slope exceeds the string's impedance (it amplifies waves of every
frequency: the grid-dependent chatter of a refinement that never converges). In a lumped
chain the bit node's share of the last element, J_e / 2, stands in for it and vanishes as
N -> inf, so the same chatter appears as a period that never settles under refinement.

The rule shared by the ``lumped`` and ``distributed`` models
(:func:`bit_end_inertia`, the one place it is written):

* **the bit body** J_body is the case's ``[bit] inertia`` (flat ``bit_body_inertia``: the
  bit's own inertia, e.g. m D^2 / 8 from its weight, as the component-table importer
  :mod:`stickslip.io.components` writes it) when the case gives it; otherwise it is
  estimated as a solid steel cylinder of the bit's diameter, as long as it is wide,

      J_body = rho pi R_B^4 / 2 * (2 R_B) = pi rho R_B^5,

  0.362 kg m^2 (62 kg) for an 8.5-in (R_B = 108 mm) bit, the order of a PDC or
  roller-cone bit body of that size. A given bit inertia *replaces* the estimate (it is
  the same body: never both).
* **discretised BHA**: the bit node carries J_body (given or estimated) plus
  ``model.bit_inertia``; the BHA's own inertia stays distributed in its sections.
* **rigid BHA**: the bit carries the BHA's lumped inertia plus ``model.bit_inertia`` plus
  the bit's inertia only where the case gives it (the estimate is left out there: the
  bit is not massless, the BHA dwarfs it, and the paper's pendulum-like rigid-BHA model
  stays exactly as published).

``model.bit_inertia`` is extra inertia on top of all this (a stabiliser, a motor's rotor).
"""

from __future__ import annotations

import math

from ..errors import require_nonnegative, require_positive

STEEL_DENSITY = 7850.0  # kg/m^3


def bit_body_inertia(bit_radius: float, density: float = STEEL_DENSITY) -> float:
    """J_bit = pi rho R_B^5 [kg m^2]: a solid cylinder of radius R_B [m] and length 2 R_B
    of density rho [kg/m^3] (module doc)."""
    radius = require_positive("bit_radius", bit_radius)
    return math.pi * require_positive("density", density) * radius**5


def bit_end_inertia(rigid_bha: bool, bit_radius: float, extra: float = 0.0, body: float | None = None) -> float:
    """Inertia [kg m^2] the bit end carries on top of the BHA's own (its distributed
    sections, or its lumped inertia when ``rigid_bha``), by the rule of the module doc.

    Parameters
    ----------
    rigid_bha : bool
        Whether the BHA is lumped rigidly on the bit.
    bit_radius : float
        R_B [m], > 0 (the bit-body estimate).
    extra : float
        ``model.bit_inertia`` [kg m^2], >= 0.
    body : float, optional
        The bit's own inertia given by the case (``[bit] inertia``) [kg m^2], >= 0; None:
        estimated (discretised BHA) or left out (rigid BHA).
    """
    extra = require_nonnegative("bit_inertia", extra)
    if body is not None:
        return require_nonnegative("bit_body_inertia", body) + extra
    if rigid_bha:
        return extra
    return bit_body_inertia(bit_radius) + extra


def check_bit_end(inertia: float, slope: float, impedance: float, damping: float = 0.0, field: str = "bit_inertia"):
    """Refuse a massless bit end whose friction law weakens faster than the string can carry
    the load away (module doc): with ``inertia`` [kg m^2] the bit's own inertia in the
    refinement limit (0: massless), ``slope`` the law's largest weakening -dT/dw [N m s/rad]
    at the operating WOB, ``impedance`` Z [N m s/rad] of the string at the bit and
    ``damping`` c_b [N m s/rad] of the bit damper, a growth (slope - Z - c_b) > 0 against
    no inertia is instantaneous: ill-posed (the wave end amplifies every frequency; in a
    lumped chain the half element that stands in for it vanishes under refinement, so the
    period never settles). Raises InputError naming ``field`` and what to change."""
    from ..errors import InputError

    load = impedance + damping
    if inertia == 0.0 and slope > load:
        raise InputError(
            field,
            0.0,
            f"> 0 kg m^2: the friction law weakens with speed at up to {slope:.4g} N m s/rad, more "
            f"than the string's impedance at the bit Z + c_b = {load:.4g} N m s/rad, so a massless bit is "
            "ill-posed (it amplifies waves of every frequency: grid-dependent chatter, no convergence); give "
            "the bit an inertia ([bit] inertia, the bit body, default pi rho R_B^5; model.bit_inertia; or "
            "bha = 'rigid') or use a law with a gentler slope (larger reference_speed)",
        )
