"""Measured records: sampling quality, spikes and dropouts, stick intervals, period, SSI.

These are the quantities of a *measured* speed record (a rig's or a downhole tool's log),
defined on samples with hysteresis thresholds, not on a model's exact phases (those are
:mod:`stickslip.analysis.outcome`). Everything is SI: time [s], speed [rad/s], torque [N m].

Quality (reported, never silently repaired)
    * time axis: refused (:class:`~stickslip.errors.InputError`) when empty, not finite or
      not strictly increasing; the nominal interval is the median sample interval h; an
      interval above ``gap_factor`` h (default 1.5) is a *gap* (listed with its start and
      end), one differing from h by more than ``irregular_tolerance`` (1 %) is *irregular*;
    * non-finite samples of a channel are *dropouts* (runs listed);
    * *spikes*: samples flagged by the Hampel identifier (median of a centred window of
      2k+1 samples, scale 1.4826 MAD, flagged where |x - median| > n_sigmas scale; Pearson
      et al., "Generalized Hampel filters", EURASIP J. Adv. Signal Process. 2016:87), with
      the local scale floored at ``floor`` times the robust spread of the whole window
      (1.4826 median|x - median x|): a local MAD collapses to zero on a smooth ramp, and
      without the floor every peak of a stick-slip swing would be "a spike"; a
      run of flagged samples is one spike, and spikes closer than ``cluster_gap`` (0.1 s)
      to each other, three or more of them, form a *dropout interval* (a sensor failing
      for a while, as the UFRJ top-speed channel does while the bit is stuck).
    * De-spiking (:func:`hampel`) replaces the flagged samples by the window median; it is
      applied only to the channels asked for, and what it changed is logged in the result.

Stick intervals (hysteresis)
    The bit is *stuck* from the first sample below ``stick_below`` until the first sample
    above ``slip_above`` (> ``stick_below``); between them the state is kept. An *onset*
    is a slip-to-stick change (a record starting stuck has none at t_0). Stick-duration
    statistics use the complete intervals only (those touching the record's ends are
    censored); the stick fraction is the stuck time (censored intervals included, each
    interval from its first stuck sample to its first slipping sample) over the duration.

Period, three ways (each on the bit speed)
    * autocorrelation: the mean of the windows' autocovariances (each window demeaned);
      the period is the lag of the highest peak after the first negative value, refined by
      a parabola through the peak and its two neighbours (error well below one sample);
    * Welch: Hann segments of ``segment`` samples, half-overlapping, averaged over the
      record; the period is 1 / the frequency of the highest peak above the second bin,
      refined by a parabola through log PSD (the Gaussian-peak interpolation), error a
      small fraction of the resolution fs / segment;
    * crossings: up-crossings of each window's mean speed with a hysteresis band of
      +-``crossing_band`` times that mean (the time where it rises through the mean, linear
      between samples); the period is the median interval between consecutive crossings.
    They *agree* when (max - min) / median <= ``agreement`` (default 5 %).

Per window (length ``window``, default 10 s, from the first sample)
    SSI_downhole = (w_max - w_min) / (2 w_mean) of the bit speed (the API RP / industry
    stick-slip index of a downhole speed: 1 at full stick-slip with a symmetric swing);
    SSI_torque = (T_max - T_min) / (2 T_mean) of the surface torque (the surface-torque
    index rig displays compute); peak/mean ratio w_max / w_mean; stick fraction; onsets.

The analysis streams: :class:`RecordAnalyser` takes the record in chunks of any size and
keeps at most one window of samples (plus bounded summaries: the averaged spectrum and
autocovariance, one row per window, one entry per stick interval, a plotting envelope of
at most ``envelope_bins`` points per window), so a record of 10^7 samples and more is
analysed in bounded memory. :func:`analyse_record` runs it over in-memory arrays.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ..errors import InputError, require_positive

#: Channels the analysis reads (SI), besides ``time``.
CHANNELS = ("bit_speed", "top_speed", "surface_torque", "bit_torque", "wob", "hookload")
RPM = 2.0 * math.pi / 60.0


# -- the time axis ---------------------------------------------------------------------------
def check_time(time, field_name: str = "time", min_samples: int = 2) -> np.ndarray:
    """The time axis as float array [s]; refused when empty, too short, not finite or not
    strictly increasing (:class:`InputError` naming the first bad sample)."""
    t = np.asarray(time, dtype=float).ravel()
    if t.size == 0:
        raise InputError(field_name, "no samples", "a non-empty time axis")
    if t.size < min_samples:
        raise InputError(field_name, f"{t.size} samples", f"at least {min_samples} samples")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise InputError(field_name, f"non-finite time at sample {int(bad[0])}", "finite times [s]")
    steps = np.diff(t)
    back = np.flatnonzero(steps <= 0)
    if back.size:
        i = int(back[0])
        raise InputError(
            field_name,
            f"t[{i + 1}] = {t[i + 1]:.6g} s after t[{i}] = {t[i]:.6g} s",
            "strictly increasing times (sort the record or remove repeated samples)",
        )
    return t


@dataclass(frozen=True)
class Interval:
    """A time interval [s] of a record."""

    start: float
    end: float

    @property
    def duration(self) -> float:
        return self.end - self.start


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(first, last) sample index of each run of True in ``mask``."""
    if mask.size == 0:
        return np.empty(0, int), np.empty(0, int)
    padded = np.concatenate([[False], mask, [False]]).astype(np.int8)
    edges = np.diff(padded)
    return np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1


