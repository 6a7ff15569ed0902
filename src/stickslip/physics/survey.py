"""Directional surveys and the well path by the minimum-curvature method.

A survey is a list of stations: measured depth MD [m] along the hole, inclination I [rad]
from vertical and azimuth A [rad] from north. Between two stations the minimum-curvature
method takes the hole to be the circular arc tangent to both station directions
(SPE-3362-PA; Sawaryn & Thorogood, SPE-84246-PA, 2005, eqs. 1-6). With the unit tangent

    t(I, A) = (sin I cos A, sin I sin A, cos I)            (north, east, down)

the dogleg angle between stations 1 and 2 is

    beta = 2 asin( sqrt( sin^2((I2 - I1)/2) + sin I1 sin I2 sin^2((A2 - A1)/2) ) )

(the haversine form of cos beta = cos(I2 - I1) - sin I1 sin I2 (1 - cos(A2 - A1)),
accurate for small and large doglegs alike), and the displacement is

    dr = (dMD / 2) (t1 + t2) RF,   RF = (2 / beta) tan(beta / 2)   (RF -> 1 as beta -> 0).

Dogleg severity DLS = beta / dMD [rad/m] (the field unit deg/30 m is DLS * 30 * 180/pi).
Between stations the arc is evaluated exactly: with curvature kappa = beta / dMD and the
unit normal n = (t2 - t1 cos beta) / sin beta, at distance l below station 1

    t(l) = t1 cos(kappa l) + n sin(kappa l),
    r(l) = r1 + t1 sin(kappa l) / kappa + n (1 - cos(kappa l)) / kappa,

so a string element's inclination, azimuth and curvature come from the same arcs as the
stations' coordinates (series forms for kappa l -> 0 keep full precision on straight parts).

Units: SI (m, rad); TVD is measured from the survey's depth datum (the first station is
placed at MD = TVD when it is vertical: give a tie-in station at MD 0 otherwise).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError


def _as_array(field: str, values) -> np.ndarray:
    try:
        array = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(field, values, "a list of numbers") from None
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        raise InputError(f"{field}[{bad[0]}]", float(array[bad[0]]), "finite numbers")
    return array


def unit_tangent(inclination, azimuth) -> np.ndarray:
    """Unit tangent (north, east, down) of the hole at inclination I and azimuth A [rad]."""
    inclination = np.asarray(inclination, dtype=float)
    azimuth = np.asarray(azimuth, dtype=float)
    s = np.sin(inclination)
    return np.stack([s * np.cos(azimuth), s * np.sin(azimuth), np.cos(inclination)], axis=-1)


def dogleg_angle(inc1, azi1, inc2, azi2) -> np.ndarray:
    """Dogleg angle beta between two hole directions [rad] (haversine form, module doc)."""
    h = np.sin((inc2 - inc1) / 2.0) ** 2 + np.sin(inc1) * np.sin(inc2) * np.sin((azi2 - azi1) / 2.0) ** 2
    return 2.0 * np.arcsin(np.sqrt(np.clip(h, 0.0, 1.0)))


def ratio_factor(beta) -> np.ndarray:
    """Minimum-curvature ratio factor RF = (2/beta) tan(beta/2), -> 1 + beta^2/12 as beta -> 0."""
    beta = np.asarray(beta, dtype=float)
    small = beta < 1e-4
    safe = np.where(small, 1.0, beta)
    return np.where(small, 1.0 + beta**2 / 12.0, 2.0 / safe * np.tan(safe / 2.0))


def _arc_functions(x):
    """sin(x)/x and (1 - cos x)/x with series near 0 (full precision)."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < 1e-4
    safe = np.where(small, 1.0, x)
    sinc = np.where(small, 1.0 - x**2 / 6.0, np.sin(safe) / safe)
    cosc = np.where(small, x / 2.0 - x**3 / 24.0, (1.0 - np.cos(safe)) / safe)
    return sinc, cosc


