"""Distributed string: the torsional wave equation along each section (``distributed`` model).

Along a uniform section (polar moment I_p, shear modulus G, density rho) the angular
speed W(x, t) and the torque T(x, t) transmitted downward obey::

    rho I_p W_t = -T_x,      T_t = -G I_p W_x

whose characteristic variables d = T + Z W (travelling down at c = sqrt(G / rho)) and
u = T - Z W (travelling up) are constant along their characteristics; Z = I_p sqrt(G rho)
is the section's characteristic impedance [N m s/rad]. The solver is the method of
characteristics with the time step dt = cell / c: every section is a pair of delay lines
of n_i = round(L_i / (c_i dt)) cells, so propagation is exact (no numerical diffusion or
dispersion, no CFL error) and only the junctions are computed:

* section interfaces: continuity of W and T, W = (d_1 - u_2) / (Z_1 + Z_2);
* the top: prescribed speed (W = phi, d = u + 2 Z phi), or a driven table inertia whose
  motor torque comes from the drive's controller (:mod:`stickslip.physics.control`:
  constant torque, PI, ... with its own states z), table and z integrated together with
  the trapezoidal rule (second order in dt) using the exactly known incoming wave at
  both ends of the step. With a torque limit the step is taken in the affine region
  (linear, or saturated at +-T_max with back-calculation) that the linear step's end
  lands in: first order at a switch of region, second order elsewhere;
* the bit, with viscous damping c_b and set-valued friction (any law of the
  :class:`~stickslip.physics.friction.FrictionLaw` protocol). Massless (J_b = 0): stuck
  while the incoming torque |d| <= T_break (the reaction), otherwise slipping with
  d - (Z + c_b) W - s T(|W|) = 0 (exact for Coulomb; Newton on the continuous branch for
  speed-dependent laws). With a bit/BHA inertia J_b > 0 (the bit body of a discretised
  BHA, or a rigid BHA): J_b W' = d - (Z + c_b) W - s T(|W|) by the trapezoidal rule
  (second order) in sub-steps with d linear over the step (:func:`bit_resolution`: the
  bit's decay (Z + c_b) / J_b and any growth (|dT/dw| - Z - c_b) / J_b are resolved), a
  stop located by linear interpolation inside its sub-step. A law without a static limit
  (smooth through zero: regularised, Ritto-type, smooth user laws) never sticks: d - (Z +
  c_b) W - T(W) = 0 with the law's signed torque (massless), or the same trapezoidal rule
  (J_b > 0), solved by a bracketed Newton iteration; the run is one ``smooth`` phase.

Well-posedness: a law whose weakening slope -dT/dw exceeds Z + c_b at a massless bit is
refused (the bit would amplify waves of every frequency: chatter that moves with the
grid); with an inertia the sub-steps resolve the bit's own time scale, or the run is
refused with the reason. Even below that slope a weakening bit reflects waves with a gain
(Z + s) / (Z - s) > 1 at every frequency its inertia does not stop: on the lossless string
(the singular limit) such a run chatters at the grid scale and does not converge; the
along-string damping removes those frequencies.

Along-string damping (``string_damping`` beta [s], the sections' ``viscous_damping``):
after each characteristics step the nodal speeds diffuse under the Kelvin-Voigt dashpots
and the mud's drag, the elastic torque held (operator splitting; the damping step is the
L-stable, second-order SDIRK2 of :mod:`stickslip.solvers.wave_steps`). The bit takes the
last cell's dashpot into its own equation. Measured: the modal damping of a uniform pipe
is beta omega_n / 2 to -1.7 % at 10 m cells (-1.4 % at 5 m), the frequencies exact to
1e-4; a mud drag's decay rate to 0.3 %; events and periods converge about linearly in the
cell (the splitting and the event location). With beta = 0 and no drag the lossless
arithmetic is unchanged.

Wall contact (``wall``, ``wall_law``; the string lying on the wall of a deviated hole,
:func:`stickslip.models.contact.wave_wall`): every lattice node g carries the wall friction
of its half cells, a set-valued torque of magnitude N_g r_g mu(|W|) (N_g the soft-string
wall force of its half cells, r_g the contact radius; a Coulomb law with a static limit
mu_s >= mu_k, or Stribeck from mu_s at rest to mu_k). A contact node is a junction of the
lattice with a point friction torque F: continuity of W and the jump T_above - T_below = F
give W = (a - b - F) / (Z_above + Z_below) with the arriving waves a, b, so the node is
stuck (W = 0, F = a - b, the torque jump it holds) while |a - b| <= N r mu_s, and slips
otherwise with (Z_above + Z_below) W = a - b - s N r mu(|W|) -- the massless bit's rule at
every node (:func:`~stickslip.solvers.wave_steps.wall_step`; a slipping node stops when no
positive speed solves it, a stuck one breaks away above its static limit). Without damping
this is exact on the lattice (the junction solution, as at the section interfaces): the
remaining error is the lumping of the distributed wall force onto the nodes, first order in
the cell. Measured on the closed form of a sticking front (a string on the wall turned
from rest with its bit held: top torque sqrt(2 G I_p q phi t)): -1.42 %, -0.72 %, -0.36 %
at 10, 5, 2.5 m cells. With along-string damping the damping step comes first and the wall
step acts on its speeds (operator splitting). The table's half cell is carried by the drive
(left out); the bit node's share is added to the bit's friction (the sum of the bit law and
the wall law; a bit law without a static limit is then refused). The release start state
carries the slipping wall: each cell's torque is the bit's break-away torque plus the
kinetic wall torque below it. A Stribeck wall needs Z_above + Z_below > N r |dmu/dw| at
every node (refused otherwise: a finer cell). Without ``wall`` the arithmetic is exactly
that of the string without contact.

Time-varying inputs (``inputs``, :class:`~stickslip.physics.inputs.Inputs`): the
prescribed top speed W(0, t_k) = phi(t_k) and the bit's normal torque W(t_k) R_bar (its
break-away limit and slip friction) are evaluated at every step t_k = k dt; a PI/motor
drive's set-point enters its trapezoidal step as the mean of phi over the step (exact for
a piecewise-linear phi between knots). The lattice solution stays exact for the sampled
prescribed speed. Knot series and functions of time are treated alike.

Numerical properties: for a prescribed top speed and a massless bit on the lossless
string the scheme is exact at the grid times for the lattice string. A section of length
L_i becomes n_i whole cells of travel time dt; its cells take the impedance
Z'_i = Z_i L_i / (n_i c_i dt) (:attr:`WaveString.lattice_impedances`), so each section keeps
its real inertia rho I_p L_i = Z'_i n_i dt, and only its compliance n_i dt / Z'_i is off, by
the factor (n_i c_i dt / L_i)^2 (the travel time by n_i c_i dt / L_i; |dL| <= cell / 2,
reported by :attr:`WaveString.length_errors`). Keeping the mass matters for a BHA of short
heavy components (a 0.67 m stabiliser made one 10 m cell carried 15 times its inertia when
its length was rounded instead). The discretisation errors are that rounding, the
trapezoidal table and bit, and the damping split. The step loop is compiled (:mod:`stickslip.solvers.wave_steps`, numba,
cached): cost O(cells) per step (O(sections) and a copy without damping), about 400 times
real time for tang2017 at 10 m cells with a Stribeck bit and damping; memory O(cells) plus
the recorded series (one sample per ``record_step``), independent of the fine grid. A run
solved for its summary only (inside :func:`stickslip.analysis.outcome.streamed`, a law that
sticks) keeps the series in a rolling buffer instead: between calls of the compiled loop the
summary stream samples what it needs of the records so far and the records before the
earliest time it still needs are released (:func:`_roll`), so memory no longer grows with
the duration (tang2017 rigid BHA probe, tracemalloc peak: 19.6 -> 5.4 MB at 600 s, 187 ->
5.7 MB at 6000 s); the summary is the full record's, field for field.
"""

