"""A PI drive's own integrator state makes a stuck bit's phase matrix carry a three-fold
zero eigenvalue (the bit's two zero rows and the conserved x_table + z); it is
diagonalisable, and the exact solver must run it (it raised 'defective' after the PI got
its own state). A truly defective matrix is still refused."""

import numpy as np
import pytest

from stickslip.config.casefile import load_case
from stickslip.errors import SolverError
from stickslip.models import bit_friction, build_model
from stickslip.solvers.linear import AffineFlow
from stickslip.testing.reference import integrate_chain

CASE = ["top.kind=pi", "top.inertia=500", "top.kp=3000", "top.ki=6000"]


def test_pi_pendulum_stick_phases_run_exactly():
    case = load_case("tang2017", CASE).replace(wob=200e3)
    model = build_model(case)
    run = model.simulate(20.0)
    sticks = [ph for ph in run.phases if ph.kind == "stick"]
    assert len(sticks) >= 3
    # against solve_ivp on the same chain and start (LSODA, rtol 1e-10): event times agree
    # to the reference's own event accuracy (~1e-7 s over these few cycles)
    chain = model.chain()
    reference = integrate_chain(chain, bit_friction(case), 20.0, run.phases[0].state, rtol=1e-10, atol=1e-10)
    stops = [ph.end for ph in run.phases if ph.kind == "slip" and ph.outcome == "stop"]
    breaks = [ph.end for ph in run.phases if ph.kind == "stick" and ph.outcome == "break-away"]
    np.testing.assert_allclose(reference.stop_times[: len(stops)], stops, atol=1e-5)
    np.testing.assert_allclose(reference.break_times[: len(breaks)], breaks, atol=1e-5)


def test_a_defective_matrix_is_still_refused():
    with pytest.raises(SolverError, match="defective"):
        AffineFlow(np.array([[0.0, 1.0], [0.0, 0.0]]), np.zeros(2))  # a Jordan block
