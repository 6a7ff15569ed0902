"""A lumped chain with Stribeck (velocity-weakening) friction at many nodes, true sticking at each.

The many-contact problem of :mod:`stickslip.solvers.contact` with friction that weakens with
speed: every friction node k (string nodes at the wall, and the bit) slipping in direction
s_k = +-1 carries

    f_k(w) = s_k [T_k + sum_j D_kj exp(-r_kj |w_k|)]

(T_k the high-speed torque; a Stribeck wall mu_c + (mu_c,s - mu_c) exp(-|w| / v_s) times N r
is T_k = mu_c N r, D = (mu_c,s - mu_c) N r, r = 1 / v_s, the law of
:func:`stickslip.models.contact.wall_law` and of the distributed model's wall; a Stribeck bit
law mu_k + (mu_s - mu_k) exp(-gamma |w| / v_f) adds its own term at the bit). A stuck node is
held at exactly zero speed while its reaction is within its static limit L_k = T_k + sum_j D_kj
(the friction at 0+), and breaks away when the reaction reaches it; a slipping node stops
when its speed reaches zero and then sticks or slips on (the rest rule of
:mod:`stickslip.solvers.contact`, the same band and rate rule).

Between events the set of stuck nodes and the directions are fixed, and the chain is

    y' = A y + b + B u(t),   u_k = s_k sum_j D_kj exp(-r_kj s_k w_k)   (slipping nodes)

with A, b the affine phase of the Coulomb solver (stuck rows replaced, the constant T_k in b)
and B = -e_{w_k} / J_k. In the modes of A (A = V Lambda V^-1, :class:`~stickslip.solvers.linear.AffineFlow`)
the linear part is exact: over a step of length h the input u is the cubic Hermite interpolant
of its values and slopes at the ends (u' = du/dw w', w' the node's acceleration) and the
modal state is its exact Duhamel integral, with the phi functions of
:func:`stickslip.solvers.modal.phi_functions` (Hochbruck & Ostermann, Acta Numerica 19 (2010),
sec. 2), as :mod:`stickslip.solvers.modal` does for the bit alone; here u is a vector (one entry
per slipping node with a weakening term). The end values solve the implicit equations
u_1 = u(w_1), u_1' = u'(w_1) a_1 by fixed-point iteration (a contraction while
h max_k D_k r_k / J_k is below ~1, which the step control keeps; it is checked, and the step
halved if it does not converge).

Accuracy. The interpolated input is the only approximation (the stiff high modes are exact
and set no step limit). At each step's midpoint the exact modal state under the cubic gives
the true friction u(w(h/2)); the step is accepted when it differs from the cubic by at most
``tolerance`` x L_k at every node. The Hermite cubic's error is h^4 u''''/384, so the local
error is O(h^5), the global O(h^4): halving ``tolerance`` shrinks the error of the state and
of the event times in proportion (measured in tests/solvers/test_contact_stribeck.py against
solve_ivp, and the ladder there). Steps are h = T_1/64 x 2^(l/2) (T_1 the chain's first
period, l <= 4: at most T_1/16), so the step constants of each level are computed once per
set of stuck nodes.

Events. Each step is checked at its quarter points (the exact dense state under the step's
cubic, with its derivative): a slipping node's speed s_k w_k and a stuck node's margin
L_k (1 + 1e-12) -+ R_k must stay positive; a sign change, or a dip of the cubic Hermite
through zero between two points (values and slopes), is root-found (Brent, to 1e-13 s) on the
dense state, and the phase ends at the earliest root. The state at an event is therefore the
scheme's own, to the same order. A zero at a phase's start (a node just broken away, at rest
with its net torque zero) is skipped.

What is guaranteed, of the scheme's dense margin g of each event over a quarter step of
length L = h/4 (not of the exact solution, whose distance from the dense state is the
scheme's error above): (i) a sign change between two check points is always found, and the
root is taken on its far side (g <= 0 there; where g is flat within its rounding near the
zero, ~1e-9 N m over ~1e-13 s on the shipped Volve chain, within about twice that width);
(ii) a zero between two positive check points is found where g goes below -2 eps,
eps = L^4 max|d^4 g/dt^4| / 384 on that quarter (the error of the cubic Hermite of g's values
and slopes: the cubic then dips below -eps, and g at the cubic's minimum, where the bracket
is checked, is below zero). Not guaranteed: a pair of zeros between two check points whose
excursion below zero is at most 2 eps deep (a grazing touch of a limit or of zero speed, or
a very short slip or stick episode inside a quarter step), and a touch of exactly zero
depth. Missed, such an episode is skipped, not misplaced: the run goes on as if the margin
had stayed positive. The Coulomb solver's search (:mod:`stickslip.solvers.root_steps`)
bounds each function rigorously; here g is not a pure exponential sum (the input is a cubic
per step), and that bound is not carried over.

Cost. The step loop of a phase runs compiled (:func:`~stickslip.solvers.contact_stribeck_steps.advance`;
the interpreted loop in :func:`simulate_stribeck_contact_chain` is its reference, the same
steps, tested), and only a step whose margins may have a zero comes back to Python for the
root. The stuck sets are decomposed from the free stretches of the chain
(:func:`stickslip.solvers.stuck_sets.decompose_held`, as the Coulomb solver) and kept, with
their step constants, across the runs of a process (:data:`KEPT_SET_BYTES`): a stuck set's
matrix does not depend on the WOB, so the runs of a bisection share them.

Well-posedness. A velocity-weakening law at a node with inertia is a smooth ODE while the
node slips (u is Lipschitz in w for s_k w_k > 0): the weakening only adds a growth rate
D_k r_k / J_k, resolved by the step control. Under refinement of the chain both N_k r_k and J_k
scale with the element length, so the rate is that of the string per metre and stays bounded
(no node-level chatter as N grows, unlike a massless node). v_s -> 0 gives the Coulomb law
with a static/kinetic jump: the rate grows as 1/v_s and the steps near a break-away shrink
with it (the cost, not the accuracy, grows). A node with zero inertia and a weakening term is
refused.

The solution samples like the Coulomb one (:class:`~stickslip.solvers.contact.ContactSolution`):
each phase holds its steps (start state and end inputs) and is evaluated at any time by the
same Duhamel integral. Cross-checked against ``solve_ivp`` with events
(:func:`stickslip.testing.contacts.integrate_contacts` with ``stribeck``); with every drop zero
it is the Coulomb problem, solved exactly (only the events are root-found here).
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..errors import InputError, SolverError, require_positive
from ..systems.chain import Chain
from .contact import LIMIT_RTOL, ContactFriction, ContactPhase, ContactSolution, check_contact_setup, slip_direction
from .contact_stribeck_steps import (
    ACCEPTED,
    CANDIDATE,
    HORIZON,
    ITERATIONS,
    NEED_LEVEL,
    NOT_CONVERGED,
    REJECTED,
    TOO_MANY,
    UNDERFLOW,
    advance,
    compiled_step,
    dense_states,
    kept_rows,
    margin_at,
    margin_root,
    step_weights,
)
from .events import BitFriction
from .linear import AffineFlow
from .modal import phi_functions
from .phases import phase_index
from .progress import Progress, current
from .stuck_sets import decompose_held, matrix_key

_FACTORIAL = (1.0, 1.0, 2.0, 6.0)
#: Longest step: T_1/64 x 2^(MAX_LEVEL/2) = T_1/16.
MAX_LEVEL = 4
#: Shortest step level: T_1/64 x 2^(-60) (a step this short means the problem is not resolvable).
MIN_LEVEL = -120
#: Fractions of a step at which events are checked (and the midpoint defect taken).
_POINTS = np.array([0.25, 0.5, 0.75, 1.0])
#: Modes whose phase data a run keeps (least recently used dropped, rebuilt when met again).
KEPT_STUCK_SETS = 128
#: Bytes of stuck sets (eigen-decompositions and step constants) kept across runs, least
#: recently used dropped (a critical-WOB search on the shipped Volve chain meets hundreds).
KEPT_SET_BYTES = 160 * 2**20
#: Event times are found to this [s] (and the relative tolerance of brentq).
EVENT_XTOL = 1e-13
_RTOL = 4 * np.finfo(float).eps
#: The trial step: compiled (numba), or :func:`interpreted_step` (the same in numpy).
step = compiled_step


@dataclass(frozen=True)
class NodeFriction:
    """Friction of every friction node (contacts first, bit last), module doc.

    Parameters
    ----------
    nodes : tuple of int
        Free-node index of each friction node.
    kinetic : (K,) array
        T_k [N m] (high-speed torque).
    drops, rates : (K, J) arrays
        D_kj [N m] >= 0 and r_kj [s/rad] > 0 of the weakening terms.
    limits : (K,) array
        Break-away limits L_k [N m] (>= the torque at 0+).
    """

    nodes: tuple
    kinetic: np.ndarray
    drops: np.ndarray
    rates: np.ndarray
    limits: np.ndarray

    def at_rest(self) -> np.ndarray:
        """Torque at 0+ of every node [N m]."""
        return self.kinetic + self.drops.sum(axis=1)

    def slipping_torque(self, k, speed):
        """|f_k| at |speed| [N m] (array ok)."""
        w = np.abs(np.asarray(speed, dtype=float))
        return self.kinetic[k] + np.sum(self.drops[k] * np.exp(-np.multiply.outer(w, self.rates[k])), axis=-1)


def stribeck_nodes(friction: BitFriction, contact: ContactFriction, stribeck_speed: float | None) -> NodeFriction:
    """The node laws of a chain with wall contact ``contact`` (kinetic mu_c N r, static
    mu_c,s N r per node) under a Stribeck wall of speed ``stribeck_speed`` v_s [rad/s] (None:
    a Coulomb wall), and the bit's law (Coulomb, or Stribeck without regularisation)."""
    from ..physics.friction.stribeck import StribeckLaw

    law = friction.law
    wall_rate = 0.0 if stribeck_speed is None else 1.0 / require_positive("contact_stribeck_speed", stribeck_speed)
    nodes = (*contact.nodes, None)
    kinetic = [*contact.kinetic, float(friction.normal_torque * law.mu_kinetic) + contact.bit_kinetic]
    wall_drop = [s - k for s, k in zip(contact.static, contact.kinetic)] + [contact.bit_static - contact.bit_kinetic]
    if stribeck_speed is None:  # a Coulomb wall: its static excess is a jump, not a term
        wall_drop = [0.0] * len(wall_drop)
    bit_drop, bit_rate = 0.0, 0.0
    if isinstance(law, StribeckLaw):
        if law.regularisation != 0.0:
            raise InputError("friction.regularisation", law.regularisation, "0 with contact friction (true sticking)")
        bit_drop = friction.normal_torque * (law.mu_static - law.mu_kinetic)
        bit_rate = law.decay / law.reference_speed
    elif not (law.piecewise_linear and law.sticks):
        raise InputError("friction.law", law.name, "coulomb or stribeck with contact friction")
    drops = np.zeros((len(nodes), 2))
    rates = np.ones((len(nodes), 2))
    drops[:, 0] = wall_drop
    if wall_rate:
        rates[:, 0] = wall_rate
    drops[-1, 1] = bit_drop
    if bit_rate:
        rates[-1, 1] = bit_rate
    if np.any(drops < 0):
        raise InputError("contact static torques", contact.static, ">= the kinetic torques with a Stribeck wall")
    kinetic = np.array(kinetic)
    limits = [max(s, k) for s, k in zip(contact.static, contact.kinetic)]
    bit_limit = friction.break_away_torque + contact.bit_static
    limits = np.maximum(np.array([*limits, bit_limit]), kinetic + drops.sum(axis=1))
    return NodeFriction(nodes, kinetic, drops, rates, limits)


