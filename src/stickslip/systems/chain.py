"""Lumped torsional chain: N inertias joined by springs and dampers (the ``lumped`` model).

Nodes 1..N run from the top of the string down to the bit (node N). Spring i (stiffness
k_i, parallel relative damper d_i) joins node i-1 to node i; node 0 is the rotary table,
either kinematic (prescribed speed) or a degree of freedom of inertia J_t (motor or PI
top drive, :mod:`stickslip.physics.topdrive`). Every node may also carry an absolute damper a_i
(drag on the node; a_N is the bit damping). Units SI: kg m^2, N m/rad, N m s/rad.

State (relative to the reference rotation phi t, phi the rotary speed or set-point)::

    y = [x_0 .. x_{m-1}, w_0 .. w_{m-1}],   x_i = th_i - phi t,   w_i = th_i'

over the m free nodes (the table is free node 0 for ``motor``/``pi``). Equations::

    x_i' = w_i - phi
    J_i w_i' = sum_springs [k (x_o - x_i) + d (w_o - w_i)] - a_i w_i + T_i

with T = motor torque on the table and T = -s T_f on the bit while it slips in direction
s. The top drive's controller (:mod:`stickslip.physics.control`) appends its own states
z (n_z of them) to the state, y = [x, w, z], with z' = A_c z + B_c (phi - w_t) and
T_m = C z + D (phi - w_t) + T_0 (``motor``: T_m constant, n_z = 0; ``pi``: z the
integral of the speed error, T_m = k_p (phi - w_t) + k_i z). With a torque limit the
drive has three affine regions (``drive`` = 0 linear, +1 / -1 at +T_max / -T_max, with
back-calculation on z). A state of only 2 m entries (the layout before controller
states) is completed by :meth:`Chain.full_state`.

While the bit is stuck its speed is held at 0 and the friction balances the reaction
torque T_r = k_N (x_{N-1} - x_N) + d_N w_{N-1} (+ table terms); it breaks away when
|T_r| reaches max(T_s, T_k) (so friction never drives it).

Building from sections: each section is cut into elements of equal length; an element
of inertia rho I_p l and stiffness G I_p / l puts half its inertia on each end node
(lumped-mass discretisation, second-order accurate in l). With ``bha = "rigid"`` the
bottom-hole-assembly sections are one rigid body lumped on the bit node.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, require_nonnegative, require_positive
from ..physics.control import Controller, holding_state, state_size, tracking_gain
from ..physics.topdrive import PRESCRIBED, TopDrive

DEFAULT_ELEMENTS = 50  # elements of a sectioned string given neither elements nor element_length


@dataclass(frozen=True)
class Chain:
    """Linear part of a lumped torsional chain (module doc).

    Parameters
    ----------
    inertias : sequence of float
        J_1..J_N [kg m^2], > 0; the last node is the bit.
    stiffnesses : sequence of float
        k_1..k_N [N m/rad], > 0; k_1 joins the table to node 1.
    spring_damping : sequence of float, optional
        d_1..d_N [N m s/rad], >= 0 (default 0).
    node_damping : sequence of float, optional
        a_1..a_N [N m s/rad], >= 0 (default 0); a_N is the bit damping.
    top : TopDrive
        Top boundary; ``top.inertia``/``top.damping`` are the table's J_t, c_t.
    rotary_speed : float
        phi [rad/s]: prescribed table speed, PI set-point, or the reference rotation of
        the coordinates for ``motor``.
    """

    inertias: tuple
    stiffnesses: tuple
    spring_damping: tuple = ()
    node_damping: tuple = ()
    top: TopDrive = field(default=PRESCRIBED)
    rotary_speed: float = 0.0

    def __post_init__(self) -> None:
        setf = object.__setattr__
        n = len(self.inertias)
        if n == 0:
            raise InputError("chain.inertias", list(self.inertias), "at least one inertia")
        setf(self, "inertias", tuple(require_positive(f"chain.inertias[{i}]", v) for i, v in enumerate(self.inertias)))
        for name in ("stiffnesses", "spring_damping", "node_damping"):
            values = tuple(getattr(self, name)) or ((0.0,) * n if name != "stiffnesses" else ())
            if len(values) != n:
                raise InputError(f"chain.{name}", list(values), f"{n} values, one per inertia")
            check = require_positive if name == "stiffnesses" else require_nonnegative
            setf(self, name, tuple(check(f"chain.{name}[{i}]", v) for i, v in enumerate(values)))

    # -- sizes and indices -------------------------------------------------------------
    @property
    def size(self) -> int:
        """Number of free nodes m (N, or N + 1 with a table degree of freedom)."""
        return len(self.inertias) + (1 if self.top.is_dof else 0)

    @property
    def controller(self) -> Controller:
        """The top drive's controller object."""
        return self.top.control

    @property
    def controller_size(self) -> int:
        """Number of controller states n_z."""
        return state_size(self.controller) if self.top.is_dof else 0

    @property
    def state_size(self) -> int:
        """Length of the state y = [x, w, z]: 2 m + n_z."""
        return 2 * self.size + self.controller_size

    def full_state(self, y) -> np.ndarray:
        """y with the controller states appended if it has only the 2 m chain entries.

        Controllers whose state is the integral of the speed error (``pi``) start from
        z = -x_t, the value the folded form before controller states implied (there
        int (phi - w_t) dt was -x_t); others from z = 0.
        """
        y = np.array(y, dtype=float)
        nz = self.controller_size
        if nz and y.shape == (2 * self.size,):
            z = np.zeros(nz)
            ss = self.controller.state_space()
            if nz == 1 and ss.A[0, 0] == 0.0 and ss.B[0] == 1.0:
                z[0] = -y[0]
            y = np.concatenate([y, z])
        return y

    @property
    def bit(self) -> int:
        """Index of the bit among the free nodes."""
        return self.size - 1

    @property
    def table(self) -> int | None:
        """Index of the table among the free nodes, None if kinematic."""
        return 0 if self.top.is_dof else None

    def node_inertias(self) -> np.ndarray:
        """Inertia of each free node [kg m^2]."""
        J = list(self.inertias)
        return np.array(([self.top.inertia] if self.top.is_dof else []) + J)

    def node_absolute_damping(self) -> np.ndarray:
        """Absolute damping of each free node [N m s/rad]."""
        a = list(self.node_damping)
        return np.array(([self.top.damping] if self.top.is_dof else []) + a)

    def springs(self) -> list[tuple[int, int, float, float]]:
        """(upper node, lower node, k, d); upper -1 is the kinematic table."""
        shift = 1 if self.top.is_dof else 0
        return [
            (i - 1 + shift if (i > 0 or shift) else -1, i + shift, k, d)
            for i, (k, d) in enumerate(zip(self.stiffnesses, self.spring_damping))
        ]

    # -- matrices ------------------------------------------------------------------------
    def matrices(self, mode: str, direction: int = 0, kinetic_torque: float = 0.0, drive: int = 0):
        """(A, b) of y' = A y + b for ``mode`` ``slip`` (bit direction, T_k) or ``stick``,
        with the drive linear (``drive`` 0) or saturated at +T_max / -T_max (+1 / -1)."""
        m = self.size
        phi = self.rotary_speed
        J = self.node_inertias()
        a = self.node_absolute_damping()
        force_x = np.zeros((m, m))
        force_w = np.zeros((m, m))
        force_0 = np.zeros(m)
        for upper, lower, k, d in self.springs():
            force_x[lower, lower] -= k
            force_w[lower, lower] -= d
            if upper < 0:
                force_0[lower] += d * phi
            else:
                force_x[lower, upper] += k
                force_w[lower, upper] += d
                force_x[upper, upper] -= k
                force_w[upper, upper] -= d
                force_x[upper, lower] += k
                force_w[upper, lower] += d
        force_w -= np.diag(a)
        nz = self.controller_size
        force_z = np.zeros((m, nz))
        if self.top.is_dof:
            _drive_rows(self.controller, phi, drive, force_w, force_0, force_z)
        if mode == "slip":
            force_0[self.bit] -= direction * kinetic_torque
        n = 2 * m + nz
        A = np.zeros((n, n))
        b = np.zeros(n)
        A[:m, m : 2 * m] = np.eye(m)
        b[:m] = -phi
        A[m : 2 * m, :m] = force_x / J[:, None]
        A[m : 2 * m, m : 2 * m] = force_w / J[:, None]
        b[m : 2 * m] = force_0 / J
        if nz:
            A[m : 2 * m, 2 * m :] = force_z / J[:, None]
            A[2 * m :, m], A[2 * m :, 2 * m :], b[2 * m :] = _controller_rows(self.controller, phi, drive)
        if self.top.is_dof:
            _torque_feedback_rows(self, A, J[0], drive)
        if mode == "stick":
            A[self.bit, :] = 0.0
            A[m + self.bit, :] = 0.0
            b[m + self.bit] = 0.0
        return A, b

    def top_torque_row(self) -> np.ndarray:
        """Row r with the string torque at the top T_s = r . y [N m] (the first spring and
        its damper, table to node 1) of a driven table (zeros for a prescribed speed)."""
        m = self.size
        row = np.zeros(self.state_size)
        if not self.top.is_dof or m < 2:
            return row
        k, d = self.stiffnesses[0], self.spring_damping[0]
        row[0], row[1], row[m], row[m + 1] = k, -k, d, -d
        return row

    def reaction(self) -> tuple[np.ndarray, float]:
        """(row, const): torque of the string on the bit excluding friction and the bit's
        own absolute damping, T_r = row . y + const [N m] (the stuck-bit reaction)."""
        m = self.size
        row = np.zeros(self.state_size)
        const = 0.0
        for upper, lower, k, d in self.springs():
            if lower != self.bit:
                continue
            row[lower] -= k
            row[m + lower] -= d
            if upper < 0:
                const += d * self.rotary_speed
            else:
                row[upper] += k
                row[m + upper] += d
        return row, const

    # -- modes ------------------------------------------------------------------------
    def mass_stiffness(self) -> tuple[np.ndarray, np.ndarray]:
        """(M, K) of the chain fixed at the table (table node clamped) [SI]."""
        n = len(self.inertias)
        M = np.diag(self.inertias)
        return M, _add_springs(np.zeros((n, n)), self.stiffnesses)

    def damping_matrix(self) -> np.ndarray:
        """C of the chain fixed at the table [N m s/rad]: the spring dampers d_i assembled as
        the stiffnesses are, plus the node dampers a_i on the diagonal."""
        return _add_springs(np.diag(np.array(self.node_damping, dtype=float)), self.spring_damping)

    def modal_damping(self, count: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(omega_n [rad/s], zeta_n [-]) of the damped chain fixed at the table, bit free,
        from the complex eigenvalues lambda of M q'' + C q' + K q = 0: an underdamped
        mode has the pair lambda = -zeta omega_n +- i omega_n sqrt(1 - zeta^2), so
        omega_n = |lambda| and zeta = -Re(lambda) / |lambda|. The underdamped modes come
        first, ordered by omega_n; an overdamped mode (two real roots, which cannot be told
        apart from another overdamped mode's) follows as omega_n = NaN, zeta = inf.
        The ratio of a stiffness-proportional damper C = beta K is beta omega_n / 2
        exactly, as for the undamped modes it leaves unchanged."""
        M, K = self.mass_stiffness()
        C = self.damping_matrix()
        n = len(self.inertias)
        inv = 1.0 / np.diag(M)
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -K * inv[:, None]
        A[n:, n:] = -C * inv[:, None]
        from scipy.linalg import eigvals  # here, not at import: a fast start for the CLI

        lam = eigvals(A)
        pairs = lam[lam.imag > 0.0]
        omega = list(np.abs(pairs))
        zeta = list(-pairs.real / np.abs(pairs))
        order = np.argsort(omega)
        overdamped = (2 * n - 2 * len(pairs)) // 2
        omega = np.concatenate([np.asarray(omega)[order], np.full(overdamped, np.nan)])
        zeta = np.concatenate([np.asarray(zeta)[order], np.full(overdamped, np.inf)])
        if count is not None:
            omega, zeta = omega[:count], zeta[:count]
        return omega, zeta

    def natural_frequencies(self, count: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Undamped natural frequencies [rad/s] and mode shapes (columns, bit = 1) with the
        table fixed and the bit free."""
        M, K = self.mass_stiffness()
        from scipy.linalg import eigh  # here, not at import: a fast start for the CLI

        values, vectors = eigh(K, M)
        omega = np.sqrt(np.maximum(values, 0.0))
        if count is not None:
            omega, vectors = omega[:count], vectors[:, :count]
        tip = vectors[-1, :]
        return omega, vectors / np.where(tip == 0, 1.0, tip)

    def energy(self, y) -> np.ndarray:
        """Stored energy (kinetic + spring) of states y (rows) [J]."""
        y = np.atleast_2d(y)
        m = self.size
        x, w = y[:, :m], y[:, m : 2 * m]
        kinetic = 0.5 * (w**2) @ self.node_inertias()
        spring = np.zeros(len(y))
        for upper, lower, k, _d in self.springs():
            stretch = x[:, lower] - (0.0 if upper < 0 else x[:, upper])
            spring += 0.5 * k * stretch**2
        return kinetic + spring

    def drive_torque(self, y, drive: int = 0) -> np.ndarray:
        """Commanded torque v = C z + D (phi - w_t) + T_0 [N m] of states y (rows), or
        +-T_max in a saturated ``drive`` region; 0 for a prescribed speed."""
        y = np.atleast_2d(y)
        if not self.top.is_dof:
            return np.zeros(len(y))
        if drive:
            return np.full(len(y), drive * self.controller.torque_limit)
        ss = self.controller.state_space()
        m = self.size
        v = ss.D * (self.rotary_speed - y[:, m]) + ss.offset
        if ss.size:
            v = v + y[:, 2 * m :] @ ss.C
        if ss.D_torque:
            v = v + ss.D_torque * (y @ self.top_torque_row())
        return v


def _drive_rows(controller, phi, drive, force_w, force_0, force_z) -> None:
    """Add the motor torque on the table (free node 0) to the force rows (module doc)."""
    if drive:
        force_0[0] += drive * controller.torque_limit
        return
    ss = controller.state_space()
    if ss.D:
        force_w[0, 0] -= ss.D
        force_0[0] += ss.D * phi
    if ss.offset:
        force_0[0] += ss.offset
    if ss.size:
        force_z[0, :] += ss.C


def _controller_rows(controller, phi, drive):
    """(column on w_t, block on z, constant) of z' = A_c z + B_c (phi - w_t) [+ L (T_m - v)]."""
    ss = controller.state_space()
    A_z = np.array(ss.A, dtype=float)
    B = np.array(ss.B, dtype=float)
    on_w = -B
    const = B * phi
    if drive:  # back-calculation: L (s T_max - C z - D (phi - w_t) - T_0)
        L = tracking_gain(controller)
        A_z = A_z - np.outer(L, ss.C)
        on_w = on_w + L * ss.D
        const = const + L * (drive * controller.torque_limit - ss.D * phi - ss.offset)
    return on_w, A_z, const


def _torque_feedback_rows(chain: Chain, A: np.ndarray, table_inertia: float, drive: int) -> None:
    """Add a controller's torque feedback on T_s = r . y (:meth:`Chain.top_torque_row`):
    D_T T_s in the table's motor torque (linear region only) and (B_T - L D_T) T_s in
    z' (L the back-calculation gain in a saturated region; module doc of
    :mod:`stickslip.physics.control.base`)."""
    ss = chain.controller.state_space()
    if not ss.has_torque_feedback:
        return
    row = chain.top_torque_row()
    m = chain.size
    if not drive:
        A[m] += ss.D_torque * row / table_inertia
    gain = ss.torque_input
    if drive:
        gain = gain - tracking_gain(chain.controller) * ss.D_torque
    if ss.size:
        A[2 * m :] += np.outer(gain, row)


@dataclass(frozen=True)
class Discretisation:
    """How a sectioned string becomes a chain.

    ``elements`` (total, spread over the sections by length, >= 1 each) or
    ``element_length`` [m] (neither: :data:`DEFAULT_ELEMENTS`); ``bha`` is
    ``discretised`` or ``rigid``.
    """

    elements: int | None = None
    element_length: float | None = None
    bha: str = "discretised"

    def __post_init__(self) -> None:
        if self.elements is not None:
            try:
                whole = not isinstance(self.elements, (bool, str)) and int(self.elements) == self.elements
            except (TypeError, ValueError, OverflowError):  # a string, None, inf, NaN
                whole = False
            if not whole or self.elements < 1:
                raise InputError("elements", self.elements, "a whole number >= 1")
            object.__setattr__(self, "elements", int(self.elements))
        if self.element_length is not None:
            object.__setattr__(self, "element_length", require_positive("element_length", self.element_length))
        if self.elements is not None and self.element_length is not None:
            raise InputError("elements", self.elements, "either elements or element_length, not both")
        bha = str(self.bha).strip().lower()
        if bha not in ("discretised", "rigid"):
            raise InputError("bha", self.bha, "'discretised' or 'rigid'")
        object.__setattr__(self, "bha", bha)

    def counts(self, lengths: list[float]) -> list[int]:
        """Elements per section."""
        if self.element_length is not None:
            return [max(1, math.ceil(L / self.element_length - 1e-9)) for L in lengths]
        total = self.elements if self.elements is not None else DEFAULT_ELEMENTS
        if total < len(lengths):
            raise InputError("elements", total, f"at least one per meshed section ({len(lengths)})")
        raw = [total * L / sum(lengths) for L in lengths]
        counts = [max(1, int(math.floor(r))) for r in raw]
        while sum(counts) < total:  # largest remainders first
            k = max(range(len(raw)), key=lambda i: raw[i] - counts[i])
            counts[k] += 1
        while sum(counts) > total:
            k = max((i for i in range(len(raw)) if counts[i] > 1), key=lambda i: counts[i] - raw[i])
            counts[k] -= 1
        return counts


def chain_from_sections(
    sections, bha_flags, discretisation: Discretisation, bit_inertia: float = 0.0
) -> tuple[list[float], list[float], float]:
    """(inertias, stiffnesses, table_share) of the lumped chain of a sectioned string.

    ``table_share`` is the half element of inertia that sits on the table node [kg m^2]
    (added to the table's inertia when the table is a degree of freedom). ``bit_inertia``
    [kg m^2] is added to the bit node beside its half element and a rigid BHA's inertia
    (the models pass :func:`~stickslip.physics.bit.bit_end_inertia`).
    """
    rigid_flags = [discretisation.bha == "rigid" and bool(flag) for flag in bha_flags]
    meshed = [s for s, rigid in zip(sections, rigid_flags) if not rigid]
    rigid_inertia = sum(s.mass_moment_of_inertia for s, rigid in zip(sections, rigid_flags) if rigid)
    if not meshed:
        raise InputError("bha", "rigid", "at least one section above the BHA to mesh")
    counts = discretisation.counts([s.length for s in meshed])
    element_inertia, stiffnesses = [], []
    for section, n in zip(meshed, counts):
        element_inertia += [section.mass_moment_of_inertia / n] * n
        stiffnesses += [section.torsional_stiffness * n] * n
    inertias = [0.0] * len(element_inertia)
    table_share = element_inertia[0] / 2.0
    for e, Je in enumerate(element_inertia):
        if e > 0:
            inertias[e - 1] += Je / 2.0
        inertias[e] += Je / 2.0
    inertias[-1] += rigid_inertia + bit_inertia
    return inertias, stiffnesses, table_share


def viscous_node_damping(sections, bha_flags, discretisation: Discretisation) -> tuple[list[float], float]:
    """(a_1..a_N, table share) [N m s/rad]: the mud's viscous drag c_v [N m s/rad per m] of
    each section (:attr:`~stickslip.physics.geometry.Section.viscous_damping`) lumped on the
    nodes as the inertia is (half of each element's c_v l on each end node; rigid BHA
    sections wholly on the bit). The table share is the top half element's drag (the
    table's own damping when the table is a degree of freedom; lost on a kinematic table,
    which no drag can slow)."""
    rigid_flags = [discretisation.bha == "rigid" and bool(flag) for flag in bha_flags]
    meshed = [s for s, rigid in zip(sections, rigid_flags) if not rigid]
    rigid_drag = sum(s.viscous_damping * s.length for s, rigid in zip(sections, rigid_flags) if rigid)
    counts = discretisation.counts([s.length for s in meshed])
    element = [s.viscous_damping * s.length / n for s, n in zip(meshed, counts) for _ in range(n)]
    node = [0.0] * len(element)
    for e, drag in enumerate(element):
        if e > 0:
            node[e - 1] += drag / 2.0
        node[e] += drag / 2.0
    node[-1] += rigid_drag
    return node, element[0] / 2.0


def release_state(chain: Chain, torque: float) -> np.ndarray:
    """State of steady winding against a stuck bit at the moment its reaction reaches ``torque``.

    Every spring carries the same torque and the speeds fall linearly in compliance from
    the table (phi) to the stuck bit (0): the chain form of the paper's release from
    break-away (eq. 9). With relative dampers the spring part is reduced by the damper
    torque d_i (w_{i-1} - w_i) so the total reaction equals ``torque``; the table of a
    motor/PI drive starts at phi with its controller states holding the torque the string
    and the table damping take, T_m = torque + c_t phi
    (:func:`~stickslip.physics.control.holding_state`; a PI's integral z = T_m / k_i, and
    the table angle x_t = -z as in the folded form before controller states, so the
    angles are unchanged).
    """
    m = chain.size
    phi = chain.rotary_speed
    torque = abs(torque) * (-1.0 if phi < 0 else 1.0)  # wound up in the table's direction
    compliance = np.cumsum([1.0 / k for k in chain.stiffnesses])
    total = compliance[-1]
    speeds = phi * (1.0 - compliance / total)
    y = np.zeros(chain.state_size)
    shift = 1 if chain.top.is_dof else 0
    x_prev, w_prev = 0.0, phi
    if shift:
        y[m] = phi
        nz = chain.controller_size
        if nz:  # the controller already delivers the torque
            z = holding_state(chain.controller, torque + chain.top.damping * phi, torque)
            y[2 * m :] = z
            if chain.top.kind == "pi" and chain.top.ki:
                x_prev = y[0] = -z[0]
    for i, (k, d) in enumerate(zip(chain.stiffnesses, chain.spring_damping)):
        w = 0.0 if i == len(chain.stiffnesses) - 1 else speeds[i]
        x = x_prev - (torque - d * (w_prev - w)) / k
        y[i + shift], y[m + i + shift] = x, w
        x_prev, w_prev = x, w
    return y


def _add_springs(matrix: np.ndarray, values) -> np.ndarray:
    """``matrix`` plus the springs (or spring dampers) ``values`` of a chain fixed at the
    table: value i joins node i to node i - 1 (node 0 to the clamped table). In place."""
    for i, value in enumerate(values):
        matrix[i, i] += value
        if i > 0:
            matrix[i - 1, i - 1] += value
            matrix[i - 1, i] -= value
            matrix[i, i - 1] -= value
    return matrix
