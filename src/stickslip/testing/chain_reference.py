"""An independent reference for lumped chains: its own ODE, its own stick/slip logic.

Written from Newton's law for a chain of plain numbers, not from
:class:`stickslip.systems.chain.Chain`, its matrices or the event solver's stick rules, so
that comparing with the package tests more than event finding (the older
``numerical.integrate_chain`` reference reused the solver's matrices and decisions).

Nodes 1..n hang below the table (node 0). Spring i (stiffness k_i, parallel damper d_i)
joins node i-1 to node i; node i has an absolute damper c_i; the bit is node n::

    J_i w_i' = k_i (x_{i-1} - x_i) - k_{i+1} (x_i - x_{i+1})
               + d_i (w_{i-1} - w_i) - d_{i+1} (w_i - w_{i+1}) - c_i w_i  [- T_f at the bit]

The table is prescribed (x_0 = phi t) or driven by a constant motor torque on its inertia
(J_t w_0' = T_m - c_t w_0 - k_1 (x_0 - x_1) - d_1 (w_0 - w_1)). Bit friction: in slip
T_f = s N mu(|w|) with mu(w) = mu_k + (mu_s - mu_k) exp(-decay |w| / v_ref) (decay = inf:
Coulomb); at rest it balances the net torque R on the bit (everything but friction) up to
N mu_s (``stick_on_spring``: the last spring's torque alone decides, the rule of Tang et al.
(2017) as their numbers need it, ../shared/docs/PAPER_NOTES.md). Stick/slip logic: a slip
ends at w_b = 0 (event); the bit then sticks if |R| <= N mu_s, else slips on the other way;
a stick ends when |R| reaches N mu_s (event), slipping in the direction of R.
Phases are integrated with scipy's DOP853 at rtol 1e-10.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class ChainReference:
    """A chain in plain numbers (module doc). Lists run from the top node down to the bit."""

    inertias: list[float]
    stiffnesses: list[float]
    spring_dampings: list[float]
    node_dampings: list[float]
    normal_torque: float
    mu_static: float
    mu_kinetic: float
    decay: float = math.inf
    reference_speed: float = 1.0
    rotary_speed: float = 0.0
    motor_torque: float | None = None  # None: prescribed table speed
    table_inertia: float = 0.0
    table_damping: float = 0.0
    stick_on_spring: bool = False  # True: stick decisions on the spring torque alone (the paper's rule)
    events: list[tuple[float, str]] = field(default_factory=list)

    @property
    def n(self) -> int:
        return len(self.inertias)

    def mu(self, speed: float) -> float:
        if math.isinf(self.decay):
            return self.mu_kinetic
        return self.mu_kinetic + (self.mu_static - self.mu_kinetic) * math.exp(
            -self.decay * abs(speed) / self.reference_speed
        )

    # -- forces ------------------------------------------------------------------------
    def _top(self, t, y):
        """(x_0, w_0) of the table and the index where node 1 starts in y."""
        if self.motor_torque is None:
            return self.rotary_speed * t, self.rotary_speed, 0
        return y[0], y[self.n + 1], 1

    def _torques(self, t, y):
        """Accelerations of the free coordinates without bit friction, and R on the bit."""
        n, driven = self.n, self.motor_torque is not None
        m = n + (1 if driven else 0)
        x, w = y[:m], y[m:]
        x0, w0, off = self._top(t, y)
        X = np.concatenate(([x0], x[off:]))
        W = np.concatenate(([w0], w[off:]))
        k, d, c = self.stiffnesses, self.spring_dampings, self.node_dampings
        net = np.zeros(n)
        for i in range(1, n + 1):
            torque = k[i - 1] * (X[i - 1] - X[i]) + d[i - 1] * (W[i - 1] - W[i]) - c[i - 1] * W[i]
            if i < n:
                torque -= k[i] * (X[i] - X[i + 1]) + d[i] * (W[i] - W[i + 1])
            net[i - 1] = torque
        table = None
        if driven:
            table = self.motor_torque - self.table_damping * w0 - k[0] * (X[0] - X[1]) - d[0] * (W[0] - W[1])
        return net, table

    def _rhs(self, t, y, mode):
        n, driven = self.n, self.motor_torque is not None
        m = n + (1 if driven else 0)
        net, table = self._torques(t, y)
        acc = net / np.asarray(self.inertias)
        if mode == 0:
            acc[-1] = 0.0
        else:
            acc[-1] -= mode * self.normal_torque * self.mu(y[-1]) / self.inertias[-1]
        dx = y[m:].copy()
        if mode == 0:
            dx[-1] = 0.0
        out = np.concatenate((dx, ([table / self.table_inertia] if driven else []), acc))
        return out

    def reaction(self, t, y) -> float:
        """Net torque on the bit from the string and its own damper (friction excluded);
        with ``stick_on_spring``, the last spring's torque k_n (x_{n-1} - x_n) alone."""
        if self.stick_on_spring:
            x0, _, off = self._top(t, y)
            m = self.n + off
            upper = x0 if self.n == 1 else y[m - 2]
            return float(self.stiffnesses[-1] * (upper - y[m - 1]))
        return float(self._torques(t, y)[0][-1])

    # -- the run -----------------------------------------------------------------------
    def simulate(self, duration: float, y0, mode: int = 0, max_step: float = np.inf):
        """Run from the state ``y0`` (x then w; with a motor table, the table first) in
        ``mode`` (0 stuck, +1/-1 slipping) over [0, duration]. Returns (t, y) on the
        solver's steps; ``events`` lists (time, "stop" | "break-away")."""
        from scipy.integrate import solve_ivp

        limit = self.normal_torque * self.mu_static
        t, y = 0.0, np.asarray(y0, dtype=float)
        times, states = [np.array([0.0])], [y[:, None]]
        self.events = []
        while t < duration:
            if mode == 0:

                def event(s, q, *_):
                    return abs(self.reaction(s, q)) - limit

                event.direction = 1
            else:

                def event(s, q, *_, mode=mode):
                    return q[-1] * mode

                event.direction = -1
            event.terminal = True
            sol = solve_ivp(
                self._rhs,
                (t, duration),
                y,
                args=(mode,),
                method="DOP853",
                rtol=1e-10,
                atol=1e-12,
                events=event,
                max_step=max_step,
                dense_output=False,
            )
            times.append(sol.t[1:])
            states.append(sol.y[:, 1:])
            if sol.status != 1:
                break
            t, y = float(sol.t_events[0][0]), sol.y_events[0][0].copy()
            if mode == 0:
                mode = 1 if self.reaction(t, y) > 0 else -1
                self.events.append((t, "break-away"))
            else:
                y[-1] = 0.0
                self.events.append((t, "stop"))
                r = self.reaction(t, y)
                mode = 0 if abs(r) <= limit else (1 if r > 0 else -1)
        return np.concatenate(times), np.concatenate(states, axis=1)

    def break_aways(self) -> np.ndarray:
        return np.array([t for t, kind in self.events if kind == "break-away"])

    def stops(self) -> np.ndarray:
        return np.array([t for t, kind in self.events if kind == "stop"])


