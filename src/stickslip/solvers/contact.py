"""Exact event-driven solution of a lumped chain with Coulomb friction at many nodes.

The bit and any number of string nodes carry Coulomb friction: the bit its law's
mu W R_bar, each string node k the string-wall contact torque T_k = mu_c N_k r_k
(:mod:`stickslip.physics.torque_drag`: the soft-string wall force N_k lumped on the node,
r_k the contact radius), with a static limit T_s,k >= T_k. Every friction node is, at each
instant, either slipping in a direction s_k = +-1 (friction -s_k T_k, constant) or stuck
(its speed held at exactly 0, friction = the reaction of its neighbours, within +-T_s,k).
For a given mode (s_k for every friction node, 0 = stuck) the chain is affine,
y' = A_mode y + b_mode (the friction-free chain with the rows of the stuck nodes' angle and
speed replaced by x' = -phi, w' = 0 and the slipping nodes' constant friction in b), so each
phase is propagated exactly (:class:`~stickslip.solvers.linear.AffineFlow`, one
eigen-decomposition per set of stuck nodes, shared by every direction pattern, built from
the free stretches of the chain between stuck nodes, each decomposed once per process:
:mod:`stickslip.solvers.stuck_sets`).

The phase ends at the first of these events, each the first root of an exponential sum
(rigorous bounds, no root skipped, ~1e-13 s; every node's functions scanned in lock step on
one grid, compiled: :func:`stickslip.solvers.root_steps.first_event`):

* a slipping node's speed reaches zero (it stops);
* a stuck node's reaction torque R_k = (springs and relative dampers on the node) reaches
  its break-away limit max(T_s,k, T_k).

At a stop the node is set exactly at rest and sticks if |R_k| is below the limit, else it
slips on in the direction of R_k; within 1e-12 of the limit it slips only if the reaction is
still growing with the node held or it would accelerate (friction never drives a node), the
rule of the single-contact solver (:mod:`stickslip.solvers.events`). After every event all
stuck nodes are checked again at the new state. Nodes decide locally: friction acts only on
its own node, and a stuck node's reaction is a linear function of the state.

With no contact node this is the bit-only solver's problem; the models call this module only
when some contact torque is non-zero (a case with ``contact_friction`` = 0 or a vertical hole
runs :mod:`stickslip.solvers.events`, unchanged). Coulomb bit friction and a linear top
boundary (prescribed speed, motor, PI without a torque limit), constant inputs; other
combinations are refused with the reason. Cross-checked against ``solve_ivp`` with events
(:func:`stickslip.testing.reference.integrate_contacts`) on random small chains.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, SolverError, require_positive
from ..systems.chain import Chain
from .events import BitFriction, ChainPhase, ChainSolution
from .linear import ROOT_XTOL, AffineFlow
from .phases import phase_index
from .progress import Progress, current
from .stuck_sets import decompose_held, matrix_key

#: Relative band about a break-away limit in which the rate rule decides (module doc).
LIMIT_RTOL = 1e-12


@dataclass(frozen=True)
class ContactFriction:
    """Coulomb string-wall friction at chain nodes (module doc).

    Parameters
    ----------
    nodes : tuple of int
        Free-node indices (not the bit, not a table degree of freedom), increasing.
    kinetic : tuple of float
        T_k of each node [N m], >= 0 (mu_c N r).
    static : tuple of float, optional
        T_s of each node [N m] (default: = kinetic, Coulomb with one coefficient).
    bit_kinetic, bit_static : float
        Contact torque on the bit node itself [N m], added to the bit's Coulomb friction
        (kinetic and static; static default = kinetic).
    """

    nodes: tuple
    kinetic: tuple
    static: tuple = ()
    bit_kinetic: float = 0.0
    bit_static: float | None = None

    def __post_init__(self) -> None:
        nodes = tuple(int(n) for n in self.nodes)
        kinetic = tuple(float(v) for v in self.kinetic)
        static = tuple(float(v) for v in self.static) or kinetic
        if not (len(nodes) == len(kinetic) == len(static)):
            raise InputError("contact", (len(nodes), len(kinetic), len(static)), "one torque per contact node")
        if any(not math.isfinite(v) or v < 0 for v in kinetic + static):
            raise InputError("contact torques", kinetic, "finite torques >= 0 [N m]")
        if len(set(nodes)) != len(nodes):
            raise InputError("contact nodes", nodes, "distinct nodes")
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "kinetic", kinetic)
        object.__setattr__(self, "static", static)
        bit_static = self.bit_kinetic if self.bit_static is None else self.bit_static
        for name, value in (("bit_kinetic", self.bit_kinetic), ("bit_static", bit_static)):
            if not math.isfinite(float(value)) or float(value) < 0:
                raise InputError(name, value, "a torque >= 0 [N m]")
        object.__setattr__(self, "bit_kinetic", float(self.bit_kinetic))
        object.__setattr__(self, "bit_static", float(bit_static))

    @property
    def total(self) -> float:
        """Sum of the kinetic contact torques [N m] (the steady rotating contact torque)."""
        return float(sum(self.kinetic)) + self.bit_kinetic


@dataclass
class ContactPhase(ChainPhase):
    """A phase of the many-contact solver: ``kind``/``direction`` are the bit's (stick/slip),
    ``mode`` the direction (or 0, stuck) of every friction node, contacts first, bit last."""

    mode: tuple = ()


@dataclass
class ContactSolution(ChainSolution):
    """Phases of a many-contact run (module doc), with exact evaluation at any time."""

    contact: ContactFriction = None
    flows: dict = field(default_factory=dict)  # the most recently used modes' flows
    modes: object = None  # the run's _Modes: any phase's flow, recomputed if no longer kept

    def _states(self, t: np.ndarray, index: np.ndarray) -> np.ndarray:
        out = np.empty((t.size, self.chain.state_size))
        m = self.chain.size
        speeds = m + np.array((*self.contact.nodes, self.chain.bit))
        # each phase's times, in their order: one sort, then a slice per phase (not a mask
        # over all the times per phase)
        order = np.argsort(index, kind="stable")
        ordered = index[order]
        ks, firsts = np.unique(ordered, return_index=True)
        lasts = np.append(firsts[1:], ordered.size)
        for k, a, b in zip(ks.tolist(), firsts.tolist(), lasts.tolist()):
            ph = self.phases[k]
            rows = order[a:b]
            flow = self.flows[ph.mode] if self.modes is None else self.modes.flow(ph.mode)
            stuck = speeds[np.asarray(ph.mode) == 0]
            out[rows] = flow.state(ph.state, t[rows] - ph.start)
            out[np.ix_(rows, stuck)] = 0.0
        return out

    def sample(self, t) -> dict[str, np.ndarray]:
        """Series on the times t [s] (:data:`~stickslip.solvers.phases.SAMPLE_UNITS`); the
        friction torque of a slipping bit includes the contact torque on its node."""
        t = np.asarray(t, dtype=float)
        index = phase_index(self.phases, t)
        y = self._states(t, index)
        bit_speed = y[:, self.chain.size + self.chain.bit]
        kinetic = float(self.friction.kinetic_torque(1.0)) + self.contact.bit_kinetic
        phi = self.chain.rotary_speed
        return self._series(t, index, y, phi, phi * t, np.sign(bit_speed) * kinetic)

    def stuck_nodes(self, t) -> np.ndarray:
        """Boolean array (times x friction nodes, contacts then bit): which are stuck."""
        t = np.asarray(t, dtype=float)
        modes = np.array([ph.mode for ph in self.phases])
        return modes[phase_index(self.phases, t)] == 0


#: Most stuck sets (and modes) whose eigen-decompositions a run keeps: each holds O(n^2)
#: numbers (0.4 MB at Volve's 49 contact nodes) and a long stick-slip run meets hundreds of
#: sets, so the least recently used are dropped (and recomputed, to the same numbers, if met
#: again): the memory is bounded whatever the duration.
KEPT_STUCK_SETS = 64


class _Modes:
    """Phase matrices and flows per mode, one eigen-decomposition per stuck set (the
    :data:`KEPT_STUCK_SETS` most recently used kept)."""

    def __init__(self, chain: Chain, nodes: tuple, kinetic: np.ndarray):
        self.chain = chain
        self.nodes = nodes
        self.kinetic = kinetic
        self.A0, self.b0 = chain.matrices("slip", 0, 0.0)
        self.key = matrix_key(self.A0)
        self.J = chain.node_inertias()
        self.by_stuck: OrderedDict = OrderedDict()
        self.flows: OrderedDict = OrderedDict()

    def matrices(self, mode):
        m = self.chain.size
        A = self.A0.copy()
        b = self.b0.copy()
        for node, s, tk in zip(self.nodes, mode, self.kinetic):
            if s == 0:
                A[node, :] = 0.0
                A[m + node, :] = 0.0
                A[:, m + node] = 0.0  # its speed is 0 in the state: exact, and better conditioned
                b[m + node] = 0.0
            else:
                b[m + node] -= s * tk / self.J[node]
        return A, b

    def _decomposed(self, A, b, mode) -> AffineFlow:
        """The flow of a new stuck set: its decomposition from the free stretches of the chain
        (:mod:`stickslip.solvers.stuck_sets`, kept across runs), or of the whole A where that
        does not apply."""
        m = self.chain.size
        held = [n for n, s in zip(self.nodes, mode) if s == 0]
        parts = decompose_held(self.A0, self.key, held, [m + n for n in held])
        return AffineFlow(A, b) if parts is None else AffineFlow.from_modes(A, b, *parts)

    def flow(self, mode) -> AffineFlow:
        mode = tuple(mode)
        found = self.flows.get(mode)
        if found is None:
            A, b = self.matrices(mode)
            stuck = tuple(s == 0 for s in mode)
            base = self.by_stuck.get(stuck)
            found = self._decomposed(A, b, mode) if base is None else base.forced(b)
            _keep(self.by_stuck, stuck, base if base is not None else found, KEPT_STUCK_SETS)
            _keep(self.flows, mode, found, 2 * KEPT_STUCK_SETS)
        else:
            self.flows.move_to_end(mode)
        return found


#: The last run solved (by everything that determines it: matrices, friction, start state): a
#: longer run of the same (a probe doubling its run length, :func:`stickslip.models.regimes.probe`)
#: takes its phases and goes on from the start of the phase its horizon cut, so it computes
#: exactly what a run from t = 0 would (the phases before are the same computations; an
#: event in the very last scan interval before the shorter horizon is the one exception, found
#: there on an interval cut at the horizon: the same event to the root tolerance).
_LAST_RUN: dict = {}
#: A run with more phases is not kept (its phases' states: ~1 kB each at Volve's 50 nodes).
KEPT_RUN_PHASES = 20_000


def clear_kept() -> None:
    """Forget the last run and every kept decomposition (benchmarks time the cold cost)."""
    from .stuck_sets import clear_blocks

    _LAST_RUN.clear()
    clear_blocks()


def _keep(cache: OrderedDict, key, value, most: int) -> None:
    """Put ``key`` last (most recent) in ``cache``, dropping the oldest beyond ``most``."""
    cache[key] = value
    cache.move_to_end(key)
    while len(cache) > most:
        cache.popitem(last=False)


def _sparse_rows(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(columns, values), each (rows, k): the non-zero entries of every row, padded with
    zeros to the longest (rows[i] . y = values[i] . y[columns[i]])."""
    width = max(1, max(np.count_nonzero(r) for r in rows))
    columns = np.zeros((len(rows), width), dtype=int)
    values = np.zeros((len(rows), width))
    for i, r in enumerate(rows):
        nz = np.flatnonzero(r)
        columns[i, : nz.size], values[i, : nz.size] = nz, r[nz]
    return columns, values


