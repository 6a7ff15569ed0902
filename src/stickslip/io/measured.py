"""Reading measured records (rig and downhole logs) into one xarray Dataset.

Formats (one reader each, chosen by the file's suffix or ``format=``; :data:`READERS`):

* ``csv`` (``.csv``, ``.txt``, ``.tsv``): pandas, the delimiter sniffed; read in chunks;
* ``parquet`` (``.parquet``, ``.pq``): pyarrow, read in record batches;
* ``mat`` (``.mat``): MATLAB v4-v7.2 via :func:`scipy.io.loadmat`; each vector variable
  (n x 1 or 1 x n) is a column;
* ``las`` (``.las``): Log ASCII Standard via lasio; the curves' own units are used where
  the column map gives none.

A *column map* names, for each quantity of :data:`QUANTITIES`, the file's column (default:
a column of that name, case-insensitive) and its unit (default: :data:`QUANTITIES`' bare
unit, rpm for speeds as everywhere in stickslip, SI otherwise; a LAS curve's unit). Units
are parsed with pint (:mod:`stickslip.units`) and must have the quantity's dimension: a
speed in "Hz" or a torque in "N" is refused. ``rpm`` is the rigs' name of the surface
rotary speed: it is read as ``top_speed``.

The result (:func:`read_record`) has coordinate ``time`` [s] and one variable per quantity
present, in SI (rad/s, N m, N), each with ``units``, ``source_column`` and
``source_unit`` attributes; the dataset's ``attrs`` carry the file, format, column map and
the sampling report (:func:`stickslip.analysis.records.check_time` refuses an empty or
non-monotonic axis; gaps and irregular intervals are listed, not interpolated).
:func:`iter_record` yields the same columns in chunks (bounded memory for CSV and Parquet;
MATLAB and LAS files are read whole, which their libraries require). Bad input raises
:class:`~stickslip.errors.InputError` naming the column or unit.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..analysis.records import check_time
from ..errors import InputError, UnitError
from ..units import parse_quantity

#: quantity -> (kind of :mod:`stickslip.units`, default unit, SI unit, description)
QUANTITIES: dict[str, tuple[str, str, str, str]] = {
    "time": ("time", "s", "s", "time"),
    "bit_speed": ("bit_speed", "rpm", "rad/s", "bit (downhole) rotary speed"),
    "top_speed": ("bit_speed", "rpm", "rad/s", "top-drive (surface) rotary speed"),
    "surface_torque": ("torque", "N*m", "N*m", "surface (top-drive) torque"),
    "bit_torque": ("torque", "N*m", "N*m", "torque on bit"),
    "wob": ("force", "N", "N", "weight on bit"),
    "hookload": ("force", "N", "N", "hook load"),
}
#: other names read as a quantity
ALIASES = {"rpm": "top_speed"}


@dataclass(frozen=True)
class ColumnMap:
    """Which file column holds each quantity, and in which unit.

    Parameters
    ----------
    columns : dict
        quantity -> column name in the file (quantities of :data:`QUANTITIES` or
        :data:`ALIASES`); quantities not named are looked for under their own name.
    units : dict
        quantity -> unit string (pint), e.g. ``{"bit_speed": "rpm", "wob": "kN"}``.
    """

    columns: dict = field(default_factory=dict)
    units: dict = field(default_factory=dict)

    def __post_init__(self):
        for what, mapping in (("column", self.columns), ("unit", self.units)):
            for name in mapping:
                if _canonical(name) is None:
                    raise InputError(f"{what} map", name, "one of " + ", ".join([*QUANTITIES, *ALIASES]))
        object.__setattr__(self, "columns", {_canonical(k): str(v) for k, v in self.columns.items()})
        object.__setattr__(self, "units", {_canonical(k): str(v) for k, v in self.units.items()})

    @classmethod
    def from_file(cls, path: str | Path) -> ColumnMap:
        """A map from a TOML file: a ``[columns]`` table of ``quantity = "column"`` or
        ``quantity = {column = "...", unit = "..."}``, and optionally ``[units]``."""
        path = Path(path)
        try:
            with open(path, "rb") as stream:
                table = tomllib.load(stream)
        except FileNotFoundError:
            raise InputError("--map", str(path), "an existing TOML column-map file") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise InputError("--map", str(path), f"a valid TOML file ({exc})") from None
        return cls.from_table(table, "--map")

    @classmethod
    def from_table(cls, table: dict, field: str = "column_map") -> ColumnMap:
        """A map from a parsed column-map TOML table (:meth:`from_file`); an error names
        ``field`` (the flag or key the table came from)."""
        unknown = set(table) - {"columns", "units"}
        if unknown:
            raise InputError(field, sorted(unknown), "only the tables [columns] and [units]")
        columns, units = {}, dict(table.get("units", {}))
        for name, entry in table.get("columns", {}).items():
            if isinstance(entry, dict):
                if set(entry) - {"column", "unit"} or "column" not in entry:
                    raise InputError(f"{field} columns.{name}", entry, 'a table {column = "...", unit = "..."}')
                columns[name] = entry["column"]
                if "unit" in entry:
                    units[name] = entry["unit"]
            else:
                columns[name] = entry
        return cls(columns, units)

    def merged(self, columns: dict | None = None, units: dict | None = None) -> ColumnMap:
        """This map with ``columns``/``units`` entries replacing its own."""
        return ColumnMap({**self.columns, **(columns or {})}, {**self.units, **(units or {})})


def _canonical(name: str) -> str | None:
    key = str(name).strip().lower()
    key = ALIASES.get(key, key)
    return key if key in QUANTITIES else None


def unit_factor(quantity: str, unit: str) -> float:
    """SI value of one ``unit`` of ``quantity`` (multiplicative units), checked for the
    quantity's dimension (:class:`~stickslip.errors.UnitError` naming the quantity)."""
    kind, _, si, description = QUANTITIES[quantity]
    try:
        return parse_quantity(f"unit of {quantity}", f"1 {unit}", kind)
    except UnitError as exc:
        raise UnitError(
            f"unit of {quantity}", unit, f"a unit of {description} convertible to {si} ({exc.allowed})"
        ) from None


