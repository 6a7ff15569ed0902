"""The stick-slip limit cycle and the steady rotation it competes with.

A stick-slip **limit cycle** is a fixed point of the break-away-to-break-away return map
P: the state of the string at one release is mapped to its state at the next release of
the same kind (p releases later when the cycle holds p - 1 sub-sticks,
:func:`stickslip.analysis.outcome.recurrence`). Every return is computed by the model's
own solver -- exact event solution for the pendulum and the lumped chain (closed-form
phases, root-found stops and break-aways), the characteristics solver for the
distributed string -- so the map is exact up to that solver's error. The fixed point is
found by **iterating the map** (integrating on) until the cycle repeats to the recurrence
tolerance (:func:`cycle_from_run`), and for a chain by **shooting** (:func:`shoot_cycle`:
Broyden's secant method on P(y) - y = 0 over the section's free coordinates, every
evaluation of P one exact event-solver run, to a residual of ``SHOOT_TOL`` of the state's
scale -- it converges onto unstable cycles too); its stability is the dominant **Floquet
multiplier** lambda of P, estimated from the geometric decay of the distances between successive returns,

    e_k = |y_{k+p} - y_k| ~ C |lambda|^k,    |lambda| ~ (e_last / e_first)^(1 / (K - 1)),

(from the states at break-away when the solver exposes them -- the chain -- otherwise
from the release intervals). A Coulomb pendulum released from break-away returns to the
same state after one cycle: lambda = 0 (every release is the same state, eq. 9 of Tang
et al. 2017). A cycle is *stable* when |lambda| < 1 and the returns converged.

**Steady rotation** is the equilibrium of the slipping string turning at the operating
speed w* (:func:`operating_speed`: the table speed under a prescribed speed or an
integrating speed controller; for a constant motor torque the highest speed at which
T_m = (c_t + sum a_i) w + T_f(w)). Its linear stability comes from the linearised slip
system with the friction's slope at w* (dT_f/dw, negative for a velocity-weakening law)
added to the bit's damping: the steady rotation is stable when every eigenvalue of the
linearised matrix has a negative real part (the rigid-rotation eigenvalue 0 of a
motor-driven chain excluded). With Coulomb friction (slope 0) and any damping it is
stable at every WOB, so where the cycle exists the string is strictly **bistable**; a
velocity-weakening law (Stribeck) destabilises it above a Hopf WOB, beyond which the cycle
is the only attractor (``stick-slip``).

Units SI: rad/s, N m, s.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from .outcome import RunSummary


@dataclass(frozen=True)
class SteadyRotation:
    """Steady rotation at the operating speed and its linear stability.

    ``speed`` w* [rad/s] (None: no steady slip exists, e.g. a motor torque below the
    friction), ``state`` the equilibrium state of the chain in the frame rotating at w*,
    ``growth_rate`` the largest real part of the linearised eigenvalues [1/s] (rigid
    rotation excluded), ``stable`` growth_rate < 0.
    """

    speed: float | None
    stable: bool
    growth_rate: float | None
    state: np.ndarray | None = None


@dataclass(frozen=True)
class LimitCycle:
    """A stick-slip limit cycle found by iterating the return map (module doc).

    period, slip, stick [s] (slip + stick = period), ``stick_fraction`` = stick / period,
    ``peak_speed`` [rad/s] in the table's direction, ``multiplier`` |lambda| (dominant
    Floquet multiplier estimate, 0 when the returns repeat exactly), ``recurrence`` p
    (releases per cycle), ``returns`` the number of returns the estimate used,
    ``converged`` whether the last returns agree to the recurrence tolerance (``method``
    ``returns``) or the shooting's residual |P(y) - y| fell below its tolerance
    (``method`` ``shooting``: :func:`shoot_cycle`; ``residual`` relative to the state's
    scale, after ``iterations`` Broyden steps; ``state`` the full state at the break-away
    the shot cycle starts from, None for a cycle found by iterating the map).
    """

    period: float
    slip: float
    stick: float
    stick_fraction: float
    peak_speed: float
    multiplier: float
    recurrence: int
    returns: int
    converged: bool
    method: str = "returns"
    residual: float = math.nan
    iterations: int = 0
    state: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def stable(self) -> bool:
        return self.converged and self.multiplier < 1.0

    def to_dict(self) -> dict:
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "state"}
        return {**out, "stable": self.stable}


def operating_speed(chain, friction) -> float | None:
    """Steady operating speed w* [rad/s] of ``chain`` with bit ``friction`` (module doc).

    The table speed phi for a kinematic table and for controllers with integral action
    (a singular A_c: the set point is held exactly); otherwise the highest root w > 0 (in
    the reference direction) of T_m(w) - (sum of absolute dampings) w - T_f(w), T_m(w)
    the controller's steady torque at speed error phi - w (clipped to its limit). None
    when no such root exists (the motor cannot keep the bit turning).
    """
    phi = float(chain.rotary_speed)
    if not chain.top.is_dof:
        return phi
    controller = chain.controller
    ss = controller.state_space()
    if ss.size:
        if abs(np.linalg.det(np.atleast_2d(ss.A))) < 1e-300:
            return phi
        gain = float(ss.D - ss.C @ np.linalg.solve(ss.A, ss.B))
    else:
        gain = float(ss.D)
    offset = float(ss.offset)
    losses = float(np.sum(chain.node_absolute_damping()))
    limit = controller.torque_limit
    sign = 1.0 if (offset + gain * phi) >= 0 else -1.0

    def balance(w):  # w > 0 in the drive's direction (scalar or array)
        w = np.asarray(w, dtype=float)
        torque = sign * (offset + gain * (phi - sign * w))
        if limit is not None:
            torque = np.minimum(torque, limit)
        return torque - losses * w - np.asarray(friction.law.coefficient(w), dtype=float) * friction.normal_torque

    high = 1.0
    while balance(high) > 0.0:
        high *= 2.0
        if high > 1e6:
            return None
    grid = np.geomspace(high * 1e-6, high, 4000)
    values = balance(grid)
    change = np.flatnonzero(np.sign(values[:-1]) != np.sign(values[1:]))
    if change.size == 0:
        return None
    lo, hi = grid[change[-1]], grid[change[-1] + 1]
    positive = balance(lo) > 0.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        if (balance(mid) > 0.0) == positive:
            lo = mid
        else:
            hi = mid
    return sign * 0.5 * (lo + hi)


def steady_rotation(chain, friction) -> SteadyRotation:
    """The steady rotation of ``chain`` at :func:`operating_speed` and its linear
    stability (module doc). The returned state is in the frame of the chain rotating at
    w* (``dataclasses.replace(chain, rotary_speed=w*)`` for a motor drive)."""
    speed = operating_speed(chain, friction)
    if speed is None or speed == 0.0:
        return SteadyRotation(None, False, None)
    frame = chain if not chain.top.is_dof or chain.controller_size else dataclasses.replace(chain, rotary_speed=speed)
    direction = 1 if speed > 0 else -1
    law, normal = friction.law, friction.normal_torque
    kinetic = float(law.coefficient(abs(speed))) * normal
    A, b = frame.matrices("slip", direction, kinetic)
    y, *_ = np.linalg.lstsq(A, -b, rcond=None)
    m = frame.size
    bit = m + frame.bit
    slope = float(law.slope(abs(speed))) * normal  # d T_f / d|w|
    A = A.copy()
    A[bit, bit] -= slope / frame.node_inertias()[frame.bit]
    eig = np.linalg.eigvals(A)
    scale = max(1.0, float(np.max(np.abs(eig))))
    kept = eig[np.abs(eig) > 1e-9 * scale]
    growth = float(np.max(kept.real)) if kept.size else 0.0
    return SteadyRotation(speed, growth < -1e-12 * scale, growth, y)


def cycle_from_run(run, summary: RunSummary) -> LimitCycle | None:
    """The limit cycle the end of ``run`` settled on (module doc), or None.

    ``summary`` is the run's :func:`stickslip.analysis.outcome.summarise`; a cycle needs a
    recurrence there. The multiplier is estimated from the states at the releases of
    the same kind when the run's phases carry states (chain solver), else from the
    release intervals.
    """
    p = summary.recurrence
    if p is None or summary.period is None:
        return None
    releases = [ph for ph in run.phases if ph.kind == "stick" and ph.outcome == "break-away"]
    points = _return_points(run, releases)
    if points is None:  # no states: the release times
        times = np.array([ph.end for ph in releases if ph.end >= summary.window_start])
        points = np.diff(times)[:, None] if times.size > 1 else None
    multiplier, returns = _multiplier(points, p)
    stick = float(summary.stick_duration or 0.0)
    return LimitCycle(
        period=float(summary.period),
        slip=float(summary.period - stick),
        stick=stick,
        stick_fraction=stick / float(summary.period),
        peak_speed=float(summary.peak_bit_speed),
        multiplier=multiplier,
        recurrence=p,
        returns=returns,
        converged=True,  # the summary's recurrence: the last cycle repeats the one before
    )


def _return_points(run, releases) -> np.ndarray | None:
    """States at the releases (the start states of the phases after each break-away)."""
    phases = run.phases
    index = {id(ph): k for k, ph in enumerate(phases)}
    out = []
    for ph in releases:
        k = index[id(ph)] + 1
        if k >= len(phases) or getattr(phases[k], "state", None) is None:
            return None
        out.append(np.asarray(phases[k].state, dtype=float))
    if len(out) < 2:
        return None
    out = np.array(out)
    chain = getattr(run, "chain", None)
    if chain is not None:  # angles as twists against the bit: a driven table's rotation drifts
        m = chain.size
        out[:, :m] -= out[:, m - 1 : m]
    return out


def _multiplier(points, p: int) -> tuple[float, int]:
    """(|lambda| estimate, returns used) from return points (rows, one per release).

    e_k = |y_{k+p} - y_k| decays by |lambda| every p releases, so by |lambda|^(1/p) a
    release: |lambda| = (e_last / e_first)^(p / (last - first)) over the last returns
    above round-off (1e-10 of the state scale); 0 when they repeat to round-off.
    """
    if points is None or len(points) < p + 2:
        return math.nan, 0
    scale = float(np.max(np.abs(points))) or 1.0
    e = np.linalg.norm(points[p:] - points[:-p], axis=1) / scale
    k = np.flatnonzero(e > 1e-10)
    k = k[k >= min(2, k.size)] if k.size > 3 else k  # skip the start-up returns
    if k.size < 2:
        return 0.0, len(e)
    slope = np.polyfit(k.astype(float), np.log(e[k]), 1)[0]  # log e_k ~ k log|lambda| / p
    return float(min(np.exp(slope * p), 1e6)), int(k.size)


# -- shooting on the return map ------------------------------------------------------------
#: Relative tolerance of the shooting: |P(y) - y| <= SHOOT_TOL x the section state's scale.
SHOOT_TOL = 1e-8
#: Broyden iterations of the shooting at most.
SHOOT_ITERATIONS = 40
#: Returns of the power iteration that measures a shot fixed point's multiplier (_perturbed_multiplier).
MULTIPLIER_RETURNS = 24
#: Fewest returns of that power iteration; it stops early (every 4 returns from here) once its
#: estimate moved by less than 2 % over the last 4.
MULTIPLIER_MIN_RETURNS = 12


class _Section:
    """Coordinates on the break-away section of a chain (:func:`shoot_cycle`).

    At a break-away the bit is at rest (w_bit = 0) and the string's reaction on it is at
    the static limit, row . y + const = ``level`` (:meth:`Chain.reaction`); a drive with a
    table degree of freedom is invariant to a common rotation of all nodes, so its bit
    angle is pinned at 0. The free coordinates q are the remaining entries of y; ``lift``
    rebuilds y with the one angle the reaction constraint fixes (the angle with the largest
    weight in it).
    """

    def __init__(self, chain, level: float):
        m = chain.size
        self.chain, self.level = chain, float(level)
        self.row, self.const = chain.reaction()
        self.rotates = chain.top.is_dof
        pinned = {m + chain.bit} | ({chain.bit} if self.rotates else set())
        weights = np.abs(self.row[:m]).copy()
        weights[list(i for i in pinned if i < m)] = -1.0
        self.solved = int(np.argmax(weights))
        self.free = np.array([i for i in range(chain.state_size) if i not in pinned and i != self.solved], dtype=int)

    def reduce(self, y) -> np.ndarray:
        y = np.array(y, dtype=float)
        if self.rotates:
            m = self.chain.size
            y[:m] -= y[self.chain.bit]
        return y[self.free]

    def lift(self, q) -> np.ndarray:
        m = self.chain.size
        y = np.zeros(self.chain.state_size)
        y[self.free] = q
        rest = float(self.row @ y) + self.const
        y[self.solved] = (self.level - rest) / self.row[self.solved]
        y[m + self.chain.bit] = 0.0
        return y


def releases(run) -> list[tuple[float, np.ndarray]]:
    """(time, state) at every break-away of a chain run after its start: the start state
    of the phase after each stick phase that ends in a break-away."""
    phases = run.phases
    out = []
    for k, ph in enumerate(phases[:-1]):
        if ph.kind == "stick" and ph.outcome == "break-away" and ph.end > 1e-9 * max(run.duration, 1.0):
            out.append((float(ph.end), np.asarray(phases[k + 1].state, dtype=float)))
    return out


def _follow(chain, friction, y, returns: int, guess: float, simulate):
    """Run from ``y`` until ``returns`` break-aways have happened (horizon from the period
    ``guess`` [s], doubled up to 3 times): (run, releases) or None if they do not happen."""
    horizon = max(guess, 1e-9) * (1.0 + 0.25 / max(returns, 1)) + 1e-9
    for _ in range(4):
        run = simulate(chain, friction, horizon, y)
        found = releases(run)
        if len(found) >= returns:
            return run, found
        if run.phases and run.phases[-1].outcome in ("stuck", "settles"):
            return None
        horizon *= 2.0
    return None


def shoot_cycle(
    chain,
    friction,
    state,
    recurrence: int = 1,
    period: float | None = None,
    tol: float = SHOOT_TOL,
    iterations: int = SHOOT_ITERATIONS,
    simulate=None,
) -> LimitCycle | None:
    """The stick-slip limit cycle through the break-away section, by shooting (module doc).

    The cycle is a fixed point y* = P(y*) of the return map P: from a state y at a
    break-away, run the chain with the exact event solver
    (:func:`stickslip.solvers.events.simulate_chain`) to its ``recurrence``-th break-away
    after the start. On the section's coordinates q (:class:`_Section`: the bit at rest,
    its reaction at the break-away level of ``state``) G(q) = P(q) - q = 0 is solved by
    Broyden's (secant) method from the Jacobian guess -I (the first step is one iteration
    of the map; the secant updates accelerate it, and converge onto an unstable cycle as
    well), until |G| <= ``tol`` x the state's scale. Its stability is the dominant
    Floquet multiplier |lambda|, by power iteration on the return map linearised about the
    fixed point (:func:`_perturbed_multiplier`: a perturbation of 1e-6 of its scale mapped
    and renormalised ``MULTIPLIER_RETURNS`` times); 0 when the section has no free coordinate (a Coulomb
    pendulum under a prescribed speed: every break-away is the same state, eq. 9 of Tang
    et al. 2017) or the perturbation dies to round-off.

    Parameters
    ----------
    chain, friction : the chain and its bit friction (:mod:`stickslip.solvers.events`).
    state : array
        A state at (or near) a break-away: the start state of a slip phase after one.
    recurrence : int
        Break-aways per cycle p (sub-sticks inside the cycle).
    period : float, optional
        Guess of the cycle's period [s] (sets the run horizons; default 4 T_1).

    Returns
    -------
    LimitCycle or None
        ``method`` ``shooting``; None when a return does not happen (the bit stays stuck or
        the string settles into steady rotation). ``converged`` False: the residual did
        not reach ``tol`` within ``iterations`` steps (no fixed point near the guess).
    """
    if simulate is None:
        from ..solvers.events import simulate_chain

        def simulate(c, f, duration, y0):
            return simulate_chain(c, f, duration, y0)

    p = max(int(recurrence), 1)
    y0 = chain.full_state(np.asarray(state, dtype=float))
    row, const = chain.reaction()
    # the section's level: the static limit, on the side of the string's reaction at y0 (a
    # state near a break-away, e.g. a fixed point of a neighbouring case, is lifted onto it)
    section = _Section(chain, math.copysign(float(friction.break_away_torque), float(row @ y0) + const))
    first = 2.0 * math.pi / float(chain.natural_frequencies(1)[0][0])
    guess = float(period) if period else 4.0 * first

    def P(q):
        found = _follow(chain, friction, section.lift(q), p, guess, simulate)
        if found is None:
            return None
        run, releases = found
        return section.reduce(releases[p - 1][1]), run, releases

    q = section.reduce(y0)
    scale = max(float(np.max(np.abs(q))) if q.size else 0.0, abs(float(chain.rotary_speed)), 1.0)
    step = P(q)
    if step is None:
        return None
    image, run, releases = step
    G = image - q
    B = -np.eye(q.size)
    residual = float(np.linalg.norm(G)) / scale if q.size else 0.0
    done = 0
    while residual > tol and done < iterations:
        dq = -np.linalg.solve(B, G)
        step = P(q + dq)
        if step is None:
            return None
        image, run, releases = step
        G_new = image - (q + dq)
        B += np.outer(G_new - G - B @ dq, dq) / float(dq @ dq)
        q, G = q + dq, G_new
        residual = float(np.linalg.norm(G)) / scale
        guess = releases[p - 1][0]
        done += 1
    # the cycle through the last evaluated point (its run starts on it)
    period_found = releases[p - 1][0]
    stick = sum(max(0.0, min(ph.end, period_found) - ph.start) for ph in run.phases if ph.kind == "stick")
    forward = float(chain.rotary_speed) >= 0.0
    t = np.linspace(0.0, period_found, max(401, int(math.ceil(400.0 * period_found / first)) + 1))
    u = np.asarray(run.sample(t)["bit_speed"], dtype=float)
    peak = float(u.max() if forward else -u.min())
    multiplier, used = (
        (0.0, 0)
        if q.size == 0
        else _perturbed_multiplier(chain, friction, section, q, image, p, period_found, scale, simulate)
    )
    return LimitCycle(
        period=float(period_found),
        slip=float(period_found - stick),
        stick=float(stick),
        stick_fraction=float(stick / period_found),
        peak_speed=peak,
        multiplier=multiplier,
        recurrence=p,
        returns=used,
        converged=bool(residual <= tol),
        method="shooting",
        residual=residual,
        iterations=done,
        state=section.lift(q),
    )


def _perturbed_multiplier(chain, friction, section, q, image, p, period, scale, simulate) -> tuple[float, int]:
    """|lambda| of the fixed point ``q`` (``image`` = P(q)) by power iteration on the
    return map linearised about it (:func:`shoot_cycle`): a perturbation d of 1e-6
    ``scale`` (first in a fixed pseudo-random direction) is mapped, d' = P(q + d) - P(q),
    and scaled back to 1e-6 ``scale``, up to MULTIPLIER_RETURNS times; |lambda| is the
    geometric mean of the growths |d'| / |d| over the second half (stopping from
    MULTIPLIER_MIN_RETURNS returns on once that estimate moves by less than 2 % in 4
    returns). Renormalising keeps every step in the linear range (an unstable cycle's
    perturbation does not saturate, a stable one's does not sink into the shooting's
    residual), and the first half lets the perturbation
    turn onto the dominant eigenvector: a string's return map is far from normal, and a
    perturbation off that eigenvector can grow over the first returns of a cycle that
    contracts by |lambda| ~ 0.8 (volve-f5, rigid BHA, 100 elements, 140 kN: a 6-return fit
    of an unperturbed run gave 1.05, an "unstable" cycle that a 480 s run converges to).
    0 when the perturbation dies to round-off (1e-12 of the scale)."""
    direction = np.random.default_rng(20261215).standard_normal(q.size)
    size = 1e-6 * scale
    d = size * direction / np.linalg.norm(direction)
    growths: list[float] = []
    for _ in range(MULTIPLIER_RETURNS):
        found = _follow(chain, friction, section.lift(q + d), p, period, simulate)
        if found is None:
            return math.nan, len(growths)
        moved = section.reduce(found[1][p - 1][1]) - image
        norm = float(np.linalg.norm(moved))
        if norm <= 1e-12 * scale:
            return 0.0, len(growths) + 1
        growths.append(math.log(norm / size))
        d = moved * (size / norm)
        k = len(growths)
        if k >= MULTIPLIER_MIN_RETURNS and k % 4 == 0 and abs(_tail_mean(growths) - _tail_mean(growths[:-4])) <= 0.02:
            break  # the estimate moved by less than 2 % over the last 4 returns
    return float(min(math.exp(_tail_mean(growths)), 1e6)), len(growths)


def _tail_mean(growths: list[float]) -> float:
    """Mean of the second half of the log growths (:func:`_perturbed_multiplier`)."""
    tail = growths[len(growths) // 2 :]
    return sum(tail) / len(tail)