@dataclass(frozen=True)
class Survey:
    """Survey stations: MD [m] (strictly increasing, >= 0), inclination [rad] in [0, pi],
    azimuth [rad] (any value; taken modulo 2 pi).

    Built with :meth:`from_degrees` from field units. Equal surveys compare equal.
    """

    md: tuple[float, ...]
    inclination: tuple[float, ...]
    azimuth: tuple[float, ...]

    def __post_init__(self) -> None:
        md = _as_array("survey.md", self.md)
        inc = _as_array("survey.inclination", self.inclination)
        azi = _as_array("survey.azimuth", self.azimuth)
        if not (md.size == inc.size == azi.size):
            raise InputError("survey", (md.size, inc.size, azi.size), "md, inclination and azimuth of equal length")
        if md.size < 2:
            raise InputError("survey.md", md.tolist(), "at least two stations")
        if md[0] < 0.0:
            raise InputError("survey.md[0]", float(md[0]), "measured depths >= 0, strictly increasing")
        back = np.flatnonzero(np.diff(md) <= 0.0)
        if back.size:
            i = int(back[0]) + 1
            raise InputError(
                f"survey.md[{i}]",
                float(md[i]),
                f"measured depths >= 0, strictly increasing (station {i - 1} is at {md[i - 1]:g} m)",
            )
        wrong = np.flatnonzero((inc < 0.0) | (inc > math.pi))
        if wrong.size:
            i = int(wrong[0])
            raise InputError(f"survey.inclination[{i}]", float(inc[i]), "inclinations in [0, pi] rad (0-180 deg)")
        object.__setattr__(self, "md", tuple(md.tolist()))
        object.__setattr__(self, "inclination", tuple(inc.tolist()))
        object.__setattr__(self, "azimuth", tuple(azi.tolist()))

    @classmethod
    def from_degrees(cls, md, inclination_deg, azimuth_deg) -> Survey:
        """A survey from MD [m] and inclination, azimuth in degrees."""
        degrees = _as_array("survey.inclination", inclination_deg)
        wrong = np.flatnonzero((degrees < 0.0) | (degrees > 180.0))
        if wrong.size:  # named in the degrees given, before the conversion
            i = int(wrong[0])
            raise InputError(f"survey.inclination[{i}]", f"{degrees[i]:g} deg", "inclinations 0-180 deg ([0, pi] rad)")
        return cls(
            tuple(np.asarray(md, dtype=float).tolist()),
            tuple(np.radians(np.asarray(inclination_deg, dtype=float)).tolist()),
            tuple(np.radians(np.asarray(azimuth_deg, dtype=float)).tolist()),
        )

    @property
    def total_depth(self) -> float:
        """MD of the last station [m]."""
        return self.md[-1]

    def path(self) -> WellPath:
        """The minimum-curvature well path through the stations."""
        return WellPath.from_survey(self)