# -- raw readers: name -> column arrays --------------------------------------------------------
class RawTable:
    """A file's columns: ``names``, ``units`` (from the file, LAS only) and chunks."""

    def __init__(self, names, units=None):
        self.names = list(names)
        self.units = dict(units or {})

    def chunks(self, wanted: list[str], size: int) -> Iterator[dict[str, np.ndarray]]:
        raise NotImplementedError


class _InMemory(RawTable):
    def __init__(self, columns: dict[str, np.ndarray], units=None):
        super().__init__(columns, units)
        self.columns = columns

    def chunks(self, wanted, size):
        n = len(next(iter(self.columns.values()))) if self.columns else 0
        for i in range(0, max(n, 1), size):
            yield {name: self.columns[name][i : i + size] for name in wanted}


def _numeric(name: str, values) -> np.ndarray:
    array = np.asarray(values)
    if array.dtype.kind in "Mm":  # datetimes: seconds from the first sample
        seconds = (array - array[0]).astype("timedelta64[ns]").astype(np.int64) / 1e9
        return seconds.astype(float)
    try:
        return array.astype(float)
    except (TypeError, ValueError):
        raise InputError(f"column {name}", str(array[:3].tolist()), "numbers (or date-times for time)") from None


class _Csv(RawTable):
    def __init__(self, path: Path):
        import pandas as pd

        self.path = path
        try:
            head = pd.read_csv(path, sep=None, engine="python", nrows=5)
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
            raise InputError("record", str(path), f"a readable CSV file with a header row ({exc})") from None
        self.sep = _sniffed_separator(path)
        super().__init__([str(c).strip() for c in head.columns])

    def chunks(self, wanted, size):
        import pandas as pd

        names = {c.strip(): c for c in pd.read_csv(self.path, sep=self.sep, nrows=0).columns}
        use = [names[w] for w in wanted]
        try:
            reader = pd.read_csv(self.path, sep=self.sep, usecols=use, chunksize=size)
            for frame in reader:
                yield {w: _csv_column(frame[names[w]], w) for w in wanted}
        except (pd.errors.ParserError, ValueError) as exc:
            raise InputError("record", str(self.path), f"a well-formed CSV file ({exc})") from None


def _csv_column(series, name):
    import pandas as pd

    if series.dtype == object or str(series.dtype).startswith(("str", "string")):
        numeric = pd.to_numeric(series, errors="coerce")
        if numeric.notna().sum() == 0 and series.notna().any():
            try:
                return _numeric(name, pd.to_datetime(series).to_numpy())
            except (ValueError, TypeError):
                pass
        return numeric.to_numpy(dtype=float)
    return _numeric(name, series.to_numpy())


def _sniffed_separator(path: Path) -> str:
    import csv

    with open(path, newline="", encoding="utf-8", errors="replace") as stream:
        sample = stream.read(65536)
    try:
        return csv.Sniffer().sniff(sample, delimiters=",;\t| ").delimiter
    except csv.Error:
        return ","


