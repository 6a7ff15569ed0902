"""Measured-record analysis on synthetic records whose answers are known in closed form."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.analysis.records import RPM, RecordAnalyser, Thresholds, analyse_record, check_time, hampel
from stickslip.errors import InputError

PERIOD, STICK, AMPLITUDE, RATE = 1.0, 0.3, 20.0, 1000.0
SLIP = PERIOD - STICK


def stick_slip(duration=30.0, phase=0.1, rate=RATE):
    """Stuck (0) for STICK s, then a half sine of AMPLITUDE [rad/s] for SLIP s, repeated;
    the record starts ``phase`` s into a slip."""
    t = np.arange(0.0, duration, 1.0 / rate)
    tau = np.mod(t + phase, PERIOD)
    w = np.where(tau < SLIP, AMPLITUDE * np.sin(np.pi * np.minimum(tau, SLIP) / SLIP), 0.0)
    return t, w


def expected_stuck_duration(th=None):
    """Closed form: from the half sine's fall through stick_below to its rise through slip_above."""
    th = th or Thresholds()
    fall = SLIP / math.pi * math.asin(th.stick_below / AMPLITUDE)
    rise = SLIP / math.pi * math.asin(th.slip_above / AMPLITUDE)
    return STICK + fall + rise


def test_stick_intervals_fraction_and_onsets_match_the_closed_form():
    t, w = stick_slip()
    result = analyse_record(t, w)
    # 30 s from 0.1 s into a slip: a stick starts in every one of the 30 periods
    assert result.onsets == 30
    assert not any(result.censored)
    # each interval runs from the first sample below stick_below to the first above
    # slip_above: the closed form within one sample (1 ms) of quantisation
    durations = np.array([i.duration for i in result.stick_intervals])
    assert np.allclose(durations, expected_stuck_duration(), atol=1.0 / RATE)
    assert result.stick_durations["count"] == 30
    assert result.stick_fraction == pytest.approx(30 * expected_stuck_duration() / 30.0, abs=30 / RATE / 30.0)


def test_periods_agree_with_the_true_period():
    t, w = stick_slip()
    periods = analyse_record(t, w).periods
    # autocorrelation and crossings resolve the sample spacing (1 ms) and better
    assert periods.autocorrelation == pytest.approx(PERIOD, abs=1e-3)
    assert periods.crossings == pytest.approx(PERIOD, abs=1e-3)
    # Welch: 4096-sample segments give 0.244 Hz bins at a 1 Hz fundamental; the
    # Gaussian-peak interpolation of a Hann window is good to a few % of the frequency there
    assert periods.welch == pytest.approx(PERIOD, rel=0.03)
    assert periods.agree


def test_ssi_and_peak_ratio_match_the_closed_form():
    t, w = stick_slip(duration=30.0, phase=0.0)
    result = analyse_record(t, w, window=10.0)
    # mean of the half-sine cycle: A (2/pi) SLIP / PERIOD; SSI = (A - 0) / (2 mean)
    mean = AMPLITUDE * 2.0 / math.pi * SLIP / PERIOD
    for row in result.windows:  # whole periods per window: sampling error ~1e-4
        assert row["ssi"] == pytest.approx(AMPLITUDE / (2.0 * mean), rel=1e-3)
        assert row["peak_mean_ratio"] == pytest.approx(AMPLITUDE / mean, rel=1e-3)
        assert row["stick_fraction"] == pytest.approx(expected_stuck_duration(), abs=0.01)
    assert result.ssi == pytest.approx(AMPLITUDE / (2.0 * mean), rel=1e-3)


def test_hysteresis_keeps_noise_at_standstill_from_making_onsets():
    t, w = stick_slip()
    noisy = w + np.random.default_rng(1).normal(0.0, 0.05, w.size)  # 0.5 rpm noise
    assert analyse_record(t, noisy).onsets == 30
    # without a band (thresholds 0.05 / 0.06 rad/s) the same noise makes many false onsets
    assert analyse_record(t, noisy, thresholds=Thresholds(0.05, 0.06)).onsets > 100


@settings(max_examples=12)
@given(st.integers(min_value=2, max_value=40000), st.floats(min_value=0.0, max_value=0.99))
def test_chunking_does_not_change_the_answer(chunk, phase):
    t, w = stick_slip(duration=12.0, phase=phase, rate=200.0)
    whole = analyse_record(t, w, chunk=10**7)
    parts = analyse_record(t, w, chunk=chunk)
    assert parts.onsets == whole.onsets
    assert parts.stick_intervals == whole.stick_intervals
    assert parts.windows == whole.windows
    assert parts.periods == whole.periods