class _StuckSet:
    """The eigen-decomposition of the phase matrix of one set of stuck nodes, with the step
    constants of each level computed on first use. The decomposition is that of the Coulomb
    solver (:func:`stickslip.solvers.stuck_sets.decompose_held`, from the free stretches of
    the chain, kept across runs), or of the whole matrix where that does not apply."""

    def __init__(self, A, parts=None):
        self.A = A
        zero = np.zeros(A.shape[0])
        self.flow = AffineFlow(A, zero) if parts is None else AffineFlow.from_modes(A, zero, *parts)
        self.pairs = _pairs(self.flow.rates, self.flow.vectors)
        # the levels' constants as the compiled loop takes them: table[slot_of[level - MIN_LEVEL]]
        self.table = np.empty((0, 6, len(_POINTS), A.shape[0]), dtype=complex)
        self.slot_of = np.full(MAX_LEVEL - MIN_LEVEL + 1, -1, dtype=np.int64)
        self.used = 0

    def add_level(self, level: int, h: float) -> None:
        """Put the constants of ``level`` (step h) in :attr:`table`."""
        used = self.used
        if used == self.table.shape[0]:  # room for twice as many levels
            table = np.empty((max(4, 2 * used), *self.table.shape[1:]), dtype=complex)
            table[:used] = self.table[:used]
            self.table = table
        slot = self.table[used]
        if step is compiled_step:  # written in place: _weights' numbers without the copies
            step_weights(np.ascontiguousarray(self.flow.rates, dtype=complex), float(h), h * _POINTS, *slot)
        else:
            E, M0, W = _weights(self.flow.rates, h, h * _POINTS)
            for i, part in enumerate((E, M0, *W)):
                slot[i] = part
        self.slot_of[level - MIN_LEVEL] = used
        self.used = used + 1

    def constants(self, h: float, level: int):
        """(E, M0, (W0, W1, W2, W3)) of :func:`_weights` at the quarter points of a step of
        ``level`` (length h), from :attr:`table` (computed on first use)."""
        if self.slot_of[level - MIN_LEVEL] < 0:
            self.add_level(level, h)
        found = self.table[self.slot_of[level - MIN_LEVEL]]
        return found[0], found[1], tuple(found[2:])

    @property
    def nbytes(self) -> int:
        """Bytes charged to the set: its decomposition and a table of 16 levels (a run's set
        meets ~14 on the shipped Volve chain), fixed so that a running total stays exact."""
        entry = self.table[0].nbytes if self.table.shape[0] else 6 * len(_POINTS) * self.A.shape[0] * 16
        return self.flow.vectors.nbytes + self.flow.inverse.nbytes + self.A.nbytes + 16 * entry