class _Parquet(RawTable):
    def __init__(self, path: Path):
        import pyarrow.parquet as pq

        try:
            self.file = pq.ParquetFile(path)
        except Exception as exc:  # pyarrow raises ArrowInvalid / OSError subclasses
            raise InputError("record", str(path), f"a readable Parquet file ({exc})") from None
        super().__init__(self.file.schema_arrow.names)

    def chunks(self, wanted, size):
        for batch in self.file.iter_batches(batch_size=size, columns=wanted):
            yield {w: _numeric(w, batch.column(w).to_numpy(zero_copy_only=False)) for w in wanted}


def _mat(path: Path) -> RawTable:
    from scipy.io import loadmat

    try:
        content = loadmat(path)
    except NotImplementedError:
        raise InputError("record", str(path), "a MATLAB v4-v7.2 file (save v7.3 files with -v7)") from None
    except (ValueError, OSError, TypeError) as exc:
        raise InputError("record", str(path), f"a readable MATLAB .mat file ({exc})") from None
    columns = {}
    for name, value in content.items():
        if name.startswith("__") or not isinstance(value, np.ndarray) or value.dtype.kind not in "iuf":
            continue
        if value.ndim == 2 and 1 in value.shape:
            columns[name] = value.ravel().astype(float)
    return _InMemory(columns)


def _las(path: Path) -> RawTable:
    import lasio

    try:
        las = lasio.read(str(path))
    except Exception as exc:  # lasio raises many kinds for a malformed file
        raise InputError("record", str(path), f"a readable LAS file ({exc})") from None
    columns, units = {}, {}
    for curve in las.curves:
        columns[curve.mnemonic] = np.asarray(curve.data, dtype=float)
        if curve.unit:
            units[curve.mnemonic] = curve.unit
    return _InMemory(columns, units)


#: format -> (suffixes, reader(path) -> RawTable)
READERS = {
    "csv": ((".csv", ".txt", ".tsv"), _Csv),
    "parquet": ((".parquet", ".pq"), _Parquet),
    "mat": ((".mat",), _mat),
    "las": ((".las",), _las),
}


def open_table(path: str | Path, format: str | None = None) -> tuple[RawTable, str]:
    """The file's raw table and its format name (by suffix unless ``format`` is given)."""
    path = Path(path)
    if format is None:
        suffix = path.suffix.lower()
        format = next((name for name, (suffixes, _) in READERS.items() if suffix in suffixes), None)
        if format is None:
            known = ", ".join(s for suffixes, _ in READERS.values() for s in suffixes)
            raise InputError("record", str(path), f"a file ending in {known} (or give --format)")
    if format not in READERS:
        raise InputError("--format", format, "one of " + ", ".join(READERS))
    if not path.is_file():
        raise InputError("record", str(path), "an existing record file")
    return READERS[format][1](path), format


@dataclass(frozen=True)
class Columns:
    """The resolved mapping of one file: quantity -> (column, unit, SI factor)."""

    entries: dict

    def describe(self) -> dict:
        return {q: {"column": c, "unit": u, "si_factor": f} for q, (c, u, f) in self.entries.items()}


def resolve_columns(table: RawTable, column_map: ColumnMap, required=("time",)) -> Columns:
    """Match quantities to the table's columns (module doc); a named column that is not in
    the file, or a required quantity that is found nowhere, is refused."""
    by_lower = {}
    for name in table.names:
        by_lower.setdefault(name.strip().lower(), name)
    entries = {}
    listing = ", ".join(table.names[:30]) + (" ..." if len(table.names) > 30 else "")
    for quantity in QUANTITIES:
        if quantity in column_map.columns:
            wanted = column_map.columns[quantity]
            column = wanted if wanted in table.names else by_lower.get(wanted.strip().lower())
            if column is None:
                raise InputError(f"column {quantity}", wanted, f"a column of the file: {listing}")
        else:
            column = by_lower.get(quantity)
            if column is None:
                alias = next((a for a, q in ALIASES.items() if q == quantity and a in by_lower), None)
                column = by_lower.get(alias) if alias else None
            if column is None:
                if quantity in required:
                    raise InputError(
                        f"column {quantity}", None, f"a column named in the column map (--column), one of: {listing}"
                    )
                continue
        unit = column_map.units.get(quantity) or table.units.get(column) or QUANTITIES[quantity][1]
        entries[quantity] = (column, unit, _file_unit_factor(quantity, unit))
    for quantity in column_map.units:
        if quantity not in entries:
            raise InputError(f"unit of {quantity}", column_map.units[quantity], "a unit for a quantity in the record")
    return Columns(entries)


def _file_unit_factor(quantity: str, unit: str) -> float:
    try:
        return unit_factor(quantity, unit)
    except UnitError:
        lowered = unit.strip().lower()  # LAS files write RPM, S, N.M
        if lowered != unit:
            try:
                return unit_factor(quantity, lowered.replace(".", "*"))
            except UnitError:
                pass
        raise


