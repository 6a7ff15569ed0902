"""Issue #10 acceptance on the real string: Volve 15/9-F-5, 8.5-in section (``volve-f5``).

Contains data from the Volve field, courtesy of Equinor and the Volve licence partners.

The lumped chain (N -> inf) and the distributed string (dx -> 0), each converged by its own
ladder (:func:`stickslip.studies.convergence.converge`, tolerance 1 %), agree on the
stick-slip cycle's period (the cycle's own recurrence, analysis.outcome), stick fraction and
peak bit speed, and on the critical WOB, to within the sum of the errors the two ladders
state. References: the two models are independent discretisations of the same continuous
string (an event-driven chain of inertias and springs; the method of characteristics on the
wave equation), so each converged value is an independent estimate of the limit and the gap
between them must be covered by the sum of their stated errors (discretisation + bisection);
no value here is typed in, each model's is checked against the other's.

Operating point of the cycle tests: 300 kN, 100 rpm (2.3 x the critical WOB, ~131 kN). Measured
(120 s runs): at 300 kN both BHA options give a period-1 cycle (6.23-6.28 s, stick fraction
0.60-0.62) at every rung of both ladders. At 200 kN (the point first suggested) the sticking
is sustained but aperiodic in both models (break-away intervals 4.5-5.5 s that do not repeat
within 8 releases, lumped 100/200 elements and distributed 5/2.5 m cells alike), and 250 kN
is period-1 in the lumped chain but period-2/aperiodic in the distributed string at 5 m
cells, so neither can be a convergence test of a cycle. The distributed ladder of the
default discretised BHA starts at 626 cells (5 m): at 313 (10 m) the string settles on a
period-2 cycle (12.62 s) where the finer grids give period 1, i.e. 10 m cells do not resolve
the 102 m BHA's dynamics here; with a rigid BHA 10 m cells already resolve it.

The full critical-WOB ladder (``stickslip advise volve-f5``, ~90 s CPU) is marked
``acceptance``: deselected by default (pyproject addopts), run by ``make acceptance``.
"""

from __future__ import annotations

import pytest

from stickslip.analysis.outcome import STICK_SLIP_REGIMES
from stickslip.config.casefile import load_case
from stickslip.errors import quiet_physics
from stickslip.models import build_model
from stickslip.models.regimes import probe
from stickslip.studies.advice import AGREES, REFERENCE, advise
from stickslip.studies.convergence import converge, critical_quantity

QUANTITIES = ("period", "stick_fraction", "peak_bit_speed")
#: well inside stick-slip (critical WOB ~131 kN at 100 rpm): a robust period-1 cycle (module doc)
CYCLE_WOB = 300e3
#: run length [s]: ~19 cycles of ~6.3 s; the outcome window (last 60 s) holds ~9
DURATION = 120.0


@pytest.fixture(scope="module")
def volve():
    return load_case("volve-f5")


def _cycle(case):
    """The run summary's cycle quantities plus its recurrence (releases per cycle)."""
    model = build_model(case)
    only = getattr(model, "summary_only", None)
    summary = only() if only is not None else model.summary(model.simulate())
    assert summary.regime == "stick-slip", (case.model, case.elements, summary.regime)
    return {name: getattr(summary, name) for name in QUANTITIES} | {"recurrence": summary.recurrence}


def _agree(lumped, distributed, names):
    for name in names:
        a, b = lumped[name], distributed[name]
        assert a.converged and b.converged, (name, a, b)
        assert a.value is not None and b.value is not None, name
        # each ladder's error bounds its own distance to the limit: the gap is within the sum
        assert abs(a.value - b.value) <= a.error + b.error, (name, a, b)