#: Stuck sets kept across runs, by (all-free matrix, base step, stuck nodes): the runs of one
#: critical-WOB bisection or sweep meet the same sets (their matrices do not depend on the WOB
#: or the friction torques), least recently used dropped beyond :data:`KEPT_SET_BYTES`.
_STUCK_SETS: OrderedDict = OrderedDict()
_STUCK_BYTES = [0]


#: The last run solved (by everything that determines it): a longer run of the same (a probe
#: doubling its run length, :func:`stickslip.models.regimes.probe`) takes its phases and goes
#: on from the start of the phase its horizon cut, at that phase's step level, so it computes
#: exactly what a run from t = 0 would (as :mod:`stickslip.solvers.contact` does).
_LAST_RUN: dict = {}
#: A run with more phases is not kept.
KEPT_RUN_PHASES = 20_000


def clear_kept() -> None:
    """Forget the stuck sets kept across runs and the last run (and the Coulomb solver's
    kept decompositions)."""
    from .contact import clear_kept as clear_coulomb

    _LAST_RUN.clear()
    _STUCK_SETS.clear()
    _STUCK_BYTES[0] = 0
    clear_coulomb()


def _release_past_limit(start_margin, ev_sign, ev_owner, mode, limits, at_rest, rest_rate, y) -> bool:
    """Release (in ``mode``, in place) the stuck nodes whose margin starts the phase below
    zero; True if one was. The rest rule decided them stuck from the state's reaction, which
    was inside the limit; the margins are the same reaction evaluated on the mode's modal
    rows, which differ from it by round-off (~1e-11 of the limit). A margin starting below
    zero is searched only from where it turns positive (``start_zero``), and a stuck node's
    margin whose torque keeps growing never does, so such a node would stay stuck however
    far its torque grew past the limit: measured on
    volve-f5-survey with a Stribeck wall (mu_c,s 0.3, v_s 0.5 rad/s, 130 kN, released), the bit
    started 1.9e-11 of its limit below it by the state and 5.5e-8 N m past it by the modal
    rows, and stayed stuck for the whole 60 s run. Such a node is taken as at its limit
    (the rest rule's band): it slips if its torque keeps growing with it held or exceeds its
    friction at rest, else it stays stuck (its margin then rises and is searched from there)."""
    released = False
    for e in np.flatnonzero(start_margin < 0.0).tolist():
        k = ev_owner[e]
        if mode[k] != 0:
            continue  # a slipping node's speed margin below zero by round-off: searched from where it is positive
        s = slip_direction(
            float(ev_sign[e]) * float(limits[k]), float(limits[k]), float(at_rest[k]), mode, k, rest_rate(k, y)
        )
        if s:
            mode[k], released = s, True
    return released


def _event_setup(ph, mode, m: int, free, reaction_columns, reaction_consts, limits):
    """The event functions of a mode (module doc), margin = level - sign (row . y + const),
    positive while nothing happens: (P, row, sign, const, level, owner), P the rows in the
    mode's modal basis (one per friction node: its speed if slipping, its reaction if stuck,
    which gives two margins: the reaction against +- its limit)."""
    rows, ev_row, ev_sign, ev_const, ev_level, ev_owner = [], [], [], [], [], []
    for k, (n, s) in enumerate(zip(free, mode)):
        if s != 0:
            rows.append(ph.V[m + n])
            ev_row.append(len(rows) - 1)
            ev_sign.append(-float(s))
            ev_const.append(0.0)
            ev_level.append(0.0)
            ev_owner.append(k)
        else:
            columns, values = reaction_columns[k]
            rows.append(values @ ph.V[columns])
            for direction in (1.0, -1.0):
                ev_row.append(len(rows) - 1)
                ev_sign.append(direction)
                ev_const.append(reaction_consts[k])
                ev_level.append(limits[k] * (1 + LIMIT_RTOL) + 1e-300)
                ev_owner.append(k)
    P = np.ascontiguousarray(np.array(rows).reshape(len(rows), ph.V.shape[1]), dtype=complex)
    keep, weight, _partner = ph.stuck.pairs
    fast = kept_rows(P, ph.rates, ph.beta, ph.G, keep, weight)
    return (P, np.array(ev_row, dtype=np.int64), np.array(ev_sign), np.array(ev_const), np.array(ev_level), ev_owner,
            fast)  # fmt: skip


def _weights(rates, h: float, tau):
    """(E, M0, (W0, W1, W2, W3)) at the times ``tau`` (1-D) of a step of length h: e^{lambda tau},
    int_0^tau e^{lambda (tau - s)} ds and the weights of (u0, h-scaled u0', u1, u1') in
    int_0^tau e^{lambda (tau - s)} u(s) ds for the cubic Hermite u over [0, h]; shapes (len(tau), n)."""
    tau = np.asarray(tau, dtype=float)
    if step is compiled_step and tau.ndim == 1:
        rates = np.ascontiguousarray(rates, dtype=complex)
        out = [np.empty((tau.size, rates.size), dtype=complex) for _ in range(6)]
        step_weights(rates, float(h), np.ascontiguousarray(tau), *out)
        return out[0], out[1], tuple(out[2:])
    z = np.multiply.outer(tau, rates)
    phis = phi_functions(z)
    T = tau[:, None]
    x = T / h
    M = [T * _FACTORIAL[k] * phis[k + 1] * x**k for k in range(4)]
    M0, M1, M2, M3 = M
    return phis[0], M0, (2 * M3 - 3 * M2 + M0, h * (M3 - 2 * M2 + M1), -2 * M3 + 3 * M2, h * (M3 - M2))