class _EventSetup:
    """What :func:`_first_event` needs of a mode that does not change from phase to phase:
    which rows of the event functions (a slipping node's speed; a stuck node's reaction
    minus its limit and minus the reaction minus its limit), their signs, levels and constant
    terms, the flow's rates and the functions' modal weights and polynomial coefficients
    (:func:`~stickslip.solvers.root_steps.event_weights`: of the flow, not of the start
    state); built once per mode and kept by the run next to its flow (rebuilt if the flow
    was recomputed)."""

    __slots__ = (
        "flow",
        "owner",
        "sign",
        "skip",
        "level",
        "consts",
        "columns",
        "values",
        "rates",
        "weights",
        "a1",
        "a2",
    )

    def __init__(self, flow: AffineFlow, mode, event_rows, reaction_consts: np.ndarray, limits: np.ndarray):
        from . import root_steps  # numba: imported when a many-contact run starts

        self.flow = flow
        mode = np.asarray(mode)
        nodes = mode.size
        stuck_nodes = mode == 0
        pick = np.where(stuck_nodes, nodes + np.arange(nodes), np.arange(nodes))
        rows = (event_rows[0][pick], event_rows[1][pick])
        consts = np.where(stuck_nodes, reaction_consts, 0.0)
        levels = np.where(stuck_nodes, limits * (1 + LIMIT_RTOL) + 1e-300, -1.0)
        index = np.repeat(np.arange(nodes), np.where(stuck_nodes, 2, 1))  # a stuck node: +R - L, -R - L
        sign = np.ones(index.size)
        sign[np.flatnonzero(np.diff(index) == 0) + 1] = -1.0
        stuck = stuck_nodes[index]
        self.owner = index
        self.sign = sign
        self.skip = ~stuck
        self.level = np.where(stuck, levels[index], 0.0)
        self.consts = consts[index]
        self.columns, self.values = rows[0][index], rows[1][index]  # a node's speed, or the few springs on it
        self.rates = np.ascontiguousarray(flow.rates, dtype=np.complex128)
        quadratic = np.zeros(flow.rates.size, dtype=complex) if flow.drift is None else flow.quadratic
        _constant, linear, _moving = flow.modal(np.zeros(flow.rates.size))  # linear: the same for every start
        self.weights, self.a1, self.a2 = root_steps.event_weights(
            self.columns, self.values, np.ascontiguousarray(flow.vectors, dtype=np.complex128),
            np.ascontiguousarray(linear, dtype=np.complex128), np.ascontiguousarray(quadratic, dtype=np.complex128),
            self.sign,
        )  # fmt: skip