@pytest.mark.parametrize(
    ("bha", "lumped_start", "distributed_start"),
    [
        # the case as shipped: discretised BHA with the bit body (0.172 kg m^2);
        # measured: lumped 100/200 elements 6.2698/6.2682 s, 0.6169/0.6173, 31.748/31.910 rad/s;
        # distributed 626/1252 cells 6.2848/6.2693 s, 0.6233/0.6177, 31.865/31.913 rad/s
        ("discretised", 100, 626),
        # rigid BHA (lumped on the bit); measured: lumped 50/100 elements 6.2373/6.2332 s,
        # 0.6056/0.6039, 31.699/31.946 rad/s; distributed 313/626 cells 6.2308/6.2309 s,
        # 0.6030/0.6031, 32.045/32.015 rad/s
        ("rigid", 50, 313),
    ],
)
def test_volve_cycle_agrees_between_lumped_and_distributed(volve, bha, lumped_start, distributed_start):
    """300 kN, 100 rpm, Coulomb: both ladders converge to 1 % on a period-1 cycle and agree
    on its period, stick fraction and peak bit speed within the sum of their errors; the
    lumped finest rung's cycle, shot on the return map (models.regimes.probe), is a stable
    fixed point with the same period."""
    case = volve.replace(wob=CYCLE_WOB, duration=DURATION)
    if bha == "rigid":
        case = case.replace(bha="rigid")
    lumped = converge(case.replace(model="lumped"), _cycle, start=lumped_start, max_levels=3)
    distributed = converge(case.replace(model="distributed"), _cycle, start=distributed_start, max_levels=3)
    assert lumped.converged and distributed.converged, (lumped.reason, distributed.reason)
    _agree(lumped, distributed, QUANTITIES)
    assert lumped["recurrence"].value == distributed["recurrence"].value == 1.0
    finest = lumped.levels[-1].elements
    with quiet_physics():
        shot = probe(case.replace(model="lumped", elements=finest, element_length=None))
    # bistable: the cycle coexists with the (Coulomb: linearly stable) steady rotation
    assert shot.regime in STICK_SLIP_REGIMES and shot.cycle is not None, shot.regime
    assert shot.cycle.method == "shooting" and shot.cycle.converged and shot.cycle.stable, shot.cycle
    # the shot fixed point against the run's last block: within the run ladder's own error
    assert abs(shot.cycle.period - lumped["period"].value) <= lumped["period"].error, (shot.cycle, lumped["period"])


@pytest.mark.acceptance
def test_volve_advise_ladder_lumped_agrees_with_distributed(volve):
    """``stickslip advise volve-f5`` (100 rpm, tolerance 1 %, the whole ladder; ~90 s CPU):
    the converged distributed string is the reference, the converged lumped chain agrees
    with it within the sum of the two stated errors (measured on main at a19495f: distributed
    131.02 +- 1.1 kN at 626 cells, lumped 130.58 +- 0.70 kN at 100 elements), and every
    pendulum rule either agrees or is said not to apply, with the reason."""
    with quiet_physics():
        advice = advise(volve)
    rows = {a.label: a for a in advice.answers}
    distributed, lumped = rows["distributed"], rows["lumped"]
    assert advice.reference == "distributed", advice
    assert distributed.status == REFERENCE and distributed.converged, distributed
    assert lumped.status == AGREES and lumped.converged, lumped
    assert abs(lumped.critical_wob - distributed.critical_wob) <= lumped.error + distributed.error
    for row in advice.answers:
        assert row.status in (REFERENCE, AGREES) or row.why, row
    # the operating WOB of the case (100 kN) is below the safe WOB: no stick-slip expected there
    assert advice.wob < distributed.critical_wob - distributed.error


@pytest.mark.acceptance
def test_volve_rigid_bha_critical_wob_agrees_between_lumped_and_distributed(volve):
    """Rigid BHA, 100 rpm, Coulomb: the lumped critical-WOB ladder (50 -> 100 -> ...
    elements) and the distributed one (313 -> 626 -> ... cells) converge to 1 % and agree
    within the sum of their errors (discretisation + bisection 0.2 %). Measured: lumped
    129.27 / 129.40 / 129.60 kN at N = 50 / 100 / 200, distributed 130.37 / 129.61 kN at
    10 / 5 m. Before the shot cycle's multiplier was measured by power iteration
    (analysis.cycle) the lumped N = 100 / 200 rungs gave 143.47 / 142.37 kN: the stable
    period-1 cycles of 129-143 kN (|lambda| ~ 0.8) were called unstable and the probe
    called them transient; this test is the guard against that class of disagreement."""
    case = volve.replace(bha="rigid")
    lumped = converge(case.replace(model="lumped"), critical_quantity, start=50, max_levels=3)
    distributed = converge(case.replace(model="distributed"), critical_quantity, start=313, max_levels=3)
    _agree(lumped, distributed, ("critical_wob",))
    assert lumped["onset"].value == distributed["onset"].value == 1.0
