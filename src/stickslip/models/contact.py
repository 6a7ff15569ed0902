"""String-wall contact friction for the lumped and distributed models: torque and drag -> node friction.

The distributed model's wave string gets the same wall forces per cell (:func:`wave_wall`,
solved by :mod:`stickslip.solvers.characteristics`, "Wall contact"); the rest of this doc
is the lumped chain's.

A lumped chain built from sections (:func:`~stickslip.systems.chain.chain_from_sections`)
has its nodes at the element ends. Each element's wall contact force N_e [N] comes from the
soft-string torque and drag of the case in steady rotation on bottom
(:func:`stickslip.config.well.rotating_normal_force`: the case's survey, mud, WOB and torque
on bit), and its contact torque mu_c N_e r_e is lumped half
on each end node, as its inertia is (with a rigid BHA, the BHA's contact goes to the bit
node with its inertia, each BHA section's N at its own radius). r_e is the section's
contact radius [m] (:attr:`~stickslip.physics.geometry.Section.contact_radius`: its
``contact_diameter`` / 2, the tool joints' that touch the wall, else its outer radius), the
same as the static torque and drag's, so the nodes carry the T&D torque profile. The half element on a
prescribed-speed table acts on the table only (the drive supplies it: it adds to the surface
torque, not to the dynamics) and is left out of the chain; on a top-drive degree of freedom
it is left out too (the table is not a contact node). The node's law is Coulomb: kinetic
mu_c, static mu_c,s (``contact_static_friction``, default mu_c), so a node sticks truly when
its reaction is within mu_c,s N r. With ``contact_stribeck_speed`` v_s the wall law is
Stribeck, mu_c + (mu_c,s - mu_c) exp(-|w| / v_s) (:func:`wall_law`, the distributed
model's), true sticking at mu_c,s N r; the chain is then solved by
:mod:`stickslip.solvers.contact_stribeck` (linear part exact, the weakening friction of the
slipping nodes by a fourth-order step with error control), which also takes a Stribeck bit
law with a Coulomb or Stribeck wall.

The contact torque lumped on the bit node is added to the bit's friction (the sum of two
laws at one node: ``friction_torque`` of a run then includes it).

Only cases with a non-zero contact torque somewhere use this (``contact_friction`` > 0 and
a hole that is not vertical); every other case runs the bit-only solver exactly as before.
The normal forces are those of steady rotation at the case's WOB: the axial dynamics and
the change of N with the torsional motion are not modelled (torsional model).
"""

from __future__ import annotations

import numpy as np

from ..solvers.contact import ContactFriction, simulate_contact_chain
from ..solvers.events import BitFriction
from ..systems.chain import release_state


def element_boundaries(model) -> np.ndarray:
    """MD of the lumped chain's element ends [m] (0 at the table), over the meshed sections
    and, with a rigid BHA, the BHA as one last element."""
    depths = model.node_depths()
    c = model.case
    ends = np.concatenate([[0.0], depths])
    if ends[-1] < c.string.length * (1 - 1e-12):  # a rigid BHA below the meshed part
        ends = np.concatenate([ends, [c.string.length]])
    return ends


def node_contact_torques(model) -> tuple[np.ndarray, float]:
    """(torque on each string node [N m], torque on the bit node [N m]) from the case's
    torque and drag (module doc); the string nodes are the chain's free nodes above the bit."""
    from ..config.well import rotating_normal_force

    c = model.case
    ends = element_boundaries(model)
    n_nodes = len(model.node_depths())
    bounds = np.concatenate([[0.0], np.cumsum([s.length for s in c.string.sections])])
    if ends.size > n_nodes + 1:  # a rigid BHA: cut at its sections, each at its own radius
        ends = np.concatenate([ends[: n_nodes + 1], bounds[bounds > ends[n_nodes] * (1 + 1e-12)]])
    normal = rotating_normal_force(c, ends)
    middle = 0.5 * (ends[:-1] + ends[1:])
    index = np.clip(np.searchsorted(bounds, middle, side="right") - 1, 0, len(c.string.sections) - 1)
    radius = np.array([s.contact_radius for s in c.string.sections])[index]
    element = c.contact_friction * normal * radius
    torque = np.zeros(n_nodes)
    meshed = min(len(element), n_nodes)
    for e in range(meshed):  # element e joins node e-1 (the table for e = 0) and node e
        if e > 0:
            torque[e - 1] += 0.5 * element[e]
        torque[e] += 0.5 * element[e]
    if len(element) > n_nodes:  # the rigid BHA: on the bit node, whole
        torque[-1] += element[n_nodes:].sum()
    return torque[:-1], float(torque[-1])


def wall_contact(model) -> ContactFriction | None:
    """The chain's contact friction, None when there is none (mu_c = 0, a vertical hole,
    a chain given directly): then the model runs exactly as without a [well]."""
    c = model.case
    if c.contact_friction == 0.0 or c.string is None or c.chain is not None or c.survey is None:
        return None
    string_nodes, bit_node = node_contact_torques(model)
    if not np.any(string_nodes > 0.0) and bit_node == 0.0:
        return None
    shift = 1 if c.top.kind != "speed" else 0  # a top-drive degree of freedom is free node 0
    keep = np.flatnonzero(string_nodes > 0.0)
    ratio = wall_static(c) / c.contact_friction  # static / kinetic, the same at every node
    return ContactFriction(
        tuple(int(i) + shift for i in keep),
        tuple(string_nodes[keep].tolist()),
        tuple((string_nodes[keep] * ratio).tolist()),
        bit_kinetic=bit_node,
        bit_static=bit_node * ratio,
    )