def tang_pendulum_from_sections(
    sections,
    radius: float,
    wob: float,
    mu_static: float,
    mu_kinetic: float,
    zeta: float,
    rpm: float,
    damping: str = "absolute",
) -> ChainReference:
    """The paper's 1-DOF pendulum built from the sections by Tang et al. (2017) eqs.
    (1)-(4): J = pi rho sum L_i (D_i^4 - d_i^4) / 96, K_D = series of K_i = pi G (D_i^4 -
    d_i^4) / (32 L_i); sections are (length, D, d, density, G); friction radius 2 R / 3.
    ``damping`` ``absolute``: c w (mud drag on the bit); ``paper``: c (w - phi) while
    slipping and the stick broken on the spring torque alone (the variant that reproduces
    the paper's numbers, ../shared/docs/PAPER_NOTES.md)."""
    inertia = sum(math.pi * rho * L * (D**4 - d**4) / 96.0 for L, D, d, rho, _ in sections)
    compliance = sum(32.0 * L / (math.pi * G * (D**4 - d**4)) for L, D, d, _, G in sections)
    stiffness = 1.0 / compliance
    c = 2.0 * zeta * math.sqrt(stiffness * inertia)
    if damping not in ("absolute", "paper"):
        raise ValueError(f"damping {damping!r}: 'absolute' or 'paper'")
    paper = damping == "paper"
    return ChainReference(
        [inertia],
        [stiffness],
        [c if paper else 0.0],
        [0.0 if paper else c],
        wob * 2.0 * radius / 3.0,
        mu_static,
        mu_kinetic,
        rotary_speed=rpm * math.pi / 30.0,
        stick_on_spring=paper,
    )


def lumped_from_sections(sections, counts, bit_inertia: float = 0.0) -> tuple[list[float], list[float], float]:
    """(inertias, stiffnesses, table share) of a sectioned string cut into elements, from
    the plain section data (length, D, d, density, G) and the element count of each
    section: an element of length l has polar moment I_p = pi (D^4 - d^4) / 32, stiffness
    G I_p / l and inertia rho I_p l, half of it on each end node (the lumped-mass rule);
    ``bit_inertia`` is added to the last node. The table share is the top half element."""
    element_inertia, stiffnesses = [], []
    for (length, D, d, rho, G), n in zip(sections, counts):
        polar = math.pi * (D**4 - d**4) / 32.0
        step = length / n
        element_inertia += [rho * polar * step] * n
        stiffnesses += [G * polar / step] * n
    inertias = [0.0] * len(element_inertia)
    for e, Je in enumerate(element_inertia):
        inertias[e] += Je / 2.0
        if e > 0:
            inertias[e - 1] += Je / 2.0
    inertias[-1] += bit_inertia
    return inertias, stiffnesses, element_inertia[0] / 2.0
