"""The lumped chain as a string model: sections cut into elements, or a chain given directly."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..config.well import drag_sections
from ..errors import InputError
from ..physics.bit import bit_end_inertia, check_bit_end
from ..systems.chain import Chain, Discretisation, chain_from_sections, viscous_node_damping
from .base import BaseModel, bit_friction, register_model, top_drive, top_impedance
from .resources import chain_estimate, check, check_run, lumped_nodes


class LumpedModel(BaseModel):
    """A chain of inertias and springs, from the sections or given directly.

    Damping of a chain built from sections: the case's bit or string damper
    (:mod:`stickslip.models.base`), plus along-string damping
    (:class:`~stickslip.config.parts.DampingSpec`): a dashpot beta k_i in parallel with
    every spring, beta = 2 zeta_s / omega_s (stiffness-proportional, so the undamped mode
    shapes stay modes and mode n gets zeta_s omega_n / omega_s more), and each section's
    viscous mud drag per metre lumped on the nodes
    (:func:`~stickslip.systems.chain.viscous_node_damping`). A chain given directly
    (``[chain]``) is used as given.

    The bit node: the rule the distributed model shares
    (:func:`~stickslip.physics.bit.bit_end_inertia`): a discretised BHA's bit node carries
    the bit body (``[bit] inertia``, else pi rho R_B^5) besides its half element, so the
    bit keeps a physical inertia as N -> inf; a rigid BHA's carries the BHA.
    """

    name = "lumped"

    def _undamped(self) -> tuple[list, list, float]:
        c = self.case
        if c.chain is not None:
            return list(c.chain.inertias), list(c.chain.stiffnesses), 0.0
        if c.string is None:
            raise InputError("model", "lumped", "[[sections]] or a [chain] table in the case file")
        check(chain_estimate(lumped_nodes(c), None, 1.0))  # the dense eigenproblem (models.resources)
        bit = bit_end_inertia(c.bha == "rigid", c.bit_radius, c.bit_inertia, c.bit_body_inertia)
        return chain_from_sections(c.string.sections, c.string.bha_flags, self._discretisation(), bit)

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
        top = top_drive(c, top_impedance(c), omega_1)
        if top.is_dof and table_share:
            top = dataclasses.replace(top, inertia=top.inertia + table_share, tuning="")
        if c.chain is not None:
            return Chain(
                c.chain.inertias, c.chain.stiffnesses, c.chain.spring_damping, c.chain.node_damping, top, c.rotary_speed
            )
        n = len(J)
        if c.damping_placement == "string":
            spring = [2.0 * c.zeta / omega_1 * k for k in K]
            node = [0.0] * n
        else:
            spring, node = [0.0] * n, [0.0] * (n - 1) + [c.damping]
        # along-string damping: stiffness-proportional dashpots beta k_i (zeta_n = beta omega_n / 2)
        beta = c.damping_spec.string_beta
        if beta:
            spring = [d + beta * k for d, k in zip(spring, K)]
        drag, table_drag = viscous_node_damping(drag_sections(c), c.string.bha_flags, self._discretisation())
        if any(drag):
            node = [a + v for a, v in zip(node, drag)]
            if top.is_dof:
                top = dataclasses.replace(top, damping=top.damping + table_drag, tuning="")
        return Chain(tuple(J), tuple(K), tuple(spring), tuple(node), top, c.rotary_speed)

    def simulate(self, duration: float | None = None):
        check_run(self, self._run_time(duration))
        from .contact import simulate_with_contact, wall_contact  # string-wall friction ([well])

        chain = self.chain()
        self.check_bit_end(chain)
        contact = wall_contact(self)
        if contact is not None:
            return simulate_with_contact(self, chain, contact, self._run_time(duration))
        return self._simulate_chain(chain, self._run_time(duration))

    def check_bit_end(self, chain: Chain | None = None) -> None:
        """Refuse a discretised BHA whose bit has no inertia of its own (``[bit] inertia = 0``
        and no ``model.bit_inertia``) under a law that weakens faster than the impedance of
        the string at the bit (:func:`~stickslip.physics.bit.check_bit_end`, the check the
        distributed model makes): the bit node's half element J_e / 2 is then all that holds
        it, and the bit's growth rate (slope - Z - c_b) / (J_e / 2) grows as fast as the
        chain's cut-off 2 sqrt(k_e / J_e) under refinement (their ratio is slope / Z - 1 at
        every N), so no N resolves it. The slope is taken at the case's WOB; c_b is the bit
        node's damping (bit damper, mud)."""
        c = self.case
        if c.chain is not None or c.string is None or c.bha == "rigid":
            return
        own = bit_end_inertia(False, c.bit_radius, c.bit_inertia, c.bit_body_inertia)
        if own > 0.0:
            return
        from ..solvers.characteristics import weakening_slope

        chain = self.chain() if chain is None else chain
        slope = bit_friction(c).normal_torque * float(np.max(weakening_slope(c.law)))
        field = "bit_body_inertia" if c.bit_body_inertia is not None else "bit_inertia"
        check_bit_end(own, slope, c.string.sections[-1].impedance, chain.node_damping[-1], field)

    def modal_damping(self, count: int = 5) -> np.ndarray:
        """Damping ratios of the damped chain's modes, table fixed
        (:meth:`~stickslip.systems.chain.Chain.modal_damping`)."""
        return self.chain().modal_damping(count)[1]

    def mode_shapes(self, count: int = 5):
        """Chain modes (table fixed, bit free) at the node depths, 0 at the table."""
        omegas, vectors = self.chain().natural_frequencies(count)
        depth = np.concatenate(([0.0], self.node_depths()))
        return omegas, [(depth, np.concatenate(([0.0], vectors[:, i]))) for i in range(len(omegas))]


register_model("lumped", LumpedModel)