def _first_event(flow: AffineFlow, setup: _EventSetup, y, modal, horizon: float, step: float):
    """(friction node, time) of the phase's first event, or (None, horizon) if none by
    ``horizon``: the earliest first root (the rigorous scan of
    :func:`stickslip.solvers.root_steps.first_event`, all nodes in lock step, compiled) of
    each node's event functions (ties: the later node): a slipping
    node's speed (its start zero skipped), a stuck node's reaction minus its limit and
    minus the reaction minus its limit (``setup``, :class:`_EventSetup`). The functions are
    those of :meth:`~stickslip.solvers.linear.AffineFlow.functional` with
    :meth:`~stickslip.solvers.linear.ExpSum.shifted`, built for all nodes at once on the
    flow's full set of rates (a zero amplitude is skipped by the compiled search); ``modal``:
    :meth:`~stickslip.solvers.linear.AffineFlow.modal` of ``y``."""
    from . import root_steps

    _constant, _linear, moving = modal
    g0 = setup.sign * (setup.consts + (setup.values * y[setup.columns]).sum(1)) - setup.level
    found, tau = root_steps.first_event_rows(
        float(horizon), float(step), setup.skip, float(flow.condition), ROOT_XTOL, g0, setup.weights, setup.a1,
        setup.a2, np.ascontiguousarray(moving, dtype=np.complex128), setup.rates, setup.sign,
    )  # fmt: skip
    return (int(setup.owner[found]), float(tau)) if found >= 0 else (None, float(horizon))


