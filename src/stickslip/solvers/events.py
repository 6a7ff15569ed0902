"""Event-driven stick/slip solution of a lumped chain with bit friction.

The run is a sequence of phases. A stick phase (bit speed held at 0) is linear for every
friction law and is propagated exactly (:class:`~stickslip.solvers.linear.AffineFlow`); it ends
when the reaction torque |T_r| reaches the break-away limit max(T_s, T(0+)), located by
:func:`~stickslip.solvers.linear.first_root`. A slip phase is

* exact for Coulomb friction (constant -s T_k): the bit-speed zero is the first root of
  an exponential sum, to ~1e-13 s;
* integrated for speed-dependent laws (Stribeck, tanh, user laws) in the chain's modes
  (:mod:`stickslip.solvers.modal`): the slip is a linear system driven by the one scalar
  friction torque at the bit, integrated exactly for a piecewise-cubic torque, with only
  the scalar bit equation solved (Newton) -- O(n) per step, the stiff modes exact; the
  stop is the step length that lands the bit speed on zero. ``method`` = a solve_ivp name
  integrates the full state by ``scipy.integrate.solve_ivp`` instead (the former default,
  DOP853 or Radau) with a terminal event on the bit speed.

At a stop the bit is set exactly at rest; it sticks if |T_r| is below the limit and
otherwise slips on in the direction of T_r (reversal). A law without a static limit
(``law.sticks`` False: ``regularisation`` > 0, the Ritto-type law, a smooth user law) is
smooth through zero: the whole run is one integrated phase with the law's signed torque,
with no sticking. The solver asks the law only through the protocol
:class:`~stickslip.physics.friction.FrictionLaw`, so any registered or user law runs.
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, SolverError, require_positive
from ..physics.friction import FrictionLaw, slip_torque_functions
from ..systems.chain import Chain
from .integrated import integrate_phase
from .linear import AffineFlow, ExpSum, first_root, first_root_of, one_blas_thread
from .phases import SampledRun, phase_index, sample_times
from .progress import Progress, current


@dataclass(frozen=True)
class BitFriction:
    """Friction law at the bit with its normal torque W_B R_B_bar [N m]."""

    law: FrictionLaw
    normal_torque: float

    @property
    def static_torque(self) -> float:
        """mu_s W R [N m]."""
        return self.law.mu_static * self.normal_torque

    @property
    def break_away_torque(self) -> float:
        """Reaction torque at which a stuck bit starts to slip: max(T_s, T(0+)) [N m]."""
        return self.normal_torque * max(self.law.mu_static, float(self.law.coefficient(0.0)))

    def kinetic_torque(self, speed):
        """T(|w|) = mu(|w|) W R while slipping [N m]."""
        return self.normal_torque * self.law.coefficient(speed)


@dataclass
class ChainPhase:
    """One phase: ``kind`` stick/slip/smooth, from ``start`` to ``end`` [s], start state ``state``,
    bit ``direction`` (slip), ``outcome`` (stop, break-away, settles, stuck, horizon)."""

    kind: str
    start: float
    end: float
    state: np.ndarray
    direction: int
    outcome: str
    dense: object = None  # step samples of integrated phases (cubic Hermite)
    drive: int = 0  # top-drive region: 0 linear, +1 / -1 saturated at +T_max / -T_max

    @property
    def duration(self) -> float:
        return self.end - self.start


@dataclass
class ChainSolution(SampledRun):
    """Phases of a chain run, with exact (or dense-output) evaluation at any time."""

    chain: Chain
    friction: BitFriction
    duration: float
    phases: list = field(default_factory=list)
    flows: dict = field(default_factory=dict)
    #: the summary stream of a run solved for its summary only (:func:`streaming`), else None
    stream: object = None
    released: int = 0  # phases before this index have had their step data released

    def states(self, t) -> np.ndarray:
        """Chain state rows [x, w] (2 m entries) for the times t [s] (1-D array)."""
        return self.full_states(t)[:, : 2 * self.chain.size]

    def full_states(self, t) -> np.ndarray:
        """State rows y(t) = [x, w, z] with the controller states z (2 m + n_z entries)."""
        t = np.asarray(t, dtype=float)
        return self._states(t, phase_index(self.phases, t))

    def motor_torque(self, t) -> np.ndarray:
        """Motor torque T_m on the table at the times t [s] [N m] (0 for a prescribed speed)."""
        t = np.asarray(t, dtype=float)
        index = phase_index(self.phases, t)
        y = self._states(t, index)
        drive = np.array([ph.drive for ph in self.phases])[index]
        v = self.chain.drive_torque(y)
        limit = self.chain.controller.torque_limit if self.chain.top.is_dof else None
        return np.where(drive != 0, drive * (limit or 0.0), v if limit is None else np.clip(v, -limit, limit))

    def _states(self, t: np.ndarray, index: np.ndarray, columns=None) -> np.ndarray:
        """State rows at t; with ``columns`` (a sorted index array) only those columns are
        computed (the others are NaN): the sample series need a handful of them."""
        out = np.empty((t.size, self.chain.state_size))
        if columns is not None:
            out.fill(np.nan)
        for k in np.unique(index):
            ph = self.phases[k]
            mask = index == k
            if ph.dense is not None:
                fast = columns is not None and getattr(ph.dense, "keep", None) is not None
                if fast and np.array_equal(ph.dense.keep, columns):
                    out[np.ix_(mask, columns)] = ph.dense.columns(t[mask])
                else:
                    out[mask] = ph.dense(t[mask]).T
            else:
                key = (ph.kind, ph.direction) if not ph.drive else (ph.kind, ph.direction, ph.drive)
                if columns is None:
                    out[mask] = self.flows[key].state(ph.state, t[mask] - ph.start)
                else:
                    out[np.ix_(mask, columns)] = self.flows[key].state(ph.state, t[mask] - ph.start, columns)
            if ph.kind == "stick":
                out[mask, self.chain.size + self.chain.bit] = 0.0
        return out

    def sample(self, t) -> dict[str, np.ndarray]:
        """Series on the times t [s], the keys of :data:`~stickslip.solvers.phases.SAMPLE_UNITS`:
        ``driving_torque`` is the string's torque on the bit (springs and relative dampers),
        ``damping_torque`` the bit's absolute damper, ``top_torque`` the torque into the
        string at the top [N m]."""
        t = sample_times(t)
        chunk = sample_chunk(self.chain.state_size)
        if t.ndim == 1 and t.size > chunk:  # bounded memory: a chunk at a time
            parts = [self.sample(t[i : i + chunk]) for i in range(0, t.size, chunk)]
            return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}
        index = phase_index(self.phases, t)
        y = self._states(t, index, sample_columns(self.chain))
        bit_speed = y[:, self.chain.size + self.chain.bit]
        slip_friction = np.sign(bit_speed) * self.friction.kinetic_torque(bit_speed)
        if not self.friction.law.sticks:  # smooth law: its signed torque
            slip_friction = self.friction.law.torque(bit_speed, self.friction.normal_torque)
        phi = self.chain.rotary_speed
        return self._series(t, index, y, phi, phi * t, slip_friction)

    def _series(self, t, index, y, phi, angle, slip_friction) -> dict[str, np.ndarray]:
        """The sample series from the states ``y`` at ``t`` [s] (phase ``index``), the table
        speed ``phi`` [rad/s] and reference angle ``angle`` [rad] (scalars or arrays) and the
        friction torque of a slipping bit ``slip_friction`` [N m]."""
        c = self.chain
        m = c.size
        row, unit = dataclasses.replace(c, rotary_speed=1.0).reaction()  # T_r = row . y + unit phi
        used = np.flatnonzero(row)  # y may hold only the sampled columns (sample_columns)
        driving = y[:, used] @ row[used] + unit * phi
        bit_speed = y[:, m + c.bit].copy()  # not a view: it would keep every state row alive
        stuck = np.array([ph.kind == "stick" for ph in self.phases])[index]
        friction = np.where(stuck, driving, slip_friction)
        upper, lower, k, d = c.springs()[0]
        x_top = 0.0 if upper < 0 else y[:, upper]
        w_top = phi if upper < 0 else y[:, m + upper]
        top_torque = k * (x_top - y[:, lower]) + d * (w_top - y[:, m + lower])
        table_speed = np.broadcast_to(w_top, t.shape).astype(float)
        return {
            "time": t,
            "table_angle": x_top + angle,
            "table_speed": table_speed,
            "bit_angle": y[:, c.bit] + angle,
            "bit_speed": bit_speed,
            "relative_angle": y[:, c.bit].copy(),
            "relative_speed": bit_speed - table_speed,
            "driving_torque": driving,
            "damping_torque": -c.node_absolute_damping()[c.bit] * bit_speed,
            "friction_torque": friction,
            "top_torque": top_torque,
            "stuck": stuck,
        }

    def stored_energy(self, t) -> np.ndarray:
        """Kinetic + spring energy at t [J] (absolute speeds)."""
        return self.chain.energy(self.states(t))


#: Times sampled at once by :meth:`ChainSolution.sample` (longer requests go in chunks, so
#: a run's summary never holds a fine grid of whole states).
SAMPLE_CHUNK = 8192
#: ... and at most this many (time, mode) pairs at once: an exact phase's samples pass
#: through a (times x modes) complex array (4 MB at this size, a few of them while it is formed).
SAMPLE_MODES = 2**18


class ReleasedSamples:
    """Stands in for the step data of an integrated phase released by a run solved for its
    summary only (:func:`streaming`): sampling that phase is refused with the reason."""

    keep = None

    def __init__(self, start: float, end: float):
        self.start, self.end = start, end

    def __call__(self, t):
        raise SolverError(
            f"the step data of the slip phase [{self.start:.6g}, {self.end:.6g}] s was released: the run was "
            "solved for its summary only (stickslip.analysis.outcome.streamed); run it without that to sample it"
        )

    columns = __call__


_STREAM: contextvars.ContextVar = contextvars.ContextVar("stickslip_summary_stream", default=None)


@contextlib.contextmanager
def streaming(factory):
    """Solve the chain runs inside the block for their summary only: each run of
    :func:`simulate_chain` (and of the distributed string, whose recorded series are kept
    in a rolling buffer: :mod:`stickslip.solvers.characteristics`) gets
    ``stream = factory(solution)``, whose ``consume(solution)``
    is called after each phase and returns the time [s] before which the run's samples are
    no longer needed; the step data of the integrated phases that end before it are
    released (:class:`ReleasedSamples`), so the run's memory is bounded independently of its
    duration (the phases themselves, a few numbers and one state each, are kept). The
    stream is left on the solution (``solution.stream``) for the summary to finish.
    ``factory`` None: full records (the default)."""
    token = _STREAM.set(factory)
    try:
        yield
    finally:
        _STREAM.reset(token)


def summary_stream_factory():
    """The stream factory of the enclosing :func:`streaming` block (None outside one): the
    other solvers that can solve a run for its summary only (the distributed string's,
    :mod:`stickslip.solvers.characteristics`) ask it here."""
    return _STREAM.get()


def _release(solution: ChainSolution, stream) -> None:
    """Release the step data the stream no longer needs (:func:`streaming`); never the
    last phase's."""
    before = stream.consume(solution)
    phases = solution.phases
    k = solution.released
    while k < len(phases) - 1 and phases[k].end < before:
        ph = phases[k]
        if ph.dense is not None:
            ph.dense = ReleasedSamples(ph.start, ph.end)
        k += 1
    solution.released = k