@dataclass(frozen=True)
class WellPath:
    """The minimum-curvature path (module doc): station coordinates and the arcs between.

    Attributes (arrays over stations; interval arrays have one entry fewer)
    ----------
    md, inclination, azimuth : ndarray
        Stations [m, rad, rad].
    north, east, tvd : ndarray
        Station coordinates [m] (north, east; TVD down from the datum).
    dogleg : ndarray
        Dogleg angle of each interval [rad].
    """

    md: np.ndarray
    inclination: np.ndarray
    azimuth: np.ndarray
    north: np.ndarray
    east: np.ndarray
    tvd: np.ndarray
    dogleg: np.ndarray

    @classmethod
    def from_survey(cls, survey: Survey) -> WellPath:
        md = np.asarray(survey.md)
        inc = np.asarray(survey.inclination)
        azi = np.asarray(survey.azimuth)
        beta = dogleg_angle(inc[:-1], azi[:-1], inc[1:], azi[1:])
        t = unit_tangent(inc, azi)
        step = (np.diff(md) / 2.0 * ratio_factor(beta))[:, None] * (t[:-1] + t[1:])
        start = md[0] * t[0]  # a straight tie-in from the datum (MD 0) in the first station's direction
        r = np.vstack([start, start + np.cumsum(step, axis=0)])
        return cls(md, inc, azi, r[:, 0], r[:, 1], r[:, 2], beta)

    @property
    def dogleg_severity(self) -> np.ndarray:
        """Dogleg severity of each interval beta / dMD [rad/m]."""
        return self.dogleg / np.diff(self.md)

    @property
    def total_depth(self) -> float:
        return float(self.md[-1])

    def _locate(self, md) -> tuple[np.ndarray, np.ndarray]:
        md = np.asarray(md, dtype=float)
        if np.any(md < 0.0) or np.any(md > self.md[-1] * (1 + 1e-12)):
            raise InputError("md", float(np.max(md)), f"depths within the survey, 0 to {self.md[-1]:.6g} m")
        index = np.clip(np.searchsorted(self.md, md, side="right") - 1, 0, self.md.size - 2)
        return index, np.maximum(md - self.md[index], 0.0)

    def at(self, md) -> dict:
        """Position and direction at measured depths ``md`` [m] on the arcs (module doc).

        Above the first station (a survey starting below MD 0) the hole runs straight in
        the first station's direction. Returns arrays ``north``, ``east``, ``tvd`` [m],
        ``inclination``, ``azimuth`` [rad], ``tangent`` (unit vectors) and ``curvature``
        [1/m] (kappa of the arc the depth lies on).
        """
        md = np.asarray(md, dtype=float)
        above = md < self.md[0]
        index, along = self._locate(np.where(above, self.md[0], md))
        t1 = unit_tangent(self.inclination[index], self.azimuth[index])
        t2 = unit_tangent(self.inclination[index + 1], self.azimuth[index + 1])
        beta = self.dogleg[index]
        length = np.diff(self.md)[index]
        kappa = beta / length
        sin_beta = np.sin(beta)
        straight = beta < 1e-9
        normal = np.where(
            straight[..., None], 0.0, (t2 - t1 * np.cos(beta)[..., None]) / np.where(straight, 1.0, sin_beta)[..., None]
        )
        x = kappa * along
        sinc, cosc = _arc_functions(x)
        tangent = t1 * np.cos(x)[..., None] + normal * np.sin(x)[..., None]
        r1 = np.stack([self.north[index], self.east[index], self.tvd[index]], axis=-1)
        r = r1 + t1 * (along * sinc)[..., None] + normal * (along * cosc)[..., None]
        if np.any(above):  # straight above the first station
            first = unit_tangent(self.inclination[0], self.azimuth[0])
            r0 = np.array([self.north[0], self.east[0], self.tvd[0]])
            r = np.where(above[..., None], r0 + first * (md - self.md[0])[..., None], r)
            tangent = np.where(above[..., None], first, tangent)
            kappa = np.where(above, 0.0, kappa)
        tangent = tangent / np.linalg.norm(tangent, axis=-1, keepdims=True)
        inclination = np.arccos(np.clip(tangent[..., 2], -1.0, 1.0))
        azimuth = np.mod(np.arctan2(tangent[..., 1], tangent[..., 0]), 2.0 * math.pi)
        return {
            "north": r[..., 0],
            "east": r[..., 1],
            "tvd": r[..., 2],
            "inclination": inclination,
            "azimuth": azimuth,
            "tangent": tangent,
            "curvature": kappa,
        }


@dataclass(frozen=True)
class DepthCheck:
    """How a string of a given length sits on a survey.

    Attributes
    ----------
    string_length : float
        Bit depth MD [m] (the string hangs from MD 0).
    total_depth : float
        Survey TD [m].
    extension : float
        Length of string below the last station [m] (0 if it fits): the hole is taken
        straight on in the last station's direction there.
    note : str
        One line for a report ("" when the bit is at TD).
    """

    string_length: float
    total_depth: float
    extension: float
    note: str


def check_depth(survey: Survey, string_length: float) -> DepthCheck:
    """Compare a string's length with the survey TD (module doc; the note says how far
    the bit is above TD, or how much string runs below the last station)."""
    td = survey.total_depth
    gap = td - string_length
    if abs(gap) <= 1e-6 * max(td, 1.0):
        return DepthCheck(string_length, td, 0.0, "")
    if gap > 0:
        note = (
            f"the string ({string_length:.2f} m) is {gap:.2f} m shorter than the survey TD ({td:.2f} m): "
            f"bit at MD {string_length:.2f} m"
        )
        return DepthCheck(string_length, td, 0.0, note)
    note = (
        f"the string ({string_length:.2f} m) is {-gap:.2f} m longer than the survey TD ({td:.2f} m): "
        "the hole below TD is taken straight on in the last station's direction"
    )
    return DepthCheck(string_length, td, -gap, note)


def extended(survey: Survey, depth: float) -> Survey:
    """The survey, with one more station straight on from the last down to ``depth`` [m] if deeper."""
    if depth <= survey.total_depth:
        return survey
    return Survey(
        (*survey.md, float(depth)), (*survey.inclination, survey.inclination[-1]), (*survey.azimuth, survey.azimuth[-1])
    )