def check_contact_setup(chain, contact: ContactFriction) -> None:
    """What every many-contact solver refuses (InputError): a torque-limited top drive,
    and a contact node that is the bit, the table or not a node of ``chain``."""
    if chain.top.is_dof and chain.controller.torque_limit is not None:
        raise InputError("top.torque_limit", chain.controller.torque_limit, "none with contact friction (not yet)")
    m = chain.size
    bad = [n for n in contact.nodes if n == chain.bit or n == chain.table or not 0 <= n < m]
    if bad:
        raise InputError("contact nodes", bad, f"string nodes other than the bit and the table (0..{m - 1})")


def slip_direction(torque: float, limit: float, at_rest: float, mode, k: int, rate) -> int:
    """Direction in which friction node ``k``, at rest under the string's ``torque`` [N m]
    on it, slips (0: it sticks) -- the rest rule of every many-contact solver. Clearly
    inside its static ``limit`` it sticks, clearly past it it slips; at the limit (within
    LIMIT_RTOL) it slips where the torque keeps growing with the node held
    (``rate(held)``: d torque / dt [N m/s] with ``mode`` but node k stuck) or where it
    exceeds the node's friction at rest ``at_rest`` (the node then accelerates from rest)."""
    if torque == 0.0 or abs(torque) < limit * (1 - LIMIT_RTOL):
        return 0
    s = 1 if torque > 0 else -1
    if abs(torque) > limit * (1 + LIMIT_RTOL):
        return s
    held = list(mode)
    held[k] = 0
    growing = s * rate(held) > 0.0
    accelerates = abs(torque) - at_rest > 1e-12 * max(limit, 1.0)
    return s if (growing or accelerates) else 0


