"""A friction law from a user-supplied mu(w) callable.

Two kinds, chosen by ``mu_static``:

* with a static limit (``mu_static`` a number): ``mu`` is the slip coefficient of the
  speed magnitude, mu(|w|) >= 0, and the bit truly sticks, breaking away at
  max(mu_s, mu(0)) W_B R_B_bar (set-valued friction, as the built-in laws);
* smooth (``mu_static=None``): ``mu`` is the signed coefficient mu(w), odd and opposing
  the motion (w mu(w) >= 0); no sticking, the solvers integrate the whole run.

Without a ``slope`` the derivative is a central difference with step
h = eps^(1/3) max(1, |w|) ~ 6e-6 max(1, |w|) (one-sided, second order, within h of zero
for a law of |w|): truncation error h^2 |mu'''| / 6 plus round-off ~ eps |mu| / h, about
1e-10 of mu's scale for a law that varies on a speed scale of 1 rad/s. The slope only
steers Newton iterations (distributed model) and the Radau Jacobian (stiff chains); the
solutions themselves do not depend on its error, only the iteration counts.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ...errors import InputError, require_nonnegative

#: Bit speeds [rad/s] at which a user mu is checked once at construction (0 to ~955 rpm).
PROBE_SPEEDS = np.concatenate([np.linspace(0.0, 2.0, 81), np.linspace(2.05, 100.0, 80)])
_STEP = np.finfo(float).eps ** (1.0 / 3.0)


def _is_vectorised(function: Callable) -> bool:
    """True if ``function`` maps a 1-D float array to finite values of the same shape."""
    try:
        with np.errstate(all="ignore"):
            out = np.asarray(function(np.array([0.5, 1.5])), dtype=float)
    except Exception:  # a scalar-only callable (math.*, if-branches): called per element
        return False
    return out.shape == (2,)


@dataclass(frozen=True, init=False)
class CallableFriction:
    """Bit friction from a user callable ``mu`` (module doc).

    Parameters
    ----------
    mu : callable
        mu(w) [-] of the bit speed w [rad/s], scalar or vectorised (detected once): of |w|
        (>= 0) with a static limit, the signed odd coefficient without one.
    mu_static : float or None
        Static coefficient mu_s [-], >= 0: true sticking with break-away at
        max(mu_s, mu(0)); None: smooth through zero, no sticking.
    slope : callable or None
        d mu / dw [s/rad]; None: the finite difference of the module doc.
    mu_kinetic : float or None
        High-speed coefficient [-] (a starting guess of Newton solves only); None:
        |mu(100 rad/s)|.
    name : str
        Label reported as the law's name.

    Raises
    ------
    InputError
        ``friction.mu`` / ``friction.slope`` not callable, or not finite on
        :data:`PROBE_SPEEDS`; mu < 0 with a static limit; w mu(w) < 0 or mu(0) != 0
        without one.
    """

    mu: Callable
    mu_static: float
    mu_kinetic: float
    slope_function: Callable | None
    name: str
    smooth: bool
    _vectorised: bool = field(repr=False, compare=False)

    def __init__(self, mu, mu_static=None, slope=None, mu_kinetic=None, name="callable"):
        setf = object.__setattr__
        if not callable(mu):
            raise InputError("friction.mu", mu, "a callable mu(speed [rad/s]) -> coefficient [-]")
        if slope is not None and not callable(slope):
            raise InputError("friction.slope", slope, "None or a callable d mu / dw (speed [rad/s]) -> [s/rad]")
        setf(self, "mu", mu)
        setf(self, "slope_function", slope)
        setf(self, "name", str(name))
        setf(self, "smooth", mu_static is None)
        setf(self, "mu_static", 0.0 if mu_static is None else require_nonnegative("friction.mu_static", mu_static))
        setf(self, "_vectorised", _is_vectorised(mu))
        probe = PROBE_SPEEDS if self.sticks else np.concatenate([-PROBE_SPEEDS[:0:-1], PROBE_SPEEDS])
        try:
            with np.errstate(all="ignore"):  # reported below as non-finite values
                values = self._call(mu, probe)
        except Exception as exc:
            raise InputError(
                "friction.mu", mu, f"a callable that evaluates at bit speeds 0..100 rad/s ({exc!r})"
            ) from exc
        if not np.all(np.isfinite(values)):
            bad = float(probe[~np.isfinite(values)][0])
            raise InputError("friction.mu", mu, f"finite values at bit speeds 0..100 rad/s (mu({bad:g}) is not)")
        if self.sticks and np.any(values < 0.0):
            bad = float(probe[values < 0.0][0])
            raise InputError("friction.mu", mu, f"mu(|w|) >= 0 with a static limit (mu({bad:g}) < 0)")
        if not self.sticks and np.any(probe * values < 0.0):
            bad = float(probe[probe * values < 0.0][0])
            raise InputError("friction.mu", mu, f"a coefficient opposing the motion, w mu(w) >= 0 (fails at {bad:g})")
        if not self.sticks and abs(self._call(mu, 0.0)) > 1e-12 * max(1.0, float(np.max(np.abs(values)))):
            raise InputError("friction.mu", mu, "mu(0) = 0 for a smooth law (or give mu_static for a static limit)")
        if slope is not None:
            slopes = np.asarray([float(slope(float(w))) for w in probe])
            if not np.all(np.isfinite(slopes)):
                raise InputError("friction.slope", slope, "finite values at bit speeds 0..100 rad/s")
        if mu_kinetic is None:
            mu_kinetic = abs(float(values[-1]))
        setf(self, "mu_kinetic", require_nonnegative("friction.mu_kinetic", mu_kinetic))

    @property
    def sticks(self) -> bool:
        """True with a static limit (true sticking), False for a smooth law."""
        return not self.smooth

    @property
    def piecewise_linear(self) -> bool:
        """False: a user law is integrated (give ``coulomb`` for the exact solver)."""
        return False

    def _call(self, function, speed):
        w = np.asarray(speed, dtype=float)
        if w.ndim == 0:
            return float(function(float(w)))
        if self._vectorised:
            return np.broadcast_to(np.asarray(function(w), dtype=float), w.shape).copy()
        return np.array([float(function(float(x))) for x in w.ravel()]).reshape(w.shape)

    def _derivative(self, speed, one_sided: bool):
        """d mu / dw at ``speed`` [rad/s]: the user slope or the finite difference (module doc)."""
        if self.slope_function is not None:
            return self._call(self.slope_function, speed)
        w = np.asarray(speed, dtype=float)
        h = _STEP * np.maximum(1.0, np.abs(w))
        central = (self._call(self.mu, w + h) - self._call(self.mu, w - h)) / (2.0 * h)
        if not one_sided:
            return central
        near = w < h  # mu is a law of |w| >= 0: a one-sided second-order difference at 0
        if not np.any(near):
            return central
        forward = (
            -3.0 * self._call(self.mu, w) + 4.0 * self._call(self.mu, w + h) - self._call(self.mu, w + 2 * h)
        ) / (2.0 * h)
        return np.where(near, forward, central) if np.ndim(w) else (forward if near else central)

    def coefficient(self, speed):
        """mu(|w|) [-] at bit speed ``speed`` [rad/s] (array ok)."""
        return self._call(self.mu, np.abs(np.asarray(speed, dtype=float)))

    def slope(self, speed):
        """d mu / d|w| [s/rad] (array ok)."""
        return self._derivative(np.abs(np.asarray(speed, dtype=float)), one_sided=True)

    def torque(self, speed, normal_torque: float):
        """Signed torque [N m]: W R mu(w) (smooth), else the slip branch sign(w) W R mu(|w|)."""
        if self.sticks:
            return np.sign(speed) * (normal_torque * self.coefficient(speed))
        return normal_torque * self._call(self.mu, speed)

    def torque_slope(self, speed, normal_torque: float):
        """d torque / d w [N m s/rad] (sticking: the slip branch, W R mu'(|w|))."""
        if self.sticks:
            return normal_torque * self.slope(speed)
        return normal_torque * self._derivative(speed, one_sided=False)