def sample_chunk(state_size: int) -> int:
    """Times sampled at once for a chain of ``state_size`` states (SAMPLE_CHUNK, fewer for
    big chains so the modal work array stays within SAMPLE_MODES entries)."""
    return max(256, min(SAMPLE_CHUNK, SAMPLE_MODES // max(state_size, 1)))


def sample_columns(chain: Chain) -> np.ndarray:
    """The state columns the sample series read (sorted): the bit's angle and speed, the
    nodes of the bit's spring, and the top spring's nodes."""
    m = chain.size
    row, _ = chain.reaction()
    cols = set(np.flatnonzero(row).tolist()) | {chain.bit, m + chain.bit}
    upper, lower, _k, _d = chain.springs()[0]
    cols |= {lower, m + lower}
    if upper >= 0:
        cols |= {upper, m + upper}
    return np.array(sorted(cols), dtype=int)


def _scan_step(chain: Chain) -> float:
    omega = chain.natural_frequencies(1)[0][0]
    return 2.0 * math.pi / omega / 16.0


def simulate_chain(
    chain: Chain,
    friction: BitFriction,
    duration: float,
    initial_state=None,
    *,
    rtol: float = 1e-9,
    atol: float | None = None,
    method: str = "auto",
    max_phases: int = 200_000,
    progress: Progress | None = None,
) -> ChainSolution:
    """Solve a chain with bit friction over [0, duration] (module doc).

    Parameters
    ----------
    chain : Chain
    friction : BitFriction
    duration : float
        Simulated time [s], > 0.
    initial_state : array, optional
        y(0) (see :mod:`stickslip.systems.chain`); default: start-up from rest, every node at
        rest and untwisted, the bit stuck (the table at phi for a prescribed speed).
    rtol, atol, method
        Error control of the integrated slip phases (speed-dependent friction only).
        ``auto`` (= ``modal``): the modal exponential integrator
        (:mod:`stickslip.solvers.modal`; ``rtol`` bounds the friction torque's
        interpolation defect per step relative to W_B R_B_bar; ``atol`` unused), O(n) per
        step; a solve_ivp method name (``DOP853``, ``Radau``, ...) integrates the full
        state instead (``rtol``, ``atol`` its tolerances). A torque-limited drive always
        uses solve_ivp (:mod:`stickslip.solvers.drive`).
    progress : callable, optional
        ``progress(t, duration)`` [s] after each phase (:mod:`stickslip.solvers.progress`;
        default: the callback of an enclosing ``reporting`` block, if any).
    """
    with one_blas_thread(chain.state_size):
        return _simulate_chain(chain, friction, duration, initial_state, rtol, atol, method, max_phases, progress)


def _simulate_chain(chain, friction, duration, initial_state, rtol, atol, method, max_phases, progress):
    duration = require_positive("duration", duration)
    progress = current(progress)
    m = chain.size
    y = np.zeros(chain.state_size) if initial_state is None else chain.full_state(initial_state)
    if y.shape != (chain.state_size,):
        raise InputError(
            "initial_state",
            list(y),
            f"{2 * m} values (angles then speeds of {m} nodes), or {chain.state_size} with the controller states",
        )
    if chain.top.is_dof and chain.controller.torque_limit is not None:  # piecewise-affine drive
        import sys

        from .drive import simulate_limited

        kit = sys.modules[__name__]  # this module's phases and event helpers (drive does not import events)
        method = "auto" if method == "modal" else method  # the saturated drive integrates by solve_ivp
        return simulate_limited(chain, friction, duration, y, rtol=rtol, atol=atol, method=method, kit=kit)
    solution = ChainSolution(chain, friction, duration)
    law = friction.law
    scale = max(1.0, abs(chain.rotary_speed))
    atol = 1e-9 * scale if atol is None else atol
    step = _scan_step(chain)
    # integrated phases keep their state every T_1/2000, coarser only to stay within a
    # budget of 4e6 stored numbers (peak ~130 MB with the integrator's copies) for big runs
    record = max(step * 16.0 / 2000.0, duration * 2 * m / 4e6)
    row, const = chain.reaction()
    speed_row = np.zeros(chain.state_size)
    speed_row[m + chain.bit] = 1.0
    flows = solution.flows

    def flow(kind, direction):
        key = (kind, direction)
        if key not in flows:
            T_k = friction.kinetic_torque(1.0) if law.piecewise_linear else 0.0
            flows[key] = AffineFlow.cached(*chain.matrices(kind, direction, T_k))
        return flows[key]

    if method == "auto":  # the modal slip integrator for laws that stick; smooth laws keep DOP853
        method = "modal" if law.sticks else "DOP853"
    modal = None
    if method == "modal" and not law.piecewise_linear:
        modal = _modal_slip(chain, friction, rtol, 16.0 * step)
    elif method not in ("modal", "DOP853", "Radau", "BDF", "LSODA", "RK45", "RK23"):
        raise InputError("method", method, "auto, modal or a solve_ivp method (DOP853, Radau, BDF, LSODA, RK45, RK23)")
    if not law.sticks:
        if modal is not None:
            dense, _ = _integrate_modal(modal, friction, y, 0.0, duration, 0, False)
        else:
            dense, _ = _integrate(chain, friction, y, 0.0, duration, 0, rtol, atol, method, False, record)
        solution.phases.append(ChainPhase("smooth", 0.0, duration, y, 0, "horizon", dense))
        if progress is not None:
            progress(duration, duration)
        return solution

    t = 0.0
    limit = friction.break_away_torque
    stuck = y[m + chain.bit] == 0.0
    pending = 0
    factory = _STREAM.get()
    stream = solution.stream = factory(solution) if factory is not None else None
    while t < duration:
        if stream is not None and solution.phases:
            _release(solution, stream)
        if len(solution.phases) >= max_phases:
            raise SolverError(f"more than max_phases = {max_phases} phases before t = {duration} s")
        if stuck:
            y[m + chain.bit] = 0.0
            start_direction = rest_direction(chain, friction, y)
            if start_direction:
                stuck, direction = False, start_direction
            else:
                f = flow("stick", 0)
                g = f.functional(y, row, const)
                tau, proved = _first_threshold(g, limit, duration - t, step)
                if tau is None:
                    outcome = "stuck" if proved else "horizon"
                    solution.phases.append(ChainPhase("stick", t, duration, y.copy(), 0, outcome))
                    break
                solution.phases.append(ChainPhase("stick", t, t + tau, y.copy(), 0, "break-away"))
                y = f.state(y, tau)
                y[m + chain.bit] = 0.0
                t += tau
                torque = float(row @ y + const)
                stuck, direction = False, (1 if torque > 0 else -1)
        else:
            direction = pending or (1 if y[m + chain.bit] > 0 else -1)
        pending = 0
        # slip phase in `direction` from (t, y)
        if law.piecewise_linear:
            f = flow("slip", direction)
            g = f.functional(y, speed_row)
            horizon = duration - t
            proved = False
            settle = g.envelope_time(abs(g.limit)) if g.limit * direction > 0 else math.inf
            if settle < horizon:
                horizon, proved = settle, True
            tau = first_root(g, horizon, step) if horizon > 0 else None
            if tau is None:
                outcome = "settles" if proved else "horizon"
                solution.phases.append(ChainPhase("slip", t, duration, y.copy(), direction, outcome))
                break
            solution.phases.append(ChainPhase("slip", t, t + tau, y.copy(), direction, "stop"))
            y = f.state(y, tau)
            t += tau
        else:
            if modal is not None:
                dense, end = _integrate_modal(modal, friction, y, t, duration, direction, True)
            else:
                dense, end = _integrate(chain, friction, y, t, duration, direction, rtol, atol, method, True, record)
            if end is None:
                solution.phases.append(ChainPhase("slip", t, duration, y.copy(), direction, "horizon", dense))
                break
            solution.phases.append(ChainPhase("slip", t, end, y.copy(), direction, "stop", dense))
            y = dense.final.copy() if hasattr(dense, "final") else dense(end)
            t = end
        y[m + chain.bit] = 0.0
        pending = rest_direction(chain, friction, y)
        stuck = pending == 0  # otherwise the string torque exceeds the static limit at once: slip on
        if progress is not None:
            progress(min(t, duration), duration)
    if progress is not None:
        progress(duration, duration)
    return solution


#: Relative round-off band of the break-away decision: a held bit breaks away once the
#: reaction torque is beyond the static limit by more than this; within it, the rate rule
#: of :func:`rest_direction` decides.
BREAK_AWAY_RTOL = 1e-12


def break_away_level(limit: float) -> float:
    """The reaction torque [N m], strictly beyond the static ``limit``, at which a stick
    phase ends (the event level of the exact solver and of the solve_ivp reference)."""
    return limit * (1 + BREAK_AWAY_RTOL) + 1e-300


def rest_direction(chain: Chain, friction: BitFriction, y) -> int:
    """Direction (+1/-1) in which a bit at rest in state y starts to slip, 0 if it stays stuck.

    It slips when the reaction torque |T_r| exceeds the break-away limit; exactly at the
    limit it slips only if it would accelerate (|T_r| > T(0+)) or the reaction is still
    growing (d|T_r|/dt > 0 with the bit held), so friction never drives the bit.
    """
    row, const = chain.reaction()
    y = np.array(y, dtype=float)
    y[chain.size + chain.bit] = 0.0
    torque = float(row @ y + const)
    limit = friction.break_away_torque
    if torque == 0.0 or abs(torque) < limit * (1 - BREAK_AWAY_RTOL):
        return 0
    s = 1 if torque > 0 else -1
    if abs(torque) > limit * (1 + BREAK_AWAY_RTOL):
        return s
    A, b = chain.matrices("stick")
    growing = s * float(row @ (A @ y + b)) > 0.0
    accelerates = abs(torque) - float(friction.kinetic_torque(0.0)) > 1e-12 * max(limit, 1.0)
    return s if (growing or accelerates) else 0


def _first_threshold(g: ExpSum, limit: float, horizon: float, step: float) -> tuple[float | None, bool]:
    """First time |g| exceeds ``limit``; (None, proved-never) if not within horizon."""
    limit = break_away_level(limit)
    upper, lower = g.shifted(limit), g.shifted(limit, -1.0)
    proved = False
    if g.a1 == 0.0 and abs(g.limit) < limit:
        settle = g.envelope_time(limit - abs(g.limit))
        if settle < horizon:
            horizon, proved = settle, True
    root = first_root_of((upper, lower), horizon, step, skip_start=False)  # in lock step (linear.py)
    if root is None:
        return None, proved
    return root, False


def _modal_slip(chain: Chain, friction: BitFriction, rtol: float, first_period: float):
    """The modal slip integrator of ``chain`` (:mod:`stickslip.solvers.modal`): its torque
    tolerance rtol x the normal torque, its sample tolerance 1e3 rtol x the speed scale
    (1e-6 |phi| at the default rtol = 1e-9, on angles [rad] and speeds [rad/s])."""
    from .modal import ModalSlip

    A, b = _free_matrices(chain)
    flow = AffineFlow.cached(A, b)
    J_bit = chain.node_inertias()[chain.bit]
    tolerance = rtol * max(friction.normal_torque, 1e-300)
    slip = ModalSlip(flow, chain.size + chain.bit, J_bit, None, None, tolerance, first_period, sample_columns(chain))
    slip.speed_scale = max(1.0, abs(chain.rotary_speed))
    slip.column_tolerance = 1e3 * rtol * slip.speed_scale  # samples to ~1e-6 of the speed scale
    return slip


def _integrate_modal(modal, friction: BitFriction, y0, t0, duration, direction, terminal):
    """A slip phase (or a smooth law's whole run) by the modal integrator: (samples, stop)."""
    torque, dtorque = slip_torque_functions(friction.law, friction.normal_torque, direction)
    modal.law = _compiled_law(friction, direction, terminal, torque, dtorque)
    if terminal:  # past the stop (a step that overshoots it) continue the slip branch C^1-linearly
        # from w = 0, so the stop search's Newton solves never meet the law's kink at rest
        rest_torque, s0 = float(torque(0.0)), float(dtorque(0.0))

        def torque_c1(w, torque=torque):
            return torque(w) if direction * w >= 0.0 else rest_torque + s0 * w

        def dtorque_c1(w, dtorque=dtorque):
            return dtorque(w) if direction * w >= 0.0 else s0

        torque, dtorque = torque_c1, dtorque_c1
    modal.torque, modal.dtorque = torque, dtorque
    offset = 1e-12 * modal.speed_scale  # the stop level of solve_ivp phases (integrated.py)
    samples, stop, final = modal.run(y0, t0, duration, direction, terminal, offset, 50_000_000)
    samples.final = final
    return samples, stop


def _compiled_law(friction: BitFriction, direction: int, terminal: bool, torque, dtorque):
    """The law as the compiled modal loop takes it (:mod:`stickslip.solvers.modal_steps`):
    (code, parameters, W_B R_B_bar, direction, smooth, rest torque, rest slope), the rest
    values NaN unless a terminal slip continues C^1-linearly past rest; None for a law the
    compiled loop has no code for (a user law: the interpreted loop)."""
    from .wave_steps import law_code as _law_code  # (not characteristics: it imports this module)

    code, p = _law_code(friction.law)
    if code is None:
        return None
    smooth = not friction.law.sticks
    rest, s0 = (float(torque(0.0)), float(dtorque(0.0))) if terminal and not smooth else (math.nan, math.nan)
    return (int(code), p, float(friction.normal_torque), int(direction), smooth, rest, s0)


def _integrate(chain, friction, y0, t0, duration, direction, rtol, atol, method, terminal, record_step):
    """Integrate a slip phase with speed-dependent friction (or a whole run of a smooth law)."""
    m = chain.size
    bit = m + chain.bit
    A, b = _free_matrices(chain)
    J_bit = chain.node_inertias()[chain.bit]
    torque, dtorque = slip_torque_functions(friction.law, friction.normal_torque, direction)

    def rhs(_t, y):
        dy = A @ y + b
        dy[bit] -= torque(y[bit]) / J_bit
        return dy

    def jac(_t, y):
        jm = A.copy()
        jm[bit, bit] -= dtorque(y[bit]) / J_bit
        return jm

    return integrate_phase(
        rhs,
        jac,
        y0,
        t0,
        duration,
        bit=bit,
        direction=direction,
        terminal=terminal,
        speed=chain.rotary_speed,
        rtol=rtol,
        atol=atol,
        method=method,
        record_step=record_step,
    )


_MATRICES: dict = {}


def _free_matrices(chain: Chain):
    """Friction-free slip matrices, shared by all integrated phases of a chain."""
    key = id(chain)
    cached = _MATRICES.get(key)
    if cached is None or cached[0] is not chain:
        _MATRICES.clear()
        cached = (chain, *chain.matrices("slip", 0, 0.0))
        _MATRICES[key] = cached
    return cached[1], cached[2]
