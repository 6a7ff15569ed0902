"""What the engineers' CSV tables (components, surveys, muds) share: the file read, the
rows and the header cells.

A table is CSV text with ``,``, ``;`` or tab separators (sniffed from the header line);
blank lines and lines starting with ``#`` are skipped. A header cell is a name with an
optional unit in brackets, ``Length (m)``. Spreadsheet files are refused with what to do
(save the sheet as CSV): they are not read.
"""

from __future__ import annotations

import csv
import io as _io
import re
from pathlib import Path

from ..errors import InputError

#: File suffixes of spreadsheets (refused: the sheet is to be saved as CSV).
SPREADSHEETS = frozenset({".xlsx", ".xlsm", ".xls", ".ods", ".numbers"})
#: A header cell: its name and, in brackets, its unit.
HEADER = re.compile(r"^\s*(?P<name>[^()]*?)\s*(?:\((?P<unit>[^()]*)\))?\s*$")


def read_table_text(path: str | Path, field: str) -> str:
    """The text of the table file ``path`` (``field``: the argument that named it, for the
    InputError of a spreadsheet or an unreadable file)."""
    path = Path(path)
    if path.suffix.lower() in SPREADSHEETS:
        raise InputError(field, str(path), "a CSV file (a spreadsheet is not read: save the sheet as CSV)")
    try:
        return path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(field, str(path), f"a readable UTF-8 CSV file ({exc})") from None


def table_rows(text: str, source: str, what: str, least: int, needs: str) -> tuple[list[list[str]], str]:
    """(rows, delimiter): the rows (header first) of CSV ``text`` and its sniffed separator;
    fewer than ``least`` lines is an InputError on ``what`` (e.g. "survey table") that
    ``needs`` (what it must hold)."""
    lines = [line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#")]
    if len(lines) < least:
        raise InputError(what, source or text[:40], needs)
    try:
        delimiter = csv.Sniffer().sniff(lines[0], delimiters=";,\t").delimiter
    except csv.Error:
        delimiter = ","
    return list(csv.reader(_io.StringIO("\n".join(lines)), delimiter=delimiter)), delimiter