def test_spikes_are_found_replaced_when_asked_and_clustered_into_dropouts():
    t, w = stick_slip()
    top = 10.0 + 0.5 * np.sin(2 * np.pi * t)
    spikes = [2000, 7000, 12000, 20000, 20040, 20080, 20120]  # the last four within 0.1 s
    for i in spikes:
        top[i : i + 5] -= 30.0
    result = analyse_record(t, w, top_speed=top, despike=("top_speed",))
    quality = result.channels["top_speed"]
    assert quality.spikes == len(spikes)
    assert quality.replaced_samples == 5 * len(spikes)
    assert len(quality.dropout_intervals) == 1
    assert quality.dropout_intervals[0].start == pytest.approx(t[20000])
    assert result.channels["bit_speed"].spikes == 0  # the stick-slip swing itself is no spike
    cleaned, mask = hampel(top)
    assert mask.sum() == 5 * len(spikes)
    assert np.max(np.abs(cleaned - (10.0 + 0.5 * np.sin(2 * np.pi * t)))) < 0.05


def test_gaps_irregular_sampling_and_missing_samples_are_reported():
    t, w = stick_slip()
    keep = np.ones(t.size, bool)
    keep[5000:5100] = False  # a 0.1 s gap
    t, w = t[keep], w[keep].copy()
    w[9000:9010] = np.nan
    result = analyse_record(t, w)
    assert [(g.start, g.end) for g in result.gaps] == [(pytest.approx(4.999), pytest.approx(5.1))]
    assert result.irregular_intervals == 1
    assert result.channels["bit_speed"].nonfinite_samples == 10
    assert len(result.channels["bit_speed"].nonfinite_runs) == 1
    assert any("uniform grid" in note for note in result.notes)


def test_a_record_that_never_sticks_is_analysed_and_not_stick_slip():
    t = np.arange(0.0, 20.0, 1e-3)
    result = analyse_record(t, 10.0 + np.sin(2 * np.pi * 0.5 * t))
    assert not result.stick_slip and result.stick_fraction == 0.0
    assert result.periods.autocorrelation == pytest.approx(2.0, abs=2e-3)


def test_bad_records_are_refused():
    with pytest.raises(InputError, match="non-empty"):
        check_time([])
    with pytest.raises(InputError, match="strictly increasing"):
        check_time([0.0, 1.0, 0.5])
    with pytest.raises(InputError, match="strictly increasing"):
        check_time([0.0, 1.0, 1.0])
    with pytest.raises(InputError, match="finite"):
        check_time([0.0, np.nan, 2.0])
    t, w = stick_slip(duration=1.2, phase=0.1)  # one stick onset: no full cycle
    with pytest.raises(InputError, match="at least one full stick-slip cycle"):
        analyse_record(t, w)
    with pytest.raises(InputError, match="slip_above"):
        Thresholds(5 * RPM, 2 * RPM)
    analyser = RecordAnalyser()
    analyser.feed([0.0, 1.0], bit_speed=[1.0, 1.0])
    with pytest.raises(InputError, match="strictly increasing"):
        analyser.feed([0.5, 2.0], bit_speed=[1.0, 1.0])
    with pytest.raises(InputError, match="no samples"):
        RecordAnalyser().finish()


def test_streamed_welch_spectrum_is_scipys():
    """The streamed Welch accumulation equals scipy.signal.welch (Hann, half overlap,
    constant detrend, density scaling) on a window: an independent implementation."""
    from scipy.signal import welch

    rng = np.random.default_rng(0)
    t = np.arange(0.0, 10.0, 1e-3)
    x = np.sin(2 * np.pi * 2.7 * t) + rng.normal(0.0, 0.3, t.size) + 5.0
    result = analyse_record(t, x, window=10.0, detect_spikes=False)
    f, p = welch(x, fs=1000.0, nperseg=4096, noverlap=2048, detrend="constant")
    assert np.allclose(result.spectrum[0], f)
    assert np.allclose(result.spectrum[1], p, rtol=1e-10, atol=1e-14 * p.max())


def test_rolling_window_follows_a_growing_record():
    from stickslip.analysis.records import RollingWindow

    t, w = stick_slip(duration=30.0, phase=0.0)
    rolling = RollingWindow(window=10.0)
    for i in range(0, t.size, 1234):  # as a log arrives, in uneven pieces
        rolling.add(t[i : i + 1234], w[i : i + 1234])
    snap = rolling.snapshot()
    mean = AMPLITUDE * 2.0 / math.pi * SLIP / PERIOD
    assert snap.samples == 10000 and snap.time == pytest.approx(t[-1])
    assert snap.ssi == pytest.approx(AMPLITUDE / (2.0 * mean), rel=1e-3)  # whole periods in the window
    assert snap.stick_fraction == pytest.approx(expected_stuck_duration(), abs=2e-3)
    assert snap.stuck  # the record ends in a stick


def test_hysteresis_states_hold_inside_the_band():
    """Stuck from a sample below stick_below, slipping from one above slip_above, the state
    before in between (the initial state before the first decisive sample); the record
    analyser and the rolling window share this rule."""
    th = Thresholds(stick_below=1.0, slip_above=2.0)
    w = np.array([1.5, 0.5, 1.5, 1.99, 2.5, 1.5, 0.9, 1.0])
    expected = [True, True, True, True, False, False, True, True]
    assert th.states(w, True).tolist() == expected
    assert th.states(w, False).tolist() == [False, *expected[1:]]
