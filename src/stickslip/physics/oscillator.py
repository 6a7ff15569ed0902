"""Closed-form free response of the damped oscillator z'' + 2 sigma z' + omega_n^2 z = 0.

This is the homogeneous part of Tang et al. (2017) eq. 5; the slip phase of every
damping variant is ``x = x_eq + z`` (eq. 6 is the underdamped case). All three
regimes are exact:

* underdamped (sigma < omega_n):  z = e^{-sigma t} [z0 cos(w_d t) + p sin(w_d t)/w_d]
* critically damped (sigma = omega_n): z = e^{-sigma t} [z0 + p t]
* overdamped (sigma > omega_n):   z = e^{-sigma t} [z0 cosh(b t) + p sinh(b t)/b]

with p = z0' + sigma z0, w_d = sqrt(omega_n^2 - sigma^2), b = sqrt(sigma^2 - omega_n^2).
The overdamped basis is evaluated as a sum of decaying exponentials (no overflow) and
with a series near b t = 0 (no cancellation). Time [s], rates [1/s].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

_SERIES_LIMIT = 1e-3  # below this b*t the sinh/cosh series is used (truncation < 1e-22)


@dataclass(frozen=True)
class FreeOscillator:
    """Free response of z'' + 2 sigma z' + omega_n^2 z = 0.

    Parameters
    ----------
    decay_rate : float
        sigma = c / (2 J) [1/s], >= 0.
    natural_frequency : float
        omega_n = sqrt(K / J) [rad/s], > 0.
    """

    decay_rate: float
    natural_frequency: float

    @property
    def regime(self) -> str:
        """``"underdamped"``, ``"critical"`` or ``"overdamped"``."""
        if self.decay_rate < self.natural_frequency:
            return "underdamped"
        if self.decay_rate == self.natural_frequency:
            return "critical"
        return "overdamped"

    @property
    def damped_frequency(self) -> float:
        """w_d = omega_n sqrt(1 - zeta^2) [rad/s]; 0 unless underdamped."""
        s, w = self.decay_rate, self.natural_frequency
        return math.sqrt((w - s) * (w + s)) if s < w else 0.0

    @property
    def overdamped_rate(self) -> float:
        """b = sqrt(sigma^2 - omega_n^2) [1/s]; 0 unless overdamped."""
        s, w = self.decay_rate, self.natural_frequency
        return math.sqrt((s - w) * (s + w)) if s > w else 0.0

    def basis(self, t):
        """Return (C, S): z(t) = z0 C(t) + (z0' + sigma z0) S(t), damping factor included."""
        t = np.asarray(t, dtype=float)
        s = self.decay_rate
        regime = self.regime
        if regime == "underdamped":
            wd = self.damped_frequency
            decay = np.exp(-s * t)
            return decay * np.cos(wd * t), decay * np.sin(wd * t) / wd
        if regime == "critical":
            decay = np.exp(-s * t)
            return decay, decay * t
        b = self.overdamped_rate
        slow = -(self.natural_frequency**2) / (s + b)  # -sigma + b, without cancellation
        fast = -s - b
        bt = b * t
        with np.errstate(over="ignore", invalid="ignore"):
            e_slow, e_fast = np.exp(slow * t), np.exp(fast * t)
            cosh_part = 0.5 * (e_slow + e_fast)
            sinh_part = (e_slow - e_fast) / (2.0 * b)
            decay = np.exp(-s * t)
            series_c = decay * (1.0 + bt**2 / 2.0 + bt**4 / 24.0)
            series_s = decay * t * (1.0 + bt**2 / 6.0 + bt**4 / 120.0)
        small = bt < _SERIES_LIMIT
        return np.where(small, series_c, cosh_part), np.where(small, series_s, sinh_part)

    def response(self, z0: float, dz0: float, t):
        """Exact (z(t), z'(t)) from z(0) = z0, z'(0) = dz0. Accepts scalar or array t."""
        c, sn = self.basis(t)
        s, w2 = self.decay_rate, self.natural_frequency**2
        z = z0 * c + (dz0 + s * z0) * sn
        dz = dz0 * c - (s * dz0 + w2 * z0) * sn
        return z, dz

    def acceleration(self, z, dz):
        """z'' from the equation of motion."""
        return -2.0 * self.decay_rate * dz - self.natural_frequency**2 * z

    def amplitude_bound(self, w0: float, dw0: float) -> tuple[float, float]:
        """(M, r) with |w(t)| <= M e^{-r t} for all t >= 0, for the free response w."""
        s = self.decay_rate
        p = dw0 + s * w0
        regime = self.regime
        if regime == "underdamped":
            return math.hypot(w0, p / self.damped_frequency), s
        if regime == "overdamped":
            b = self.overdamped_rate
            slow = -(self.natural_frequency**2) / (s + b)
            fast = -s - b
            a_slow = (dw0 - fast * w0) / (slow - fast)
            a_fast = (slow * w0 - dw0) / (slow - fast)
            return abs(a_slow) + abs(a_fast), -slow
        # critical: |(w0 + p t) e^{-s t}| <= (|w0| + |p|/(e * s/2)) e^{-s t / 2}
        return abs(w0) + 2.0 * abs(p) / (math.e * s), s / 2.0

    def zeros(self, w0: float, dw0: float, t_max: float, limit: int = 64) -> np.ndarray:
        """Times in (0, t_max] where the free response w (w(0)=w0, w'(0)=dw0) is zero.

        Exact from the closed form; at most ``limit`` values (the earliest), sorted.
        """
        s = self.decay_rate
        p = dw0 + s * w0
        if w0 == 0.0 and p == 0.0:
            return np.empty(0)
        regime = self.regime
        if regime == "underdamped":
            wd = self.damped_frequency
            # w = R e^{-st} cos(wd t - delta); zeros at wd t = delta + pi/2 + k pi
            delta = math.atan2(p / wd, w0)
            base = delta + 0.5 * math.pi
            k0 = math.floor(-base / math.pi) + 1
            times = (base + math.pi * np.arange(k0, k0 + limit)) / wd
            times = times[times > 0.0]
        elif regime == "critical":
            times = np.array([-w0 / p]) if p != 0.0 else np.empty(0)
            times = times[times > 0.0]
        else:
            b = self.overdamped_rate
            arg = -w0 * b / p if p != 0.0 else math.inf
            times = np.array([math.atanh(arg) / b]) if 0.0 < arg < 1.0 else np.empty(0)
        return times[times <= t_max]

    def speed_extremum_times(self, z0: float, dz0: float, t_max: float, limit: int = 64) -> np.ndarray:
        """Times in (0, t_max] where z' is extremal (z'' = 0), for z(0) = z0, z'(0) = dz0.

        z'' is itself a free response, with initial value a0 = z''(0) and slope
        -2 sigma a0 - omega_n^2 z'(0); its zeros come from :meth:`zeros`.
        """
        ddz0 = self.acceleration(z0, dz0)
        return self.zeros(ddz0, -2.0 * self.decay_rate * ddz0 - self.natural_frequency**2 * dz0, t_max, limit)