class _Phase:
    """One mode's flow: modal data, the slipping weakening nodes and the event functions."""

    def __init__(self, stuck: _StuckSet, b, chain: Chain, law: NodeFriction, mode, J):
        m = chain.size
        flow = stuck.flow
        self.stuck = stuck
        self.rates = flow.rates
        self.V = flow.vectors
        self.Vinv = flow.inverse
        self.A = stuck.A
        self.b = b
        self.beta = flow.inverse @ b
        self.mode = tuple(mode)
        weak = [k for k, s in enumerate(mode) if s != 0 and law.drops[k].any()]
        self.weak = np.array(weak, dtype=int)
        self.sign = np.array([mode[k] for k in weak], dtype=float)
        self.rows = np.array([m + law_node(law, chain, k) for k in weak], dtype=int)
        self.J = np.array([J[law_node(law, chain, k)] for k in weak])
        if np.any(self.J <= 0):
            raise InputError("node inertia", 0.0, "> 0 at a node whose friction weakens with speed")
        self.drops = law.drops[self.weak]
        self.rates_w = law.rates[self.weak]
        self.G = np.ascontiguousarray(self.Vinv[:, self.rows] * (-1.0 / self.J), dtype=complex)
        self.Vs = np.ascontiguousarray(self.V[self.rows, :], dtype=complex)
        self.scale = np.ascontiguousarray(law.limits[self.weak], dtype=float)
        self.drops = np.ascontiguousarray(self.drops, dtype=float).reshape(len(weak), law.drops.shape[1])
        self.rates_w = np.ascontiguousarray(self.rates_w, dtype=float).reshape(len(weak), law.drops.shape[1])
        self.beta = np.ascontiguousarray(self.beta, dtype=complex)
        self.rates = np.ascontiguousarray(self.rates, dtype=complex)
        self.zero_rows = [m + law_node(law, chain, k) for k, s in enumerate(mode) if s == 0]
        self.events = None  # the event functions (_event_setup), on first use
        keep, weight, _partner = stuck.pairs
        self.speed_rows = kept_rows(self.Vs, self.rates, self.beta, self.G, keep, weight)[:3]

    def friction(self, w):
        """(u, du/dw) of the slipping weakening nodes at their speeds w [N m, N m s/rad]."""
        speed = np.maximum(self.sign * w, 0.0)
        terms = self.drops * np.exp(-self.rates_w * speed[:, None])
        return self.sign * terms.sum(axis=1), -(terms * self.rates_w).sum(axis=1)

    def modal(self, y):
        return self.Vinv @ y

    def states(self, weights, q0, inputs):
        """Modal states at the weights' times under the inputs (Gu0, Gup0, Gu1, Gup1)."""
        E, M0, W = weights
        q = E * q0 + M0 * self.beta
        for Wk, g in zip(W, inputs):
            if g is not None:
                q = q + Wk * g
        return q


def law_node(law: NodeFriction, chain: Chain, k: int) -> int:
    """Free-node index of friction node k (the bit for the last)."""
    n = law.nodes[k]
    return chain.bit if n is None else n


class _Dense:
    """Dense output of one phase: its steps (start, length, modal start state on the kept
    modes, end inputs)."""

    keep = None

    def __init__(self, mode: tuple, rebuild):
        self.mode = mode
        self.rebuild = rebuild  # mode -> its _Phase (kept or rebuilt)
        self.count = 0
        self._chunks: list = []

    def add(self, t0, h, q0, u0, up0, u1, up1):
        self.extend(np.array([t0]), np.array([h]), np.asarray(q0)[None], np.array([[u0, up0, u1, up1]]))

    def extend(self, starts, lengths, states, inputs):
        """Record steps (copies of the arrays: starts, lengths, modal start states, and the
        inputs (u0, u0', u1, u1') of each, shape (steps, 4, weakening nodes))."""
        if len(starts):
            self._chunks.append((starts.copy(), lengths.copy(), states.copy(), inputs.copy()))
            self.count += len(starts)

    def close(self) -> None:
        """Join the recorded steps into :attr:`starts`, :attr:`lengths`, :attr:`states`, :attr:`inputs`."""
        chunks = self._chunks
        self.starts = np.concatenate([c[0] for c in chunks])
        self.lengths = np.concatenate([c[1] for c in chunks])
        self.states = np.concatenate([c[2] for c in chunks])
        self.inputs = np.concatenate([c[3] for c in chunks])
        del self._chunks

    def __call__(self, t):
        t = np.ascontiguousarray(t, dtype=float)
        ph = self.rebuild(self.mode)
        out = np.empty((ph.V.shape[0], t.size))
        keep, weight, _partner = ph.stuck.pairs
        dense_states(
            t, self.starts, self.lengths, self.states, self.inputs, ph.rates, ph.beta, np.ascontiguousarray(ph.G),
            np.ascontiguousarray(ph.V, dtype=complex), keep, weight, out,
        )  # fmt: skip
        out[ph.zero_rows, :] = 0.0
        return out


class StribeckContactSolution(ContactSolution):
    """Phases of a run of :func:`simulate_stribeck_contact_chain` (each with its dense
    output), sampled as the Coulomb solution; ``law`` holds the node laws."""

    law: NodeFriction = None

    def _states(self, t, index, columns=None):
        out = np.empty((t.size, self.chain.state_size))
        for k in np.unique(index):
            mask = index == k
            out[mask] = self.phases[k].dense(t[mask]).T
        return out

    def sample(self, t) -> dict[str, np.ndarray]:
        """Series on the times t [s] (:data:`~stickslip.solvers.phases.SAMPLE_UNITS`); the
        friction torque of a slipping bit is its node's whole law (bit law and wall)."""
        t = np.asarray(t, dtype=float)
        index = phase_index(self.phases, t)
        y = self._states(t, index)
        bit_speed = y[:, self.chain.size + self.chain.bit]
        slip = np.sign(bit_speed) * self.law.slipping_torque(len(self.law.nodes) - 1, bit_speed)
        phi = self.chain.rotary_speed
        return self._series(t, index, y, phi, phi * t, slip)