def iter_record(
    path: str | Path,
    column_map: ColumnMap = ColumnMap(),
    *,
    format: str | None = None,
    chunk: int = 1_000_000,
    required=("time", "bit_speed"),
) -> tuple[Columns, str, Iterator[dict[str, np.ndarray]]]:
    """(columns, format, chunks): the record's quantities in SI, ``chunk`` samples at a time
    (dict quantity -> array). The column map and units are checked before the first chunk."""
    table, format = open_table(path, format)
    columns = resolve_columns(table, column_map, required)

    def chunks():
        wanted = [column for column, _, _ in columns.entries.values()]
        for raw in table.chunks(list(dict.fromkeys(wanted)), chunk):
            yield {q: raw[c] * factor for q, (c, _, factor) in columns.entries.items()}

    return columns, format, chunks()


def read_record(
    path: str | Path,
    column_map: ColumnMap = ColumnMap(),
    *,
    format: str | None = None,
    required=("time", "bit_speed"),
):
    """The whole record as an xarray Dataset (module doc)."""
    import xarray as xr

    columns, format, chunks = iter_record(path, column_map, format=format, required=required)
    parts: dict[str, list] = {}
    for piece in chunks:
        for name, values in piece.items():
            parts.setdefault(name, []).append(values)
    data = {name: np.concatenate(values) if values else np.empty(0) for name, values in parts.items()}
    time = check_time(data.get("time", np.empty(0)))
    quality = sampling_summary(time)
    variables = {}
    for quantity, (column, unit, _) in columns.entries.items():
        if quantity == "time":
            continue
        variables[quantity] = (
            "time",
            data[quantity],
            {
                "units": QUANTITIES[quantity][2],
                "long_name": QUANTITIES[quantity][3],
                "source_column": column,
                "source_unit": unit,
            },
        )
    dataset = xr.Dataset(
        variables,
        coords={"time": ("time", time, {"units": "s", "source_column": columns.entries["time"][0]})},
        attrs={
            "source": str(path),
            "format": format,
            "columns": columns.describe(),
            "sampling": quality,
        },
    )
    return dataset


def sampling_summary(time: np.ndarray, gap_factor: float = 1.5, irregular_tolerance: float = 0.01) -> dict:
    """Samples, duration, nominal interval and rate, irregular intervals and gaps of a
    checked time axis (the analysis' definitions)."""
    h = float(np.median(np.diff(time)))
    steps = np.diff(time)
    gaps = np.flatnonzero(steps > gap_factor * h)
    return {
        "samples": int(time.size),
        "duration_s": float(time[-1] - time[0] + h),
        "sample_interval_s": h,
        "sample_rate_Hz": 1.0 / h if h > 0 else math.inf,
        "irregular_intervals": int(np.count_nonzero(np.abs(steps - h) > irregular_tolerance * h)),
        "gaps": [{"start": float(time[i]), "end": float(time[i + 1])} for i in gaps],
    }


def follow_csv(path: str | Path, column_map: ColumnMap = ColumnMap(), *, required=("time", "bit_speed")):
    """A CSV record that is still being written, read incrementally: each call of the
    returned function gives the quantities (SI arrays) of the complete lines added since the
    last call (empty arrays when none). A partly written last line waits for its newline."""
    import csv
    import io as _io

    path = Path(path)
    if not path.is_file():
        raise InputError("record", str(path), "an existing CSV record file")
    with open(path, newline="", encoding="utf-8") as stream:
        header_line = stream.readline()
        if not header_line.endswith("\n"):
            raise InputError("record", str(path), "a CSV file with a complete header line")
        offset = stream.tell()
    separator = _sniffed_separator(path)
    names = [n.strip() for n in next(csv.reader([header_line], delimiter=separator))]
    columns = resolve_columns(RawTable(names), column_map, required)
    index = {q: names.index(c) for q, (c, _, _) in columns.entries.items()}
    state = {"offset": offset}

    def read_new() -> dict[str, np.ndarray]:
        with open(path, "rb") as stream:
            stream.seek(state["offset"])
            data = stream.read()
        complete = data.rfind(b"\n") + 1
        state["offset"] += complete
        rows = list(csv.reader(_io.StringIO(data[:complete].decode("utf-8")), delimiter=separator))
        rows = [r for r in rows if r]
        out = {}
        for quantity, (_, _, factor) in columns.entries.items():
            values = np.array([float(r[index[quantity]]) if r[index[quantity]].strip() else np.nan for r in rows])
            out[quantity] = values * factor
        return out

    return columns, read_new
