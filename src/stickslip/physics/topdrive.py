"""Top boundary of the string: prescribed speed, constant motor torque, PI top drive.

``speed``
    The rotary table turns at the prescribed speed phi whatever the load (Tang et al.
    2017): an infinitely stiff drive.
``motor``
    A constant motor torque T_m acts on the rotary-table inertia J_t with viscous
    damping c_t: J_t w_t' = T_m - c_t w_t - T_string (Navarro-Lopez & Cortes 2007).
``pi``
    A top drive (inertia J_t, damping c_t) whose motor torque comes from a PI speed
    controller on the set-point phi: T_m = k_p (phi - w_t) + k_i int(phi - w_t) dt.

Soft-torque tuning (``tuning = "soft-torque"``): the controller is made to act as a
damper matched to the drill pipe, so torsional waves arriving at the top are absorbed
rather than reflected. Following Kyllingstad & Nessjoen (2009), "A new stick-slip
prevention system", SPE/IADC 119660, and Dwars (2015), SPE/IADC 173037::

    k_p = Z = I_p sqrt(G rho)       (characteristic impedance of the top section) [N m s/rad]
    k_i = omega_s^2 J_t             (cancels the drive inertia at the stick-slip frequency)

with omega_s the first natural frequency of the string (fixed at the top, free at the
bit), the frequency at which stick-slip oscillates. Units: SI throughout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InputError, require_finite, require_nonnegative

TOP_KINDS = ("speed", "motor", "pi")


@dataclass(frozen=True)
class TopDrive:
    """How the string is driven at the surface.

    Parameters
    ----------
    kind : str
        ``speed``, ``motor`` or ``pi``.
    inertia : float
        Rotary-table / top-drive inertia J_t [kg m^2], >= 0 (``motor``, ``pi``).
    damping : float
        Table/drive viscous damping c_t [N m s/rad], >= 0.
    torque : float
        Constant motor torque T_m [N m] (``motor``).
    kp : float
        Proportional gain [N m s/rad] (``pi``); None with ``tuning``.
    ki : float
        Integral gain [N m/rad] (``pi``); None with ``tuning``.
    tuning : str
        ``""`` (gains given) or ``"soft-torque"``.
    """

    kind: str = "speed"
    inertia: float = 0.0
    damping: float = 0.0
    torque: float = 0.0
    kp: float | None = None
    ki: float | None = None
    tuning: str = ""

    def __post_init__(self) -> None:
        setf = object.__setattr__
        kind = str(self.kind).strip().lower()
        if kind not in TOP_KINDS:
            raise InputError("top.kind", self.kind, "one of " + ", ".join(TOP_KINDS))
        setf(self, "kind", kind)
        setf(self, "inertia", require_nonnegative("top.inertia", self.inertia))
        setf(self, "damping", require_nonnegative("top.damping", self.damping))
        setf(self, "torque", require_finite("top.torque", self.torque))
        tuning = str(self.tuning).strip().lower()
        if tuning not in ("", "soft-torque"):
            raise InputError("top.tuning", self.tuning, "'soft-torque' or empty (gains given)")
        setf(self, "tuning", tuning)
        if kind == "pi":
            if tuning:
                if self.kp is not None or self.ki is not None:
                    raise InputError("top.kp", self.kp, "no gains when tuning = 'soft-torque' (they are computed)")
            elif self.kp is None or self.ki is None:
                raise InputError("top.kp", self.kp, "both kp and ki, or tuning = 'soft-torque'")
            else:
                setf(self, "kp", require_nonnegative("top.kp", self.kp))
                setf(self, "ki", require_nonnegative("top.ki", self.ki))
            if self.inertia == 0.0:
                raise InputError("top.inertia", self.inertia, "a top-drive inertia > 0 for kind = 'pi'")

    @property
    def is_dof(self) -> bool:
        """True if the table is a degree of freedom (``motor``, ``pi``)."""
        return self.kind != "speed"

    def tuned(self, impedance: float, frequency: float) -> TopDrive:
        """Soft-torque gains k_p = Z, k_i = omega_s^2 J_t (module doc); self if not tuned."""
        if self.kind != "pi" or not self.tuning:
            return self
        if not (impedance > 0 and math.isfinite(frequency) and frequency > 0):
            raise InputError("top.tuning", self.tuning, "a string with a known impedance and first mode")
        return TopDrive("pi", self.inertia, self.damping, 0.0, impedance, frequency**2 * self.inertia, "")


PRESCRIBED = TopDrive()


def pi_release_integral(top: TopDrive, torque: float, speed: float) -> float:
    """int(phi - w_t) dt [rad] of a PI drive holding the table at ``speed`` while it
    delivers ``torque`` into the string: k_i e = torque + c_t phi (the release state)."""
    return (torque + top.damping * speed) / top.ki