def simulate_stribeck_contact_chain(
    chain: Chain,
    friction: BitFriction,
    contact: ContactFriction,
    duration: float,
    stribeck_speed: float | None = None,
    initial_state=None,
    *,
    tolerance: float = 1e-6,
    max_phases: int = 500_000,
    max_steps: int = 5_000_000,
    progress: Progress | None = None,
) -> StribeckContactSolution:
    """Solve a chain with Stribeck wall friction at the contact nodes and a Coulomb or
    Stribeck bit law (module doc).

    Parameters
    ----------
    chain : Chain
        Linear top boundary (prescribed speed, motor, PI without a torque limit).
    friction : BitFriction
        A Coulomb or Stribeck bit law (true sticking).
    contact : ContactFriction
        Kinetic mu_c N r and static mu_c,s N r of each contact node (and the bit node's).
    duration : float
        [s], > 0.
    stribeck_speed : float, optional
        The wall's Stribeck speed v_s [rad/s] (None: a Coulomb wall).
    initial_state : array, optional
        y(0); default rest, untwisted.
    tolerance : float
        Largest midpoint defect of each weakening node's friction, relative to its limit [-].

    Raises
    ------
    InputError
        Another bit law, a torque-limited drive, a contact at the bit or the table node.
    SolverError
        More than ``max_phases`` phases or ``max_steps`` steps, or a step below
        T_1/64 x 2^-60 (an unresolvable weakening).
    """
    duration = require_positive("duration", duration)
    tolerance = require_positive("tolerance", tolerance)
    check_contact_setup(chain, contact)
    m = chain.size
    law = stribeck_nodes(friction, contact, stribeck_speed)
    progress = current(progress)
    K = len(law.nodes)
    free = [law_node(law, chain, k) for k in range(K)]
    A0, b0 = chain.matrices("slip", 0, 0.0)
    J = chain.node_inertias()
    N = chain.state_size
    reaction_rows = np.array([np.where(np.arange(N) == m + n, 0.0, J[n] * A0[m + n, :]) for n in free])
    reaction_consts = np.array([float(J[n] * b0[m + n]) for n in free])
    reaction_matrix = np.ascontiguousarray(reaction_rows)
    reaction_columns = [(np.flatnonzero(r), r[np.flatnonzero(r)]) for r in reaction_rows]
    speed_index = np.array([m + n for n in free])
    surely_held = law.limits * (1 - 1e-8)
    at_rest = law.at_rest()
    limits = law.limits
    matrix_id = matrix_key(A0)
    base = 2.0 * math.pi / chain.natural_frequencies(1)[0][0] / 64.0

    def matrices(mode):
        A = A0.copy()
        b = b0.copy()
        for n, s, tk in zip(free, mode, law.kinetic):
            if s == 0:
                A[n, :] = 0.0
                A[m + n, :] = 0.0
                A[:, m + n] = 0.0
                b[m + n] = 0.0
            else:
                b[m + n] -= s * tk / J[n]
        return A, b

    kept_phases: OrderedDict = OrderedDict()

    def phase_of(mode) -> _Phase:
        """The mode's phase data: the :data:`KEPT_STUCK_SETS` most recently used modes and
        stuck sets are kept (a run meets hundreds; an evicted one is rebuilt, to the same
        numbers, when met again or sampled), so the memory is bounded whatever the duration."""
        mode = tuple(mode)
        found = kept_phases.get(mode)
        if found is None:
            key = (matrix_id, base, tuple(s == 0 for s in mode))
            A, b = matrices(mode)
            stuck = _STUCK_SETS.get(key)
            if stuck is None:
                held = [n for n, s in zip(free, mode) if s == 0]
                stuck = _StuckSet(A, decompose_held(A0, matrix_id, held, [m + n for n in held]))
            _keep_bytes(_STUCK_SETS, key, stuck)
            found = _Phase(stuck, b, chain, law, mode, J)
        _keep(kept_phases, mode, found)
        return found

    def derivative(mode, y):
        """y' in ``mode`` with every slipping node's whole friction."""
        A, b = matrices(mode)
        dy = A @ y + b
        for k, (n, s) in enumerate(zip(free, mode)):
            if s != 0:
                dy[m + n] -= s * (law.slipping_torque(k, y[m + n]) - law.kinetic[k]) / J[n]
        return dy

    def reaction(k, y) -> float:
        return float(reaction_rows[k] @ y + reaction_consts[k])

    def rest_rate(k, y):
        """d(reaction of node k)/dt [N m/s] in ``y`` with the mode ``held``."""
        return lambda held: float(reaction_rows[k] @ derivative(held, y))

    def rest_direction(k, y, mode) -> int:
        """Direction in which friction node k, at rest in ``y``, slips (0: it sticks)."""
        return slip_direction(reaction(k, y), limits[k], at_rest[k], mode, k, rest_rate(k, y))

    y = np.zeros(N) if initial_state is None else chain.full_state(initial_state)
    if y.shape != (N,):
        raise InputError("initial_state", list(y), f"{N} values")
    solution = StribeckContactSolution(chain, friction, duration, contact=contact)
    solution.law = law
    mode = [0 if y[m + n] == 0.0 else (1 if y[m + n] > 0 else -1) for n in free]
    t = 0.0
    level = MAX_LEVEL
    steps = 0
    signature = (
        matrix_id, b0.tobytes(), J.tobytes(), tuple(free), law.kinetic.tobytes(), law.drops.tobytes(),
        law.rates.tobytes(), law.limits.tobytes(), float(tolerance), base, step is compiled_step, y.tobytes(),
    )  # fmt: skip
    earlier = _LAST_RUN.get(signature)
    if earlier is not None and earlier.duration < duration and earlier.phases[-1].outcome == "horizon":
        # the same run, shorter: its phases are this run's; the one its horizon cut is redone
        # from its start, at its step level (the same steps as from t = 0)
        solution.phases = list(earlier.phases[:-1])
        cut = earlier.phases[-1]
        t, y, mode, level = cut.start, cut.state.copy(), list(cut.mode), cut.level
    while t < duration:
        if len(solution.phases) >= max_phases:
            raise SolverError(f"more than max_phases = {max_phases} phases before t = {duration} s")
        changed = True
        while changed:  # every stuck node: held at rest, released at once if past its limit
            changed = False
            held = np.array(mode) == 0
            if not held.any():
                break
            y[speed_index[held]] = 0.0
            # clearly inside its limit a node sticks (rest_direction's band is LIMIT_RTOL):
            # only the others are decided one by one
            near = held & ~(np.abs(reaction_matrix @ y + reaction_consts) < surely_held)
            for k in np.flatnonzero(near).tolist():
                s = rest_direction(k, y, mode)
                if s:
                    mode[k], changed = s, True
        phase_level = level
        ph = phase_of(mode)
        if ph.events is None:
            ph.events = _event_setup(ph, mode, m, free, reaction_columns, reaction_consts, limits)
        P, ev_row, ev_sign, ev_const, ev_level, ev_owner, fast = ph.events

        def margin(q, sign=ev_sign, const=ev_const, lev=ev_level, P=P, row=ev_row):
            return lev - sign * ((q @ P.T).real[:, row] + const)

        start_margin = margin(ph.modal(y)[None, :])[0]
        if _release_past_limit(start_margin, ev_sign, ev_owner, mode, limits, at_rest, rest_rate, y):
            continue  # a stuck node was at its limit with its torque growing: slipping from t
        start_zero = start_margin <= 0.0  # below zero by round-off: searched from where it is positive
        dense = _Dense(ph.mode, phase_of)
        key = tuple(mode)
        bit_mode = mode[-1]
        kind = "stick" if bit_mode == 0 else "slip"
        phase_start = t
        start_state = y.copy()
        weak = ph.weak.size > 0
        q0 = ph.modal(y)
        if weak:
            w0 = y[ph.rows]
            u0, du0 = ph.friction(w0)
            a0 = (ph.A[ph.rows] @ y + ph.b[ph.rows]) - u0 / ph.J
            up0 = du0 * a0
        else:
            u0 = up0 = np.zeros(0)
        event = None
        previous = None  # (u, u', h) at the start of the last accepted step of this phase
        events = (P, ev_row, ev_sign, ev_const, ev_level)
        if step is compiled_step:
            t, y, event, level, steps = _compiled_phase(
                ph, t, duration, level, base, steps, max_steps, q0, u0, up0, tolerance, events, start_zero,
                dense, margin, progress, fast,
            )  # fmt: skip
            if event is not None:
                event = ev_owner[event]
        while step is not compiled_step:
            steps += 1
            if steps > max_steps:
                raise SolverError(f"more than max_steps = {max_steps} steps before t = {duration} s")
            remaining = duration - t
            h = base * 2.0 ** (level / 2.0)
            last = h >= remaining
            if last:
                h = remaining
                weights = _weights(ph.rates, h, h * _POINTS)
            else:
                weights = ph.stuck.constants(h, level)
            E, M0, W = weights
            u1, up1 = _guess(u0, up0, h, previous)
            Q = np.empty((len(_POINTS), ph.rates.size), dtype=complex)
            values = np.empty((len(_POINTS) + 1, ev_sign.size))
            slopes = np.empty_like(values)
            status, defect = step(
                h, q0, ph.beta, ph.rates, E, M0, *W, ph.G, ph.Vs, u0, up0, ph.J, ph.sign, ph.drops,
                ph.rates_w, ph.scale, tolerance, P, ev_row, ev_sign, ev_const, ev_level, _POINTS, *ph.stuck.pairs,
                u1, up1, Q, values, slopes, *fast, *ph.speed_rows,
            )  # fmt: skip
            if status != ACCEPTED:
                if last:
                    level = min(level, int(math.floor(2 * math.log2(h / base))))
                level -= 2 if status == NOT_CONVERGED else 1 + int(math.log(defect) / math.log(4.0))
                if level < MIN_LEVEL:
                    raise SolverError(_underflow(t))
                continue
            first = start_zero if not dense.count else None
            inputs = _Inputs(ph, (u0, up0, u1, up1))  # G u of the step's inputs, formed when needed
            at = _dense_margin(ph, q0, inputs, h, margin, events)
            tau = _earliest(values, slopes, h, first, at)
            if tau is not None:
                tau, event = tau
            dense.add(t, h, q0[ph.stuck.pairs[0]], u0, up0, u1, up1)
            if tau is not None:
                qe = ph.states(_weights(ph.rates, h, np.array([tau])), q0, inputs.vectors())[0]
                y = (ph.V @ qe).real
                t = t + tau
                event = ev_owner[event]
                break
            y = (ph.V @ Q[-1]).real
            for r in ph.zero_rows:
                y[r] = 0.0
            q0 = Q[-1]
            previous = (u0, up0, h)
            u0, up0 = u1, up1
            t = t + h
            if defect < 1.0 / 8.0 and level < MAX_LEVEL and not last:
                level += 1
            if last:
                t = duration
                break
            if progress is not None:
                progress(min(t, duration), duration)
        for r in ph.zero_rows:
            y[r] = 0.0
        dense.close()
        if event is None:
            end = ContactPhase(kind, phase_start, duration, start_state, bit_mode, "horizon", mode=key)
            end.dense = dense
            end.level = phase_level
            solution.phases.append(end)
            break
        k = event
        if mode[k] == 0:  # break-away
            mode[k] = 1 if reaction(k, y) > 0 else -1
            outcome = "break-away" if k == K - 1 else "contact"
        else:  # a stop
            y[m + free[k]] = 0.0
            mode[k] = 0
            mode[k] = rest_direction(k, y, mode)
            outcome = "stop" if k == K - 1 else "contact"
        solution.phases.append(ContactPhase(kind, phase_start, t, start_state, bit_mode, outcome, mode=key))
        solution.phases[-1].level = phase_level
        solution.phases[-1].dense = dense
        if progress is not None:
            progress(min(t, duration), duration)
    if progress is not None:
        progress(duration, duration)
    _LAST_RUN.clear()
    if len(solution.phases) <= KEPT_RUN_PHASES:
        _LAST_RUN[signature] = solution
    return solution