# -- spikes ----------------------------------------------------------------------------------
def hampel(values, half_window: int = 25, n_sigmas: float = 3.0, floor: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Hampel identifier: (de-spiked copy, outlier mask) of ``values`` (module doc).

    The window median m_i and scale s_i = 1.4826 median|x - m| over 2k+1 samples centred on
    i (edges: the nearest sample repeated); x_i is an outlier where |x_i - m_i| >
    n max(s_i, floor S), S = 1.4826 median|x - median(x)| the spread of all of ``values``
    (and the deviation exceeds 1e-12 |m_i|, so a flat signal has none). Non-finite samples
    are neither flagged nor replaced (they are dropouts, reported separately); they are
    bridged by their neighbours for the filter only.

    Parameters
    ----------
    values : array
        Samples (any unit).
    half_window : int
        k [samples]: wider than the spikes to remove (a spike of w samples needs k >~ 2w).
    n_sigmas : float
        Threshold in scale units (3: ~0.3 % false alarms on Gaussian noise).
    floor : float
        Floor of the local scale as a fraction of the global spread S (>= 0; 0 is the
        classical Hampel filter).
    """
    from scipy.ndimage import median_filter

    if int(half_window) < 1:
        raise InputError("despike half_window", half_window, "an integer >= 1 [samples]")
    require_positive("despike n_sigmas", n_sigmas)
    if not (math.isfinite(floor) and floor >= 0):
        raise InputError("despike floor", floor, "a finite number >= 0 (fraction of the signal's spread)")
    x = np.asarray(values, dtype=float)
    finite = np.isfinite(x)
    work = x
    if not finite.all():
        if not finite.any():
            return x.copy(), np.zeros(x.shape, bool)
        index = np.arange(x.size)
        work = x.copy()
        work[~finite] = np.interp(index[~finite], index[finite], x[finite])
    size = 2 * int(half_window) + 1
    median = median_filter(work, size=size, mode="nearest")
    deviation = np.abs(work - median)
    floor_scale = floor * 1.4826 * float(np.median(np.abs(work - np.median(work)))) if floor > 0 else 0.0
    # the local scale is needed only where the deviation exceeds n times the floor (all
    # samples for the classical filter); elsewhere the sample is no outlier whatever it is
    candidates = np.flatnonzero(deviation > n_sigmas * floor_scale)
    scale = np.full(x.shape, floor_scale)
    if candidates.size > x.size // 4:
        np.maximum(scale, 1.4826 * median_filter(deviation, size=size, mode="nearest"), out=scale)
    elif candidates.size:
        padded = np.pad(deviation, int(half_window), mode="edge")
        windows = np.lib.stride_tricks.sliding_window_view(padded, size)[candidates]
        scale[candidates] = np.maximum(floor_scale, 1.4826 * np.median(windows, axis=1))
    outlier = finite & (deviation > n_sigmas * scale) & (deviation > 1e-12 * np.abs(median))
    cleaned = x.copy()
    cleaned[outlier] = median[outlier]
    return cleaned, outlier


@dataclass
class ChannelQuality:
    """What was found in one channel (module doc): dropouts (non-finite runs), spikes and
    dropout intervals (clusters of spikes), and what de-spiking replaced."""

    nonfinite_samples: int = 0
    nonfinite_runs: list = field(default_factory=list)
    spikes: int = 0
    spike_samples: int = 0
    dropout_intervals: list = field(default_factory=list)
    despiked: bool = False
    replaced_samples: int = 0
    _cluster: list | None = None  # open cluster [start, end, count] across windows

    def record(self) -> dict:
        out = {k: v for k, v in asdict(self).items() if not k.startswith("_")}
        out["nonfinite_runs"] = [asdict(i) for i in self.nonfinite_runs]
        out["dropout_intervals"] = [asdict(i) for i in self.dropout_intervals]
        return out


# -- results ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Thresholds:
    """Stick-detection hysteresis [rad/s]: stuck below ``stick_below``, slipping again above
    ``slip_above``."""

    stick_below: float = 2.0 * RPM
    slip_above: float = 5.0 * RPM

    def __post_init__(self):
        if not (math.isfinite(self.stick_below) and math.isfinite(self.slip_above)):
            raise InputError("stick thresholds", (self.stick_below, self.slip_above), "finite speeds")
        if self.slip_above <= self.stick_below:
            raise InputError(
                "slip_above",
                f"{self.slip_above / RPM:.6g} rpm",
                f"a speed above stick_below = {self.stick_below / RPM:.6g} rpm (the hysteresis band)",
            )

    def states(self, bit_speed: np.ndarray, initial: bool) -> np.ndarray:
        """The hysteresis state (True: stuck) at each sample of ``bit_speed`` [rad/s]: stuck
        from a sample below ``stick_below``, slipping from one above ``slip_above``, else the
        state before (``initial`` before the first decisive sample)."""
        decisive = np.full(bit_speed.shape, -1, np.int8)
        decisive[bit_speed < self.stick_below] = 1
        decisive[bit_speed > self.slip_above] = 0
        index = np.where(decisive >= 0, np.arange(bit_speed.size), -1)
        np.maximum.accumulate(index, out=index)
        return np.where(index >= 0, decisive[np.maximum(index, 0)], int(initial)).astype(bool)


@dataclass(frozen=True)
class Periods:
    """The stick-slip period [s] by three methods and whether they agree (module doc)."""

    autocorrelation: float | None
    welch: float | None
    crossings: float | None
    welch_resolution: float | None  # frequency resolution fs / segment [Hz]
    crossing_count: int
    agree: bool | None
    spread: float | None  # (max - min) / median of the available periods

    @property
    def best(self) -> float | None:
        """The autocorrelation period, else Welch's, else the crossings'."""
        for value in (self.autocorrelation, self.welch, self.crossings):
            if value is not None:
                return value
        return None


@dataclass(frozen=True)
class RecordAnalysis:
    """The analysis of one record (module doc). Speeds [rad/s], times [s]."""

    samples: int
    start: float
    duration: float
    interval: float  # nominal sample interval h [s]
    irregular_intervals: int
    gaps: list
    channels: dict  # name -> ChannelQuality
    thresholds: Thresholds
    stick_intervals: list  # of Interval (censored ones included)
    censored: list  # bool per stick interval: touches the record's start or end
    onsets: int
    stick_fraction: float
    stick_durations: dict  # count, mean, median, std, min, max of complete intervals [s]
    periods: Periods
    ssi: float | None  # over the whole record
    ssi_median_window: float | None
    torque_ssi: float | None
    peak_mean_ratio: float | None
    mean_bit_speed: float
    min_bit_speed: float
    max_bit_speed: float
    windows: list  # one dict per window
    spectrum: tuple  # (frequency [Hz], PSD [(rad/s)^2/Hz])
    autocorrelation: tuple  # (lag [s], normalised autocorrelation)
    envelope: tuple  # (time, min, max) of the bit speed for figures
    notes: list

    @property
    def stick_slip(self) -> bool:
        return self.onsets > 0

    def summary(self) -> dict:
        """Flat summary with SI keys suffixed by their unit (for JSON/CSV)."""
        periods = self.periods
        out = {
            "samples": self.samples,
            "start_s": self.start,
            "duration_s": self.duration,
            "sample_interval_s": self.interval,
            "sample_rate_Hz": 1.0 / self.interval,
            "irregular_intervals": self.irregular_intervals,
            "gaps": [asdict(g) for g in self.gaps],
            "stick_below_rad_s": self.thresholds.stick_below,
            "slip_above_rad_s": self.thresholds.slip_above,
            "stick_slip": self.stick_slip,
            "onsets": self.onsets,
            "stick_intervals": len(self.stick_intervals),
            "stick_fraction": self.stick_fraction,
            **{f"stick_duration_{k}" + ("" if k == "count" else "_s"): v for k, v in self.stick_durations.items()},
            "period_s": periods.best,
            "period_autocorrelation_s": periods.autocorrelation,
            "period_welch_s": periods.welch,
            "period_crossings_s": periods.crossings,
            "welch_resolution_Hz": periods.welch_resolution,
            "crossings": periods.crossing_count,
            "periods_agree": periods.agree,
            "period_spread": periods.spread,
            "ssi": self.ssi,
            "ssi_median_window": self.ssi_median_window,
            "torque_ssi": self.torque_ssi,
            "peak_mean_ratio": self.peak_mean_ratio,
            "mean_bit_speed_rad_s": self.mean_bit_speed,
            "min_bit_speed_rad_s": self.min_bit_speed,
            "max_bit_speed_rad_s": self.max_bit_speed,
            "windows": len(self.windows),
            "channels": {name: q.record() for name, q in self.channels.items()},
            "notes": list(self.notes),
        }
        return out

    def window_columns(self) -> dict[str, np.ndarray]:
        """The per-window table as columns (SI, unit-suffixed names)."""
        keys = list(self.windows[0]) if self.windows else list(_WINDOW_KEYS)
        return {k: np.array([w[k] for w in self.windows], dtype=float) for k in keys}


_WINDOW_KEYS = (
    "start_s",
    "end_s",
    "samples",
    "mean_bit_speed_rad_s",
    "min_bit_speed_rad_s",
    "max_bit_speed_rad_s",
    "ssi",
    "peak_mean_ratio",
    "stick_fraction",
    "onsets",
    "torque_ssi",
    "mean_surface_torque_Nm",
    "mean_top_speed_rad_s",
)


# -- the streaming analyser ------------------------------------------------------------------
class RecordAnalyser:
    """Streaming analysis of a record (module doc): :meth:`feed` chunks, then :meth:`finish`.

    Parameters
    ----------
    thresholds : Thresholds
        Stick hysteresis [rad/s].
    window : float
        Window length [s] for SSI, spectra and crossings (> 0).
    segment : int or None
        Welch segment [samples] (default: the largest power of two <= half a window).
    despike : iterable of str
        Channels to de-spike (Hampel) before analysis; the others are only checked.
    detect_spikes : bool
        Run the Hampel identifier on every channel to report spikes (costs ~0.1 us/sample).
    half_window, n_sigmas, floor : Hampel settings (:func:`hampel`).
    gap_factor, irregular_tolerance : sampling checks (module doc).
    crossing_band, agreement : period settings (module doc).
    envelope_bins : int
        Bins per window of the (min, max) plotting envelope.
    """

    def __init__(
        self,
        thresholds: Thresholds = Thresholds(),
        *,
        window: float = 10.0,
        segment: int | None = None,
        despike=(),
        detect_spikes: bool = True,
        half_window: int = 25,
        n_sigmas: float = 3.0,
        floor: float = 1.0,
        gap_factor: float = 1.5,
        irregular_tolerance: float = 0.01,
        crossing_band: float = 0.1,
        agreement: float = 0.05,
        cluster_gap: float = 0.1,
        envelope_bins: int = 1000,
    ):
        self.thresholds = thresholds
        self.window = require_positive("window", window)
        self.segment = segment
        self.despike = tuple(despike)
        for name in self.despike:
            if name not in CHANNELS:
                raise InputError("despike", name, "one of " + ", ".join(CHANNELS))
        self.detect_spikes = detect_spikes
        self.half_window, self.n_sigmas, self.floor = int(half_window), float(n_sigmas), float(floor)
        hampel(np.zeros(3), self.half_window, self.n_sigmas, self.floor)  # validates the settings
        self.gap_factor = require_positive("gap_factor", gap_factor)
        self.irregular_tolerance = require_positive("irregular_tolerance", irregular_tolerance)
        self.crossing_band = require_positive("crossing_band", crossing_band)
        self.agreement = require_positive("agreement", agreement)
        self.cluster_gap = require_positive("cluster_gap", cluster_gap)
        self.envelope_bins = int(envelope_bins)
        # state
        self._buffer: dict[str, list[np.ndarray]] = {}
        self._buffered = 0
        self._t0 = None
        self._h = None
        self._last_t = None
        self._previous_t = None
        self._before: dict[str, np.ndarray] = {}
        self._samples = 0
        self._irregular = 0
        self._gaps: list[Interval] = []
        self._quality: dict[str, ChannelQuality] = {}
        self._stuck = None  # hysteresis state carried between windows
        self._stick_start = None
        self._intervals: list[Interval] = []
        self._censored: list[bool] = []
        self._onsets = 0
        self._windows: list[dict] = []
        self._psd_sum = None
        self._psd_count = 0
        self._taper = None
        self._acov_sum = None
        self._acov_weight = 0
        self._cross_state = None
        self._crossings: list[float] = []
        self._sum_w = 0.0
        self._count_w = 0
        self._min_w, self._max_w = math.inf, -math.inf
        self._torque = [0.0, 0, math.inf, -math.inf]  # sum, count, min, max
        self._envelope: list[np.ndarray] = []
        self._notes: list[str] = []
        self._resampled = False

    # -- input ----------------------------------------------------------------------------
    def feed(self, time, **channels) -> None:
        """Add a chunk: ``time`` [s] and channel arrays of the same length (SI; the names of
        :data:`CHANNELS`, ``bit_speed`` required)."""
        t = np.asarray(time, dtype=float).ravel()
        if t.size == 0:
            return
        if "bit_speed" not in channels or channels["bit_speed"] is None:
            raise InputError("bit_speed", None, "a bit-speed channel (the analysis is of the bit speed)")
        data = {}
        for name, values in channels.items():
            if values is None:
                continue
            if name not in CHANNELS:
                raise InputError("channel", name, "one of " + ", ".join(CHANNELS))
            v = np.asarray(values, dtype=float).ravel()
            if v.size != t.size:
                raise InputError(name, f"{v.size} samples", f"{t.size} samples, one per time")
            data[name] = v
        if self._buffer and set(data) != set(self._buffer) - {"time"}:
            raise InputError("channels", sorted(data), f"the channels of the first chunk: {sorted(self._buffer)}")
        self._check_chunk_time(t)
        self._buffer.setdefault("time", []).append(t)
        for name, v in data.items():
            self._buffer.setdefault(name, []).append(v)
        self._buffered += t.size
        self._samples += t.size
        while self._t0 is not None and self._last_t >= self._window_end():
            if not self._flush(final=False):
                break

    def _check_chunk_time(self, t: np.ndarray) -> None:
        joined = t if self._last_t is None else np.concatenate([[self._last_t], t])
        check_time(joined, min_samples=1)
        if self._t0 is None:
            self._t0 = float(t[0])
            self._next_window = self._t0
        self._last_t = float(t[-1])

    def _check_sampling(self, t: np.ndarray) -> None:
        """Gaps and irregular intervals of a window's samples (and the step into it); the
        nominal interval h is the median interval of the first window."""
        if self._h is None:
            if t.size < 2:
                raise InputError("time", f"{t.size} samples in the first window", "at least 2 samples per window")
            self._h = float(np.median(np.diff(t)))
        joined = t if self._previous_t is None else np.concatenate([[self._previous_t], t])
        steps = np.diff(joined)
        self._irregular += int(np.count_nonzero(np.abs(steps - self._h) > self.irregular_tolerance * self._h))
        big = np.flatnonzero(steps > self.gap_factor * self._h)
        self._gaps.extend(Interval(float(joined[i]), float(joined[i + 1])) for i in big)
        self._previous_t = float(t[-1])

    def _window_end(self) -> float:
        return self._next_window + self.window

    # -- one window -----------------------------------------------------------------------
    def _take(self, final: bool) -> dict[str, np.ndarray] | None:
        if not self._buffered:
            return None
        data = {k: np.concatenate(v) if len(v) > 1 else v[0] for k, v in self._buffer.items()}
        if final:
            cut = data["time"].size
        else:
            cut = int(np.searchsorted(data["time"], self._window_end(), side="left"))
        window = {k: v[:cut] for k, v in data.items()}
        # the samples just after the window: context for the Hampel filter at its end
        window["_after"] = {k: v[cut : cut + self.half_window] for k, v in data.items() if k != "time"}
        self._buffer = {k: [v[cut:]] for k, v in data.items()}
        self._buffered = data["time"].size - cut
        start = self._next_window
        self._next_window = self._window_end()
        if cut == 0:
            return {"_start": start}
        window["_start"] = start
        return window

    def _flush(self, final: bool) -> bool:
        window = self._take(final)
        if window is None:
            return False
        start = window.pop("_start")
        if "time" in window:
            self._analyse_window(start, window, final)
        return True

    def _analyse_window(self, start: float, data: dict[str, np.ndarray], final: bool) -> None:
        after = data.pop("_after")
        t = data["time"]
        self._check_sampling(t)
        for name in list(data):
            if name == "time":
                continue
            before = self._before.get(name, np.empty(0))
            self._before[name] = data[name][-self.half_window :]
            data[name] = self._check_channel(name, t, data[name], before, after[name])
        w = data["bit_speed"]
        finite = np.isfinite(w)
        end = t[-1] + self._h if final else start + self.window
        row = {"start_s": start, "end_s": float(min(end, t[-1] + self._h)), "samples": t.size}
        if finite.any():
            wf = w[finite]
            mean, low, high = float(wf.mean()), float(wf.min()), float(wf.max())
            self._sum_w += float(wf.sum())
            self._count_w += wf.size
            self._min_w, self._max_w = min(self._min_w, low), max(self._max_w, high)
        else:
            mean = low = high = math.nan
        row.update(
            mean_bit_speed_rad_s=mean,
            min_bit_speed_rad_s=low,
            max_bit_speed_rad_s=high,
            ssi=(high - low) / (2.0 * mean) if mean > 0 else math.nan,
            peak_mean_ratio=high / mean if mean > 0 else math.nan,
        )
        stuck_time, onsets = self._stick(t, w, start, row["end_s"], final)
        row["stick_fraction"] = float(stuck_time / max(row["end_s"] - start, self._h))
        row["onsets"] = onsets
        torque = data.get("surface_torque")
        if torque is not None and np.isfinite(torque).any():
            tf = torque[np.isfinite(torque)]
            tmean = float(tf.mean())
            row["torque_ssi"] = (float(tf.max()) - float(tf.min())) / (2.0 * tmean) if tmean > 0 else math.nan
            row["mean_surface_torque_Nm"] = tmean
            acc = self._torque
            acc[0] += float(tf.sum())
            acc[1] += tf.size
            acc[2], acc[3] = min(acc[2], float(tf.min())), max(acc[3], float(tf.max()))
        else:
            row["torque_ssi"] = row["mean_surface_torque_Nm"] = math.nan
        top = data.get("top_speed")
        row["mean_top_speed_rad_s"] = float(np.nanmean(top)) if top is not None and np.isfinite(top).any() else math.nan
        self._windows.append(row)
        if finite.sum() >= 4:
            uniform = self._uniform(t, w, finite)
            self._spectra(uniform)
            self._crossing(t[finite], w[finite], mean)
        self._envelope_of(t, w)

    def _check_channel(self, name: str, t: np.ndarray, values: np.ndarray, before, after) -> np.ndarray:
        """Dropouts and spikes of one channel over a window; the Hampel filter sees the
        ``half_window`` raw samples on either side (``before``, ``after``), so a window's
        edges are filtered as its inside is."""
        quality = self._quality.setdefault(name, ChannelQuality())
        bad = ~np.isfinite(values)
        if bad.any():
            quality.nonfinite_samples += int(bad.sum())
            first, last = _runs(bad)
            quality.nonfinite_runs.extend(Interval(float(t[a]), float(t[b])) for a, b in zip(first, last))
        if not (self.detect_spikes or name in self.despike) or values.size < 3:
            return values
        cleaned, outlier = hampel(np.concatenate([before, values, after]), self.half_window, self.n_sigmas, self.floor)
        inside = slice(before.size, before.size + values.size)
        cleaned, outlier = cleaned[inside], outlier[inside]
        first, last = _runs(outlier)
        quality.spikes += first.size
        quality.spike_samples += int(outlier.sum())
        self._cluster_spikes(quality, t[first], t[last])
        if name in self.despike:
            quality.despiked = True
            quality.replaced_samples += int(outlier.sum())
            return cleaned
        return values

    def _cluster_spikes(self, quality: ChannelQuality, starts: np.ndarray, ends: np.ndarray) -> None:
        cluster = quality._cluster
        for a, b in zip(starts.tolist(), ends.tolist()):
            if cluster is not None and a - cluster[1] <= self.cluster_gap:
                cluster[1], cluster[2] = b, cluster[2] + 1
                continue
            self._close_cluster(quality, cluster)
            cluster = [a, b, 1]
        quality._cluster = cluster

    @staticmethod
    def _close_cluster(quality: ChannelQuality, cluster) -> None:
        if cluster is not None and cluster[2] >= 3:
            quality.dropout_intervals.append(Interval(cluster[0], cluster[1]))

    def _stick(self, t, w, start, end, final) -> tuple[float, int]:
        """Hysteresis state over this window's samples; closes/opens stick intervals."""
        state = self.thresholds.states(w, bool(self._stuck))
        previous = np.concatenate([[bool(self._stuck) if self._stuck is not None else False], state[:-1]])
        enters = np.flatnonzero(state & ~previous)
        leaves = np.flatnonzero(~state & previous)
        stuck_time = 0.0
        onsets = 0
        first_window = self._stuck is None
        if first_window and state[0]:
            self._stick_start = (float(t[0]), True)  # censored: stuck at the record's start
            enters = enters[enters != 0]
        events = sorted([(i, 1) for i in enters.tolist()] + [(i, 0) for i in leaves.tolist()])
        for i, kind in events:
            if kind == 1:
                self._stick_start = (float(t[i]), False)
                onsets += 1
            else:
                begin, censored = self._stick_start
                self._intervals.append(Interval(begin, float(t[i])))
                self._censored.append(censored)
                stuck_time += float(t[i]) - max(begin, start)
                self._stick_start = None
        if state[-1] and self._stick_start is not None:
            stuck_time += end - max(self._stick_start[0], start)
            if final:
                begin, _ = self._stick_start
                self._intervals.append(Interval(begin, float(t[-1]) + self._h))
                self._censored.append(True)
                self._stick_start = None
        self._onsets += onsets
        self._stuck = bool(state[-1])
        return stuck_time, onsets

    def _uniform(self, t, w, finite) -> np.ndarray:
        """The window's bit speed on the nominal grid (linear between samples where the
        sampling is irregular or has dropouts; noted in the result)."""
        regular = finite.all() and (t.size < 2 or np.all(np.abs(np.diff(t) - self._h) <= 0.01 * self._h))
        if regular:
            return w
        self._resampled = True
        grid = np.arange(t[0], t[-1] + 0.5 * self._h, self._h)
        return np.interp(grid, t[finite], w[finite])

    def _spectra(self, x: np.ndarray) -> None:
        from scipy import fft

        segment = self.segment or _power_of_two(max(int(round(self.window / self._h)) // 2, 16))
        if x.size >= segment:
            # Welch: Hann segments, half-overlapping, each demeaned; one-sided PSD
            # 2 |X_k|^2 / (fs sum(win^2)) (scipy.signal.welch's "density" scaling)
            if self._taper is None or self._taper.size != segment:
                self._taper = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(segment) / segment)  # periodic Hann
            segments = np.lib.stride_tricks.sliding_window_view(x, segment)[:: segment // 2]
            segments = (segments - segments.mean(axis=1, keepdims=True)) * self._taper
            spectrum = fft.rfft(segments, axis=1)
            power = (spectrum.real**2 + spectrum.imag**2).sum(axis=0)
            power *= 2.0 * self._h / float(np.sum(self._taper**2))
            power[0] /= 2.0
            if segment % 2 == 0:
                power[-1] /= 2.0
            if self._psd_sum is None:
                self._psd_freq = fft.rfftfreq(segment, self._h)
                self._psd_sum = power
            else:
                self._psd_sum += power
            self._psd_count += segments.shape[0]
        lags = max(int(round(self.window / self._h)) // 2, 2)
        if x.size > lags:
            from scipy import fft

            y = x - x.mean()
            n = fft.next_fast_len(y.size + lags + 1, real=True)  # no wrap-around up to lag `lags`
            spectrum = fft.rfft(y, n)
            acov = fft.irfft(spectrum.real**2 + spectrum.imag**2, n)[: lags + 1]
            if self._acov_sum is None:
                self._acov_sum = np.zeros(lags + 1)
            self._acov_sum += acov
            self._acov_weight += y.size

    def _crossing(self, t, w, mean) -> None:
        if not (mean > 0) or t.size < 2:
            return
        upper, lower = mean * (1.0 + self.crossing_band), mean * (1.0 - self.crossing_band)
        decisive = np.full(w.shape, -1, np.int8)
        decisive[w > upper] = 1
        decisive[w < lower] = 0
        index = np.where(decisive >= 0, np.arange(w.size), -1)
        np.maximum.accumulate(index, out=index)
        initial = -1 if self._cross_state is None else self._cross_state
        state = np.where(index >= 0, decisive[np.maximum(index, 0)], initial)
        previous = np.concatenate([[initial], state[:-1]])
        rises = np.flatnonzero((state == 1) & (previous == 0))
        if rises.size:
            # the last sample at or below the mean before each rise through the upper level
            below = np.flatnonzero(w <= mean)
            k = np.searchsorted(below, rises, side="right") - 1
            j = np.where(k >= 0, below[np.maximum(k, 0)], -1)
            inside = (j >= 0) & (j + 1 < w.size)
            jj = np.where(inside, j, 0)
            step = w[np.minimum(jj + 1, w.size - 1)] - w[jj]
            fraction = np.where(step != 0, (mean - w[jj]) / np.where(step != 0, step, 1.0), 0.0)
            at = np.where(inside, t[jj] + fraction * (t[np.minimum(jj + 1, w.size - 1)] - t[jj]), t[rises])
            self._crossings.extend(at.tolist())
        if state[-1] >= 0:
            self._cross_state = int(state[-1])

    def _envelope_of(self, t, w) -> None:
        bins = max(1, min(self.envelope_bins, t.size))
        edges = (np.arange(bins) * t.size) // bins  # strictly increasing, as bins <= size
        safe = np.where(np.isfinite(w), w, np.nan)
        with np.errstate(invalid="ignore"):
            low = np.fmin.reduceat(safe, edges)
            high = np.fmax.reduceat(safe, edges)
        self._envelope.append(np.stack([t[edges], low, high]))

    # -- result ---------------------------------------------------------------------------
    def finish(self) -> RecordAnalysis:
        """Analyse what is buffered and return the result; refuses a record with no samples
        or one too short for one stick-slip cycle (the bit sticks, but no period is found or
        the record is shorter than it; a record that never sticks is analysed, as not in
        stick-slip)."""
        if self._samples == 0:
            raise InputError("time", "no samples", "a non-empty record")
        while self._flush(final=True):
            pass
        for quality in self._quality.values():
            self._close_cluster(quality, quality._cluster)
            quality._cluster = None
        duration = self._last_t + self._h - self._t0
        stuck_total = sum(i.duration for i in self._intervals)
        periods = self._periods()
        best = periods.best
        if self._onsets > 0 and (best is None or duration < best):
            raise InputError(
                "record",
                f"{duration:.6g} s with {self._onsets} stick onset(s) and no period found",
                "a record covering at least one full stick-slip cycle; give a longer record",
            )
        complete = [i.duration for i, c in zip(self._intervals, self._censored) if not c]
        stats = _stats(complete)
        mean = self._sum_w / self._count_w if self._count_w else math.nan
        ssi = (self._max_w - self._min_w) / (2.0 * mean) if mean > 0 else None
        ratios = [w["ssi"] for w in self._windows if math.isfinite(w["ssi"])]
        tsum, tcount, tmin, tmax = self._torque
        torque_ssi = (tmax - tmin) / (2.0 * tsum / tcount) if tcount and tsum > 0 else None
        notes = list(self._notes)
        if self._resampled:
            notes.append(
                "spectral methods used a uniform grid at the nominal interval over irregular or missing samples"
            )
        if self._psd_sum is None:
            spectrum = (np.empty(0), np.empty(0))
        else:
            spectrum = (self._psd_freq, self._psd_sum / self._psd_count)
        if self._acov_sum is None or self._acov_sum[0] <= 0:
            acf = (np.empty(0), np.empty(0))
        else:
            acf = (np.arange(self._acov_sum.size) * self._h, self._acov_sum / self._acov_sum[0])
        envelope = tuple(np.concatenate(parts) for parts in zip(*self._envelope)) if self._envelope else ()
        return RecordAnalysis(
            samples=self._samples,
            start=self._t0,
            duration=duration,
            interval=self._h,
            irregular_intervals=self._irregular,
            gaps=self._gaps,
            channels=self._quality,
            thresholds=self.thresholds,
            stick_intervals=self._intervals,
            censored=self._censored,
            onsets=self._onsets,
            stick_fraction=stuck_total / duration,
            stick_durations=stats,
            periods=periods,
            ssi=ssi,
            ssi_median_window=float(np.median(ratios)) if ratios else None,
            torque_ssi=torque_ssi,
            peak_mean_ratio=self._max_w / mean if mean > 0 else None,
            mean_bit_speed=mean,
            min_bit_speed=self._min_w,
            max_bit_speed=self._max_w,
            windows=self._windows,
            spectrum=spectrum,
            autocorrelation=acf,
            envelope=envelope,
            notes=notes,
        )

    def _periods(self) -> Periods:
        auto = welch_period = resolution = None
        if self._acov_sum is not None and self._acov_sum[0] > 0:
            auto = _acf_period(self._acov_sum / self._acov_sum[0], self._h)
        if self._psd_sum is not None:
            f = self._psd_freq
            resolution = float(f[1] - f[0])
            welch_period = _welch_period(f, self._psd_sum / self._psd_count)
        crossings = None
        if len(self._crossings) >= 3:
            crossings = float(np.median(np.diff(self._crossings)))
        found = [p for p in (auto, welch_period, crossings) if p is not None]
        spread = agree = None
        if len(found) >= 2:
            spread = (max(found) - min(found)) / float(np.median(found))
            agree = spread <= self.agreement
        return Periods(auto, welch_period, crossings, resolution, len(self._crossings), agree, spread)


def _power_of_two(n: int) -> int:
    return 1 << max(int(math.floor(math.log2(max(n, 1)))), 1)


def _stats(values) -> dict:
    if not values:
        return {"count": 0, "mean": None, "median": None, "std": None, "min": None, "max": None}
    v = np.asarray(values, dtype=float)
    return {
        "count": int(v.size),
        "mean": float(v.mean()),
        "median": float(np.median(v)),
        "std": float(v.std(ddof=1)) if v.size > 1 else 0.0,
        "min": float(v.min()),
        "max": float(v.max()),
    }


def _parabola(y_minus: float, y0: float, y_plus: float) -> float:
    """Offset in [-0.5, 0.5] of the vertex of the parabola through three equally spaced
    points (0 when flat)."""
    denominator = y_minus - 2.0 * y0 + y_plus
    if denominator == 0.0:
        return 0.0
    return float(np.clip(0.5 * (y_minus - y_plus) / denominator, -0.5, 0.5))


def _acf_period(acf: np.ndarray, h: float) -> float | None:
    negative = np.flatnonzero(acf < 0)
    if negative.size == 0:
        return None
    start = int(negative[0])
    if start + 2 >= acf.size:
        return None
    k = start + int(np.argmax(acf[start:-1]))
    if k <= start or acf[k] <= 0:
        return None
    return (k + _parabola(acf[k - 1], acf[k], acf[k + 1])) * h


def _welch_period(f: np.ndarray, psd: np.ndarray) -> float | None:
    if f.size < 4:
        return None
    k = 2 + int(np.argmax(psd[2:-1]))
    if psd[k] <= 0:
        return None
    logs = np.log(np.maximum(psd[k - 1 : k + 2], 1e-300))
    frequency = f[k] + _parabola(*logs) * (f[1] - f[0])
    return 1.0 / frequency if frequency > 0 else None


def analyse_record(
    time, bit_speed, *, chunk: int = 1_000_000, thresholds: Thresholds = Thresholds(), **options
) -> RecordAnalysis:
    """Analyse in-memory arrays (time [s], bit speed [rad/s], other channels as keywords
    of :data:`CHANNELS`, SI) with :class:`RecordAnalyser`; ``options`` go to it."""
    channels = {k: options.pop(k) for k in list(options) if k in CHANNELS}
    t = check_time(time)
    analyser = RecordAnalyser(thresholds, **options)
    arrays = {"bit_speed": np.asarray(bit_speed, dtype=float).ravel()}
    arrays.update({k: np.asarray(v, dtype=float).ravel() for k, v in channels.items() if v is not None})
    for name, values in arrays.items():
        if values.size != t.size:
            raise InputError(name, f"{values.size} samples", f"{t.size} samples, one per time")
    for i in range(0, t.size, chunk):
        analyser.feed(t[i : i + chunk], **{k: v[i : i + chunk] for k, v in arrays.items()})
    return analyser.finish()


@dataclass(frozen=True)
class Snapshot:
    """The state of the last ``window`` seconds of a growing record (:class:`RollingWindow`)."""

    time: float  # the latest sample's time [s]
    span: float  # seconds of data in the window [s]
    samples: int
    mean_bit_speed: float  # [rad/s]
    ssi: float | None  # (w_max - w_min) / (2 w_mean) over the window
    stick_fraction: float  # stuck samples / samples in the window
    stuck: bool  # the hysteresis state at the latest sample


class RollingWindow:
    """The last ``window`` seconds of a record that keeps growing (a rig log being written):
    :meth:`add` new samples, :meth:`snapshot` for the current SSI and stick fraction.
    Memory: the samples of one window. The hysteresis state is carried over the whole record,
    so a stick that began before the window is still a stick."""

    def __init__(self, window: float = 10.0, thresholds: Thresholds = Thresholds()):
        self.window = require_positive("window", window)
        self.thresholds = thresholds
        self._t = np.empty(0)
        self._w = np.empty(0)
        self._stuck = np.empty(0, bool)
        self._state = False

    def add(self, time, bit_speed) -> None:
        t = np.asarray(time, dtype=float).ravel()
        w = np.asarray(bit_speed, dtype=float).ravel()
        if t.size == 0:
            return
        if w.size != t.size:
            raise InputError("bit_speed", f"{w.size} samples", f"{t.size} samples, one per time")
        check_time(t if self._t.size == 0 else np.concatenate([self._t[-1:], t]), min_samples=1)
        stuck = self.thresholds.states(w, self._state)
        self._state = bool(stuck[-1])
        keep = np.concatenate([self._t, t]) > t[-1] - self.window
        self._t = np.concatenate([self._t, t])[keep]
        self._w = np.concatenate([self._w, w])[keep]
        self._stuck = np.concatenate([self._stuck, stuck])[keep]

    def snapshot(self) -> Snapshot | None:
        """The current window's numbers, None before the first sample."""
        if self._t.size == 0:
            return None
        finite = np.isfinite(self._w)
        w = self._w[finite]
        mean = float(w.mean()) if w.size else math.nan
        ssi = (float(w.max()) - float(w.min())) / (2.0 * mean) if w.size and mean > 0 else None
        return Snapshot(
            time=float(self._t[-1]),
            span=float(self._t[-1] - self._t[0]),
            samples=int(self._t.size),
            mean_bit_speed=mean,
            ssi=ssi,
            stick_fraction=float(self._stuck.mean()),
            stuck=self._state,
        )
