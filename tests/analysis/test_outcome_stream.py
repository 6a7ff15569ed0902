"""A run solved for its summary only (stickslip.analysis.outcome.streamed / SummaryStream):
the summary equals the full record's, the step data is released as the run goes, and
peak memory no longer grows with the duration.

The reference is the full-record summary of the same run (the same solver, every slip
step kept): the stream samples the same times of the same phases, so the summaries must be
equal field by field (no tolerance). The memory bound is the solver's own bookkeeping: a
run ten times longer may exceed the shorter only by its extra phases (a few numbers and one state
each, bounded per phase below) and 1 MB, where the full record grows ~14 kB per simulated
second (benchmarks/bench_nonlinear.py, growth table)."""

import tracemalloc
from dataclasses import dataclass

import numpy as np
import pytest

from stickslip.analysis.outcome import SummaryStream, streamed, summarise
from stickslip.config.casefile import load_case
from stickslip.errors import SolverError
from stickslip.models import build_model
from stickslip.solvers.events import ReleasedSamples

STRIBECK = ["friction.law=stribeck", "friction.reference_speed=2", "model.bha=rigid", "model.kind=lumped"]


def _model(n):
    return build_model(load_case("tang2017", [*STRIBECK, f"model.elements={n}"]))


def test_summary_only_equals_the_full_record_on_tang2017_stribeck():
    model = _model(50)
    full = model.summary(model.simulate(600.0))
    assert full.regime == "stick-slip" and full.recurrence is not None  # peaks were compared
    with streamed(model.first_period):
        run = model.simulate(600.0)
    assert model.summary(run) == full
    assert model.summary_only(600.0) == full
    # the stream did the work during the run: old step data released, peaks sampled on the fly
    released = [ph for ph in run.phases if isinstance(ph.dense, ReleasedSamples)]
    assert len(released) > 0.7 * sum(ph.kind == "slip" for ph in run.phases)
    assert len(run.stream.peaks) >= full.cycles - 3
    with pytest.raises(SolverError, match="summary only"):
        run.sample([released[0].start + 0.5 * released[0].duration])
    # the last phases keep their samples (the window's last chunk)
    last = run.phases[-1]
    assert np.isfinite(run.sample([0.5 * (last.start + last.end)])["bit_speed"]).all()


def _peak_memory(model, duration):
    """(peak traced bytes, summary, phases) of a run solved for its summary only."""
    tracemalloc.start()
    try:
        with streamed(model.first_period):
            run = model.simulate(duration)
        summary = model.summary(run)
        return tracemalloc.get_traced_memory()[1], summary, len(run.phases)
    finally:
        tracemalloc.stop()


def test_summary_only_memory_is_bounded_in_the_duration():
    # 150 s and 1500 s (the growth table's 600 / 6000 s cost ~50 s here under tracemalloc):
    # the same factor 10 in duration
    model = _model(10)
    model.summary_only(20.0)  # caches (eigen-decompositions, compiled loop) filled before tracing
    short, _s, phases_short = _peak_memory(model, 150.0)
    long, s_long, phases_long = _peak_memory(model, 1500.0)
    assert s_long.regime == "stick-slip"
    state = 2 * model.chain().size * 8  # one kept state per phase [bytes]
    per_phase = state + 1200  # + the phase record and its release marker (Python objects)
    assert long - short <= (phases_long - phases_short) * per_phase + 1e6
    # the full record of a 1500 s run keeps ~1.4e5 slip steps, ~20 MB: far above the bound
    assert long < 10e6


@dataclass
class _Phase:
    kind: str
    start: float
    end: float
    outcome: str


