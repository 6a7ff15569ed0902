"""Directional survey tables (CSV) -> :class:`~stickslip.physics.survey.Survey`.

A survey table has one row per station and a header naming the columns with units in
parentheses, e.g. the Volve 15/9-F-5 survey::

    MD (m RKB);Inc (deg);Azim (deg);TVD (m RKB);E/W (m);N/S (m);DLS (deg/30m)

Columns recognised (case and punctuation ignored): measured depth ``md`` /
``measured depth`` / ``depth`` (m, ft; a datum word after the unit, ``m RKB``, is allowed),
inclination ``inc`` / ``inclination`` (deg, rad), azimuth ``azi`` / ``azim`` / ``azimuth``
(deg, rad); units default to m and degrees. Other columns (TVD, N/S, E/W, DLS: computed
from these three) are ignored. ``,``, ``;`` or tab separated (sniffed).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from ..errors import InputError
from ..physics.survey import Survey
from .tables import HEADER as _HEADER
from .tables import read_table_text, table_rows

_NAMES = {
    "md": ("md", "measured depth", "depth", "mdepth"),
    "inclination": ("inc", "incl", "inclination"),
    "azimuth": ("azi", "azim", "azimuth", "az"),
}
_LENGTH = {"m": 1.0, "ft": 0.3048, "feet": 0.3048}
_ANGLE = {"deg": 1.0, "degree": 1.0, "degrees": 1.0, "°": 1.0, "rad": 180.0 / math.pi}


def parse_survey_table(text: str, source: str = "") -> Survey:
    """Read a survey from CSV text (module doc)."""
    rows, _ = table_rows(text, source, "survey table", 3, "a header line and at least two stations")
    columns: dict[str, tuple[int, float]] = {}
    for index, raw in enumerate(rows[0]):
        match = _HEADER.match(raw)
        words = " ".join(re.sub(r"[^a-z0-9°]+", " ", (match.group("name") if match else raw).lower()).split())
        role = next((r for r, names in _NAMES.items() if words in names), None)
        if role is None or role in columns:
            continue
        unit = ((match.group("unit") or "").strip().split() or [""])[0].lower() if match else ""
        table = _LENGTH if role == "md" else _ANGLE
        if not unit:
            unit = "m" if role == "md" else "deg"
        if unit not in table:
            raise InputError(f"column '{raw.strip()}'", unit, "a unit of " + ", ".join(table))
        columns[role] = (index, table[unit])
    for role in _NAMES:
        if role not in columns:
            article = "an" if role[0] in "aeiou" else "a"
            raise InputError(
                "survey table header", rows[0], f"{article} {role} column (e.g. MD (m); Inc (deg); Azim (deg))"
            )
    values: dict[str, list[float]] = {role: [] for role in _NAMES}
    for number, row in enumerate(rows[1:], start=2):
        for role, (index, factor) in columns.items():
            cell = row[index].strip() if index < len(row) else "(missing)"
            try:
                values[role].append(float(cell) * factor)
            except ValueError:
                raise InputError(f"{source or 'survey'} line {number} {role}", cell, "a number") from None
    return Survey.from_degrees(values["md"], values["inclination"], values["azimuth"])


def read_survey_table(path: str | Path) -> Survey:
    """Read a survey table file (:func:`parse_survey_table`)."""
    return parse_survey_table(read_table_text(path, "SURVEY"), str(path))


def survey_table_dict(survey: Survey) -> dict:
    """The ``[well.survey]`` table of a case file for ``survey`` (angles in degrees, as
    surveys are written; radians converted with numpy.degrees)."""
    import numpy as np

    return {
        "md": list(survey.md),
        "inclination": np.degrees(survey.inclination).tolist(),
        "azimuth": np.degrees(survey.azimuth).tolist(),
    }
