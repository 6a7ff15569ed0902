"""``stickslip reproduce``: a paper's tables and figures with a side-by-side report."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..errors import InputError
from .common import JsonOpt, console, guard


def reproduce(
    paper: Annotated[str, typer.Argument(help="The paper to reproduce: tang2017.")] = "tang2017",
    out: Annotated[Path, typer.Option("--out", help="Report folder (replaced atomically).")] = Path("reproduction"),
    json: JsonOpt = False,
) -> None:
    """Reproduce a paper's tables and figures with a side-by-side report."""
    with guard():
        from ..validation.tang2017 import REPRODUCTIONS

        if paper not in REPRODUCTIONS:
            raise InputError("PAPER", paper, "one of " + ", ".join(REPRODUCTIONS))
        written = REPRODUCTIONS[paper](out)
        if json:
            from ..io.files import json_text

            record = {"paper": paper, "report": str(out / "report.md"), "files": [str(p) for p in written]}
            typer.echo(json_text(record))
            return
        console().print(f"wrote {len(written)} files to {out}/ (report: {out / 'report.md'})")