class _Growing:
    """A synthetic run revealed a phase at a time, as the solver builds one: stick pieces
    hold the bit at 0, slip pieces are sine bumps; ``sample`` refuses times after the
    phases so far (a stream must not look ahead)."""

    def __init__(self, pieces, duration):
        self.duration = duration
        self.all, t = [], 0.0
        while t < duration:
            for kind, length, peak in pieces:
                end = min(t + length, duration)
                outcome = ("break-away" if kind == "stick" else "stop") if end < duration else "horizon"
                self.all.append((_Phase(kind, t, end, outcome), peak))
                t = end
                if t >= duration:
                    break
        self.phases = []

    def sample(self, t):
        t = np.asarray(t, dtype=float)
        assert not self.phases or t.max(initial=0.0) <= self.phases[-1].end
        w = np.zeros(t.shape)
        for ph, peak in self.all:
            inside = (t >= ph.start) & (t <= ph.end)
            if ph.kind == "slip":
                w[inside] = peak * np.sin(np.pi * (t[inside] - ph.start) / (ph.end - ph.start))
        return {"bit_speed": w}


@pytest.mark.parametrize("micro", [1e-3, 0.05])
def test_stream_merges_sub_sticks_as_the_summary_does(micro):
    # stick, slip (peak 25), stick, a micro-slip shorter (1e-3 s) or longer (0.05 s) than
    # the merge gap (T_1/400 = 0.01 s), stick, slip (peak 6): the stream must pair the same
    # releases as stick_episodes does
    pieces = [("stick", 1.0, 0), ("slip", 2.0, 25.0), ("stick", 0.3, 0), ("slip", micro, 0.1)]
    pieces += [("stick", 0.2, 0), ("slip", 1.1, 6.0)]
    run = _Growing(pieces, 120.0)
    stream = SummaryStream(run, 4.0)
    for ph, _peak in run.all:
        run.phases.append(ph)
        stream.consume(run)
    run.stream = stream
    streamed_summary = summarise(run, 10.0, first_period=4.0)
    run.stream = None
    assert streamed_summary == summarise(run, 10.0, first_period=4.0)
    assert streamed_summary.regime == "stick-slip"
    assert len(stream.peaks) >= streamed_summary.cycles - 3


def test_distributed_run_solved_for_its_summary_only_keeps_a_bounded_rolling_record():
    """The distributed string (tang2017, rigid BHA, 200 kN, 50 m cells): solved for its
    summary only, the characteristics run keeps its recorded series in a rolling buffer
    released behind what the summary stream still needs; the summary equals the full
    record's field for field (the same records, interpolated between the same two
    points), the kept tail samples as the full record (bit speed exactly; the angles,
    integrated from the released span's carried integral, to round-off), earlier times are
    refused, and a run 4 times longer keeps no more than the stream's bound: the next window
    chunk (8192 grid steps of T_1 / 400), one compiled-loop call (4096 wave steps) and the
    phases not yet ended (two cycles)."""
    case = load_case("tang2017", ["model.kind=distributed", "model.bha=rigid", "operation.wob=200 kN"])
    case = case.replace(elements=None, element_length=50.0)
    model = build_model(case)
    full_run = model.simulate(600.0)
    full = model.summary(full_run)
    assert full.regime == "stick-slip" and full.recurrence is not None
    run, only = model.summarised_run(600.0)
    assert only == full
    assert run.released and run.time[0] > 0.5 * 600.0
    t = np.linspace(run.time[0], 600.0, 2001)
    kept, reference = run.sample(t), full_run.sample(t)
    np.testing.assert_array_equal(kept["bit_speed"], reference["bit_speed"])
    for key in ("bit_angle", "table_angle", "relative_angle"):
        np.testing.assert_allclose(kept[key], reference[key], rtol=1e-12, atol=1e-9)
    with pytest.raises(SolverError, match="summary only"):
        run.sample([run.time[0] - 1.0])
    long_run, long = model.summarised_run(2400.0)
    assert long.regime == "stick-slip" and long.period == pytest.approx(full.period, rel=2e-3)
    spacing = float(long_run.time[1] - long_run.time[0])
    span = 8192 * model.first_period / 400.0 + 4096 * model.wave_string().time_step + 2.0 * long.period
    assert long_run.time.size * spacing <= span