#: Steps the compiled loop records before it returns to the caller (progress, more room).
_CHUNK = 256


def _compiled_phase(ph, t, duration, level, base, steps, max_steps, q0, u0, up0, tolerance, events, start_zero,
                    dense, margin, progress, fast):  # fmt: skip
    """The step loop of one phase, compiled (:func:`~stickslip.solvers.contact_stribeck_steps.advance`,
    the interpreted loop of :func:`simulate_stribeck_contact_chain` step for step); only a
    step whose margins may have a zero comes back here for :func:`_earliest`. Returns
    (t, y, event index or None, level, steps) at the phase's end."""
    P, ev_row, ev_sign, ev_const, ev_level = events
    n, p, ne = ph.rates.size, u0.size, ev_sign.size
    starts, lengths = np.empty(_CHUNK), np.empty(_CHUNK)
    states = np.empty((_CHUNK, ph.stuck.pairs[0].size), dtype=complex)
    inputs = np.empty((_CHUNK, 4, p))
    Q = np.empty((len(_POINTS), n), dtype=complex)
    values = np.empty((len(_POINTS) + 1, ne))
    slopes = np.empty_like(values)
    u1, up1 = np.empty(p), np.empty(p)
    prev = np.zeros((3, max(p, 1)))
    prev[2, 0] = -1.0
    q0 = np.array(q0, dtype=complex)
    u0, up0 = np.array(u0, dtype=float), np.array(up0, dtype=float)
    start_zero = np.ascontiguousarray(start_zero, dtype=np.bool_)
    stuck = ph.stuck
    first = True
    while True:
        before = dense.count
        status, t_new, level, steps, count, defect, last = advance(
            t, duration, level, base, MAX_LEVEL, MIN_LEVEL, steps, max_steps, q0, u0, up0, prev, stuck.table,
            stuck.slot_of, ph.beta, ph.rates, ph.G, ph.Vs, ph.J, ph.sign, ph.drops, ph.rates_w, ph.scale,
            tolerance, P, ev_row, ev_sign, ev_const, ev_level, _POINTS, *stuck.pairs, start_zero, first, starts,
            lengths, states, inputs, Q, values, slopes, u1, up1, *fast, *ph.speed_rows,
        )  # fmt: skip
        dense.extend(starts[:count], lengths[:count], states[:count], inputs[:count])
        first = first and count == 0
        t = t_new
        if status == NEED_LEVEL:
            stuck.add_level(level, base * 2.0 ** (level / 2.0))
            continue
        if status == UNDERFLOW:
            raise SolverError(_underflow(t_new))
        if status == TOO_MANY:
            raise SolverError(f"more than max_steps = {max_steps} steps before t = {duration} s")
        if status == CANDIDATE:
            h = float(lengths[count - 1])
            step_inputs = _Inputs(ph, (u0.copy(), up0.copy(), u1.copy(), up1.copy()))
            at = _dense_margin(ph, q0, step_inputs, h, margin, events)
            found = _earliest(values, slopes, h, start_zero if before + count == 1 else None, at)
            if found is not None:
                tau, event = found
                qe = ph.states(_weights(ph.rates, h, np.array([tau])), q0, step_inputs.vectors())[0]
                return t + tau, (ph.V @ qe).real, int(event), level, steps
            prev[0, :p], prev[1, :p], prev[2, 0] = u0, up0, h  # no zero: the step is taken
            q0[:] = Q[-1]
            u0[:], up0[:] = u1, up1
            t = t + h
            if defect < 1.0 / 8.0 and level < MAX_LEVEL and not last:
                level += 1
            if last:
                status = HORIZON
        if status == HORIZON:
            y = (ph.V @ q0).real
            return duration, y, None, level, steps
        if progress is not None:
            progress(min(t, duration), duration)