def simulate_contact_chain(
    chain: Chain,
    friction: BitFriction,
    contact: ContactFriction,
    duration: float,
    initial_state=None,
    *,
    max_phases: int = 500_000,
    progress: Progress | None = None,
) -> ContactSolution:
    """Solve a chain with Coulomb friction at the bit and the contact nodes (module doc).

    Parameters
    ----------
    chain : Chain
        Linear top boundary (prescribed speed, motor, PI without a torque limit).
    friction : BitFriction
        A Coulomb bit law (``law.piecewise_linear`` and ``law.sticks``).
    contact : ContactFriction
        The string-wall torques.
    duration : float
        [s], > 0.
    initial_state : array, optional
        y(0); default: every node at rest and untwisted (all friction nodes stuck).

    Raises
    ------
    InputError
        A speed-dependent or smooth bit law, a torque-limited drive, a contact at the bit
        or the table node.
    SolverError
        More than ``max_phases`` phases (e.g. a node chattering at its limit).
    """
    duration = require_positive("duration", duration)
    law = friction.law
    if not (law.piecewise_linear and law.sticks):
        raise InputError(
            "friction.law", law.name, "coulomb with contact friction (speed-dependent bit laws: not yet with contacts)"
        )
    check_contact_setup(chain, contact)
    m = chain.size
    progress = current(progress)
    nodes = (*contact.nodes, chain.bit)
    kinetic = np.array([*contact.kinetic, float(friction.kinetic_torque(1.0)) + contact.bit_kinetic])
    limits = np.array(
        [max(s, k) for s, k in zip(contact.static, contact.kinetic)]
        + [max(friction.break_away_torque + contact.bit_static, float(kinetic[-1]))]
    )
    modes = _Modes(chain, nodes, kinetic)
    J = modes.J
    reaction_rows = [J[n] * modes.A0[m + n, :] for n in nodes]
    reaction_rows = [np.where(np.arange(chain.state_size) == m + n, 0.0, row) for row, n in zip(reaction_rows, nodes)]
    reaction_consts = [float(J[n] * modes.b0[m + n]) for n in nodes]
    speed_rows = [np.eye(chain.state_size)[m + n] for n in nodes]
    event_rows = _sparse_rows(np.array(speed_rows + reaction_rows))  # each node's speed, then its reaction
    y = np.zeros(chain.state_size) if initial_state is None else chain.full_state(initial_state)
    if y.shape != (chain.state_size,):
        raise InputError("initial_state", list(y), f"{chain.state_size} values")
    solution = ContactSolution(chain, friction, duration, contact=contact)
    solution.flows = modes.flows
    solution.modes = modes
    omega = chain.natural_frequencies(1)[0][0]
    step = 2.0 * math.pi / omega / 16.0

    reaction_matrix = np.array(reaction_rows)
    reaction_offsets = np.array(reaction_consts)
    speed_index = np.array([m + n for n in nodes])
    # a stuck node whose reaction is this far inside its limit sticks (rest_direction's band
    # is LIMIT_RTOL): only the others are decided one by one
    surely_held = limits * (1 - 1e-8)
    setups: OrderedDict = OrderedDict()

    def reaction(k, state) -> float:
        return float(reaction_rows[k] @ state + reaction_consts[k])

    def rest_direction(k, state, mode) -> int:
        """Direction in which friction node k, at rest in ``state``, slips (0: it sticks)."""

        def rate(held):  # d(reaction)/dt with the node held
            A, b = modes.matrices(held)
            return float(reaction_rows[k] @ (A @ state + b))

        return slip_direction(reaction(k, state), limits[k], kinetic[k], mode, k, rate)

    mode = [0 if y[m + n] == 0.0 else (1 if y[m + n] > 0 else -1) for n in nodes]
    t = 0.0
    signature = (modes.key, modes.b0.tobytes(), J.tobytes(), nodes, kinetic.tobytes(), limits.tobytes(), y.tobytes())
    earlier = _LAST_RUN.get(signature)
    if earlier is not None and earlier.duration < duration and earlier.phases[-1].outcome == "horizon":
        # the same run, shorter: its phases are this run's; the one its horizon cut is redone
        solution.phases = list(earlier.phases[:-1])
        last = earlier.phases[-1]
        t, y, mode = last.start, last.state.copy(), list(last.mode)
    while t < duration:
        if len(solution.phases) >= max_phases:
            raise SolverError(f"more than max_phases = {max_phases} phases before t = {duration} s")
        # every stuck node: held at rest, and released at once if its reaction is beyond its limit
        changed = True
        while changed:
            changed = False
            held = np.array(mode) == 0
            if not held.any():
                break
            y[speed_index[held]] = 0.0
            near = held & ~(np.abs(reaction_matrix @ y + reaction_offsets) < surely_held)
            for k in np.flatnonzero(near).tolist():
                s = rest_direction(k, y, mode)
                if s:
                    mode[k], changed = s, True
        key = tuple(mode)
        flow = modes.flow(key)
        setup = setups.get(key)
        if setup is None or setup.flow is not flow:
            setup = _EventSetup(flow, key, event_rows, reaction_offsets, limits)
        _keep(setups, key, setup, 2 * KEPT_STUCK_SETS)
        horizon = duration - t
        coefficients = flow.modal(y)
        event, horizon = _first_event(flow, setup, y, coefficients, horizon, step)
        bit_mode = mode[-1]
        kind = "stick" if bit_mode == 0 else "slip"
        start_state = y.copy()
        if event is None:
            solution.phases.append(ContactPhase(kind, t, duration, start_state, bit_mode, "horizon", mode=key))
            break
        y = flow.state(y, horizon, coefficients=coefficients)
        end = t + horizon
        k = event
        if mode[k] == 0:  # break-away
            mode[k] = 1 if reaction(k, y) > 0 else -1
            outcome = "break-away" if k == len(nodes) - 1 else "contact"
        else:  # a stop
            y[m + nodes[k]] = 0.0
            mode[k] = 0
            mode[k] = rest_direction(k, y, mode)
            outcome = "stop" if k == len(nodes) - 1 else "contact"
        solution.phases.append(ContactPhase(kind, t, end, start_state, bit_mode, outcome, mode=key))
        t = end
        if progress is not None:
            progress(min(t, duration), duration)
    if progress is not None:
        progress(duration, duration)
    _LAST_RUN.clear()
    if len(solution.phases) <= KEPT_RUN_PHASES:
        _LAST_RUN[signature] = solution
    return solution
