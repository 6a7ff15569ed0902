"""Issue #10 acceptance: the lumped chain (N -> inf) and the distributed string (dx -> 0)
agree on tang2017 with along-string damping, each converged by its own ladder
(studies.convergence), to within the errors the ladders state.

References: the two models are independent discretisations of the same continuous string
(an event-driven chain of inertias and springs; the method of characteristics on the wave
equation), so each one's converged value is an independent estimate of the limit and the
gap between them must be covered by the sum of their stated errors (discretisation +
bisection). Case: tang2017 (Tang et al. 2017, Table 1) with the default along-string damping
(``[damping] string_ratio`` 0.05 at 100 rad/s, mode 1 at the paper's zeta at the bit), the
configuration under which issue #10 measured a sustained cycle at 160 kN (period-2,
intervals ~5.27 s, stick fraction ~0.27). Run lengths: 120 s (the outcome rule, analysis.outcome,
reports a period once the cycle has repeated in the window: the last 60 s).
"""

from __future__ import annotations

import numpy as np
import pytest

from stickslip.config.casefile import load_case
from stickslip.errors import InputError, quiet_physics
from stickslip.models import build_model
from stickslip.studies.convergence import converge, critical_quantity, run_quantities

QUANTITIES = ("period", "stick_fraction", "peak_bit_speed")


@pytest.fixture(scope="module")
def tang():
    return load_case("tang2017")


def _agree(lumped, distributed, names):
    for name in names:
        a, b = lumped[name], distributed[name]
        assert a.converged and b.converged, name
        assert a.value is not None and b.value is not None, name
        # each ladder's error bounds its own distance to the limit: the gap is within the sum
        assert abs(a.value - b.value) <= a.error + b.error, (name, a, b)


def test_rigid_bha_cycle_agrees_between_lumped_and_distributed(tang):
    """Rigid BHA (lumped on the bit), Coulomb, 160 kN: the lumped ladder 50 -> 100 -> ...
    elements and the distributed 10 m -> 5 m -> ... cells both converge to 1 % and agree on
    the cycle's period, stick fraction and peak bit speed (measured: lumped 100 elements
    10.5341 s / 0.27311 / 26.764 rad/s, distributed 5 m 10.5349 s / 0.27352 / 26.763 rad/s)."""
    case = tang.replace(bha="rigid", duration=120.0)
    lumped = converge(case.replace(model="lumped"), run_quantities, start=50, max_levels=3)
    distributed = converge(case.replace(model="distributed"), run_quantities, max_levels=3)
    assert lumped.converged and distributed.converged
    _agree(lumped, distributed, QUANTITIES)
    # the cycle issue #10 measured independently: period-2 of ~5.27 s intervals
    assert lumped["period"].value == pytest.approx(2 * 5.27, rel=0.01)


def test_rigid_bha_critical_wob_agrees_between_lumped_and_distributed(tang):
    """Rigid BHA, Coulomb, 100 rpm: the critical WOB of the lumped ladder (50 -> 100
    elements) and of the distributed one (20 m -> 10 m cells) agree within their stated
    errors (measured: lumped 154.09 / 153.86 kN, distributed 154.33 / 154.09 kN, bisection
    tolerance 0.2 %), near the first-mode pendulum's onset (issue #10: 155-160 kN)."""
    case = tang.replace(bha="rigid")
    lumped = converge(case.replace(model="lumped"), critical_quantity, start=50, max_levels=2)
    distributed = converge(case.replace(model="distributed"), critical_quantity, start=140, max_levels=2)
    _agree(lumped, distributed, ("critical_wob",))
    assert lumped["onset"].value == distributed["onset"].value == 1.0
    assert 150e3 < lumped["critical_wob"].value < 160e3


def test_discretised_bha_stribeck_cycle_agrees_between_lumped_and_distributed(tang):
    """Discretised BHA with the bit body (physics.bit: pi rho R_B^5 = 0.362 kg m^2), Stribeck
    (v_f = 1 rad/s, slope 4320 N m s/rad at 200 kN against the collars' impedance
    1801 N m s/rad): well-posed, so both refinements converge, to the same period-1 cycle
    (measured: lumped 200 / 400 elements 5.4729 / 5.4700 s, stick fraction 0.3355 / 0.3360,
    peak 28.451 / 28.429 rad/s; distributed 10 / 5 m 5.4680 / 5.4680 s, 0.3366 / 0.3364,
    28.428 / 28.417 rad/s). Coarser grids (lumped <= 100 elements, <= 7 in the BHA;
    distributed 20 m) settle on a period-doubled cycle, so the ladders start where the cycle
    is resolved (a ladder started coarser would report the period as not converged)."""
    case = tang.replace(friction_law="stribeck", wob=200e3, duration=120.0)
    lumped = converge(case.replace(model="lumped"), run_quantities, start=200, max_levels=2)
    distributed = converge(case.replace(model="distributed"), run_quantities, max_levels=2)
    _agree(lumped, distributed, QUANTITIES)
    assert lumped["period"].value == pytest.approx(5.47, rel=0.01)


def _with_spacing(case):
    """run_quantities plus the median time between break-aways [s] of the whole run."""
    model = build_model(case)
    run = model.simulate()
    summary = model.summary(run)
    starts = [p.end for p in run.phases if p.kind == "stick"]
    spacing = float(np.median(np.diff(starts))) if len(starts) >= 3 else None
    return {name: getattr(summary, name) for name in QUANTITIES} | {"spacing": spacing}


def test_stribeck_grid_chatter_cannot_be_produced_silently(tang):
    """The grid-chatter class of issue #10 (tang2017, 160 kN, Stribeck, discretised BHA: on
    main before the bit body, lumped N = 10/25/50 gave 'periods' 0.31/0.39/0.33 s and the
    distributed one fell from 0.093 to 0.030 s with the cell). Now: (1) a massless bit
    (``[bit] inertia = 0``) is refused by both models, naming the field; (2) with the bit
    body every level of both ladders sticks at the torsional cycle's time scale (median
    break-away spacing measured 5.21-5.24 s lumped 50-200 elements, 4.98-5.16 s distributed
    10-5 m; not the grid's fractions of a second), and no level reports a chatter period:
    at 160 kN this law's stick-slip is chaotic in both models (stick durations vary from
    cycle to cycle, rigid BHA too), so the cycle never repeats and the period is undefined
    (None) -- a ladder that found one would have to agree with the other model's."""
    case = tang.replace(friction_law="stribeck", duration=60.0)
    for model in ("lumped", "distributed"):
        with pytest.raises(InputError, match="bit_body_inertia|bit_inertia") as refused:
            with quiet_physics():
                build_model(case.replace(model=model, bit_body_inertia=0.0, elements=50)).simulate(1.0)
        assert "ill-posed" in str(refused.value) and "[bit] inertia" in str(refused.value)
    lumped = converge(case.replace(model="lumped"), _with_spacing, start=50, max_levels=3)
    distributed = converge(case.replace(model="distributed"), _with_spacing, max_levels=2)
    for result in (lumped, distributed):
        for level in result.levels:
            assert level.values["spacing"] is not None and level.values["spacing"] > 2.0, level
            assert level.values["period"] is None or level.values["period"] > 2.0, level
    if lumped["period"].value is not None or distributed["period"].value is not None:
        _agree(lumped, distributed, ("period",))
