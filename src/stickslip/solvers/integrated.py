"""One integrated (solve_ivp) phase of a chain, shared by the event solvers.

Speed-dependent friction, smooth laws, a saturated drive and time-varying inputs each
build their own right-hand side; what follows is the same for all of them and lives here:
the terminal event on the bit speed (slip in ``direction`` ends where the speed crosses
-1e-12 of the speed scale, so a bit released exactly at rest is not stopped at once), the
record grid, the truncation at the event and the phase's samples (:class:`StepSamples`).
"""

from __future__ import annotations

import numpy as np

from ..errors import SolverError

#: solve_ivp methods that use the analytic Jacobian.
IMPLICIT = ("Radau", "BDF", "LSODA")


def integrate_phase(
    rhs,
    jac,
    y0,
    t0: float,
    end: float,
    *,
    bit: int,
    direction: int,
    terminal: bool,
    speed: float,
    rtol: float,
    atol: float,
    method: str,
    record_step: float,
):
    """solve_ivp of ``rhs`` over [t0, end] [s] from ``y0``, the state kept every
    ``record_step`` [s]; with ``terminal`` the phase ends where the bit speed (state index
    ``bit``) of a slip in ``direction`` (+1/-1) reaches zero, ``speed`` [rad/s] setting the
    event's offset. Returns (samples of the phase, stop time [s] or None)."""
    from scipy.integrate import solve_ivp  # here, not at import: a fast start for the CLI

    events = None
    if terminal:
        offset = 1e-12 * max(1.0, abs(speed))

        def stop(_t, y):
            return direction * y[bit] + offset

        stop.terminal = True
        stop.direction = -1
        events = stop
    kwargs = {"jac": jac} if method in IMPLICIT else {}
    # keep the state every record_step (and at the event), not every solver step
    grid = np.arange(t0, end, record_step)
    grid = np.append(grid[grid < end], end)
    result = solve_ivp(rhs, (t0, end), y0, method=method, rtol=rtol, atol=atol, t_eval=grid, events=events, **kwargs)
    if not result.success:
        raise SolverError(f"integration failed at t = {result.t[-1]:.6g} s: {result.message}")
    stop_time = None
    times, states = result.t, result.y
    if terminal and result.t_events[0].size:
        stop_time = float(result.t_events[0][0])
        keep = times < stop_time
        times = np.append(times[keep], stop_time)
        states = np.column_stack([states[:, keep], result.y_events[0][0]])
    return StepSamples(times, states, rhs), stop_time


class StepSamples:
    """Integrated phase kept on a record grid (T_1/2000, coarser for very big runs; the
    integrator's own accuracy at those points) and evaluated in between by cubic Hermite
    interpolation with the exact derivative (fourth order). Keeping solve_ivp's dense
    output instead took ~800 MB for a 600 s run of a 75-element chain; event times and
    event states are not affected."""

    def __init__(self, times, states, rhs):
        self.times = np.asarray(times, dtype=float)
        self.states = np.asarray(states, dtype=float)
        self.rhs = rhs
        self._spline = None

    def __call__(self, t):
        if self._spline is None:
            if len(self.times) < 2:
                return np.repeat(self.states[:, :1], np.size(t), axis=1) if np.ndim(t) else self.states[:, 0]
            derivatives = np.column_stack([self.rhs(tk, yk) for tk, yk in zip(self.times, self.states.T)])
            from scipy.interpolate import CubicHermiteSpline

            self._spline = CubicHermiteSpline(self.times, self.states, derivatives, axis=1)
        return self._spline(t)
