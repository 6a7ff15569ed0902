"""Resource estimates and deadlines (issue #15 items 1 and 2): problems too large are
refused in one line before anything large is allocated, on purpose overridable; long runs
are announced and can be bounded; the stiff, lightly damped pendulum is O(1) a phase."""

import math
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import stickslip as ss
from stickslip.errors import DeadlineError, LongRunWarning, SolverError
from stickslip.models import build_model
from stickslip.models.resources import (
    Estimate,
    ResourceError,
    allow_large,
    chain_estimate,
    check,
    run_estimate,
)
from stickslip.solvers import closed_form
from stickslip.solvers.progress import deadline
from stickslip.systems.pendulum import Pendulum

SRC = Path(__file__).resolve().parents[2] / "src"
BASE = ss.load_case("tang2017")


def _cli(*args):
    import os

    env = {**os.environ, "PYTHONPATH": str(SRC)}
    return subprocess.run(
        [sys.executable, "-m", "stickslip", *args], capture_output=True, text=True, timeout=300, env=env
    )


@pytest.mark.parametrize(
    "changes, field",
    [
        ({"model": "lumped", "elements": 1_000_000_000}, "elements"),  # MemoryError for 7.28 TiB before
        ({"model": "lumped", "elements": 20_000}, "elements"),  # a dense 20 000 x 20 000 eigenproblem
        ({"model": "lumped", "duration": 1e9}, "duration"),
        ({"model": "distributed", "duration": 1e9}, "duration"),  # 2.32 TiB of records
        ({"duration": 1e308}, "duration"),  # the closed form ran on
    ],
)
def test_too_large_runs_are_refused_before_allocating(changes, field):
    model = build_model(BASE.replace(**changes))
    with pytest.raises(ResourceError, match="--allow-large") as info:
        model.simulate()
    assert info.value.field == field
    assert "limit" in str(info.value)


def test_lumped_modes_of_a_huge_chain_are_refused():
    with pytest.raises(ResourceError, match="eigenproblem"):
        build_model(BASE.replace(model="lumped", elements=20_000)).natural_frequencies(3)


def test_ordinary_runs_pass_and_estimates_are_of_the_right_order():
    for model in ("pendulum", "lumped", "distributed"):
        estimate = run_estimate(build_model(BASE.replace(model=model)))
        assert estimate.memory < 1e9 and estimate.seconds < 30.0  # each runs in about a second
    # measured (README, "Higher-fidelity models"): lumped 75 elements, 600 s: 2.2 s; within 10x
    lumped = run_estimate(build_model(BASE.replace(model="lumped", elements=75, duration=600.0)))
    assert 0.22 < lumped.seconds < 22.0
    # the undamped omega_n = 2e4 rad/s pendulum over 60 s took 381 971 phases (module doc)
    stiff = BASE.replace(stiffness=4e8 * BASE.equivalent_inertia, damping_ratio=0.0, damping_model="absolute")
    phases = 2e4 * 60.0 / math.pi
    assert run_estimate(build_model(stiff)).seconds == pytest.approx(phases * 1e-5, rel=0.01)


def test_allow_large_and_the_limits_settings(monkeypatch):
    big = Estimate("test", 1e15, 1.0, "a petabyte", "make it smaller", "x", 1)
    with pytest.raises(ResourceError, match="make it smaller"):
        check(big)
    with allow_large():
        assert check(big) is big
    monkeypatch.setenv("STICKSLIP_ALLOW_LARGE", "1")
    assert check(big) is big
    monkeypatch.delenv("STICKSLIP_ALLOW_LARGE")
    monkeypatch.setenv("STICKSLIP_MAX_MEMORY", "1000")
    with pytest.raises(ResourceError, match="STICKSLIP_MAX_MEMORY"):
        build_model(BASE.replace(model="lumped")).simulate()


def test_a_long_estimate_is_announced():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check(chain_estimate(2000, None, 1.0))
    assert any(issubclass(w.category, LongRunWarning) for w in caught)


def _search_notes(case, monkeypatch):
    """The LongRunWarnings of a critical WOB search of ``case``, stopped at its first probe."""
    from stickslip.models import regimes

    def first_probe(*args, **kwargs):
        raise RuntimeError("first probe")

    monkeypatch.setattr(regimes, "probe", first_probe)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with pytest.raises(RuntimeError, match="first probe"):
            regimes.wob_transitions(case)
    return [str(w.message) for w in caught if issubclass(w.category, LongRunWarning)]


def test_a_long_critical_search_is_announced_before_its_first_probe(monkeypatch):
    # each probe's own estimate is silenced inside it (quiet_physics), so the search
    # announces itself: 24 scan points + 3 x 10 bisections (rtol 2e-3), each probe's runs
    # 2 x 60 s on average; 401 nodes: ~20 s a probe by chain_estimate, ~1e3 s in all (> 30 s)
    case = ss.load_case("volve-f5-survey", ["model.kind=lumped", "model.elements=400"])
    notes = _search_notes(case, monkeypatch)
    assert len(notes) == 1, notes
    assert notes[0].startswith("critical WOB search: up to 54 probes, each about 401 nodes")
    assert "over 120 s" in notes[0] and "--max-time bounds it" in notes[0]
    # a short one says nothing: tang2017, 5 elements (~0.03 s a probe), and the 50-element
    # default (~0.4 s a probe: ~22 s in all; `critical tang2017 --model lumped` takes ~10 s)
    assert _search_notes(BASE.replace(model="lumped", elements=5), monkeypatch) == []
    assert _search_notes(BASE.replace(model="lumped"), monkeypatch) == []


