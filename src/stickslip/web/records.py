"""The Record page's work: an uploaded measured record (CSV, Parquet, MATLAB, LAS) read by
:mod:`stickslip.io.measured` and analysed by :mod:`stickslip.analysis.records`, exactly as
``stickslip record analyse`` does (the same streaming analyser, thresholds and window).

Uploads are written under the app's temporary folder with a random name and the original
suffix only (the suffix picks the reader); the browser refers to them by that id, never by
a path. The column map comes as TOML text (the ``--map`` file's format: ``[columns]``
``quantity = {column = "...", unit = "..."}``).
"""

from __future__ import annotations

import re
import secrets
import tempfile
import tomllib
from pathlib import Path

from ..analysis.records import RecordAnalyser, Thresholds
from ..errors import InputError
from ..io.files import csv_text, json_safe, json_text
from ..io.measured import ColumnMap, iter_record, open_table
from ..plotting.figures import figure_bytes
from ..plotting.records import record_figure
from ..solvers.progress import reporting
from ..units import parse_quantity
from .jobs import Job

#: Suffixes of the record formats the readers know (others are refused before saving).
RECORD_SUFFIXES = (".csv", ".txt", ".tsv", ".parquet", ".pq", ".mat", ".las")
_UPLOAD_ID = re.compile(r"^[0-9a-f]{16}$")
#: Samples analysed at a time (bounded memory for CSV and Parquet, as the CLI's default).
CHUNK = 1_000_000


class Uploads:
    """Uploaded records in one temporary folder, by random id."""

    def __init__(self, root: Path):
        self.folder = Path(tempfile.mkdtemp(prefix="uploads-", dir=root))
        self._names: dict[str, tuple[Path, str]] = {}

    def suffix(self, filename: str | None) -> str:
        suffix = Path(filename or "").suffix.lower()
        if suffix not in RECORD_SUFFIXES:
            raise InputError("file", filename, "a record file ending in " + ", ".join(RECORD_SUFFIXES))
        return suffix

    def new(self, filename: str | None) -> tuple[str, Path]:
        upload_id = secrets.token_hex(8)
        path = self.folder / (upload_id + self.suffix(filename))
        self._names[upload_id] = (path, Path(filename or "record").name[:120])
        return upload_id, path

    def get(self, upload_id: str) -> tuple[Path, str]:
        if not _UPLOAD_ID.match(upload_id) or upload_id not in self._names:
            raise InputError("upload", upload_id, "the id of a record uploaded to this app")
        return self._names[upload_id]

    def forget(self, upload_id: str) -> None:
        path, _ = self._names.pop(upload_id, (None, None))
        if path is not None:
            path.unlink(missing_ok=True)


def describe_upload(path: Path) -> dict:
    """The file's format and column names (what a column map can name)."""
    table, format = open_table(path)
    return {"format": format, "columns": list(table.names)}


def column_map_from_text(text: str | None) -> ColumnMap:
    """A :class:`~stickslip.io.measured.ColumnMap` from TOML text (empty: the defaults)."""
    if not text or not text.strip():
        return ColumnMap()
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError("column_map", "(the text given)", f"valid TOML ({exc})") from None
    return ColumnMap.from_table(table, "column_map")


def record_job(path: Path, name: str, mapping: ColumnMap, stick_below: str, slip_above: str, window: str):
    """The job function of a record analysis (the settings checked now, before any work)."""
    thresholds = Thresholds(
        parse_quantity("stick_below", stick_below, "angular_speed"),
        parse_quantity("slip_above", slip_above, "angular_speed"),
    )
    window_s = parse_quantity("window", window, "time")
    columns, format, chunks = iter_record(path, mapping, chunk=CHUNK)  # checks the map against the file

    def work(job: Job) -> dict:
        analyser = RecordAnalyser(thresholds, window=window_s)
        for piece in chunks:
            job.progress(0.5, 1.0)
            time = piece.pop("time")
            analyser.feed(time, **piece)
        result = analyser.finish()
        record = json_safe({"record": name, "format": format, "columns": columns.describe(), **result.summary()})
        job.add_file("record_summary.json", json_text(record), "application/json")
        job.add_file("record_windows.csv", csv_text(result.window_columns()), "text/csv")
        figure = record_figure(result, title=name)
        job.add_file("record.png", figure_bytes(figure, "png"), "image/png")
        job.add_later("record.svg", lambda: figure_bytes(figure, "svg"), "image/svg+xml")
        return {"summary": record, "rows": record_rows(record), "figures": ["record"]}

    return work


def _fmt(value, unit="", digits=4):
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}g} {unit}".strip()
    return f"{value} {unit}".strip()