def interpreted_step(
    h, q0, beta, rates, E, M0, W0, W1, W2, W3, G, Vs, u0, up0, J, sign, drops, rw, scale,
    tolerance, P, ev_row, ev_sign, ev_const, ev_level, points, keep, weight, partner, u1, up1, Q, values, slopes,
    *kept,
):  # fmt: skip
    """One trial step in numpy (the reference of the compiled
    :func:`~stickslip.solvers.contact_stribeck_steps.compiled_step`, same arguments and
    outputs): the end inputs by fixed-point iteration on the slipping weakening nodes, the
    quarter-point states, the midpoint defect, the event margins and slopes (every mode:
    ``keep``, ``weight``, ``partner`` of the compiled step's conjugate pairs and its ``kept``
    rows are not used)."""
    p = u0.size

    def friction(w):
        speed = np.maximum(sign * w, 0.0)
        terms = drops * np.exp(-rw * speed[:, None])
        return sign * terms.sum(axis=1), -(terms * rw).sum(axis=1)

    g0, gp0 = G @ u0, G @ up0
    g1 = gp1 = np.zeros_like(g0)
    defect = 0.0
    if p:
        qb = E[3] * q0 + M0[3] * beta + W0[3] * g0 + W1[3] * gp0
        a, b = u1.copy(), up1.copy()  # the first guess
        for _ in range(ITERATIONS):
            q1 = qb + W2[3] * (G @ a) + W3[3] * (G @ b)
            w1 = (Vs @ q1).real
            a1 = (Vs @ (rates * q1 + beta)).real - a / J
            nu, dnu = friction(w1)
            nup = dnu * a1
            change = np.max(np.maximum(np.abs(nu - a), h * np.abs(nup - b)) / scale)
            a, b = nu, nup
            if change < 1e-3 * tolerance:
                break
        else:
            return NOT_CONVERGED, 0.0
        u1[:], up1[:] = a, b
        g1, gp1 = G @ u1, G @ up1
    Q[:] = E * q0 + M0 * beta + W0 * g0 + W1 * gp0 + W2 * g1 + W3 * gp1
    if p:
        cubic = 0.5 * (u0 + u1) + h * (up0 - up1) / 8.0
        defect = float(np.max(np.abs(friction((Vs @ Q[1]).real)[0] - cubic) / (tolerance * scale)))
        if defect > 1.0:
            return REJECTED, defect
    x = np.concatenate([[0.0], points])[:, None]
    U = (2 * x**3 - 3 * x**2 + 1) * u0 + h * (x**3 - 2 * x**2 + x) * up0
    U = U + (-2 * x**3 + 3 * x**2) * u1 + h * (x**3 - x**2) * up1
    q = np.vstack([q0[None, :], Q])
    dq = rates * q + beta + U @ G.T
    values[:] = ev_level - ev_sign * ((q @ P.T).real[:, ev_row] + ev_const)
    slopes[:] = -ev_sign * (dq @ P.T).real[:, ev_row]
    return ACCEPTED, defect


def _pairs(rates, vectors):
    """(keep, weight, partner) of :func:`~stickslip.solvers.contact_stribeck_steps.compiled_step`:
    one mode of each complex-conjugate pair (weight 2, its partner's index) and every real
    mode (weight 1), when the decomposition pairs exactly (LAPACK's conjugate eigenvectors of
    a real matrix, adjacent or not: a block decomposition interleaves its blocks' modes);
    otherwise every mode with weight 1."""
    n = rates.size
    every = (np.arange(n, dtype=np.int64), np.ones(n), np.full(n, -1, dtype=np.int64))
    weight, partner = np.ones(n), np.full(n, -1, dtype=np.int64)
    real = rates.imag == 0.0
    if np.any(vectors[:, real].imag != 0.0):
        return every
    complex_modes = np.flatnonzero(~real)
    if complex_modes.size % 2:
        return every
    r = rates[complex_modes]
    order = np.lexsort((r.imag, np.abs(r.imag), r.real))  # each pair adjacent: -imag, +imag
    a, b = complex_modes[order[0::2]], complex_modes[order[1::2]]
    if not np.all(rates[a] == np.conj(rates[b])):
        return every  # repeated rates: not paired here
    firsts, seconds = np.minimum(a, b), np.maximum(a, b)
    if not np.array_equal(vectors[:, seconds], np.conj(vectors[:, firsts])):
        return every
    weight[firsts], partner[firsts] = 2.0, seconds
    keep = np.ones(n, dtype=bool)
    keep[seconds] = False
    return np.flatnonzero(keep).astype(np.int64), weight, partner


def _guess(u0, up0, h: float, previous):
    """First guess of the end inputs (u1, u1') of a step of length h: the previous step's
    cubic Hermite extrapolated (its error is the scheme's, so the fixed point starts near
    its solution) when that step is at least half as long, else u0 + h u0', u0'."""
    if previous is None or previous[2] * 2.0 < h or u0.size == 0:
        return u0 + h * up0, up0.copy()
    ua, upa, ha = previous
    x = 1.0 + h / ha
    x2, x3 = x * x, x * x * x
    u = (2 * x3 - 3 * x2 + 1) * ua + ha * (x3 - 2 * x2 + x) * upa + (-2 * x3 + 3 * x2) * u0 + ha * (x3 - x2) * up0
    du = (6 * x2 - 6 * x) * ua + ha * (3 * x2 - 4 * x + 1) * upa + (-6 * x2 + 6 * x) * u0 + ha * (3 * x2 - 2 * x) * up0
    return u, du / ha


def _keep_bytes(cache: OrderedDict, key, value) -> None:
    """Put ``key`` last (most recent) in ``cache``, dropping the oldest while the values'
    bytes (``nbytes``, a running total in :data:`_STUCK_BYTES`) exceed :data:`KEPT_SET_BYTES`."""
    if key in cache:
        cache.move_to_end(key)
        return
    cache[key] = value
    _STUCK_BYTES[0] += value.nbytes
    while _STUCK_BYTES[0] > KEPT_SET_BYTES and len(cache) > 1:
        _STUCK_BYTES[0] -= cache.popitem(last=False)[1].nbytes


def _keep(cache: OrderedDict, key, value) -> None:
    """Put ``key`` last (most recent) in ``cache``, dropping the oldest beyond :data:`KEPT_STUCK_SETS`."""
    cache[key] = value
    cache.move_to_end(key)
    while len(cache) > KEPT_STUCK_SETS:
        cache.popitem(last=False)


def _underflow(t: float) -> str:
    return (
        f"the step of the Stribeck contact solver fell below T_1/64 x 2^-60 at t = {t:.6g} s: the weakening "
        "is not resolvable (a node with a tiny inertia against a steep law); use a larger Stribeck speed"
    )


