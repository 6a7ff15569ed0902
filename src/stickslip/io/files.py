"""Atomic file output: nothing half-written.

Every file is written to a temporary file in the destination folder and renamed over
the target (``os.replace`` is atomic on POSIX and Windows); a report folder is built in
a temporary sibling folder and swapped in as a whole.
"""

from __future__ import annotations

import contextlib
import csv
import io as _io
import json
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np


@contextlib.contextmanager
def atomic_path(path: str | Path):
    """Yield a temporary path beside ``path``; on success it is renamed over ``path``
    (``os.replace``, atomic), on an exception removed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(handle)
    try:
        yield temporary
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)
        raise


def is_temporary(path: str | Path) -> bool:
    """True for a file :func:`atomic_path` creates (``.NAME.RANDOM.tmp``): what a process
    killed before its rename leaves behind."""
    path = Path(path)
    return path.is_file() and path.name.startswith(".") and path.name.endswith(".tmp")


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file + rename)."""
    with atomic_path(path) as temporary, open(temporary, "wb") as stream:
        stream.write(data)
        stream.flush()
        os.fsync(stream.fileno())
    return Path(path)


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


@contextlib.contextmanager
def atomic_directory(path: str | Path):
    """Yield a temporary folder; on success it replaces ``path`` as a whole.

    On an exception the temporary folder is removed and ``path`` is left untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent))
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    old = None
    if path.exists():
        old = path.parent / f".{path.name}.old-{os.getpid()}"
        os.replace(path, old)
    os.replace(staging, path)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def csv_text(columns: dict[str, np.ndarray]) -> str:
    """CSV text of equal-length columns (header = the keys), full float precision."""
    names = list(columns)
    arrays = [np.asarray(columns[name]) for name in names]
    buffer = _io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(names)
    for row in zip(*arrays):
        writer.writerow([_cell(value) for value in row])
    return buffer.getvalue()


def _cell(value):
    if isinstance(value, (bool, np.bool_)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return value


def json_safe(value):
    """Replace non-finite floats by None, numpy scalars by Python ones, recursively."""
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value


def json_text(value) -> str:
    """Strict JSON (no NaN/Infinity)."""
    return json.dumps(json_safe(value), indent=2, allow_nan=False)


def write_netcdf(dataset, path: str | Path) -> Path:
    """Write an xarray dataset as NetCDF-4 (h5netcdf engine) atomically."""
    with atomic_path(path) as temporary:
        dataset.to_netcdf(temporary, engine="h5netcdf")
    return Path(path)


def _unit_suffix(units: str) -> str:
    clean = units.replace("**", "").replace("*", "_").replace("/", "_").replace(" ", "")
    return "" if clean in ("", "1") else "_" + clean


def dataset_columns(dataset, names=None) -> dict[str, np.ndarray]:
    """Columns of a gridded dataset in long form: one row per point, unit-suffixed names
    (a coordinate's ``column_name`` attribute, if any, names its column); a flag variable
    (CF ``flag_values``/``flag_meanings``, e.g. the regime) is written as its words."""
    names = list(names or dataset.data_vars)
    first = dataset[names[0]]
    dims = first.dims
    grids = np.meshgrid(*(dataset[d].values for d in dims), indexing="ij")
    columns = {}
    for d, grid in zip(dims, grids):
        attrs = dataset[d].attrs
        columns[attrs.get("column_name", d) + _unit_suffix(attrs.get("units", ""))] = grid.ravel()
    for name in names:
        if dataset[name].dims == dims:
            attrs = dataset[name].attrs
            values = dataset[name].values.ravel()
            if "flag_meanings" in attrs:
                words = dict(zip(np.asarray(attrs["flag_values"]).tolist(), str(attrs["flag_meanings"]).split()))
                values = np.array([words.get(int(v), "") if v == v else "" for v in values], dtype=object)
            columns[name + _unit_suffix(attrs.get("units", ""))] = values
    return columns