from __future__ import annotations

import bisect
import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, SolverError, require_nonnegative, require_positive
from ..physics.bit import check_bit_end
from ..physics.control import holding_state, motor_torque, state_size, tracking_gain
from ..physics.inputs import Inputs
from ..physics.topdrive import PRESCRIBED, TopDrive
from .events import BitFriction, summary_stream_factory
from .phases import SampledRun, phase_index
from .progress import Progress, current


@dataclass(frozen=True)
class WaveString:
    """Sectioned continuous string with top and bit boundaries (module doc).

    Parameters
    ----------
    sections : sequence of Section
        Table to bit.
    friction : BitFriction
        Bit friction law and normal torque W_B R_B_bar.
    rotary_speed : float
        phi [rad/s]: prescribed speed or PI set-point.
    cell : float
        Target cell length [m], > 0 (time step cell / c of the first section).
    top : TopDrive
    bit_damping : float
        c_b [N m s/rad], >= 0.
    bit_inertia : float
        Lumped inertia at the bit J_b [kg m^2], >= 0 (a rigid BHA); 0: massless bit.
    inputs : Inputs, optional
        Time-varying phi(t) [rad/s] and W(t) [N] (module doc); None: constant
        ``rotary_speed`` and ``friction.normal_torque``.
    string_damping : float
        Stiffness-proportional (Kelvin-Voigt) coefficient beta [s], >= 0: the torque
        T = -G I_p (theta_x + beta W_x), modal damping ratio beta omega_n / 2 (module doc);
        0: lossless sections. The sections' ``viscous_damping`` [N m s/rad per m] adds the
        mud's drag.
    wall : sequence of float, optional
        String-wall contact: the wall normal torque N r [N m] on each lattice node (one
        value per node, table first, ``sum(cells) + 1`` values, the table's 0: its half
        cell is carried by the drive; the bit's last, added to the bit's friction; module
        doc, "Wall contact"). None: no contact (the former arithmetic, unchanged).
    wall_law : FrictionLaw, optional
        The wall's friction coefficient mu(|w|): a :class:`CoulombLaw` (static limit
        mu_static >= mu_kinetic) or a :class:`StribeckLaw`; required with ``wall``.
    """

    sections: tuple
    friction: BitFriction
    rotary_speed: float
    cell: float = 10.0
    top: TopDrive = field(default=PRESCRIBED)
    bit_damping: float = 0.0
    bit_inertia: float = 0.0
    inputs: Inputs | None = None
    string_damping: float = 0.0
    wall: tuple | None = None
    wall_law: object = None

    def __post_init__(self) -> None:
        if self.inputs is not None and not isinstance(self.inputs, Inputs):
            raise InputError("inputs", self.inputs, "an Inputs(rotary_speed=..., wob=...) or None")
        object.__setattr__(self, "sections", tuple(self.sections))
        object.__setattr__(self, "bit_inertia", require_nonnegative("bit_inertia", self.bit_inertia))
        object.__setattr__(self, "cell", require_positive("element_length", self.cell))
        object.__setattr__(self, "bit_damping", require_nonnegative("bit_damping", self.bit_damping))
        object.__setattr__(self, "string_damping", require_nonnegative("string_damping", self.string_damping))
        if not self.sections:
            raise InputError("sections", [], "at least one section for the distributed model")
        if any(n > 5_000_000 for n in self.cells):
            raise InputError("element_length", self.cell, "a cell giving at most 5e6 cells per section")
        if self.wall is not None:
            _check_wall(self)

    @property
    def node_inertias(self) -> np.ndarray:
        """Inertia of each lattice node [kg m^2]: rho I_p h / 2 = Z dt / 2 from each cell it
        ends (the table and bit inertias not included)."""
        dt = self.time_step
        out = np.zeros(sum(self.cells) + 1)
        g = 0
        for ni, zi in zip(self.cells, self.lattice_impedances):
            out[g : g + ni] += 0.5 * zi * dt
            out[g + 1 : g + ni + 1] += 0.5 * zi * dt
            g += ni
        return out

    @property
    def bit_wall(self) -> float:
        """The wall normal torque N r on the bit node [N m] (0 without contact)."""
        return 0.0 if self.wall is None else float(self.wall[-1])

    def bit_wall_static(self) -> float:
        """The static wall torque on the bit node, N r mu_static [N m]."""
        return 0.0 if self.wall is None else self.bit_wall * float(self.wall_law.mu_static)

    @property
    def wave_speeds(self) -> list[float]:
        """c_i = sqrt(G_i / rho_i) [m/s]."""
        return [s.wave_speed for s in self.sections]

    @property
    def impedances(self) -> list[float]:
        """Z_i = I_p sqrt(G rho) [N m s/rad]."""
        return [s.impedance for s in self.sections]

    @property
    def lattice_impedances(self) -> list[float]:
        """Impedance of each section's cells in the lattice [N m s/rad]: Z_i L_i / (n_i c_i dt),
        so that the n_i cells of travel time dt carry the section's real inertia
        rho I_p L_i = Z'_i n_i dt exactly whatever the rounding of L_i to whole cells (module
        doc, "Numerical properties"); Z_i where the section is a whole number of cells."""
        dt = self.time_step
        parts = zip(self.impedances, self.sections, self.cells, self.wave_speeds)
        return [z * s.length / (n * c * dt) for z, s, n, c in parts]

    @property
    def time_step(self) -> float:
        """dt = cell / c_1 [s]."""
        return self.cell / self.wave_speeds[0]

    @property
    def cells(self) -> list[int]:
        """Cells per section n_i (>= 1)."""
        dt = self.time_step
        return [max(1, round(s.length / (c * dt))) for s, c in zip(self.sections, self.wave_speeds)]

    @property
    def length_errors(self) -> list[float]:
        """Modelled minus real length of each section [m] (rounding to whole cells)."""
        dt = self.time_step
        return [n * c * dt - s.length for n, s, c in zip(self.cells, self.sections, self.wave_speeds)]

    @property
    def viscous_damping(self) -> list[float]:
        """Mud drag c_v of each section [N m s/rad per m] (0 where a section gives none)."""
        return [float(s.viscous_damping) for s in self.sections]

    def damping_layout(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(node masses [kg m^2], cell conductances [N m s/rad], node drags [N m s/rad]) of the
        along-string damping step, or None for lossless sections: a cell of section i (L_i /
        n_i of string) has inertia Z'_i dt (half on each end node; Z' the lattice impedance,
        so the section's inertia is exact), the dashpot beta times its stiffness,
        beta Z'_i / dt, and drag c_v L_i / n_i (half on each end node). The table and bit inertias are
        added by the run."""
        beta = self.string_damping
        drag = self.viscous_damping
        if beta == 0.0 and not any(drag):
            return None
        dt = self.time_step
        n = self.cells
        N = sum(n)
        mass = np.zeros(N + 1)
        visc = np.zeros(N + 1)
        cond = np.zeros(N)
        g = 0
        for ni, Zi, s, cv in zip(n, self.lattice_impedances, self.sections, drag):
            for _ in range(ni):
                mass[g] += 0.5 * Zi * dt
                mass[g + 1] += 0.5 * Zi * dt
                visc[g] += 0.5 * cv * s.length / ni
                visc[g + 1] += 0.5 * cv * s.length / ni
                cond[g] = beta * Zi / dt
                g += 1
        return mass, cond, visc

    def simulate(
        self,
        duration: float,
        start: str = "release",
        record_step: float | None = None,
        progress: Progress | None = None,
    ) -> WaveSolution:
        """Run over [0, duration].

        ``start``: ``release`` (default) -- the bit stuck at the break-away torque with
        the string in steady winding (uniform torque, speed falling linearly in
        compliance from phi at the top to 0 at the bit: the exact stick-phase solution,
        the distributed form of the paper's eq. 9 release); ``rest`` -- string at rest
        and untwisted, the table starting at phi at t = 0 (a hard start-up).
        ``record_step`` [s]: spacing of the recorded series (default about 2 ms, a whole
        number of steps). Stick/slip events are found at every step regardless.
        ``progress``: ``progress(step, steps)`` every 4096 time steps and at the end
        (:mod:`stickslip.solvers.progress`; default: the callback of an enclosing
        ``reporting`` block, if any).
        """
        duration = require_positive("duration", duration)
        if start not in ("release", "rest"):
            raise InputError("start", start, "'release' or 'rest'")
        dt = self.time_step
        steps = int(math.ceil(duration / dt))
        every = max(1, int(round((record_step or 0.002) / dt)))
        return _run(self, steps, every, start == "release", current(progress))

    def release_profile(self) -> tuple[float, list]:
        """(torque, speed at the top of each section) of the steady-winding release state."""
        dt = self.time_step  # once: the property is O(sections) (quadratic in a comprehension)
        compliance = [n * dt / z for n, z in zip(self.cells, self.lattice_impedances)]  # as the lattice has it
        total = sum(compliance)
        speeds, left = [], 1.0
        phi, friction = _inputs_at(self, 0.0)
        for comp in compliance:
            speeds.append(phi * left)
            left -= comp / total
        return (friction.break_away_torque + self.bit_wall_static()) * (1 if phi >= 0 else -1), speeds


@dataclass
class WaveSolution(SampledRun):
    """Recorded series of a distributed run and its stick/slip phases."""

    model: WaveString
    duration: float
    time: np.ndarray
    bit_speed: np.ndarray
    table_speed: np.ndarray
    top_torque: np.ndarray
    bit_torque: np.ndarray
    stuck_series: np.ndarray
    phases: list
    #: Share of the wall contact nodes stuck at each recorded time [-] (None without contact).
    wall_stuck: np.ndarray | None = None
    #: A run solved for its summary only (:func:`stickslip.solvers.events.streaming`): its
    #: summary stream, and the series before ``time[0]`` were released (``angles``: the table's
    #: and the bit's angle [rad] at ``time[0]``, what the released records integrated to).
    stream: object = None
    released: bool = False
    angles: tuple[float, float] = (0.0, 0.0)

    def sample(self, t=None) -> dict[str, np.ndarray]:
        """Series on the recorded grid (``t`` None) or linearly interpolated onto ``t`` [s]:
        the keys of :data:`~stickslip.solvers.phases.SAMPLE_UNITS`. The angles are the
        trapezoidal integrals of the recorded speeds (second order in the record step;
        exact for the table at a prescribed constant speed); ``driving_torque`` is the
        string's torque on the bit, ``damping_torque`` the bit damper -c_b w. A run solved
        for its summary only refuses times before the records it kept."""
        if self.released and (t is None or np.min(t, initial=math.inf) < self.time[0]):
            raise SolverError(
                f"the distributed run's records before t = {self.time[0]:.6g} s were released: the run was solved "
                "for its summary only (stickslip.analysis.outcome.streamed); run it without that to sample it"
            )
        damping = -self.model.bit_damping * self.bit_speed
        table_angle = self.angles[0] + _cumulative_trapezoid(self.time, self.table_speed)
        bit_angle = self.angles[1] + _cumulative_trapezoid(self.time, self.bit_speed)
        reference = self.model.rotary_speed * self.time
        series = {
            "time": self.time,
            "table_angle": table_angle,
            "table_speed": self.table_speed,
            "bit_angle": bit_angle,
            "bit_speed": self.bit_speed,
            "relative_angle": bit_angle - reference,
            "relative_speed": self.bit_speed - self.table_speed,
            "driving_torque": self.bit_torque,
            "damping_torque": damping,
            "friction_torque": self.bit_torque + damping,
            "top_torque": self.top_torque,
            "stuck": self.stuck_series,
        }
        if t is None:
            return dict(series)
        t = np.asarray(t, dtype=float)
        out = {"time": t}
        for key, values in series.items():
            if key not in ("time", "stuck"):
                out[key] = np.interp(t, self.time, values)
        # stuck from the event times (step resolution), so a stuck bit reads exactly 0
        out["stuck"] = np.array([ph.kind == "stick" for ph in self.phases])[phase_index(self.phases, t)]
        for key in ("bit_speed", "damping_torque"):
            out[key] = np.where(out["stuck"], 0.0, out[key])
        out["relative_speed"] = out["bit_speed"] - out["table_speed"]
        return out


def _cumulative_trapezoid(time: np.ndarray, values: np.ndarray) -> np.ndarray:
    """int_0^t values dt on the record grid (trapezoidal rule), starting at 0."""
    out = np.zeros_like(values, dtype=float)
    if len(time) > 1:
        out[1:] = np.cumsum(0.5 * (values[1:] + values[:-1]) * np.diff(time))
    return out


@dataclass(frozen=True)
class WavePhase:
    """A stick or slip interval of a distributed run (times at step resolution)."""

    kind: str
    start: float
    end: float
    direction: int
    outcome: str

    @property
    def duration(self) -> float:
        return self.end - self.start


def _top_state(top: TopDrive, phi: float, release_torque: float | None) -> np.ndarray:
    """Start state s = [w_t, z] of the driven table: at phi (release) or at rest, the
    controller holding the release torque plus the table damping's (z has one slot
    even for a controller with no state, as the integral e of the layout before)."""
    controller = top.control
    s = np.zeros(1 + max(1, state_size(controller)))
    s[0] = phi if release_torque is not None else 0.0
    if release_torque is not None and state_size(controller) and (top.kind != "pi" or top.ki):
        s[1:] = holding_state(controller, release_torque + top.damping * phi, release_torque)
    return s


def _law_code(law) -> tuple[int | None, np.ndarray]:
    """:func:`stickslip.solvers.wave_steps.law_code` (imported when first needed: numba)."""
    from .wave_steps import law_code

    return law_code(law)


def _wall_code(law) -> tuple[int, np.ndarray]:
    """(code of :func:`~stickslip.solvers.wave_steps.wall_mu`, parameters) of a wall law."""
    from ..physics.friction.coulomb import CoulombLaw
    from ..physics.friction.stribeck import StribeckLaw

    p = np.zeros(9)
    p[0], p[1] = law.mu_static, law.mu_kinetic
    if type(law) is CoulombLaw:
        return 0, p
    if type(law) is StribeckLaw:
        p[2], p[3] = law.decay, law.reference_speed
        return 1, p
    raise InputError("wall_law", getattr(law, "name", law), "a Coulomb or Stribeck wall law")


def _check_wall(model: WaveString) -> None:
    """Validate the wall contact of a wave string (module doc, "Wall contact")."""
    wall = np.asarray(model.wall, dtype=float)
    nodes = sum(model.cells) + 1
    if wall.shape != (nodes,) or not np.all(np.isfinite(wall)) or np.any(wall < 0.0):
        raise InputError("wall", f"{wall.size} values", f"{nodes} finite wall normal torques >= 0 [N m], one per node")
    if wall[0] != 0.0:
        raise InputError("wall[0]", float(wall[0]), "0 (the table's half cell is carried by the drive)")
    law = model.wall_law
    if law is None:
        raise InputError("wall_law", None, "a Coulomb or Stribeck wall law with the wall contact")
    _wall_code(law)
    if getattr(law, "regularisation", 0.0):
        raise InputError("wall_law.regularisation", law.regularisation, "0 (the wall law sticks truly)")
    if law.mu_static < law.mu_kinetic:
        raise InputError("wall_law.mu_static", law.mu_static, f">= mu_kinetic = {law.mu_kinetic}")
    if wall[-1] > 0.0 and not model.friction.law.sticks:
        raise InputError(
            "friction.law", model.friction.law.name, "a law with a static limit when the bit node carries wall contact"
        )
    weakening = float(np.max(weakening_slope(law)))
    if weakening > 0.0:  # the wall step needs Z_above + Z_below > N r |mu'| (wave_steps.wall_step)
        gain = 2.0 * model.node_inertias / model.time_step
        worst = wall[1:-1] * weakening / np.maximum(gain[1:-1], 1e-300)
        if worst.size and float(np.max(worst)) >= 1.0:
            raise InputError(
                "element_length",
                model.cell,
                f"a finer cell: the wall law weakens at {weakening:.3g} s/rad and a node's wall torque "
                f"{float(np.max(wall[1:-1])):.4g} N m outweighs its impedance (the wall step needs "
                "N r |dmu/dw| < Z_above + Z_below); halve the cell or use a gentler wall law (a larger Stribeck speed)",
            )


def wall_profile(model: WaveString) -> np.ndarray:
    """Extra torque of the slipping release state in each cell [N m] (cell e between nodes
    e and e + 1): the kinetic wall torque of the string nodes below it (module doc, "Wall
    contact")."""
    if model.wall is None:
        return np.zeros(sum(model.cells))
    kinetic = np.asarray(model.wall, dtype=float) * float(model.wall_law.mu_kinetic)
    kinetic[-1] = 0.0  # the bit's own is in its break-away torque
    return np.cumsum(kinetic[::-1])[::-1][1:]


def _inputs_at(model: WaveString, t: float) -> tuple[float, BitFriction]:
    """(phi, bit friction) at time t [s]: the model's constants without inputs."""
    inputs = model.inputs
    if inputs is None:
        return model.rotary_speed, model.friction
    phi = float(inputs.speed(t, model.rotary_speed))
    if inputs.wob is None:
        return phi, model.friction
    return phi, BitFriction(model.friction.law, float(inputs.normal_torque(t, model.friction.normal_torque)))


def _top_arrays(top: TopDrive, Z: float, dt: float, phi: float) -> dict:
    """The table's update for the compiled loop: kind 0 prescribed speed, 1 massless motor
    (algebraic w = (T_m - u) / (c + Z)), 2 table inertia by the trapezoidal rule.

    For kind 2 with state s = [w_t, z] (z the controller's states):
    J w' = T_m - c w - (u + Z w); z' = A_c z + B_c (phi - w) + B_T T_s [+ L (T_m - v)];
    T_m = C z + D (phi - w) + D_T T_s + T_0, clipped to +-T_max, with T_s = u + Z w the
    string torque at the top (module doc of :mod:`stickslip.physics.control.base`). The step is
    s_new = left (right s + dt/2 G (u_old + u_new) + dt h) in the drive region 0 (linear),
    1 (+T_max) or 2 (-T_max), h affine in the set-point (``h0 + phi h1``; ``hconst`` at the
    constant phi). A controller with no state carries one dummy slot integrating phi - w
    (unused), so a motor's arithmetic is that of the 2 x 2 form.
    """
    size = 2
    out = {
        "kind": 0,
        "torque": 0.0,
        "damping": 0.0,
        "limit": -1.0,
        "D": 0.0,
        "offset": 0.0,
        "C": np.zeros(1),
        "nz": 0,
    }
    if not top.is_dof:
        pass
    elif top.inertia == 0.0:
        out.update(kind=1, torque=float(motor_torque(top.control, np.zeros(0), 0.0)), damping=top.damping)
    else:
        controller = top.control
        J, c = top.inertia, top.damping
        ss = controller.state_space()
        limit = controller.torque_limit
        nz = ss.size
        size = 1 + max(1, nz)

        def forcing(drive: int, setpoint: float) -> np.ndarray:
            """The constant part h of s' = F s + h in a drive region at set-point phi [rad/s]."""
            h = np.zeros(size)
            if nz == 0:
                h[1] = setpoint
            if drive == 0:
                h[0] = (ss.D * setpoint + ss.offset) / J
                if nz:
                    h[1:] = ss.B * setpoint
            else:
                h[0] = drive * limit / J
                if nz:
                    L = tracking_gain(controller)
                    h[1:] = ss.B * setpoint + L * (drive * limit - ss.D * setpoint - ss.offset)
            return h

        D_T = ss.D_torque
        B_T = ss.torque_input

        def system(drive: int):
            F = np.zeros((size, size))
            G = np.zeros(size)  # the coefficient of the arriving wave u
            G[0] = -1.0 / J
            if nz == 0:
                F[1, 0] = -1.0
            if drive == 0:
                F[0, 0] = -(c + Z + ss.D - D_T * Z) / J
                G[0] = -(1.0 - D_T) / J
                if nz:
                    F[0, 1:] = ss.C / J
                    F[1:, 0] = -ss.B + B_T * Z
                    F[1:, 1:] = ss.A
                    G[1:] = B_T
            else:
                F[0, 0] = -(c + Z) / J
                if nz:
                    L = tracking_gain(controller)
                    gain = B_T - L * D_T  # torque feedback through the back-calculation
                    F[1:, 0] = -ss.B + L * ss.D + gain * Z
                    F[1:, 1:] = ss.A - np.outer(L, ss.C)
                    G[1:] = gain
            return np.linalg.inv(np.eye(size) - 0.5 * dt * F), np.eye(size) + 0.5 * dt * F, G

        drives = (0, 1, -1) if limit is not None else (0, 0, 0)
        matrices = [system(dr) for dr in drives]
        out.update(
            kind=2,
            limit=-1.0 if limit is None else float(limit),
            D=float(ss.D),
            offset=float(ss.offset),
            C=np.array(ss.C, dtype=float).reshape(-1) if nz else np.zeros(1),
            nz=nz,
            left=np.array([m[0] for m in matrices]),
            right=np.array([m[1] for m in matrices]),
            G=np.array([m[2] for m in matrices]),
            DT=float(D_T),
            hconst=np.array([forcing(dr, phi) for dr in drives]),
            h0=np.array([forcing(dr, 0.0) for dr in drives]),
            h1=np.array([forcing(dr, 1.0) - forcing(dr, 0.0) for dr in drives]),
        )
    out.setdefault("G", np.zeros((3, size)))
    out.setdefault("DT", 0.0)
    for key in ("left", "right"):
        out.setdefault(key, np.zeros((3, size, size)))
    for key in ("hconst", "h0", "h1"):
        out.setdefault(key, np.zeros((3, size)))
    return out


#: Bit sub-steps are sized so that the fastest growth of the bit's own dynamics stays at
#: rate * sub-step <= BIT_STEP_GROWTH (trapezoidal rule: 0.07 % amplitude error per sub-step).
BIT_STEP_GROWTH = 0.2
#: ... and its decay at rate * sub-step <= BIT_STEP_DECAY (the trapezoidal rule's amplification
#: (1 - z/2) / (1 + z/2) stays >= 0: a light bit does not ring from step to step).
BIT_STEP_DECAY = 2.0
#: More bit sub-steps per wave step than this: refused (module doc).
MAX_BIT_SUBSTEPS = 20000
_SPEEDS = np.concatenate(([0.0], np.geomspace(1e-6, 1e4, 1601)))  # rad/s, for the weakening slope


def weakening_slope(law, speeds: np.ndarray = _SPEEDS) -> np.ndarray:
    """-dT/dw per unit normal torque [s/rad] of the slip branch (sticking law) or of the
    signed torque (smooth law) at the bit speeds ``speeds`` [rad/s] (> 0 where the law
    weakens with speed)."""
    if law.sticks:
        return -np.asarray(law.slope(speeds), dtype=float)
    return -np.asarray(law.torque_slope(speeds, 1.0), dtype=float)


def bit_resolution(model: WaveString, normal: float, dashpot: float = 0.0, wall: float = 0.0) -> tuple[float, int, int]:
    """(speed [rad/s] below which the bit takes the fine sub-steps, sub-steps per wave step
    above it, fine sub-steps below it) for the normal torque W R ``normal`` [N m];
    ``dashpot`` [N m s/rad]: the last cell's Kelvin-Voigt dashpot, which the bit's equation
    carries (it speeds the decay, not the growth); ``wall`` [N m]: the wall normal torque on
    the bit node (its wall law's weakening adds to the bit law's).

    The bit's own dynamics J_b w' = d - (Z + c_b) w - T(w) linearise to the rate
    lambda = (|dT/dw| - Z - c_b) / J_b between the decay -(Z + c_b) / J_b (no weakening)
    and the growth (|dT/dw|max - Z - c_b) / J_b where the law weakens faster than the
    string's impedance. The trapezoidal rule resolves it with sub-steps h <= dt / m such
    that the decay stays at |lambda| h <= :data:`BIT_STEP_DECAY` (no sign-flipping ringing
    of a light bit) everywhere and a growth at lambda h <= :data:`BIT_STEP_GROWTH` below
    the speed where the weakening is that steep. At a massless bit a growth is
    instantaneous: ill-posed, refused; more than :data:`MAX_BIT_SUBSTEPS` sub-steps:
    refused. Raises InputError with the reason and what to change.
    """
    impedance = float(model.lattice_impedances[-1])
    load = impedance + model.bit_damping
    slope = normal * weakening_slope(model.friction.law)
    if wall > 0.0:
        slope = slope + wall * weakening_slope(model.wall_law)
    excess = slope - load
    J_b = model.bit_inertia
    growing = bool(np.any(excess > 0.0))
    check_bit_end(J_b, float(np.max(slope)), impedance, float(model.bit_damping))
    if J_b == 0.0:
        return -1.0, 1, 1
    dt = model.time_step
    decay = max(1, math.ceil(dt * (load + dashpot) / J_b / BIT_STEP_DECAY))
    growth = max(1, math.ceil(dt * float(np.max(excess)) / J_b / BIT_STEP_GROWTH)) if growing else 1
    fine = max(decay, growth)
    if fine > MAX_BIT_SUBSTEPS:
        rate = max(load, float(np.max(excess))) / J_b
        raise InputError(
            "bit_inertia",
            J_b,
            f"more inertia or a finer cell: the bit's own time scale J_b / |dT/dw - Z - c_b| = {1.0 / rate:.3g} s "
            f"needs {fine} sub-steps of the {dt:.3g} s wave step (at most {MAX_BIT_SUBSTEPS})",
        )
    if not growing:
        return -1.0, decay, decay
    last = int(np.nonzero(excess > 0.0)[0][-1])
    return float(_SPEEDS[min(last + 1, len(_SPEEDS) - 1)] * 2.0), decay, fine


CHUNK = 4096  # steps per call of the compiled loop (progress is reported between calls)


def _run(model: WaveString, steps: int, every: int, release: bool, progress: Progress | None = None) -> WaveSolution:
    from . import wave_steps

    dt = model.time_step
    phi = model.rotary_speed
    inputs = model.inputs
    varying = inputs is not None and not inputs.is_constant
    speed_varies = bool(varying and inputs.rotary_speed is not None)
    wob_varies = bool(varying and inputs.wob is not None)
    given = model
    if inputs is not None and not varying:  # constant series: the constant-input arithmetic
        phi, constant_friction = _inputs_at(model, 0.0)
        model = dataclasses.replace(model, friction=constant_friction, rotary_speed=phi, inputs=None)
    elif speed_varies:
        phi = _inputs_at(model, 0.0)[0]  # the start (release state, table speed at t = 0)
    Z = model.lattice_impedances
    n = model.cells
    S = len(n)
    N = sum(n)
    friction = model.friction
    law = friction.law
    top = model.top
    ta = _top_arrays(top, Z[0], dt, phi)
    # the node lattice (module doc of wave_steps): a[g] down-going at node g, b[g] up-going
    zcell = np.concatenate([np.full(ni, zi) for ni, zi in zip(n, Z)])
    edges = np.cumsum([0] + n)
    jnode = edges[1:-1].astype(np.int64)
    jz1 = np.array(Z[:-1], dtype=float)
    jz2 = np.array(Z[1:], dtype=float)
    a = np.zeros(N + 1)
    b = np.zeros(N + 1)
    table = np.array([phi if (top.kind == "speed" or release) else 0.0, 0.0])
    if top.is_dof:
        table = _top_state(top, phi, None)
    u_top_old = 0.0
    if release:  # steady winding: uniform torque, speed linear in compliance
        torque, speeds = model.release_profile()
        ends = speeds[1:] + [0.0]
        for i in range(S):
            top_node = edges[i]
            for m in range(1, n[i] + 1):  # a at m cells below the top: j = n - m cells above the bottom
                j = n[i] - m
                a[top_node + m] = torque + Z[i] * (ends[i] + (speeds[i] - ends[i]) * j / n[i])
            for j in range(n[i]):  # b at j cells below the top
                b[top_node + j] = torque - Z[i] * (speeds[i] + (ends[i] - speeds[i]) * j / n[i])
        if model.wall is not None:  # the slipping wall's torque below each node (module doc)
            sign = 1.0 if torque >= 0 else -1.0
            extra = sign * wall_profile(model)
            a[1:] += extra  # the cell above node g
            b[:-1] += extra  # the cell below node g
        if top.is_dof:
            table = _top_state(top, phi, torque)
        u_top_old = b[0]
    table = np.ascontiguousarray(table, dtype=float)
    # along-string damping: masses Z dt / 2 per cell end, conductances beta Z / dt per cell
    damping = model.damping_layout()
    damped = damping is not None
    if damped:
        mass, cond, visc = damping
        if top.is_dof and top.inertia > 0.0:
            mass[0] += top.inertia
        mass[-1] += model.bit_inertia
    else:
        mass, cond, visc = np.ones(N + 1), np.zeros(N), np.zeros(N + 1)
    walled = model.wall is not None
    if walled:
        wall = np.ascontiguousarray(model.wall, dtype=float).copy()
        bit_wall = float(wall[-1])
        wall[-1] = 0.0  # the bit node's contact is in the bit's friction
        wall_gain = 2.0 * model.node_inertias / dt  # Z_above + Z_below (wave_steps.wall_step)
        wall_code, wall_p = _wall_code(model.wall_law)
    else:
        wall, wall_gain, bit_wall = np.zeros(1), np.ones(1), 0.0
        wall_code, wall_p = 0, np.zeros(9)
    wall_stuck = np.full(wall.shape[0], 0 if release else 1, dtype=np.int64)
    bit_wall_static = bit_wall * float(wall_p[0])
    W = np.zeros(N + 1)
    if damped or walled:  # the nodal speeds of the start state (the bit's dashpot reads W[N - 1])
        W[1:N] = (a[1:N] - b[1:N]) / (2.0 * zcell[1:N])
        for g, z1, z2 in zip(jnode, jz1, jz2):
            W[g] = (a[g] - b[g]) / (z1 + z2)
        W[0] = table[0] if top.is_dof else phi
    T = np.zeros(N + 1)
    work = np.zeros((2, N + 1))
    factors = np.array(wave_steps.damping_factors(mass, cond, visc, dt, ta["kind"] == 0, True))
    code, p = _law_code(law)
    kernel = wave_steps.steps if code is not None else wave_steps.interpreted_steps(law)
    code = 0 if code is None else code
    smooth = not law.sticks
    piecewise = bool(law.piecewise_linear and (bit_wall == 0.0 or wall_code == 0))
    records = steps // every + 2
    # a run solved for its summary only (a law that sticks: its stick phases are events)
    # keeps its records in a rolling buffer, released behind what its stream still needs
    factory = summary_stream_factory() if law.sticks else None
    if factory is not None:
        records = min(records, CHUNK // every + 2)
    rec = [np.empty(records) for _ in range(5)]
    rec_stuck = np.empty(records, dtype=bool)
    rec_wall = np.zeros(records)
    factor = max(law.mu_static, float(law.coefficient(0.0)))
    normal0, limit0 = friction.normal_torque, friction.break_away_torque + bit_wall_static
    start_speed = _inputs_at(model, 0.0)[0] if speed_varies else phi
    state = np.array([0.0, 0.0, u_top_old, 0.0, start_speed, 0.0, normal0, limit0, table[0], 0.0, 0.0])
    istate = np.array([0 if smooth else 1, 0, 0, 0], dtype=np.int64)
    ev_kind = np.zeros(CHUNK, dtype=np.int64)
    ev_dir = np.zeros(CHUNK, dtype=np.int64)
    ev_start, ev_end = np.zeros(CHUNK), np.zeros(CHUNK)
    load = Z[-1] + model.bit_damping
    phases = []
    constant = np.array([phi])
    rolling = None
    if factory is not None:
        rolling = WaveSolution(given, steps * dt, *(x[:0] for x in rec), rec_stuck[:0], phases)
        rolling.stream = factory(rolling)
    for k0 in range(0, steps + 1, CHUNK):
        if rolling is not None and k0:
            rec, rec_stuck, rec_wall = _roll(rolling, phases, rec, rec_stuck, rec_wall, istate, CHUNK // every + 2)
        k1 = min(steps + 1, k0 + CHUNK)
        if progress is not None:
            progress(k0, steps)
        times = np.arange(k0, k1) * dt
        phi_arr = np.asarray(inputs.speed(times, phi), dtype=float) if speed_varies else constant
        if wob_varies:
            normal_arr = np.asarray(inputs.normal_torque(times, friction.normal_torque), dtype=float)
            limit_arr = normal_arr * factor + bit_wall_static
            top_normal = float(np.max(normal_arr))
        else:
            normal_arr = limit_arr = constant
            top_normal = normal0
        fast_speed, substeps, fine = bit_resolution(model, top_normal, cond[-1] if damped else 0.0, bit_wall)
        kernel(
            k0, k1, dt, a, b, zcell, jnode, jz1, jz2, code, p, piecewise, smooth, state, istate,
            table, ta["kind"], ta["torque"], ta["damping"], ta["left"], ta["right"], ta["hconst"], ta["h0"],
            ta["h1"], ta["G"], ta["limit"], ta["D"], ta["offset"], ta["C"], ta["DT"], ta["nz"], phi_arr, normal_arr,
            limit_arr, speed_varies, wob_varies, release, model.bit_inertia, load, fast_speed, substeps, fine,
            damped, mass, cond, visc, W, T, factors, work, every, rec[0], rec[1], rec[2], rec[3], rec[4], rec_stuck,
            ev_kind, ev_start, ev_end, ev_dir, walled, wall, wall_gain, wall_code, wall_p, wall_stuck, bit_wall,
            rec_wall,
        )  # fmt: skip
        for e in range(istate[3]):
            was_stuck = bool(ev_kind[e])
            phases.append(
                WavePhase(
                    "stick" if was_stuck else "slip",
                    float(ev_start[e]),
                    float(ev_end[e]),
                    int(ev_dir[e]),
                    "break-away" if was_stuck else "stop",
                )
            )
    r = int(istate[2])
    stuck, direction = bool(istate[0]), int(istate[1])
    end = steps * dt
    kind = "smooth" if smooth else ("stick" if stuck else "slip")
    phases.append(WavePhase(kind, float(state[3]), end, 0 if stuck else direction, "horizon"))
    if progress is not None:
        progress(steps, steps)
    time, bit_speed, table_speed, top_torque, bit_torque = (x[:r] for x in rec)
    if not np.all(np.isfinite(bit_speed)):
        raise SolverError("the distributed run diverged (check the top-drive gains)")
    wall_share = rec_wall[:r] if walled else None
    solution = WaveSolution(
        given, end, time, bit_speed, table_speed, top_torque, bit_torque, rec_stuck[:r], phases, wall_share
    )
    if rolling is not None:
        solution.stream, solution.released, solution.angles = rolling.stream, rolling.released, rolling.angles
    return solution


def _roll(rolling: WaveSolution, phases: list, rec: list, rec_stuck, rec_wall, istate, room: int):
    """Between two calls of the compiled loop of a run solved for its summary only: show
    the stream the records so far (``rolling``'s series are views of them), release the
    records before the earliest time it still needs (keeping the one at or before it, for
    interpolation; the released span's angle integrals are carried in ``rolling.angles``),
    move the rest to the buffer's start (``istate[2]``: records kept) and make ``room`` for
    the next call's. Returns the buffers (new ones if they had to grow)."""
    r = int(istate[2])
    rolling.time, rolling.bit_speed, rolling.table_speed, rolling.top_torque, rolling.bit_torque = (x[:r] for x in rec)
    rolling.stuck_series = rec_stuck[:r]
    # the stream takes the phases it is shown as solved up to the last one's end: show it
    # those that end by the last record (between records np.interp would hold the last value)
    last = float(rec[0][r - 1]) if r else -math.inf
    shown = bisect.bisect_right([ph.end for ph in phases], last)
    rolling.phases = phases[:shown]
    if rolling.phases:
        before = rolling.stream.consume(rolling)
        j = max(0, int(np.searchsorted(rec[0][:r], before, side="right")) - 1)
        if j > 0:
            t = rec[0][: j + 1]
            table = float(_cumulative_trapezoid(t, rec[2][: j + 1])[-1])
            bit = float(_cumulative_trapezoid(t, rec[1][: j + 1])[-1])
            rolling.angles = (rolling.angles[0] + table, rolling.angles[1] + bit)
            rolling.released = True
            for x in (*rec, rec_stuck, rec_wall):
                x[: r - j] = x[j:r].copy()
            r -= j
            istate[2] = r
    if r + room > rec[0].size:  # the stream still needs more than the buffer holds: grow it
        size = 2 * (r + room)
        rec = [np.concatenate([x[:r], np.empty(size - r)]) for x in rec]
        rec_stuck = np.concatenate([rec_stuck[:r], np.empty(size - r, dtype=bool)])
        rec_wall = np.concatenate([rec_wall[:r], np.zeros(size - r)])
    return rec, rec_stuck, rec_wall