def _dense_margin(ph: _Phase, q0, inputs, h: float, margin, events):
    """The margin of event function e at time tau of the step (the dense state); compiled
    (:func:`~stickslip.solvers.contact_stribeck_steps.margin_at`) with the compiled step."""
    if step is compiled_step:
        q = np.ascontiguousarray(q0)
        g = [np.zeros(ph.rates.size, dtype=complex) if v is None else v for v in inputs.vectors()]

        def compiled(e: int, tau: float) -> float:
            return margin_at(int(e), float(tau), h, q, ph.beta, ph.rates, *g, *events)

        def root(e: int, ta: float, tb: float) -> float:
            """brentq's root of the margin in [ta, tb], compiled (margin_root)."""
            return margin_root(int(e), float(ta), float(tb), EVENT_XTOL, _RTOL, h, q, ph.beta, ph.rates, *g, *events)

        compiled.root = root
        return compiled

    def at(e: int, tau: float) -> float:
        q = ph.states(_weights(ph.rates, h, np.array([tau])), q0, inputs.vectors())
        return float(margin(q)[0, e])

    return at


class _Inputs:
    """The modal forcings G u of a step's inputs (u0, u0', u1, u1'), formed on first use
    (only a step with an event candidate needs them); None for each without weakening."""

    def __init__(self, ph: _Phase, values):
        self.ph, self.values, self.formed = ph, values, None

    def vectors(self) -> list:
        if self.formed is None:
            weak = self.ph.weak.size > 0
            self.formed = [np.ascontiguousarray(self.ph.G @ v) if weak else None for v in self.values]
        return self.formed


def _earliest(values, slopes, h: float, start_zero, at):
    """(tau, event) of the earliest zero of the margins over the step, or None (module doc):
    ``values``/``slopes`` at 0 and the quarter points (rows), ``at(e, tau)`` the dense margin;
    ``start_zero`` (or None) marks margins that start the phase at zero (skipped at 0)."""
    times = np.concatenate([[0.0], h * _POINTS])
    L = np.diff(times)[:, None]
    fa, fb = values[:-1], values[1:]
    sz = np.zeros(values.shape[1], dtype=bool) if start_zero is None else np.asarray(start_zero)
    first = np.zeros_like(fa, dtype=bool)
    first[0] = sz
    live = (fa > 0.0) | first
    crossing = live & (fb <= 0.0)
    da, db = slopes[:-1] * L, slopes[1:] * L
    start = np.where(first, 0.0, fa)
    # the cubic Hermite is >= min(fa, fb) - 4/27 (max(-da, 0) + max(db, 0)): only those may dip
    may_dip = live & ~crossing & (4.0 / 27.0 * (np.maximum(-da, 0.0) + np.maximum(db, 0.0)) > np.minimum(start, fb))
    if not (crossing.any() or may_dip.any()):
        return None
    x_min = np.full(fa.shape, np.nan)
    if may_dip.any():
        x_min[may_dip] = _cubic_minimum(start[may_dip], da[may_dip], fb[may_dip], db[may_dip])
    dip = may_dip & np.isfinite(x_min)
    for i in range(len(_POINTS)):
        candidates = np.flatnonzero(crossing[i] | dip[i])
        best = None
        for e in candidates:
            ta, tb = times[i], times[i + 1]
            if first[i, e]:
                start = _positive_start(at, e, tb if crossing[i, e] else ta + x_min[i, e] * L[i, 0])
                if start is None:
                    continue
                ta = start[0]
            if dip[i, e]:
                tm = times[i] + x_min[i, e] * L[i, 0]
                if tm <= ta or at(e, tm) > 0.0:
                    continue
                tb = tm
            if best is not None and ta >= best[0]:
                continue
            # the quarter-point values and the dense margin are two evaluations of one margin:
            # near a zero they can disagree in the last bits, so the bracket is checked with
            # the dense margin itself (brentq needs a sign change)
            if at(e, ta) <= 0.0:
                root = ta  # already at or past zero where the values said positive: the event is here
            elif at(e, tb) > 0.0:
                root = tb  # the values put the zero by tb; the dense margin is positive by round-off
            else:
                find = getattr(at, "root", None)
                if find is not None:
                    root = find(e, ta, tb)
                else:
                    root = brentq(lambda s, e=e: at(e, s), ta, tb, xtol=EVENT_XTOL, rtol=_RTOL)
            root = _far_side(at, e, root, tb)
            if best is None or root < best[0]:
                best = (root, e)
        if best is not None:
            return best
    return None


def _far_side(at, e: int, root: float, tb: float) -> float:
    """The first of root, root + EVENT_XTOL, root + 2 EVENT_XTOL, root + 4 EVENT_XTOL, ...
    (at most tb) where the margin ``at(e, .)`` is <= 0: the event is taken on the far side
    of its zero, so it has happened at the state kept. Near a zero the margin is a sum of
    terms far larger than itself, flat within its rounding over more than EVENT_XTOL (on
    volve-f5-survey: 2.3e-9 N m over 2.5e-13 s, terms of 3e7 N m), so a single step of
    EVENT_XTOL can stay on the near side; the doubling leaves it within about twice the
    width of that rounding plateau (taking tb there put one break-away 4.4e-5 s late)."""
    step = EVENT_XTOL
    while root < tb and at(e, root) > 0.0:
        root = min(tb, root + step)
        step *= 2.0
    return root


def _positive_start(at, e: int, tb: float):
    """For a margin that starts at zero: (tau, margin) of a point in (0, tb] where it is
    positive, halving towards 0; None if it is positive nowhere there (no event)."""
    tau = tb
    for _ in range(60):
        value = at(e, tau)
        if value > 0.0:
            return tau, value
        tau *= 0.5
    return None


def _cubic_minimum(fa, da, fb, db):
    """Elementwise: the x in (0, 1) of the first interior minimum at or below zero of the
    cubic Hermite p with p(0) = fa, p'(0) = da, p(1) = fb, p'(1) = db (slopes per unit x),
    else NaN."""
    c3 = 2 * fa - 2 * fb + da + db
    c2 = -3 * fa + 3 * fb - 2 * da - db
    c1 = da
    a, b, c = 3 * c3, 2 * c2, c1
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = np.sqrt(np.maximum(b * b - 4 * a * c, 0.0))
        big = np.abs(a) > 1e-14 * (np.abs(b) + np.abs(c) + 1e-300)
        r1 = np.where(big, (-b - disc) / (2 * a), -c / b)
        r2 = np.where(big, (-b + disc) / (2 * a), np.nan)
        out = np.full(np.shape(fa), np.nan)
        for r in (r2, r1):  # the earlier root last, so it wins
            value = fa + c1 * r + c2 * r * r + c3 * r**3
            second = 2 * c2 + 6 * c3 * r  # a minimum: p'' >= 0
            ok = (r > 0.0) & (r < 1.0) & (value <= 0.0) & (second >= 0.0)
            out = np.where(ok & (np.isnan(out) | (r < out)), r, out)
    return out


__all__ = ["NodeFriction", "StribeckContactSolution", "simulate_stribeck_contact_chain", "stribeck_nodes"]