def record_rows(record: dict) -> list[tuple[str, str]]:
    """The analysis table, as ``stickslip record analyse`` prints it (display units)."""
    rpm = 30.0 / 3.141592653589793
    mean = record.get("mean_bit_speed_rad_s")
    return [
        ("samples", f"{record['samples']} at {_fmt(record.get('sample_rate_Hz'), 'Hz', 5)}"),
        ("duration", _fmt(record.get("duration_s"), "s", 5)),
        ("gaps / irregular intervals", f"{len(record.get('gaps') or [])} / {record.get('irregular_intervals')}"),
        ("stick-slip", _fmt(record.get("stick_slip"))),
        ("stick onsets", _fmt(record.get("onsets"))),
        ("stick fraction", _fmt(record.get("stick_fraction"))),
        ("stick duration (median)", _fmt(record.get("stick_duration_median_s"), "s")),
        ("period (autocorrelation)", _fmt(record.get("period_autocorrelation_s"), "s")),
        ("period (Welch)", _fmt(record.get("period_welch_s"), "s")),
        ("period (crossings)", _fmt(record.get("period_crossings_s"), "s")),
        ("periods agree", _fmt(record.get("periods_agree"))),
        ("SSI (whole record)", _fmt(record.get("ssi"))),
        ("SSI (median of windows)", _fmt(record.get("ssi_median_window"))),
        ("peak / mean bit speed", _fmt(record.get("peak_mean_ratio"))),
        ("mean bit speed", _fmt(None if mean is None else mean * rpm, "rpm", 5)),
    ]


#: Most model runs one calibration may make (each is a run over the record's span).
MAX_EVALUATIONS = 500


def calibrate_job(
    case,
    path: Path,
    name: str,
    mapping: ColumnMap,
    fit: list[str],
    match: str,
    model: str,
    knot_step: str,
    window: str,
    max_evaluations: int,
):
    """The job function of a calibration of ``case`` to an uploaded record, as ``stickslip
    calibrate`` does (:func:`stickslip.studies.calibrate.calibrate`: the record's top speed
    and WOB drive the model; least squares on features or on the series). The request is
    checked, and the record read, before the job is queued."""
    from ..io.measured import read_record
    from ..models import model_names
    from ..plotting.records import overlay_figure
    from ..studies.calibrate import MATCHES, PARAMETERS, Record, calibrate

    names = list(dict.fromkeys(fit))
    if not names or any(n not in PARAMETERS for n in names):
        raise InputError("fit", ", ".join(fit), "one or more of " + ", ".join(PARAMETERS))
    if match not in MATCHES:
        raise InputError("match", match, "one of " + ", ".join(MATCHES))
    if model not in model_names():
        raise InputError("model", model, "one of " + ", ".join(model_names()))
    if not 1 <= max_evaluations <= MAX_EVALUATIONS:
        raise InputError("max_evaluations", max_evaluations, f"a whole number of model runs, 1 to {MAX_EVALUATIONS}")
    step = parse_quantity("knot_step", knot_step, "time")
    span = parse_quantity("window", window, "time")
    for field_name, value in (("knot_step", step), ("window", span)):
        if not value > 0:
            raise InputError(field_name, value, "a positive time, e.g. 0.05 s")
    record = Record.from_dataset(read_record(path, mapping, required=("time", "bit_speed", "top_speed")))

    def work(job: Job) -> dict:
        with reporting(job.check):  # every model run looks for a Cancel
            result = calibrate(
                case, record, names, match, knot_step=step, window=span, model=model, max_evaluations=max_evaluations
            )
        summary = json_safe({"case": case.name, "record": name, "model": model, **result.summary()})
        job.add_file("calibration.json", json_text(summary), "application/json")
        figure = overlay_figure(result.time, result.record_bit_speed, result.model_bit_speed)
        job.add_file("overlay.png", figure_bytes(figure, "png"), "image/png")
        job.add_later("overlay.svg", lambda: figure_bytes(figure, "svg"), "image/svg+xml")
        rows = [
            (n, f"{v:.5g} ± {u:.2g} (from {i:.4g})")
            for n, i, v, u in zip(result.names, result.initial, result.values, result.uncertainty)
        ]
        for key, value in result.record_features.items():
            found = result.model_features.get(key)
            rows.append((f"{key}: record / model", f"{_fmt(value)} / {_fmt(found)}"))
        rows.append(("reduced chi-square", _fmt(result.reduced_chi_square)))
        rows.append(("model runs", str(result.evaluations)))
        return {
            "summary": summary,
            "rows": rows,
            "fitted": {n: float(v) for n, v in zip(result.names, result.values)},
            "warnings": list(result.warnings),
            "figures": ["overlay"],
        }

    return work
