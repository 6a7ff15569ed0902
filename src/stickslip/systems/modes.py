"""Torsional natural frequencies and mode shapes, string fixed at the table, bit free.

Distributed (exact): in a uniform section the amplitude of the twist angle at frequency
omega is th(x) = A cos(k x) + B sin(k x), k = omega / c; with the section torque
T = G I_p th' the state (th, T) crosses a section of length L by the transfer matrix::

    [ cos kL              sin kL / (G I_p k) ]
    [ -G I_p k sin kL     cos kL             ]

From th(0) = 0, T(0) = 1 at the table, the frequency equation at the bit with an end
inertia J_b is f(omega) = T(L) - J_b omega^2 th(L) = 0 (J_b = 0: a free end, T(L) = 0).
For one uniform section it reduces to cos(kL) = 0 (omega_n = (2n - 1) pi c / 2L) and,
with an end inertia, to kL tan(kL) = rho I_p L / J_b. f is smooth in omega; its roots
are bracketed on a grid finer than the smallest possible root spacing and polished by
Brent's method.

Lumped: the eigenvalues of K v = omega^2 M v of :class:`~stickslip.systems.chain.Chain`, which
converge to the distributed values as the element length l -> 0 (second order in l).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ..errors import InputError


def _wave(s, omega: float) -> tuple[float, float]:
    """(wavenumber k = omega / c [rad/m], G I_p [N m^2/rad]) of section ``s`` at ``omega``."""
    return omega / s.wave_speed, s.shear_modulus * s.polar_moment_of_area


def _across(theta: float, torque: float, k: float, stiffness: float, length: float) -> tuple[float, float]:
    """(twist amplitude, torque) carried down a section of ``length`` (transfer matrix)."""
    ckl, skl = math.cos(k * length), math.sin(k * length)
    return theta * ckl + torque * skl / (stiffness * k), -theta * stiffness * k * skl + torque * ckl


def _transfer(sections, omega: float):
    theta, torque = 0.0, 1.0
    for s in sections:
        theta, torque = _across(theta, torque, *_wave(s, omega), s.length)
    return theta, torque


def frequency_function(sections, bit_inertia: float = 0.0):
    """f(omega) of the frequency equation (module doc); f(0+) > 0."""

    def f(omega: float) -> float:
        theta, torque = _transfer(sections, omega)
        return torque - bit_inertia * omega**2 * theta

    return f


def distributed_frequencies(sections, count: int = 5, bit_inertia: float = 0.0) -> np.ndarray:
    """First ``count`` natural frequencies [rad/s] of the sectioned string (exact roots)."""
    if isinstance(count, bool) or int(count) != count or count < 1:
        raise InputError("count", count, "a whole number >= 1")
    sections = tuple(sections)
    travel = sum(s.length / s.wave_speed for s in sections)
    # roots of cos-type equations are at least ~pi / (travel * impedance contrast) apart
    contrast = max(s.polar_moment_of_area for s in sections) / min(s.polar_moment_of_area for s in sections)
    step = math.pi / travel / (8.0 * max(1.0, math.sqrt(contrast)))
    from scipy.optimize import brentq  # here, not at import: a fast start for the CLI

    f = frequency_function(sections, bit_inertia)
    roots: list[float] = []
    lo = 1e-9 / travel
    f_lo = f(lo)
    while len(roots) < count:
        hi = lo + step
        f_hi = f(hi)
        if f_lo == 0.0:
            roots.append(lo)
        elif f_lo * f_hi < 0.0:
            roots.append(brentq(f, lo, hi, xtol=1e-13, rtol=4 * np.finfo(float).eps))
        lo, f_lo = hi, f_hi
    return np.array(roots[:count])


@lru_cache(maxsize=256)
def first_frequency(sections: tuple, bit_inertia: float = 0.0) -> float:
    """omega_1 [rad/s] of the sectioned string (cached: the first-mode equivalent pendulum
    asks for it at every use of J, K or c)."""
    return float(distributed_frequencies(sections, 1, bit_inertia)[0])


def distributed_mode_shape(sections, omega: float, points: int = 201) -> tuple[np.ndarray, np.ndarray]:
    """(depth [m], twist amplitude normalised to 1 at the bit) of the mode at ``omega``."""
    sections = tuple(sections)
    depth_all, shape_all = [], []
    theta, torque, top = 0.0, 1.0, 0.0
    total = sum(s.length for s in sections)
    for s in sections:
        k, stiffness = _wave(s, omega)
        n = max(2, int(points * s.length / total))
        x = np.linspace(0.0, s.length, n)
        shape_all.append(theta * np.cos(k * x) + torque * np.sin(k * x) / (stiffness * k))
        depth_all.append(top + x)
        theta, torque = _across(theta, torque, k, stiffness, s.length)
        top += s.length
    shape = np.concatenate(shape_all)
    return np.concatenate(depth_all), shape / shape[-1]
