"""Operating maps: the vectorised closed form against single runs, boundaries, axes, corners."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import stickslip as ss
from stickslip.analysis.pendulum import analyse
from stickslip.analysis.pendulum_map import critical_numbers
from stickslip.models import build_model
from stickslip.physics.critical import critical_friction_drop_number
from stickslip.solvers.closed_form import simulate
from stickslip.studies.parameters import apply_values, parameter
from stickslip.studies.sweeps import REGIMES, PointTask, evaluate_points, parse_axis, sweep
from stickslip.units import RPM

# corners on purpose (zero WOB, mu_k > mu_s, overdamped): their PhysicsWarnings are expected
pytestmark = pytest.mark.filterwarnings("ignore::stickslip.errors.PhysicsWarning")

# outcome.summarise samples the bit speed every T_1/400: near a smooth peak the sampled
# maximum sits below the exact one by at most (pi/400)^2/2 ~ 3.1e-5 of the amplitude.
SAMPLED_PEAK = 4e-5


def single_run(case):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ss.PhysicsWarning)
        model = build_model(case)
        return model.summary(model.simulate())


def assert_point_matches(ds_point, summary, rotary_speed, damped=True):
    """One map point against the summary of a single run of the same case.

    The map classifies by the two-start rule of `critical` (stickslip.models.regimes): a
    stick-slip cycle next to a linearly stable steady rotation is ``bistable``. With
    Coulomb friction (zero slope) the steady rotation of a damped string is stable (the
    linearised damping is the string's own, > 0), so a single run's ``stick-slip`` is the
    map's ``bistable`` there; ``damped`` False: an undamped string (marginal, not stable)."""
    assert int(ds_point["status"]) == 0
    expected = "bistable" if summary.regime == "stick-slip" and damped else summary.regime
    assert REGIMES[int(ds_point["regime"])] == expected
    assert bool(ds_point["stick_slip"]) == summary.stick_slip
    assert int(ds_point["cycles"]) == summary.cycles
    for name in ("period", "slip_duration", "stick_duration"):
        expected = getattr(summary, name)
        got = float(ds_point[name])
        if expected is None:
            assert math.isnan(got), name
        else:  # event times: exact solver (1e-14 s) vs bracketed Newton (~1e-15 relative)
            assert got == pytest.approx(expected, rel=1e-9, abs=1e-9), name
    assert float(ds_point["stick_fraction"]) == pytest.approx(summary.stick_fraction, abs=1e-9)
    swing = max(summary.max_bit_speed - summary.min_bit_speed, 1e-9)
    for name in ("max_bit_speed", "min_bit_speed", "peak_bit_speed"):
        got, expected = float(ds_point[name]), getattr(summary, name)
        # the map is exact; the single run samples: its maxima are low, its minima high
        assert abs(got - expected) <= SAMPLED_PEAK * swing + 1e-12 * abs(rotary_speed), name
    if summary.severity is not None and rotary_speed != 0.0:
        tolerance = SAMPLED_PEAK * swing / abs(rotary_speed)
        assert float(ds_point["severity"]) == pytest.approx(summary.severity, abs=tolerance)


def test_vectorised_map_matches_single_runs_point_for_point(tang):
    """The default map (Tang Table 1 string) at 60 random points vs build_model(...).simulate()."""
    ds = sweep(tang, "wob=50kN:250kN:41", "rpm=20:200:37")
    assert ds.attrs["method"].startswith("closed form")
    rng = np.random.default_rng(7)
    for i, j in zip(rng.integers(0, 41, 60), rng.integers(0, 37, 60)):
        point = ds.isel(wob=int(i), rpm=int(j))
        case = tang.replace(wob=float(point.wob), rotary_speed=float(point.rpm))
        assert_point_matches(point, single_run(case), case.rotary_speed)


def test_map_matches_the_exact_solver_cycle_of_issue_2(tang):
    """Stick-slip points carry #2's exact limit cycle: period and slip/stick times (analyse)."""
    ds = sweep(tang, "wob=130kN,160kN,180kN,240kN", "rpm=60,100,140")
    for point in (ds.isel(wob=i, rpm=j) for i in range(4) for j in range(3)):
        case = tang.replace(wob=float(point.wob), rotary_speed=float(point.rpm))
        summary = analyse(simulate(case.pendulum(), case.duration))
        assert bool(point.stick_slip) == summary.stick_slip
        if summary.stick_slip:
            assert float(point.period) == pytest.approx(summary.period, rel=1e-10)
            assert float(point.slip_duration) == pytest.approx(summary.slip_duration, rel=1e-10)
            assert float(point.stick_duration) == pytest.approx(summary.stick_duration, rel=1e-9)
            assert float(point.peak_bit_speed) == pytest.approx(summary.limit_cycle_max_bit_speed, rel=1e-12)


def test_boundary_is_the_exact_critical_wob(tang):
    """critical_wob per point equals Case.critical_wob() (same arithmetic), and the stick-slip
    region starts exactly there along every WOB line (Tang et al. 2017: 125.9 kN at 100 rpm)."""
    ds = sweep(tang, "wob=50kN:250kN:401", "rpm=40,100,160")
    for j, rpm in enumerate(ds.rpm.values):
        wc = tang.replace(rotary_speed=float(rpm)).critical_wob()
        column = ds.isel(rpm=j)
        assert np.all(column.critical_wob.values == wc)
        above = column.wob.values > wc * (1 + 1e-9)
        below = column.wob.values < wc * (1 - 1e-9)
        assert np.all(column.stick_slip.values[above] == 1)
        assert np.all(column.stick_slip.values[below] == 0)
    assert float(ds.critical_wob.sel(rpm=100 * RPM, method="nearest")[0]) == pytest.approx(125.9e3, abs=0.1e3)


@pytest.mark.parametrize(
    "spec, field",
    [
        ("length=1500:6000:10", "length"),
        ("damping_ratio=0.02:0.5:9", "damping_ratio"),
        ("rpm=30:180:6", "rotary_speed"),
        ("mu_kinetic=0.3:0.7:5", "mu_kinetic"),
    ],
)
def test_one_parameter_sweeps_agree_with_critical(tang, spec, field):
    """A 1-D sweep's critical WOB equals `critical` (Case.critical_wob) of each swept case."""
    ds = sweep(tang, spec)
    axis = parse_axis(spec)
    for value, wc in zip(axis.values, ds.critical_wob.values):
        case = apply_values(tang, {axis.name: float(value)})
        assert wc == pytest.approx(case.critical_wob(), rel=1e-14)


def test_deep_wells_are_worse(tang):
    """Critical WOB falls with depth for a fixed BHA: sqrt(K J) = sqrt(G I_p rho I_p / 3 + K J_BHA / 3)."""
    ds = sweep(tang, "length=1000:8000:15")
    wc = ds.critical_wob.values
    assert np.all(np.diff(wc) < 0)
    assert wc[0] > 1.3 * wc[-1]


def test_non_primitive_axis_combinations_match_per_point_cases(tang):
    """length x damping_ratio (one axis through the case, one direct) == cases built per point."""
    ds = sweep(tang, "length=2000:5000:4", "damping_ratio=0.05:0.2:4")
    for i in range(4):
        for j in range(4):
            point = ds.isel(length=i, damping_ratio=j)
            case = apply_values(tang, {"length": float(point.length), "damping_ratio": float(point.damping_ratio)})
            assert float(point.critical_wob) == pytest.approx(case.critical_wob(), rel=1e-13)
            assert_point_matches(point, single_run(case), case.rotary_speed)


_cases = st.fixed_dictionaries(
    {
        "wob": st.one_of(st.just(0.0), st.floats(1e3, 5e5)),
        "rpm": st.one_of(st.floats(-250, -1), st.floats(1, 400), st.just(0.0)),
        "zeta": st.one_of(st.just(0.0), st.floats(0.0, 0.95), st.floats(1.0, 3.0)),
        "mu_s": st.floats(0.3, 1.0),
        "mu_k": st.floats(0.1, 0.9),
        "model": st.sampled_from(["paper", "absolute", "relative"]),
        "duration": st.floats(8.0, 80.0),
    }
)


@settings(max_examples=60)
@given(_cases)
# friction rising with speed: the release has zero initial acceleration (found unseeded)
@example(
    p={
        "wob": 300247.0,
        "rpm": 1.9,
        "zeta": 0.8659363545773836,
        "mu_s": 0.375,
        "mu_k": 0.5,
        "model": "paper",
        "duration": 8.0,
    }
)
def test_kernel_equals_event_solver_on_random_pendulums(tang, p):
    """Hypothesis: the closed-form kernel vs one exact run per point, over reverse rotation,
    zero WOB, zero and very high rpm, undamped and overdamped strings (run by the solver)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ss.PhysicsWarning)
        base = tang.replace(damping_model=p["model"], duration=p["duration"])
    values = {
        "wob": np.array([p["wob"]]),
        "rpm": np.array([p["rpm"] * RPM]),
        "damping_ratio": np.array([p["zeta"]]),
        "mu_static": np.array([p["mu_s"]]),
        "mu_kinetic": np.array([p["mu_k"]]),
    }
    fast, _ = evaluate_points(PointTask(base, "pendulum", True, False), values)
    slow, _ = evaluate_points(PointTask(base, "pendulum", False, False), values)
    point = {k: v[0] for k, v in fast.items()}
    case = apply_values(base, {k: float(v[0]) for k, v in values.items()})
    assert int(slow["status"][0]) == 0
    # no steady rotation at phi = 0; a marginal one without damping: not bistable
    assert_point_matches(point, single_run(case), case.rotary_speed, damped=p["zeta"] > 0 and p["rpm"] != 0)
    assert float(point["critical_wob"]) == pytest.approx(case.critical_wob(), rel=1e-14)


def test_vectorised_critical_numbers_match_the_scalar_root():
    """Many distinct zeta (Monte Carlo) use a vectorised bisection; it equals Brent's root."""
    zeta = np.concatenate(([0.0, 1.0, 1.5], np.linspace(0.001, 0.99, 400)))
    fast = critical_numbers(zeta)
    slow = np.array([critical_friction_drop_number(float(z)) for z in zeta])
    finite = np.isfinite(slow)
    assert np.array_equal(np.isfinite(fast), finite)
    np.testing.assert_allclose(fast[finite], slow[finite], rtol=1e-11, atol=0)


def test_simulated_models_map_every_point_through_the_model_interface(tang):
    """A distributed-model map runs the model per point through the probe of `critical`
    (stickslip.models.regimes.probe: the same summary, the run lengthened while open)."""
    from stickslip.models.regimes import probe

    case = tang.replace(model="distributed", element_length=50.0)
    ds = sweep(case, "wob=120kN:480kN:3", "rpm=60,100")
    assert ds.attrs["method"].startswith("one simulation per point")
    assert np.all(ds.status.values == 0)
    point = ds.isel(wob=2, rpm=1)
    found = probe(case.replace(wob=float(point.wob), rotary_speed=float(point.rpm)))
    assert bool(point.stick_slip) == found.stick_slip
    assert float(point.severity) == found.summary.severity
    assert np.all(np.isnan(ds.critical_wob.values))  # not asked for: no bisection


def test_failed_points_are_kept_not_fatal(tang, monkeypatch):
    """A point whose run fails gets a status and a message; the other points complete."""
    from stickslip import models

    original = models.PendulumModel.simulate

    def flaky(self, duration=None):
        if self.case.wob > 150e3:
            raise ss.SolverError("synthetic failure for the test")
        return original(self, duration)

    monkeypatch.setattr(models.PendulumModel, "simulate", flaky)
    case = tang.replace(friction_law="stribeck", friction_decay=0.5, duration=12.0)
    ds = sweep(case, "wob=100kN,200kN", workers=1)  # in this process: the patch applies
    assert list(ds.status.values) == [0, 2]
    assert list(ds.stick_slip.values)[1] == -1
    assert "synthetic failure" in ds.attrs["failures"] and ds.attrs["failed_points"] == 1


def test_one_dimensional_and_integer_axes(tang):
    case = tang.replace(model="lumped")
    ds = sweep(case, "elements=2:6:3", y=None)
    assert list(ds.elements.values) == [2.0, 4.0, 6.0]
    assert ds.stick_slip.dims == ("elements",)


@pytest.mark.parametrize(
    "spec, expected",
    [
        ("wob=50kN:250kN:3", [50e3, 150e3, 250e3]),
        ("wob=50:250 kN:3", [50e3, 150e3, 250e3]),
        ("wob=10 klbf,20klbf", [44482.216152605, 88964.43230521]),
        ("rpm=60:120:2", [2 * math.pi, 4 * math.pi]),
        ("damping_ratio=0.01:1:3:log", [0.01, 0.1, 1.0]),
        ("depth=3000 m,9843 ft", [3000.0, 3000.1464]),
        ("sections.2.outer_diameter=6.5 in,7 in", [0.1651, 0.1778]),
    ],
)
def test_axis_syntax_with_units(spec, expected):
    np.testing.assert_allclose(parse_axis(spec).values, expected, rtol=1e-6)


@pytest.mark.parametrize(
    "spec, field",
    [
        ("wob", "--x"),
        ("torque=1:2:3", "--x"),
        ("wob=1:2", "--x"),
        ("wob=50kN:250kN:0", "--x"),
        ("wob=5 m:10 m:3", "--x wob"),
        ("wob=1,1", "--x"),
        ("damping_ratio=0:1:3:log", "--x"),
    ],
)
def test_bad_axes_name_the_field(spec, field):
    with pytest.raises(ss.InputError) as info:
        parse_axis(spec)
    assert info.value.field == field


def test_axis_values_outside_the_case_range_are_refused_before_work(tang):
    with pytest.raises(ss.InputError, match="wob"):
        sweep(tang, "wob=-10kN:100kN:3")
    with pytest.raises(ss.InputError, match="length"):
        sweep(tang, "length=100:4000:3")  # below the 200 m BHA
    with pytest.raises(ss.InputError, match="parameter name"):
        parameter("colour")


def test_simulated_map_boundary_lies_between_the_cells_it_separates(tang):
    """--critical on a simulated WOB map: one onset per value of the other axis, bisected
    between the map's own cells with the cells' rule (issue #10: the lumped boundary was
    drawn at 340-625 kN inside cells painted stick-slip from 175 kN). Every cell above the
    line has a stick-slip cycle, none below; the model's own `critical` (a scan of its own)
    finds the same onset to the bisection tolerance (2 x 0.2 %). Stiffness-proportional
    string damping keeps the higher modes damped, so the cycle is sustained (lossless
    below)."""
    from stickslip.models import bisect_critical_wob

    case = tang.replace(model="lumped", elements=4, damping_placement="string")
    ds = sweep(case, "wob=100kN:400kN:4", "rpm=60,120", critical=True)
    assert "per value of the other axis" in ds.attrs["method"]
    for j, rpm in enumerate(ds.rpm.values):
        column = ds.isel(rpm=j)
        onset = column.critical_wob.values
        assert np.all(onset == onset[0]) and 100e3 < onset[0] < 400e3
        assert np.all(column.stick_slip.values[column.wob.values >= onset[0]] == 1)
        assert np.all(column.stick_slip.values[column.wob.values < onset[0]] == 0)
        own = bisect_critical_wob(case.replace(rotary_speed=float(rpm)))
        assert onset[0] == pytest.approx(own, rel=4e-3)


def test_lossless_lumped_map_has_no_critical_wob(tang):
    """The lossless string (damper at the bit only, four elements): stick-slip is a chaotic
    transient that dies or never repeats at every WOB (issue #10), so the line's critical
    WOB is undefined (NaN), not a number."""
    case = tang.replace(model="lumped", elements=4, string_damping_ratio=0.0)
    ds = sweep(case, "wob=100kN:400kN:3", critical=True)
    assert np.all(ds.stick_slip.values == 0)
    assert "transient" in [REGIMES[int(r)] for r in ds.regime.values]
    assert np.all(np.isnan(ds.critical_wob.values))


def test_lumped_map_finds_a_bistable_band_and_draws_the_transitions_critical_reports():
    """A small tang2017 lumped map with a Stribeck bit (v_f = 2 rad/s; 4 elements, the
    damper along the string: 0.5 s a point). Each cell is probed from both starts (the run
    from release, the linearised steady rotation: stickslip.models.regimes.probe): above
    the cycle's onset the steady rotation is still stable at 80 rpm (bistable), at 60 rpm
    the Stribeck slope destabilises it above a Hopf WOB (stick-slip the only attractor).
    Every drawn boundary is a transition of stickslip.models.regimes.wob_transitions (the
    function `critical` reports them with) between two cells of different regimes, and
    the bistable -> stick-slip one brackets the WOB where the linearised steady rotation
    loses stability (an independent computation: eigenvalues, no simulation)."""
    import json

    from stickslip.models.regimes import wob_transitions
    from stickslip.plotting.maps import map_figures, transition_curves

    case = ss.load_case("tang2017").replace(model="lumped", elements=4, damping_placement="string")
    case = case.replace(friction_law="stribeck", friction_reference_speed=2.0)
    rtol = 0.02
    ds = sweep(case, "wob=50kN,100kN,200kN,300kN", "rpm=60,80", critical=True, critical_rtol=rtol, workers=1)
    regimes = [[REGIMES[int(r)] for r in ds.regime.values[:, j]] for j in range(2)]
    assert "bistable" in regimes[0] and "bistable" in regimes[1]
    assert "stick-slip" in regimes[0]  # 60 rpm: above the Hopf WOB
    rows = json.loads(ds.attrs["transitions"])
    assert {(r["below"], r["above"]) for r in rows} >= {("bistable", "stick-slip")}
    wobs = ds.wob.values
    for j, rpm in enumerate(ds.rpm.values):
        line = [r for r in rows if r["rpm"] == float(rpm)]
        assert line, rpm
        for r in line:
            assert r["low_N"] < r["wob_N"] <= r["low_N"] * (1 + rtol) / (1 - rtol) + 1e-9
            below_cells = wobs[wobs <= r["low_N"]]
            above_cells = wobs[wobs >= r["wob_N"]]
            if below_cells.size:  # between two cells painted differently
                lo, hi = np.flatnonzero(wobs == below_cells.max())[0], np.flatnonzero(wobs == above_cells.min())[0]
                assert regimes[j][lo] != regimes[j][hi]
        # the map's critical WOB is the line's onset transition
        cycle = ("stick-slip", "bistable")
        onset = [r for r in line if r["above"] in cycle and r["below"] not in cycle]
        assert float(ds.critical_wob.values[0, j]) == onset[0]["wob_N"]
    # `critical`'s own function, probing the 60 rpm cells afresh, finds the same transitions
    sixty = case.replace(rotary_speed=60 * RPM)
    own = wob_transitions(sixty, rtol=rtol, wobs=[25e3, *wobs])
    assert [(t.below, t.above, t.wob) for t in own.transitions] == [
        (r["below"], r["above"], r["wob_N"]) for r in rows if r["rpm"] == 60 * RPM
    ]
    # the Hopf WOB of the linearised steady rotation at 60 rpm, by bisection on its stability
    lo, hi = 100e3, 200e3
    stable = lambda w: build_model(sixty.replace(wob=w)).steady_rotation().stable  # noqa: E731
    assert stable(lo) and not stable(hi)
    while hi - lo > 1.0:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    hopf = [r for r in rows if r["rpm"] == 60 * RPM and (r["below"], r["above"]) == ("bistable", "stick-slip")]
    assert len(hopf) == 1 and hopf[0]["low_N"] - 1.0 <= lo and hi <= hopf[0]["wob_N"] + 1.0
    # the figure colours the bistable cells and draws each kind of transition once in its legend
    curves = transition_curves(ds, ("wob", "rpm"))
    assert {(c[0], c[1]) for c in curves} == {(r["below"], r["above"]) for r in rows}
    figure = map_figures(ds)["map_stick_slip"]
    labels = [text.get_text() for legend in figure.legends for text in legend.get_texts()]
    assert any(label.startswith("bistable") for label in labels)
    assert any(label.startswith("bistable → stick-slip") for label in labels)
    assert any(label.startswith("critical WOB") for label in labels)


@pytest.mark.parametrize("rtol", [0.0, -0.1, 1.0, math.nan])
def test_a_bad_critical_tolerance_is_refused_before_work(tang, rtol):
    with pytest.raises(ss.InputError) as info:
        sweep(tang.replace(model="lumped"), "wob=100kN,200kN", critical=True, critical_rtol=rtol)
    assert info.value.field == "critical_rtol"


def test_simulated_map_cells_are_the_full_record_probes(tang):
    """A lumped map's cells are probed with their runs solved for the summary only
    (stickslip.models.regimes.probe's default: memory bounded in the duration); every
    stored variable equals the probe of the same point on the full record (no tolerance:
    the same solver, the same samples). Stribeck bit, 10 elements, rigid BHA, 150 s."""
    from stickslip.models.regimes import probe

    case = tang.replace(
        model="lumped", bha="rigid", elements=10, friction_law="stribeck", friction_reference_speed=2.0, duration=150.0
    )
    ds = sweep(case, "wob=100kN,200kN", workers=1)
    assert np.all(ds.status.values == 0)
    for i, wob in enumerate(ds.wob.values):
        full = probe(case.replace(wob=float(wob)), summary_only=False)
        record = full.summary.to_dict()
        cell = ds.isel(wob=i)
        assert REGIMES[int(cell.regime)] == full.regime and int(cell.stick_slip) == int(full.stick_slip)
        assert int(cell.cycles) == full.summary.cycles
        for name in ("severity", "period", "slip_duration", "stick_duration", "stick_fraction"):
            expected = np.nan if record[name] is None else record[name]
            np.testing.assert_equal(float(cell[name]), expected)
        for name in ("max_bit_speed", "min_bit_speed", "peak_bit_speed", "speed_ratio"):
            np.testing.assert_equal(float(cell[name]), record[name])
