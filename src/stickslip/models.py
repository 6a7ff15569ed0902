"""One interface to every string model: ``pendulum``, ``lumped``, ``distributed``.

:func:`build_model` turns a :class:`~stickslip.case.Case` into a model object with

* ``simulate(duration=None)`` -> a run with ``phases`` and ``sample(t)``;
* ``summary(run)`` -> :class:`~stickslip.outcome.RunSummary`;
* ``natural_frequencies(count)`` [rad/s] (string fixed at the table, bit free);
* ``critical_wob()`` [N]: exact onset for the Coulomb pendulum under a prescribed speed,
  otherwise bisection on the simulated outcome (:func:`bisect_critical_wob`).

Pendulum runs with Coulomb friction and a prescribed speed use the closed-form solver
of :mod:`stickslip.solver`; any other friction law or top boundary runs the same
1-DOF system through the chain solver (:mod:`stickslip.hybrid`), which agrees with the
closed form where both apply. Damping for ``lumped``/``distributed`` built from a
damping ratio: ``damping_placement = "bit"`` puts the pendulum's c = 2 zeta sqrt(K J) on
the bit (so a 1-element chain is the ``absolute`` pendulum); ``"string"`` (lumped only)
uses stiffness-proportional dampers d_i = (2 zeta / omega_1) k_i, giving ratio zeta on
the first mode (a 1-element chain is the ``relative`` pendulum). A pendulum run through
the chain solver treats the ``paper`` variant as ``relative``: the paper's stick rule
(break-away on the spring torque alone, ignoring the damper) is not a force law a chain
can carry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .boundary import TopDrive
from .case import Case
from .chain import Chain, Discretisation, chain_from_sections, release_state
from .distributed import WaveString
from .errors import InputError, quiet_physics, require_positive
from .hybrid import BitFriction, simulate_chain
from .modes import distributed_frequencies, first_frequency
from .outcome import RunSummary, summarise
from .solver import simulate

DEFAULT_CELL = 10.0  # m


def _friction(case: Case) -> BitFriction:
    return BitFriction(case.law, case.wob * case.equivalent_radius)


def _top(case: Case, impedance: float | None, omega_1: float) -> TopDrive:
    top = case.top
    if top.kind == "pi" and top.tuning:
        if impedance is None:
            raise InputError("top.tuning", top.tuning, "a string of [[sections]] (soft-torque needs the pipe impedance)")
        return top.tuned(impedance, omega_1)
    return top


def _top_impedance(case: Case) -> float | None:
    if case.string is None:
        return None
    return case.string.sections[0].impedance


@dataclass
class _Model:
    case: Case

    name = "model"

    @property
    def first_period(self) -> float:
        return 2.0 * math.pi / float(self.natural_frequencies(1)[0])

    def summary(self, run) -> RunSummary:
        """Model-independent summary (:mod:`stickslip.outcome`)."""
        return summarise(run, self.case.rotary_speed, self.first_period)

    def critical_wob(self, **kwargs) -> float:
        """Critical WOB [N] by bisection on the simulated outcome."""
        return bisect_critical_wob(self.case, **kwargs)

    def _run_time(self, duration: float | None) -> float:
        return self.case.duration if duration is None else require_positive("duration", duration)

    def _simulate_chain(self, chain: Chain, duration: float, y0=None):
        """Run ``chain`` with the case's bit friction, from ``y0`` or the case's start."""
        friction = _friction(self.case)
        if y0 is None and self.case.start == "release":
            y0 = release_state(chain, friction.break_away_torque)
        return simulate_chain(chain, friction, duration, y0)


class PendulumModel(_Model):
    """The 1-DOF equivalent pendulum (Tang et al. 2017), any friction law or top."""

    name = "pendulum"

    @property
    def closed_form(self) -> bool:
        return self.case.law.piecewise_linear and self.case.top.kind == "speed"

    def chain(self) -> Chain:
        """The pendulum as a 1-node chain (for the chain solver)."""
        c = self.case
        J, K, damping = c.equivalent_inertia, c.equivalent_stiffness, c.damping
        omega = math.sqrt(K / J)
        spring, node = ((damping,), (0.0,)) if c.damping_model.slip_relative else ((0.0,), (damping,))
        top = _top(c, _top_impedance(c), omega)
        return Chain((J,), (K,), spring, node, top, c.rotary_speed)

    def natural_frequencies(self, count: int = 1) -> np.ndarray:
        return np.array([math.sqrt(self.case.equivalent_stiffness / self.case.equivalent_inertia)])[:count]

    def simulate(self, duration: float | None = None):
        c = self.case
        duration = self._run_time(duration)
        if self.closed_form:
            return simulate(c.pendulum(), duration, c.initial_state)
        chain = self.chain()
        y0 = None
        if c.initial_state is not None:
            y0 = [c.initial_state.relative_angle, c.initial_state.bit_speed]
            if chain.top.is_dof:  # [x_table, x_bit, w_table, w_bit], the table at phi
                y0 = [0.0, y0[0], c.rotary_speed, y0[1]]
        return self._simulate_chain(chain, duration, y0)

    def critical_wob(self, **kwargs) -> float:
        if self.closed_form:
            return self.case.critical_wob()
        return bisect_critical_wob(self.case, **kwargs)


class LumpedModel(_Model):
    """A chain of inertias and springs, from the sections or given directly."""

    name = "lumped"

    def _undamped(self) -> tuple[list, list, float]:
        c = self.case
        if c.chain is not None:
            return list(c.chain.inertias), list(c.chain.stiffnesses), 0.0
        if c.string is None:
            raise InputError("model", "lumped", "[[sections]] or a [chain] table in the case file")
        return chain_from_sections(c.string.sections, c.string.bha_flags, self._discretisation(), c.bit_inertia)

    def node_depths(self) -> np.ndarray:
        """Depth of each chain node below the table [m] (node index for a direct chain)."""
        c = self.case
        if c.chain is not None or c.string is None:
            return np.arange(1.0, len(self._undamped()[0]) + 1.0)
        disc = self._discretisation()
        flags = c.string.bha_flags
        meshed = [s for s, f in zip(c.string.sections, flags) if not (disc.bha == "rigid" and f)]
        steps = [s.length / n for s, n in zip(meshed, disc.counts([s.length for s in meshed])) for _ in range(n)]
        return np.cumsum(steps)

    def _discretisation(self) -> Discretisation:
        c = self.case
        return Discretisation(c.elements, c.element_length, c.bha)

    def natural_frequencies(self, count: int = 5) -> np.ndarray:
        J, K, _ = self._undamped()
        return Chain(tuple(J), tuple(K)).natural_frequencies(count)[0]

    def chain(self) -> Chain:
        c = self.case
        J, K, table_share = self._undamped()
        omega_1 = float(Chain(tuple(J), tuple(K)).natural_frequencies(1)[0][0])
        top = _top(c, _top_impedance(c), omega_1)
        if top.is_dof and table_share:
            top = TopDrive(top.kind, top.inertia + table_share, top.damping, top.torque, top.kp, top.ki, "")
        if c.chain is not None:
            return Chain(c.chain.inertias, c.chain.stiffnesses, c.chain.spring_damping, c.chain.node_damping,
                         top, c.rotary_speed)
        n = len(J)
        if c.damping_placement == "string":
            spring = tuple(2.0 * c.zeta / omega_1 * k for k in K)
            node = (0.0,) * n
        else:
            spring, node = (0.0,) * n, (0.0,) * (n - 1) + (c.damping,)
        return Chain(tuple(J), tuple(K), spring, node, top, c.rotary_speed)

    def simulate(self, duration: float | None = None):
        return self._simulate_chain(self.chain(), self._run_time(duration))


class DistributedModel(_Model):
    """Torsional wave equation along the sections (method of characteristics)."""

    name = "distributed"

    def wave_string(self) -> WaveString:
        c = self.case
        if c.string is None:
            raise InputError("model", "distributed", "[[sections]] in the case file")
        if c.damping_placement == "string":
            raise InputError("damping.placement", "string", "'bit' for the distributed model (lossless sections)")
        flags = c.string.bha_flags
        rigid = c.bha == "rigid"
        sections = [s for s, f in zip(c.string.sections, flags) if not (rigid and f)]
        if not sections:
            raise InputError("bha", "rigid", "at least one section above the BHA")
        lumped = sum(s.mass_moment_of_inertia for s, f in zip(c.string.sections, flags) if rigid and f)
        omega_1 = first_frequency(tuple(sections), lumped + c.bit_inertia)
        top = _top(c, _top_impedance(c), omega_1)
        if c.elements is not None:
            cell = sum(s.length for s in sections) / c.elements
        else:
            cell = c.element_length or DEFAULT_CELL
        return WaveString(tuple(sections), _friction(c), c.rotary_speed, cell, top, c.damping, lumped + c.bit_inertia)

    def natural_frequencies(self, count: int = 5) -> np.ndarray:
        ws = self.wave_string()
        return distributed_frequencies(ws.sections, count, ws.bit_inertia)

    def simulate(self, duration: float | None = None):
        return self.wave_string().simulate(self._run_time(duration), self.case.start)


MODEL_CLASSES = {"pendulum": PendulumModel, "lumped": LumpedModel, "distributed": DistributedModel}


def build_model(case: Case, model: str | None = None) -> _Model:
    """The model object for ``case`` (``model`` overrides ``case.model``)."""
    name = (model or case.model).strip().lower()
    if name not in MODEL_CLASSES:
        raise InputError("model", model, "one of " + ", ".join(MODEL_CLASSES))
    return MODEL_CLASSES[name](case)


def bisect_critical_wob(case: Case, model: str | None = None, rtol: float = 2e-3,
                        duration: float | None = None, max_wob: float = 1e8) -> float:
    """Lowest WOB [N] at which the run is in stick-slip after its transient.

    Brackets by doubling from the pendulum's exact estimate, then bisects the
    stick-slip / no-stick-slip outcome (:mod:`stickslip.outcome`, second half of a run
    of ``duration``, default max(case duration, 30 first periods)) to a relative
    tolerance ``rtol``. Assumes one transition inside the bracket; inf if no WOB up to
    ``max_wob`` gives stick-slip.
    """
    name = model or case.model

    def sticks(wob: float) -> bool:
        with quiet_physics():
            m = build_model(case.replace(wob=wob), name)
            run_time = duration or max(case.duration, 30.0 * m.first_period)
            return m.summary(m.simulate(run_time)).stick_slip

    with quiet_physics():
        guess = case.critical_wob()
    if case.rotary_speed == 0.0:
        return 0.0
    if not math.isfinite(guess) or guess <= 0:
        guess = 1e5
    low, high = 0.0, guess
    while not sticks(high):
        low, high = high, high * 2.0
        if high > max_wob:
            return math.inf
    while high - low > rtol * high:
        mid = 0.5 * (low + high)
        if sticks(mid):
            high = mid
        else:
            low = mid
    return high