def test_map_grid_product_is_checked_before_allocating():
    # each axis passed its 1e7 limit; the 1e10-point product asked numpy for 74.5 GiB
    with pytest.raises(ResourceError, match="points"):
        ss.sweep(BASE, "wob=1:2:100000", "rpm=1:2:100000")


def test_risk_size_is_checked():
    with pytest.raises(ResourceError, match="points"):
        ss.risk(BASE, ["mu_static=normal(0.8,0.05)"], samples=10_000_000, x="wob=1:2:10000")


def test_a_map_axis_the_model_ignores_is_refused():
    with pytest.raises(ss.InputError, match="ignores elements"):
        ss.sweep(BASE, "elements=10:20:3")


def test_stiff_light_damping_pendulum_is_constant_work_a_phase(monkeypatch):
    # omega_n = 5e4 rad/s, zeta = 1e-4: the bit speed's extrema were scanned one by one to
    # the envelope time (~omega_n T / pi of them: > 10 s for 60 s); three extrema decide
    p = Pendulum(1.0, 2.5e9, 2 * 1e-4 * math.sqrt(2.5e9), 10.0, 5000.0, 4900.0, "absolute")
    calls = []
    original = type(p.oscillator).speed_extremum_times

    def counted(self, *args, **kwargs):
        calls.append(args)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(type(p.oscillator), "speed_extremum_times", counted)
    solution = closed_form.simulate(p, 60.0)
    assert len(calls) <= 4 * len(solution.phases)


def test_closed_form_against_the_chain_solver_in_the_light_damping_corner():
    # the early "never stops again" proof (three extrema) against the independent exact chain
    # solver (solvers.events) on the same 1-DOF system: bit speeds agree to round-off
    import numpy as np

    for zeta, rpm in ((1e-3, 20.0), (1e-4, 60.0), (0.02, 5.0)):
        case = BASE.replace(damping_ratio=zeta, damping_model="absolute", rotary_speed=rpm * math.pi / 30.0)
        model = build_model(case.replace(model="pendulum"))
        exact = closed_form.simulate(case.pendulum(), 30.0)
        chained = model._simulate_chain(model.chain(), 30.0)
        t = np.linspace(0.0, 30.0, 3001)
        a, b = exact.sample(t)["bit_speed"], chained.sample(t)["bit_speed"]
        assert np.max(np.abs(a - b)) < 1e-6 * max(1.0, np.max(np.abs(a)))


def test_direct_closed_form_call_is_bounded():
    p = BASE.pendulum()
    with pytest.raises(SolverError, match="max_phases"):
        closed_form.simulate(p, 1e308, max_phases=1000)
    # the cycle repeats: the phases a run needs are known after one cycle, and a run that
    # needs more than max_phases is refused then (1e308 s ran 2 000 000 phases, ~10 s CPU)
    with pytest.raises(SolverError, match=r"repeats every 4\.316\d* s in 2 phases"):
        closed_form.simulate(p, 1e308)
    # 1e6 s (about 4.6e5 phases, under max_phases) runs until the deadline stops it
    with deadline(0.0), pytest.raises(DeadlineError, match="max-time"):
        closed_form.simulate(p, 1e6)


def test_cli_max_time_and_allow_large():
    done = _cli("run", "--model", "distributed", "--element-length", "1 cm", "--max-time", "1", "--quiet")
    assert done.returncode == 1 and "stopped after --max-time 1 s" in done.stderr
    assert "Traceback" not in done.stderr
    done = _cli("run", "--model", "lumped", "--elements", "1000000000")
    assert done.returncode == 2 and "--allow-large" in done.stderr and done.stderr.count("\n") == 1
    done = _cli("--allow-large", "run", "--duration", "5 s", "--json")
    assert done.returncode == 0, done.stderr
    done = _cli("run", "--max-time", "-3")
    assert done.returncode == 2 and "--max-time" in done.stderr


def test_many_distributed_sections_set_up_in_linear_work(monkeypatch):
    # 10 000 distributed sections ran for minutes past --max-time: the release profile read
    # the O(sections) time step once per section (quadratic, before the first deadline check)
    from stickslip import Section
    from stickslip.physics.friction.coulomb import CoulombLaw
    from stickslip.solvers.characteristics import WaveString
    from stickslip.solvers.events import BitFriction

    sections = tuple(Section(f"s{i}", 1.5, 0.127, 0.1086) for i in range(2000))
    ws = WaveString(sections, BitFriction(CoulombLaw(0.8, 0.5), 1e4), 10.0, 10.0)
    reads = []
    original = Section.wave_speed.fget
    monkeypatch.setattr(Section, "wave_speed", property(lambda s: reads.append(1) or original(s)))
    torque, speeds = ws.release_profile()
    assert len(speeds) == 2000 and speeds[0] == pytest.approx(10.0)
    assert len(reads) <= 10 * len(sections)  # was ~ sections^2 = 4e6