def wall_static(case) -> float:
    """The wall's static coefficient mu_c,s [-] (``contact_static_friction``, default mu_c)."""
    return case.contact_friction if case.contact_static_friction is None else case.contact_static_friction


def wall_law(case):
    """The string-wall friction law of a case: Coulomb (static mu_c,s, kinetic mu_c) or,
    with ``contact_stribeck_speed`` v_s, Stribeck mu_c + (mu_c,s - mu_c) exp(-|w| / v_s)."""
    from ..physics.friction.coulomb import CoulombLaw
    from ..physics.friction.stribeck import StribeckLaw

    if case.contact_stribeck_speed is not None:
        return StribeckLaw(wall_static(case), case.contact_friction, 1.0, case.contact_stribeck_speed)
    return CoulombLaw(wall_static(case), case.contact_friction)


def wave_wall(model, ws) -> tuple | None:
    """The wall normal torque N r [N m] on each lattice node of the distributed model's wave
    string ``ws`` (module doc of :mod:`stickslip.solvers.characteristics`, "Wall contact"),
    or None when there is no contact (mu_c = 0, a vertical hole, no sections).

    Each section's real length is cut into its cells (the lattice rounds the modelled
    length, not where the wall force acts); each cell's wall force N (soft-string torque
    and drag in steady rotation on bottom, :func:`stickslip.config.well.rotating_normal_force`)
    times its section's contact radius (``contact_diameter`` / 2, else the outer radius)
    goes half to each end node; the table's half is the drive's
    (left out, as in the lumped chain); a rigid BHA's contact goes whole to the bit node."""
    from ..config.well import rotating_normal_force

    c = model.case
    if c.contact_friction == 0.0 or c.string is None or c.chain is not None or c.survey is None:
        return None
    flags = c.string.bha_flags
    rigid = c.bha == "rigid"
    sections = [s for s, f in zip(c.string.sections, flags) if not (rigid and f)]
    bounds = [0.0]
    radius = []
    for s, n in zip(sections, ws.cells):
        top = bounds[-1]
        bounds.extend(top + s.length * np.arange(1, n + 1) / n)
        radius.extend([s.contact_radius] * n)
    cells = len(radius)
    if rigid:  # the BHA's sections below the lattice, each at its own radius
        for s, f in zip(c.string.sections, flags):
            if f:
                bounds.append(bounds[-1] + s.length)
                radius.append(s.contact_radius)
    torque = rotating_normal_force(c, np.array(bounds)) * np.array(radius)
    wall = np.zeros(cells + 1)
    wall[1:] += 0.5 * torque[:cells]
    wall[1:-1] += 0.5 * torque[1:cells]
    wall[-1] += float(np.sum(torque[cells:]))  # a rigid BHA: whole on the bit node
    if not np.any(wall > 0.0):
        return None
    return tuple(wall.tolist())


def contact_release_state(
    chain, friction: BitFriction, contact: ContactFriction, stribeck_speed: float | None = None
) -> np.ndarray:
    """Release from break-away with the wall contact slipping: the speeds of
    :func:`~stickslip.systems.chain.release_state` (every spring winding at one rate) and
    each spring's torque the bit's break-away torque plus the contact torques below it, so
    every node but the bit is in steady motion (its accelerations zero); with a Stribeck
    wall (``stribeck_speed`` v_s [rad/s]) each node's torque is the wall law's at its speed."""
    torque = friction.break_away_torque + contact.bit_static
    y = release_state(chain, torque)
    m = chain.size
    shift = 1 if chain.top.is_dof else 0
    extra = np.zeros(m)
    for node, tk, ts in zip(contact.nodes, contact.kinetic, contact.static):
        if stribeck_speed is not None:
            tk = tk + (ts - tk) * float(np.exp(-abs(y[m + node]) / stribeck_speed))
        extra[node] = tk
    below = np.cumsum(extra[::-1])[::-1]  # contact torque at and below each node [N m]
    sign = -1.0 if chain.rotary_speed < 0 else 1.0
    twist = 0.0
    for i, k in enumerate(chain.stiffnesses):  # spring i ends on node i + shift
        node = i + shift
        twist += sign * below[node] / k  # its extra twist carries the contact below it
        y[node] -= twist
    return y


def simulate_with_contact(model, chain, contact: ContactFriction, duration: float):
    """Run the lumped chain with wall contact: :mod:`stickslip.solvers.contact` (exact) for a
    Coulomb wall and bit, :mod:`stickslip.solvers.contact_stribeck` for a Stribeck wall or
    bit law."""
    from ..physics.friction.stribeck import StribeckLaw
    from .base import bit_friction

    c = model.case
    friction = bit_friction(c)
    speed = c.contact_stribeck_speed
    y0 = None
    if c.start == "release":
        y0 = contact_release_state(chain, friction, contact, speed)
    if c.inputs is not None:
        from ..errors import InputError

        raise InputError("operation series", "time-varying inputs", "constant inputs with contact friction (not yet)")
    law = friction.law
    if not (isinstance(law, StribeckLaw) or (law.piecewise_linear and law.sticks)):  # the solvers' own rule
        from ..errors import InputError

        raise InputError(
            "friction.law", friction.law.name, "coulomb or stribeck with wall contact (other bit laws: not yet)"
        )
    if speed is not None or isinstance(friction.law, StribeckLaw):
        from ..solvers.contact_stribeck import simulate_stribeck_contact_chain

        return simulate_stribeck_contact_chain(chain, friction, contact, duration, speed, y0)
    return simulate_contact_chain(chain, friction, contact, duration, y0)


__all__ = [
    "contact_release_state",
    "wave_wall",
    "element_boundaries",
    "node_contact_torques",
    "simulate_with_contact",
    "wall_contact",
]
