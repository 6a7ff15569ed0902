"""Reference integration of a chain with Coulomb or Stribeck friction at many nodes: solve_ivp + events.

An independent check of :mod:`stickslip.solvers.contact` and (with ``stribeck``) of
:mod:`stickslip.solvers.contact_stribeck`. The equations of motion are
written here from the chain's springs, dampers and inertias node by node (not from the
solver's phase matrices): for a prescribed table speed phi,

    J_i w_i' = sum_springs [k (th_o - th_i) + d (w_o - w_i)] - a_i w_i - f_i,

with f_i = s_i T_k,i on a slipping friction node (Coulomb), or with ``stribeck``
f_i = s_i [T_k,i + sum_j D_ij exp(-r_ij |w_i|)] (velocity-weakening terms, evaluated here
from the speed at every right-hand-side call). A stuck node's speed is held at 0 and its
angle fixed. solve_ivp (DOP853) integrates each phase with terminal events on every
slipping node's speed and on every stuck node's reaction reaching its limit; at an event
the node sticks if |reaction| < limit, else slips (the same physical rule, applied with
a plain threshold). Event times agree with the exact solver to the integrator's
tolerance. Test use only (prescribed table speed).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import InputError


def integrate_contacts(
    chain,
    nodes,
    kinetic,
    limits,
    duration: float,
    initial_state=None,
    *,
    rtol: float = 1e-11,
    atol: float = 1e-11,
    max_phases: int = 100_000,
    stribeck=None,
) -> dict:
    """Event times of every friction node of a prescribed-speed chain (module doc).

    Parameters
    ----------
    chain : Chain
        A chain with a prescribed table speed.
    nodes : sequence of int
        Friction nodes (free-node indices; the bit included, usually last).
    kinetic, limits : sequence of float
        Kinetic torque and break-away limit of each friction node [N m].
    duration : float
        [s].
    initial_state : array, optional
        [theta - phi t (m), w (m)] at t = 0 (default: rest).
    stribeck : (drops, rates), optional
        Arrays (friction nodes x terms): D_ij [N m] and r_ij [s/rad] of the slipping
        friction f_i = s_i [T_k,i + sum_j D_ij exp(-r_ij |w_i|)] (module doc).

    Returns
    -------
    dict
        ``events``: list of (time [s], friction-node index, "stop" | "break"),
        ``final_state``: the state at ``duration``.
    """
    if chain.top.is_dof:
        raise InputError("top", chain.top.kind, "a prescribed table speed (reference integrator)")
    m = chain.size
    phi = chain.rotary_speed
    J = np.array(chain.inertias, dtype=float)
    a = np.array(chain.node_damping, dtype=float)
    k = np.array(chain.stiffnesses, dtype=float)
    d = np.array(chain.spring_damping, dtype=float)
    nodes = list(nodes)
    kinetic = np.asarray(kinetic, dtype=float)
    limits = np.asarray(limits, dtype=float)
    if stribeck is None:
        drops = rates = np.zeros((len(nodes), 1))
    else:
        drops, rates = (np.asarray(v, dtype=float).reshape(len(nodes), -1) for v in stribeck)

    def forces(x, w):
        """Spring + damper force on each node (x: angles relative to phi t; table at x = 0, w = phi)."""
        upper_x = np.concatenate([[0.0], x[:-1]])
        upper_w = np.concatenate([[phi], w[:-1]])
        spring_above = k * (upper_x - x) + d * (upper_w - w)  # on node i from spring i (above it)
        below = np.concatenate([spring_above[1:], [0.0]])  # spring i+1 pulls node i the other way
        return spring_above - below - a * w

    y = np.zeros(2 * m) if initial_state is None else np.array(initial_state, dtype=float)[: 2 * m]
    mode = [0 if y[m + n] == 0.0 else int(np.sign(y[m + n])) for n in nodes]
    t = 0.0
    events = []

    def reaction(j, state):
        x, w = state[:m], state[m:].copy()
        w[nodes[j]] = 0.0
        return float(forces(x, w)[nodes[j]] + a[nodes[j]] * 0.0)

    def settle(state):
        changed = True
        while changed:
            changed = False
            for j, n in enumerate(nodes):
                if mode[j] == 0:
                    state[m + n] = 0.0
                    r = reaction(j, state)
                    if abs(r) > limits[j] * (1 + 1e-12):
                        mode[j], changed = (1 if r > 0 else -1), True

    for _ in range(max_phases):
        if t >= duration:
            break
        settle(y)
        held = [n for j, n in enumerate(nodes) if mode[j] == 0]
        slipping = [(j, n, mode[j]) for j, n in enumerate(nodes) if mode[j]]

        def rhs(_t, s, held=held, slipping=slipping):
            x, w = s[:m], s[m:]
            friction = np.zeros(m)
            for j, n, sign in slipping:
                friction[n] = sign * (kinetic[j] + float(np.sum(drops[j] * np.exp(-rates[j] * abs(w[n])))))
            acc = (forces(x, w) - friction) / J
            dx = w - phi
            for n in held:
                acc[n] = 0.0
            return np.concatenate([dx, acc])

        def make(j):
            n = nodes[j]
            if mode[j] == 0:

                def ev(_t, s):
                    return abs(reaction(j, s)) - limits[j] * (1 + 1e-12)

            else:
                sign = mode[j]

                def ev(_t, s, sign=sign):
                    return sign * s[m + n]

            ev.terminal = True
            ev.direction = 1 if mode[j] == 0 else -1  # a slipping node's speed falling through 0
            return ev

        handlers = [make(j) for j in range(len(nodes))]
        sol = solve_ivp(rhs, (t, duration), y, method="DOP853", rtol=rtol, atol=atol, events=handlers)
        if sol.status != 1:
            y, t = sol.y[:, -1], duration
            break
        hit = min((times[0], j) for j, times in enumerate(sol.t_events) if len(times))
        t_event, j = hit
        y = sol.y_events[j][0].copy()
        t = float(t_event)
        n = nodes[j]
        if mode[j] == 0:
            mode[j] = 1 if reaction(j, y) > 0 else -1
            events.append((t, j, "break"))
        else:
            y[m + n] = 0.0
            r = reaction(j, y)
            mode[j] = 0 if abs(r) < limits[j] * (1 - 1e-12) else (1 if r > 0 else -1)
            events.append((t, j, "stop"))
    return {"events": events, "final_state": y}


def stick_episodes(phases) -> np.ndarray:
    """(start, end) [s] of each stick interval of the bit in a run's ``phases``,
    consecutive stick phases merged (the many-contact solvers split the bit's phases at
    every wall event), zero-length ones dropped: the stick intervals to compare between
    models whose phase boundaries differ."""
    out: list[list[float]] = []
    for p in phases:
        if p.kind != "stick":
            continue
        if out and abs(out[-1][1] - p.start) < 1e-9:
            out[-1][1] = p.end
        else:
            out.append([p.start, p.end])
    episodes = np.array(out)
    return episodes[episodes[:, 1] > episodes[:, 0]]
