"""A resumable store of finished sweep chunks: nothing lost, nothing mixed.

A store is a folder holding ``manifest.json`` (the sweep's fingerprint: case, model,
grid, chunking and stickslip version) and one ``chunk-NNNNNN.npz`` per finished chunk,
each written to a temporary file and renamed (:mod:`stickslip.io.files`), so a killed sweep
leaves only whole chunks. Rerunning the same sweep on the store computes only the
missing chunks; a sweep with another fingerprint is refused, in one line naming the
fields of the description that differ from the stored one (:func:`describe_change`), or,
with ``fresh``, the old store is discarded first.

A sweep holds the store's lock (``.lock``, an OS file lock through :mod:`filelock`, which
the OS releases when the process dies, even by SIGKILL) from opening to :meth:`close`, so
two sweeps never write one store. A process killed in the middle of writing a chunk
leaves a dotted ``.chunk-NNNNNN.npz.*.tmp`` beside the whole chunks: it is never read as
a result, and the next sweep that takes the lock deletes it.
"""

from __future__ import annotations

import hashlib
import io as _io
import json
import shutil
from pathlib import Path

import numpy as np
from filelock import FileLock, Timeout

from ..errors import InputError
from ..io.files import atomic_write_bytes, atomic_write_text, is_temporary


def fingerprint(description: dict) -> str:
    """SHA-256 of the canonical JSON of ``description``."""
    text = json.dumps(description, sort_keys=True, default=repr, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _leaves(value, prefix: str = "") -> dict:
    """``{"a.b": leaf}`` for every leaf of nested dicts (lists are leaves)."""
    if not isinstance(value, dict):
        return {prefix: value}
    leaves = {}
    for key, item in value.items():
        leaves.update(_leaves(item, f"{prefix}.{key}" if prefix else str(key)))
    return leaves


def _shown(value) -> str:
    """A stored leaf in a few characters (a long grid as its size and ends)."""
    if value is _ABSENT:
        return "absent"
    if isinstance(value, list) and len(value) > 3:
        return f"{len(value)} values {value[0]}..{value[-1]}"
    text = json.dumps(value, default=repr)
    return text if len(text) <= 40 else text[:37] + "..."


_ABSENT = object()


def describe_change(stored, description: dict, limit: int = 3) -> str:
    """What differs between a store's manifest ``stored`` and the sweep ``description``, in
    one phrase: the first ``limit`` differing fields (dotted, e.g. ``case.damping_ratio was
    0.1, now 0.2``) with their stored and current values, and how many more there are.

    ``stored`` is the manifest as read (a dict with ``sweep``, the description it was written
    for), or None where it could not be read.
    """
    if not isinstance(stored, dict):
        return "its manifest.json is not a stickslip sweep manifest"
    old = stored.get("sweep")
    if not isinstance(old, dict):
        return "its manifest.json does not describe its sweep (an older store)"
    # the manifest holds the description as JSON (tuples as lists, others as repr): compare like with like
    new = json.loads(json.dumps(description, sort_keys=True, default=repr))
    old_leaves, new_leaves = _leaves(old), _leaves(new)
    changed = [
        key
        for key in sorted(old_leaves.keys() | new_leaves.keys())
        if old_leaves.get(key, _ABSENT) != new_leaves.get(key, _ABSENT)
    ]
    if not changed:
        return "same description, another fingerprint (a store written by another stickslip version)"
    parts = [
        f"{key} was {_shown(old_leaves.get(key, _ABSENT))}, now {_shown(new_leaves.get(key, _ABSENT))}"
        for key in changed[:limit]
    ]
    more = f" and {len(changed) - limit} more" if len(changed) > limit else ""
    return "; ".join(parts) + more


class ChunkStore:
    """Finished chunks of one sweep in ``path`` (module doc).

    Parameters
    ----------
    path : Path
        Store folder (created if missing).
    description : dict
        What the sweep is (JSON-serialisable); its fingerprint guards resumption.
    fresh : bool
        Discard an existing store of another sweep instead of refusing it.

    Notes
    -----
    Use it as a context manager (or call :meth:`close`): it holds the store's lock.
    """

    LOCK = ".lock"

    def __init__(self, path: str | Path, description: dict, fresh: bool = False):
        self.path = Path(path)
        self.key = fingerprint(description)
        manifest = self.path / "manifest.json"
        if (
            self.path.exists()
            and not manifest.is_file()
            and any(p.name != self.LOCK and not is_temporary(p) for p in self.path.iterdir())
        ):
            raise InputError(
                "store",
                str(self.path),
                "an empty folder or a stickslip sweep store (it holds other files and no manifest.json, "
                "so it is not discarded, not even with --fresh) -- give another output folder",
            )
        self.path.mkdir(parents=True, exist_ok=True)
        self._lock = FileLock(self.path / self.LOCK)
        try:
            self._lock.acquire(timeout=0)
        except Timeout:
            raise InputError(
                "store",
                str(self.path),
                "a store no other running sweep is writing (wait for it, or use another output folder)",
            ) from None
        try:
            self._open(manifest, description, fresh)
        except BaseException:
            self.close()
            raise

    def _open(self, manifest: Path, description: dict, fresh: bool) -> None:
        for leftover in self.path.iterdir():  # temporaries of a killed writer: we hold the lock
            if is_temporary(leftover):
                leftover.unlink(missing_ok=True)
        if manifest.is_file():
            try:
                stored = json.loads(manifest.read_text(encoding="utf-8"))
                old = stored.get("fingerprint")
            except (OSError, ValueError, AttributeError):  # unreadable, not JSON, not an object
                stored, old = None, None
            if old != self.key:
                if not fresh:
                    raise InputError(
                        "store",
                        str(self.path),
                        f"a store of this same sweep (it holds another sweep: {describe_change(stored, description)})"
                        " -- use --fresh to discard it (or delete that folder), or another output folder",
                    )
                for entry in self.path.iterdir():
                    if entry.name != self.LOCK:
                        shutil.rmtree(entry) if entry.is_dir() else entry.unlink()
        if not manifest.is_file():
            atomic_write_text(
                manifest,
                json.dumps({"fingerprint": self.key, "sweep": description}, indent=1, sort_keys=True, default=repr),
            )

    def close(self) -> None:
        """Release the store's lock (the chunks stay)."""
        self._lock.release()

    def __enter__(self) -> ChunkStore:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _chunk(self, index: int) -> Path:
        return self.path / f"chunk-{index:06d}.npz"

    def load(self, count: int, valid=None) -> dict[int, tuple[dict[str, np.ndarray], list[str]]]:
        """The finished chunks below ``count``: index -> (arrays, failure messages).

        Each chunk file is read once; one that cannot be read (impossible with atomic
        writes, but a disk can fail: truncated, corrupted) or that ``valid(index, arrays,
        failures)`` rejects (the sweep's schema: names, dtypes, lengths, value ranges; a
        damaged or tampered file) is deleted, to be computed again.
        """
        done = {}
        for index in range(count):
            path = self._chunk(index)
            if not path.is_file() or path.is_symlink():
                continue
            try:
                with np.load(path, allow_pickle=False) as data:
                    arrays = {k: data[k] for k in data.files if k != "_failures"}
                    failures = json.loads(str(data["_failures"]))
                if not isinstance(failures, list) or not all(isinstance(f, str) for f in failures):
                    raise ValueError("failures")
                if valid is not None and not valid(index, arrays, failures):
                    raise ValueError("schema")
            except Exception:  # noqa: BLE001 -- any damage (zlib, EOF, zip, schema) means: recompute
                path.unlink(missing_ok=True)
                continue
            done[index] = (arrays, failures)
        return done

    def write(self, index: int, arrays: dict[str, np.ndarray], failures: list[str]) -> None:
        """Store one finished chunk atomically."""
        buffer = _io.BytesIO()
        np.savez(buffer, **arrays, _failures=np.array(json.dumps(failures)))
        atomic_write_bytes(self._chunk(index), buffer.getvalue(), clean=False)  # cleaned at opening