def test_a_1_mm_distributed_cell_is_estimated_and_announced():
    # ran for minutes with no estimate: 3e6 cells at dt = 3e-7 s over 60 s, about 1e14 cell steps
    model = build_model(BASE.replace(model="distributed", element_length=1e-3))
    estimate = run_estimate(model)
    assert estimate.seconds > 60.0 and "cells" in estimate.size
    with pytest.warns(LongRunWarning, match="--max-time bounds it"):
        check(estimate)


def test_an_eigenproblem_longer_than_the_deadline_is_refused_before_it_starts():
    # --max-time cannot interrupt one LAPACK call: the dense eigenproblem of 3000 elements
    # (~6000 states, estimated minutes) under a 5 s deadline is refused at once, not started
    model = build_model(BASE.replace(model="lumped", elements=3000))
    with deadline(5.0), pytest.raises(DeadlineError, match="cannot interrupt"):
        model.natural_frequencies(3)
    with deadline(1e6):  # within the deadline: the check passes (the estimate alone, no LAPACK here)
        assert check(chain_estimate(3000, None, 1.0)).uninterruptible > 60.0
    done = _cli("run", "--model", "lumped", "--elements", "3000", "--max-time", "5", "--quiet")
    assert done.returncode == 1 and "cannot interrupt" in done.stderr and done.stderr.count("\n") == 1


def _phases_and_estimate(sets, duration):
    case = ss.load_case("volve-f5-survey", ["model.kind=lumped", "operation.wob=140 kN", *sets])
    model = build_model(case)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = model.simulate(duration)
    return len(run.phases), run_estimate(model, duration)


STRIBECK_WALL = ["well.contact_static_friction=0.3", "well.contact_stribeck_speed=0.5 rad/s"]
# `critical volve-f5-survey --model lumped`'s own runs, counted (phases) and timed (CPU,
# time.process_time) run by run on main at d99bc9f: Coulomb wall (the shipped case,
# solvers.contact) 41 runs, 61 963 phases, 12.6 s CPU, 0.204 ms a phase on average (0.13-0.43
# ms on every run of 300 phases or more); Stribeck wall (solvers.contact_stribeck, mu_c,s 0.3,
# v_s 0.5 rad/s) 78 runs, 158 063 phases, 126.5 s CPU, 0.80 ms a phase (0.47-1.84 ms).
SEARCHES = [([], 61_963, 2.04e-4, 4.3e-4), (STRIBECK_WALL, 158_063, 8.0e-4, 1.84e-3)]


def _phases_and_estimate(sets, duration):
    case = ss.load_case("volve-f5-survey", ["model.kind=lumped", "operation.wob=140 kN", *sets])
    model = build_model(case)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = model.simulate(duration)
    return len(run.phases), run_estimate(model, duration)


@pytest.mark.parametrize(("sets", "_", "__", "per_phase"), SEARCHES)
def test_the_lumped_wall_estimate_covers_its_measured_phases(sets, _, __, per_phase):
    """The estimate of a many-contact lumped run is at least its measured phase count times
    the highest cost of a phase measured on that solver (SEARCHES; CPU per phase, not wall
    time: the count is the solver's own). 20 s at 140 kN on volve-f5-survey: stick-slip,
    over a hundred phases. The Stribeck wall's failed before STRIBECK_WALL_FACTOR (0.51 ms
    a phase estimated)."""
    phases, estimate = _phases_and_estimate(sets, 20.0)
    assert phases > 50  # a stick-slip run: phases to count
    assert estimate.seconds >= phases * per_phase


@pytest.mark.parametrize(("sets", "phases", "mean", "_"), SEARCHES)
def test_the_critical_search_estimate_is_within_2x_of_its_measured_phases(sets, phases, mean, _):
    """The announced search estimate (54 probes of 2 x 60 s, as `critical` says it) against
    the measured search's phases x their mean measured cost (SEARCHES): not below it (an
    estimate may be conservative, not optimistic) and within ~2x (2.5: the measured costs
    vary by 10-20 % between runs of the same search). Before: Coulomb 23.4 s (1.86x) and
    Stribeck 23.4 s, 5.4x below its 126 s."""
    from stickslip.models import regimes
    from stickslip.models.resources import search_estimate
    from stickslip.studies.sweeps import CRITICAL_RTOL

    case = ss.load_case("volve-f5-survey", ["model.kind=lumped", *sets])
    probes = len(regimes.scan_wobs(case, regimes.SCAN_POINTS)) + 3 * (math.ceil(math.log2(1 / CRITICAL_RTOL)) + 1)
    assert probes == 54
    typical = regimes.TYPICAL_PROBE_FACTOR * case.duration
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        estimate = search_estimate(run_estimate(build_model(case), typical), probes)
    assert phases * mean <= estimate.seconds <= 2.5 * phases * mean
