"""The one outcome definition (stickslip.analysis.outcome) on runs whose answer is known
by construction: piecewise bit-speed histories with exact stick phases, smooth (tanh-like)
histories, runs that end stuck or stop sticking. The reference values are the
construction's own numbers (period, stick time, release times), so each test can fail."""

from dataclasses import dataclass

import numpy as np
import pytest

from stickslip.analysis.outcome import REGIMES, STICK_SPEED_FRACTION, summarise


@dataclass
class Phase:
    kind: str
    start: float
    end: float
    outcome: str


class Synthetic:
    """A run from a list of (kind, length, peak) pieces repeated to ``duration``: stick
    pieces hold the bit at 0, slip pieces are a sine bump of the given peak [rad/s]."""

    def __init__(self, pieces, duration, tail=None, smooth=False, floor=0.0):
        self.duration = duration
        self.phases = []
        self._pieces = []
        t = 0.0
        while t < duration:
            for kind, length, peak in pieces:
                if tail is not None and t >= tail:
                    break
                end = min(t + length, duration)
                self._pieces.append((kind, t, t + length, peak))
                if not smooth:
                    outcome = ("break-away" if kind == "stick" else "stop") if end < duration else "horizon"
                    self.phases.append(Phase(kind, t, end, outcome))
                t = end
                if t >= duration:
                    break
            if tail is not None and t >= tail:
                self._pieces.append(("free", t, duration, 0.0))
                if not smooth:
                    self.phases.append(Phase("slip", t, duration, "horizon"))
                t = duration
        if smooth:
            self.phases = [Phase("smooth", 0.0, duration, "horizon")]
        self.floor = floor

    def sample(self, t):
        t = np.asarray(t, dtype=float)
        w = np.full(t.shape, 10.0)
        for kind, a, b, peak in self._pieces:
            inside = (t >= a) & (t <= b)
            if kind == "stick":
                w[inside] = self.floor
            elif kind == "slip":
                s = (t[inside] - a) / (b - a)
                w[inside] = self.floor + (peak - self.floor) * np.sin(np.pi * s)
        return {"bit_speed": w}


PHI = 10.0  # table speed [rad/s]


def test_sub_sticks_do_not_shorten_the_period():
    # one cycle: stick 1.0 s, slip 2.0 s (peak 25), sub-stick 0.4 s, slip 1.1 s (peak 6):
    # period 4.5 s; the mean break-away spacing would be 2.25 s
    pieces = [("stick", 1.0, 0), ("slip", 2.0, 25.0), ("stick", 0.4, 0), ("slip", 1.1, 6.0)]
    s = summarise(Synthetic(pieces, 90.0), PHI, first_period=4.0)
    assert s.regime == "stick-slip" and s.stick_slip
    assert s.recurrence == 2
    assert s.period == pytest.approx(4.5, abs=1e-9)
    assert s.stick_duration == pytest.approx(1.4, abs=1e-9)
    assert s.slip_duration + s.stick_duration == pytest.approx(s.period, abs=1e-12)
    assert s.stick_fraction == pytest.approx(1.4 / 4.5, abs=0.02)  # window not a whole number of cycles


def test_regularised_law_slowing_the_bit_below_five_percent_is_stick_slip():
    # a smooth law never holds the bit; it creeps at 1.4 % of table speed (the tanh run)
    pieces = [("stick", 1.5, 0), ("slip", 2.8, 27.0)]
    creep = Synthetic(pieces, 90.0, smooth=True, floor=0.014 * PHI)
    s = summarise(creep, PHI, first_period=4.0)
    assert s.regime == "stick-slip"
    assert s.period == pytest.approx(4.3, abs=2e-3)  # interpolated threshold crossings
    # its "stick" is the time below the threshold (5 % of 10 rad/s = 0.5 rad/s)
    assert s.stick_duration == pytest.approx(1.5 + 2.8 / np.pi * 2 * np.arcsin((0.5 - 0.14) / (27 - 0.14)), abs=3e-3)
    above = Synthetic(pieces, 90.0, smooth=True, floor=2 * STICK_SPEED_FRACTION * PHI)
    assert summarise(above, PHI, first_period=4.0).regime == "oscillating"


def test_one_slip_then_stuck_to_the_end_is_stuck():
    run = Synthetic([("slip", 40.0, 20.0), ("stick", 100.0, 0)], 60.0)
    run.phases[-1].outcome = "stuck"  # the solver proved it never breaks away
    s = summarise(run, PHI, first_period=4.0)
    assert s.regime == "stuck" and not s.stick_slip
    unproved = Synthetic([("slip", 20.0, 20.0), ("stick", 100.0, 0)], 60.0)
    assert summarise(unproved, PHI, first_period=4.0).regime == "stuck"  # held for the whole window


def test_sticking_that_dies_is_a_transient_with_its_lifetime():
    pieces = [("stick", 1.0, 0), ("slip", 3.0, 22.0)]
    run = Synthetic(pieces, 120.0, tail=80.0)  # sticks until 80 s, then runs free
    s = summarise(run, PHI, first_period=4.0)
    assert s.regime == "transient" and not s.stick_slip
    # sticking is resolved (stick phases): the last release is the last break-away (stick
    # 76..77 s); the dip of the last slip bump to 0 at 80 s is no stick
    assert s.lifetime == pytest.approx(77.0)
    early = Synthetic(pieces, 120.0, tail=20.0)  # died before the window: steady, lifetime kept
    s = summarise(early, PHI, first_period=4.0)
    assert s.regime in ("steady", "oscillating") and s.lifetime == pytest.approx(17.0)


def test_aperiodic_sticking_is_a_transient_not_a_regime():
    rng = np.random.default_rng(7)
    pieces = []
    for _ in range(40):
        pieces += [("stick", rng.uniform(0.3, 1.5), 0), ("slip", rng.uniform(2, 4), rng.uniform(15, 30))]
    s = summarise(Synthetic(pieces, 200.0), PHI, first_period=4.0)
    assert s.regime == "transient" and s.lifetime is None and s.period is None


def test_regime_codes_keep_their_old_positions():
    # map datasets store positions: the five old names keep theirs
    assert REGIMES[:5] == ("steady", "oscillating", "stick-slip", "stuck", "undetermined")
    assert {"bistable", "transient"} <= set(REGIMES)


def test_the_summary_samples_in_chunks_and_gets_the_one_grid_answer(monkeypatch):
    """The summary streams its samples a chunk at a time (bounded memory, issue #10): with
    chunks of 7 points (crossings and episodes straddling every chunk boundary) the summary
    of a smooth creeping run and of a sticking run equals the one-chunk summary exactly
    (the same grid values, the same linear crossings)."""
    import stickslip.analysis.outcome as outcome

    pieces = [("stick", 1.5, 0), ("slip", 2.8, 27.0)]
    runs = [Synthetic(pieces, 60.0, smooth=True, floor=0.014 * PHI), Synthetic(pieces, 60.0)]
    whole = [summarise(run, PHI, first_period=4.0) for run in runs]
    monkeypatch.setattr(outcome, "CHUNK", 7)
    assert [summarise(run, PHI, first_period=4.0) for run in runs] == whole
    assert whole[0].regime == whole[1].regime == "stick-slip"
