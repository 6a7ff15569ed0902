"""Progress as a plain callback: the engine reports increasing fractions, ending at 1, and
reporting changes no number (runs with and without a callback are identical)."""

import numpy as np
import pytest

from stickslip.config.casefile import load_case
from stickslip.models import bisect_critical_wob, build_model
from stickslip.solvers.progress import Monotone, Steps, as_callback, part, reporting
from stickslip.studies.sweeps import sweep


class Recorder:
    def __init__(self):
        self.calls = []

    def __call__(self, done, total):
        self.calls.append((float(done), float(total)))

    @property
    def fractions(self):
        return [d / t for d, t in self.calls]


def _increasing_to_one(recorder):
    fractions = recorder.fractions
    assert fractions, "never called"
    assert all(0.0 <= f <= 1.0 for f in fractions)
    assert all(b >= a for a, b in zip(fractions, fractions[1:])), fractions
    assert fractions[-1] == 1.0


def _same_run(a, b, duration):
    grid = np.linspace(0.0, duration, 501)
    sa, sb = a.sample(grid), b.sample(grid)
    for key in sa:
        np.testing.assert_array_equal(sa[key], sb[key])  # bit for bit: reporting only observes


def test_chain_run_reports_simulated_time():
    """simulate_chain, through a model run inside reporting(); the lumped Table 1 string."""
    model = build_model(load_case("tang2017", ["model.kind=lumped", "model.elements=5"]))
    recorder = Recorder()
    with reporting(recorder):
        run = model.simulate(30.0)
    _increasing_to_one(recorder)
    assert len(recorder.calls) >= 3 and all(t == 30.0 for _, t in recorder.calls)
    _same_run(run, model.simulate(30.0), 30.0)


def test_integrated_chain_run_reports():
    """A speed-dependent law: the single integrated phase reports its end."""
    model = build_model(load_case("tang2017", ["model.kind=lumped", "model.elements=3", "friction.law=stribeck"]))
    recorder = Recorder()
    with reporting(recorder):
        model.simulate(4.0)
    _increasing_to_one(recorder)


def test_wave_string_reports_steps():
    model = build_model(load_case("tang2017", ["model.kind=distributed"]))
    recorder = Recorder()
    run = model.wave_string().simulate(6.0, model.case.start, progress=recorder)
    _increasing_to_one(recorder)
    assert len(recorder.calls) >= 2
    _same_run(run, model.simulate(6.0), 6.0)


def test_bisection_reports_and_finds_the_same_wob():
    """A PI-driven pendulum has no closed form: each probe is a chain run."""
    case = load_case("tang2017", ["top.kind=pi", "top.inertia=500", "top.kp=3000", "top.ki=6000"])
    recorder = Recorder()
    found = bisect_critical_wob(case, duration=20.0, progress=recorder)
    _increasing_to_one(recorder)
    assert len(recorder.calls) > 10  # the probes and their runs
    assert found == bisect_critical_wob(case, duration=20.0)


def test_bisection_inside_a_lent_callback_reports():
    """A bisection started with no callback of its own (a model's ``critical_wob()``, as a
    refinement level of ``advise`` or ``compare --converge`` runs it) reports to the one an
    enclosing reporting() lends, probe by probe; it once hid it (a lent step nested in
    its steps lent None), and ``advise volve-f5-survey`` sat at 80 % for its whole
    distributed ladder."""
    case = load_case("tang2017", ["top.kind=pi", "top.inertia=500", "top.kp=3000", "top.ki=6000"])
    recorder = Recorder()
    with reporting(recorder):
        found = bisect_critical_wob(case, duration=20.0)
    _increasing_to_one(recorder)
    assert len(recorder.calls) > 10  # the probes and their runs
    assert found == bisect_critical_wob(case, duration=20.0)


def test_sweep_reports_points():
    recorder = Recorder()
    ds = sweep("tang2017", x="wob=50kN:250kN:5", chunk_size=2, progress=recorder)
    assert recorder.calls == [(0.0, 5.0), (2.0, 5.0), (4.0, 5.0), (5.0, 5.0)]
    quiet = sweep("tang2017", x="wob=50kN:250kN:5", chunk_size=2)
    np.testing.assert_array_equal(ds.critical_wob.values, quiet.critical_wob.values)


def test_helpers():
    recorder = Recorder()
    sub = part(recorder, 0.5, 1.0)
    sub(1, 2)
    sub(0, 2)  # a step back is not passed on
    sub(2, 2)
    assert recorder.calls == [(0.75, 1.0), (1.0, 1.0)]
    assert part(None, 0, 1) is None and as_callback(False, "x") is None and as_callback(None, "x") is None
    assert as_callback(recorder, "x") is recorder and callable(as_callback(True, "x"))
    with pytest.raises(Exception, match="progress"):
        as_callback(3, "x")
    monotone, recorder = None, Recorder()
    monotone = Monotone(recorder)
    monotone(1, 4)
    monotone(1, 8)  # the estimated total grew: no step back
    monotone(6, 8)
    assert recorder.fractions == [0.25, 0.75]
    recorder = Recorder()
    with Steps(recorder, 4) as steps:
        for _ in range(2):
            with steps.next():
                pass
        steps.expect(1)
        with steps.next():
            pass
    assert recorder.fractions == [1.0]  # steps report only what their runs report, and the end
