"""Time-varying operating inputs: table speed phi(t) and weight on bit W(t).

An input is a :class:`Series`, given either

* as knots (times t_k [s], values v_k [SI]): piecewise linear between knots, constant
  outside them (v_0 before the first knot, v_last after the last), with steps allowed as
  two knots at the same time (the value at the step time is the one after it, so the
  series is right-continuous); or
* as a Python function of time, ``function(t) -> value``.

A piecewise-linear series keeps the exact chain solver exact: between consecutive knots
every input is affine in time, so each phase stays a linear system with an affine-in-time
forcing (:mod:`stickslip.solvers.driven`). A function is sampled into a piecewise-linear
series (:meth:`Series.sampled`) whose interpolation error is at most
h^2 / 8 max|f''| for a knot spacing h (the standard linear-interpolation bound).

The reference rotation of the table is Phi(t) = int_0^t phi(s) ds [rad]; for a
piecewise-linear series it is integrated in closed form (:meth:`Series.integral`): on a
segment starting at knot t_k with value v_k and slope s_k,
Phi(t) = Phi(t_k) + v_k (t - t_k) + s_k (t - t_k)^2 / 2.

:class:`Inputs` carries the two inputs a run may vary: ``rotary_speed`` (phi(t) [rad/s])
and ``wob`` (W(t) [N], entering the bit friction through the normal torque
W(t) R_bar, R_bar = 2 R_B / 3 the bit's equivalent radius, Tang et al. 2017 eq. 3).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, require_finite, require_positive


class Series:
    """An input of time: piecewise-linear knots or a function (module doc).

    Parameters
    ----------
    times : sequence of float, optional
        Knot times t_k [s], finite and non-decreasing; a time given twice is a step.
    values : sequence of float, optional
        Values v_k at the knots [SI unit of the input], finite, one per time.
    function : callable, optional
        ``function(t) -> value`` [SI] instead of knots (not piecewise linear).
    name : str
        Field name used in error messages (e.g. ``operation.rotary_speed_series``).
    """

    def __init__(self, times=None, values=None, *, function: Callable | None = None, name: str = "series"):
        self.name = name
        self.function = function
        if function is not None:
            if times is not None or values is not None:
                raise InputError(name, "times/values and function", "either knots (times, values) or a function")
            if not callable(function):
                raise InputError(f"{name}.function", function, "a callable f(t) -> value")
            self.times = self.values = None
            return
        if times is None or values is None:
            raise InputError(name, None, "knots (times [s] and values) or a function of time")
        t = np.atleast_1d(np.asarray(times, dtype=float)) if _numeric(times) else None
        v = np.atleast_1d(np.asarray(values, dtype=float)) if _numeric(values) else None
        if t is None or t.ndim != 1:
            raise InputError(f"{name}.time", times, "a 1-D sequence of finite times [s]")
        if v is None or v.ndim != 1:
            raise InputError(f"{name}.value", values, "a 1-D sequence of finite values")
        if t.size == 0:
            raise InputError(f"{name}.time", t.tolist(), "at least one knot")
        if t.size != v.size:
            raise InputError(f"{name}.value", v.tolist(), f"{t.size} values, one per time")
        if not np.all(np.isfinite(t)):
            raise InputError(f"{name}.time", t.tolist(), "finite times [s]")
        if not np.all(np.isfinite(v)):
            raise InputError(f"{name}.value", v.tolist(), "finite values")
        if np.any(np.diff(t) < 0):
            raise InputError(f"{name}.time", t.tolist(), "non-decreasing times (a step is two knots at one time)")
        self.times = t
        self.values = v
        self._time_list, self._value_list = t.tolist(), v.tolist()
        # closed-form integral of the series from the first knot to each knot [value s]
        widths = np.diff(t)
        self._cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (v[:-1] + v[1:]) * widths)])

    @classmethod
    def constant(cls, value: float, name: str = "series") -> Series:
        """A series that is ``value`` at all times (one knot at t = 0)."""
        return cls([0.0], [require_finite(name, value)], name=name)

    # -- what it is --------------------------------------------------------------------
    @property
    def piecewise_linear(self) -> bool:
        """True for a knot series (the exact solver applies), False for a function."""
        return self.function is None

    @property
    def is_constant(self) -> bool:
        """True for a knot series whose values are all equal."""
        return self.piecewise_linear and bool(np.all(self.values == self.values[0]))

    @property
    def knots(self) -> tuple[np.ndarray, np.ndarray]:
        """(times [s], values) of a piecewise-linear series."""
        self._require_knots()
        return self.times.copy(), self.values.copy()

    def breakpoints(self, start: float, end: float) -> np.ndarray:
        """Distinct knot times strictly inside (start, end) [s]: where the slope may change."""
        self._require_knots()
        t = np.unique(self.times)
        return t[(t > start) & (t < end)]

    # -- evaluation -------------------------------------------------------------------
    def value(self, t):
        """The input at time(s) t [s] (right-continuous at a step)."""
        if self.function is not None:
            out = np.vectorize(lambda s: float(self.function(s)), otypes=[float])(np.asarray(t, dtype=float))
            return float(out) if np.ndim(t) == 0 else out
        if np.ndim(t) == 0:  # scalar fast path (right-hand sides of the integrators)
            t = float(t)
            i = bisect.bisect_right(self._time_list, t) - 1
            if i < 0:
                return self._value_list[0]
            if i >= len(self._time_list) - 1:
                return self._value_list[-1]
            t0, t1 = self._time_list[i], self._time_list[i + 1]
            v0, v1 = self._value_list[i], self._value_list[i + 1]
            return float(v0 + (v1 - v0) / (t1 - t0) * (t - t0))
        start, slope, _ = self._segment(np.asarray(t, dtype=float))
        base = self._base(np.asarray(t, dtype=float))
        out = start + slope * (np.asarray(t, dtype=float) - base)
        return float(out) if np.ndim(t) == 0 else out

    def segment(self, t: float) -> tuple[float, float, float]:
        """(value at t, slope [unit/s], end time [s]) of the linear piece that starts at or
        contains t: the input is value + slope (s - t) for t <= s < end (end inf after the
        last knot)."""
        self._require_knots()
        start, slope, end = self._segment(np.asarray(float(t)))
        base = self._base(np.asarray(float(t)))
        return float(start + slope * (t - base)), float(slope), float(end)

    def integral(self, t):
        """int_0^t series ds [unit s] (Phi(t) for a speed), closed form for knots (module
        doc); by adaptive quadrature (scipy ``quad``) for a function."""
        if self.function is not None:
            from scipy.integrate import quad  # only a function input needs it

            def one(s):
                return quad(lambda u: float(self.function(u)), 0.0, s, limit=200)[0]

            out = np.vectorize(one, otypes=[float])(np.asarray(t, dtype=float))
            return float(out) if np.ndim(t) == 0 else out
        out = self._primitive(np.asarray(t, dtype=float)) - self._primitive(np.asarray(0.0))
        return float(out) if np.ndim(t) == 0 else out

    def sampled(self, step: float, start: float, end: float) -> Series:
        """A piecewise-linear series through this one on knots at spacing <= ``step`` [s]
        over [start, end]; its interpolation error is <= step^2 / 8 max|f''| (the function
        is constant outside [start, end] in the result). A knot series returns itself."""
        if self.function is None:
            return self
        step = require_positive(f"{self.name}.step", step)
        count = max(1, int(math.ceil((end - start) / step)))
        times = np.linspace(start, end, count + 1)
        return Series(times, self.value(times), name=self.name)

    # -- helpers ----------------------------------------------------------------------
    def _require_knots(self) -> None:
        if self.function is not None:
            raise InputError(self.name, self.function, "a piecewise-linear knot series here (sample it first)")

    def _index(self, t: np.ndarray) -> np.ndarray:
        """Index of the last knot at or before t (-1 before the first)."""
        return np.searchsorted(self.times, t, side="right") - 1

    def _base(self, t: np.ndarray) -> np.ndarray:
        i = self._index(t)
        return np.where(i < 0, t, self.times[np.clip(i, 0, None)])

    def _segment(self, t: np.ndarray):
        """(value at the piece's start, slope, end of the piece) for times t."""
        times, values = self.times, self.values
        i = self._index(t)
        last = len(times) - 1
        inside = (i >= 0) & (i < last)
        k = np.clip(i, 0, last)
        k1 = np.clip(i + 1, 0, last)
        width = times[k1] - times[k]
        slope = np.where(inside, (values[k1] - values[k]) / np.where(inside, width, 1.0), 0.0)
        start = np.where(i < 0, values[0], values[k])
        end = np.where(i < 0, times[0], np.where(inside, times[k1], math.inf))
        return start, slope, end

    def _primitive(self, t: np.ndarray) -> np.ndarray:
        """int_{t_0}^t series ds (t_0 the first knot), closed form."""
        i = self._index(t)
        start, slope, _ = self._segment(t)
        base = self._base(t)
        h = t - base
        before = self.values[0] * (t - self.times[0])
        inside = self._cumulative[np.clip(i, 0, None)] + start * h + 0.5 * slope * h * h
        return np.where(i < 0, before, inside)

    def __eq__(self, other) -> bool:
        if not isinstance(other, Series):
            return NotImplemented
        if self.function is not None or other.function is not None:
            return self.function is other.function
        return self._time_list == other._time_list and self._value_list == other._value_list

    def __hash__(self) -> int:
        if self.function is not None:
            return hash(self.function)
        return hash((tuple(self._time_list), tuple(self._value_list)))

    def __repr__(self) -> str:
        if self.function is not None:
            return f"Series(function={self.function!r}, name={self.name!r})"
        return f"Series(times={self.times.tolist()}, values={self.values.tolist()}, name={self.name!r})"


def _numeric(x) -> bool:
    try:
        np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        return False
    return True


@dataclass(frozen=True)
class Inputs:
    """Time-varying operating inputs of a run (module doc).

    Parameters
    ----------
    rotary_speed : Series, optional
        Table speed phi(t) [rad/s] (prescribed speed, or the set-point of a PI drive /
        the reference rotation of a motor drive); None: the system's constant phi.
    wob : Series, optional
        Weight on bit W(t) [N], >= 0; None: the friction's constant normal torque.
    equivalent_radius : float, optional
        R_bar = 2 R_B / 3 [m], > 0; required with ``wob`` (normal torque W R_bar).
    """

    rotary_speed: Series | None = None
    wob: Series | None = None
    equivalent_radius: float | None = None

    def __post_init__(self) -> None:
        for name in ("rotary_speed", "wob"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, Series):
                raise InputError(f"inputs.{name}", value, "a Series (knots or a function of time) or None")
        if self.wob is not None:
            if self.equivalent_radius is None:
                raise InputError("inputs.equivalent_radius", None, "the bit's equivalent radius [m] with a WOB series")
            object.__setattr__(
                self, "equivalent_radius", require_positive("inputs.equivalent_radius", self.equivalent_radius)
            )
            if self.wob.piecewise_linear and np.any(self.wob.values < 0):
                raise InputError("inputs.wob.value", self.wob.values.tolist(), "weights on bit >= 0 [N]")

    @property
    def piecewise_linear(self) -> bool:
        """True if every given input is a knot series."""
        return all(s is None or s.piecewise_linear for s in (self.rotary_speed, self.wob))

    @property
    def is_constant(self) -> bool:
        """True if every given input is a constant knot series."""
        return all(s is None or s.is_constant for s in (self.rotary_speed, self.wob))

    def normal_torque(self, t, default: float):
        """W(t) R_bar [N m] at time(s) t [s]; ``default`` [N m] without a WOB series."""
        if self.wob is None:
            return default if np.ndim(t) == 0 else np.full(np.shape(t), float(default))
        return self.wob.value(t) * self.equivalent_radius

    def speed(self, t, default: float):
        """phi(t) [rad/s]; ``default`` [rad/s] without a speed series."""
        if self.rotary_speed is None:
            return default if np.ndim(t) == 0 else np.full(np.shape(t), float(default))
        return self.rotary_speed.value(t)

    def angle(self, t, default: float):
        """Phi(t) = int_0^t phi ds [rad]; ``default * t`` without a speed series."""
        if self.rotary_speed is None:
            return default * np.asarray(t, dtype=float) if np.ndim(t) else default * float(t)
        return self.rotary_speed.integral(t)

    def sampled(self, step: float, end: float) -> Inputs:
        """The same inputs with every function sampled into knots at spacing <= ``step``
        [s] over [0, end] (:meth:`Series.sampled`)."""
        speed = None if self.rotary_speed is None else self.rotary_speed.sampled(step, 0.0, end)
        wob = None if self.wob is None else self.wob.sampled(step, 0.0, end)
        return Inputs(speed, wob, self.equivalent_radius)

    def breakpoints(self, start: float, end: float) -> np.ndarray:
        """Knot times of all (piecewise-linear) inputs strictly inside (start, end) [s]."""
        parts = [s.breakpoints(start, end) for s in (self.rotary_speed, self.wob) if s is not None]
        return np.unique(np.concatenate(parts)) if parts else np.empty(0)
