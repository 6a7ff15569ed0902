"""What the command groups share: options, the error guard, case building from flags,
output helpers and the progress bar.

Flags mean the same on every command that has them:

* ``--json``: print one JSON object (SI keys with unit suffixes) on stdout instead of a
  table; nothing else goes to stdout, so it is always parseable (warnings, errors and
  progress bars go to stderr).
* ``--csv FILE``: write the command's data as CSV (SI columns) into FILE; ``map`` and
  ``risk``, whose outputs all go into ``--out DIR``, take ``--csv`` as a switch that adds
  the CSV files there.
* ``--plot DIR``: write the command's figures (PNG) into DIR (``map``/``risk``:
  ``--plots/--no-plots`` into ``--out``).
* ``--quiet``: no progress bar. A bar appears on stderr, after about a second, on the
  commands that can run for long (``run`` of a simulated model, ``critical`` by bisection,
  ``compare``, ``map``, ``risk``), and only when stderr is a terminal.
"""

from __future__ import annotations

import contextlib
import errno
import math
import os
import sys
import threading
import time
import warnings
from functools import lru_cache
from pathlib import Path
from typing import Annotated, Optional

import typer

from ..errors import InputError, LongRunWarning, PhysicsWarning, SolverError
from ..solvers.progress import check_deadline
from ..units import parse_quantity

CaseArg = Annotated[str, typer.Argument(help="Built-in case name or a TOML case file.")]
WobOpt = Annotated[Optional[str], typer.Option("--wob", help="Weight on bit, e.g. '160 kN', '36 klbf' (bare: N).")]
RpmOpt = Annotated[
    Optional[str], typer.Option("--rpm", help="Rotary speed, e.g. '100 rpm', '10.47 rad/s' (bare: rpm).")
]
ZetaOpt = Annotated[Optional[float], typer.Option("--damping-ratio", help="Damping ratio zeta [-].")]
ModelOpt = Annotated[Optional[str], typer.Option("--damping-model", help="paper | absolute | relative.")]
MusOpt = Annotated[Optional[float], typer.Option("--mu-static", help="Static friction coefficient [-].")]
MukOpt = Annotated[Optional[float], typer.Option("--mu-kinetic", help="Kinetic friction coefficient [-].")]
RadiusOpt = Annotated[
    Optional[str], typer.Option("--bit-radius", help="Bit radius R_B, e.g. '108 mm', '4.25 in' (bare: m).")
]
InertiaOpt = Annotated[Optional[str], typer.Option("--inertia", help="Equivalent inertia J (bare: kg*m^2).")]
StiffOpt = Annotated[Optional[str], typer.Option("--stiffness", help="Torsional stiffness K_D (bare: N*m/rad).")]
DurationOpt = Annotated[Optional[str], typer.Option("--duration", help="Simulated time, e.g. '60 s' (bare: s).")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object (SI keys) instead of a table.")]
StringModelOpt = Annotated[
    Optional[str], typer.Option("--model", help="String model: pendulum | lumped | distributed.")
]
ElementsOpt = Annotated[
    Optional[int], typer.Option("--elements", help="Lumped elements (or distributed cells) over the string.")
]
ElementLengthOpt = Annotated[
    Optional[str], typer.Option("--element-length", help="Lumped element / distributed cell length (bare: m).")
]
SetOpt = Annotated[
    Optional[list[str]],
    typer.Option(
        "--set",
        help="Override a case-file value, TABLE.KEY=VALUE, e.g. friction.law=stribeck, "
        "top.kind=pi, top.tuning=soft-torque, model.bha=rigid (repeatable).",
    ),
]


def fail(message: str, code: int) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


@contextlib.contextmanager
def guard():
    """Turn input errors into one line + exit 2, solver errors into exit 1; echo warnings."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", PhysicsWarning)
        record = warnings.showwarning  # catch_warnings(record=True) appends through it

        def show(message, category, *args, **kwargs):
            if issubclass(category, LongRunWarning):  # an estimate: say it before the wait
                typer.echo(f"note: {message}", err=True)
                return
            record(message, category, *args, **kwargs)

        warnings.showwarning = show
        try:
            yield
        except InputError as exc:
            fail(str(exc), 2)
        except SolverError as exc:
            fail(str(exc), 1)
        except MemoryError:  # the estimates (stickslip.models.resources) should have refused it
            fail("out of memory: make the problem smaller (fewer elements, cells, points or a shorter run)", 1)
        except OSError as exc:  # the writers name the user's path (stickslip.io.files)
            target = f" {exc.filename}" if exc.filename else ""
            if exc.errno in _PATH_ERRNOS:  # the path given cannot be written: a usage error
                fail(f"cannot write{target}: {exc.strerror or exc} (give another output path)", 2)
            fail(f"cannot write{target}: {exc.strerror or exc}", 1)  # a full disk, an I/O error
        finally:
            seen = set()
            for item in caught:
                text = str(item.message)
                if issubclass(item.category, PhysicsWarning) and text not in seen:
                    seen.add(text)
                    typer.echo(f"warning: {text}", err=True)


#: OSError numbers that mean "this path cannot be written" (exit 2, like other bad input);
#: the rest (ENOSPC, EDQUOT, EIO, ...) are faults of the machine (exit 1)
_PATH_ERRNOS = frozenset(
    getattr(errno, name)
    for name in ("ENOTDIR", "EISDIR", "EACCES", "EPERM", "EROFS", "ENOENT", "ENAMETOOLONG", "EEXIST", "ELOOP", "EINVAL")
    if hasattr(errno, name)
)

#: Each case-changing flag: build_case's argument -> (the Case field it sets, the flag, the
#: dimension its text is parsed in, or None for a plain number or name).
_CASE_FLAGS = {
    "wob": ("wob", "--wob", "force"),
    "rpm": ("rotary_speed", "--rpm", "angular_speed"),
    "damping_ratio": ("damping_ratio", "--damping-ratio", None),
    "damping_model": ("damping_model", "--damping-model", None),
    "mu_static": ("mu_static", "--mu-static", None),
    "mu_kinetic": ("mu_kinetic", "--mu-kinetic", None),
    "bit_radius": ("bit_radius", "--bit-radius", "length"),
    "inertia": ("inertia", "--inertia", "inertia"),
    "stiffness": ("stiffness", "--stiffness", "stiffness"),
    "duration": ("duration", "--duration", "time"),
    "model": ("model", "--model", None),
    "elements": ("elements", "--elements", None),
    "element_length": ("element_length", "--element-length", "length"),
}
#: Case field -> the flag that sets it (an InputError on that field names the flag).
_FLAGS = {fld: flag for fld, flag, _ in _CASE_FLAGS.values()}
#: Flags that replace one another: a number of elements or an element length.
_EXCLUSIVE = {"elements": "element_length", "element_length": "elements"}


def build_case(case, sets=None, **flags):
    """The case file or built-in ``case`` (with ``--set`` overrides ``sets``) changed by the
    command's flags (keyword arguments named as in :data:`_CASE_FLAGS`; None: not given).
    A flag's bad value is an InputError naming the flag."""
    from ..config.casefile import load_case
    from ..errors import quiet_physics

    unknown = sorted(set(flags) - set(_CASE_FLAGS))
    if unknown:
        raise TypeError(f"build_case() got unknown flags {unknown}")
    given = {name: value for name, value in flags.items() if value is not None}
    # with flags the file's case is not the one run: its notes come from the replaced case
    with quiet_physics() if given else contextlib.nullcontext():
        base = load_case(case, sets)
    if not given:
        return base
    changes = {}
    for name, value in given.items():
        fld, flag, dimension = _CASE_FLAGS[name]
        changes[fld] = value if dimension is None else parse_quantity(flag, value, dimension)
        if name in _EXCLUSIVE:
            changes.setdefault(_CASE_FLAGS[_EXCLUSIVE[name]][0], None)
    try:
        return base.replace(**changes)
    except InputError as exc:
        if exc.field in _FLAGS:  # the case file's own values were checked when loaded
            raise type(exc)(_FLAGS[exc.field], exc.value, exc.allowed) from None
        raise


def fmt(value, unit: str = "", digits: int = 5) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float) and math.isinf(value):
        return "none (∞)" if value > 0 else "−∞"
    return f"{value:.{digits}g} {unit}".strip()


def quantity_table(title: str, rows: list[tuple[str, str]]):
    """A two-column quantity/value table."""
    from rich.table import Table

    table = Table(title=title, show_header=True, header_style="bold")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for name, value in rows:
        table.add_row(name, value)
    return table


QuietOpt = Annotated[bool, typer.Option("--quiet", help="No progress bar on stderr (for scripts).")]
CsvFileOpt = Annotated[
    Optional[Path], typer.Option("--csv", metavar="FILE", help="Write the printed rows as CSV (SI columns) into FILE.")
]


@lru_cache(maxsize=1)
def console():
    """The stdout console for tables and results (rich is imported on first print)."""
    from rich.console import Console

    return Console(highlight=False, markup=False, soft_wrap=True, width=None if sys.stdout.isatty() else 140)


class ProgressBar:
    """A rich progress bar on stderr, fed by the engine's ``progress(done, total)`` callback.

    It appears once the work has run for ``delay`` seconds (default 1 s, or the
    environment's ``STICKSLIP_PROGRESS_DELAY``; quick commands print nothing), only when
    enabled and stderr is a terminal; ``points`` shows done/total and
    a rate (a sweep's points), otherwise a percentage. Use as a context manager; the
    instance itself is the callback.

    Inside the ``with`` block the bar opens after ``delay`` whether or not the engine has
    reported yet (a timer thread): work that reports late or seldom -- the solvers'
    compilation on their first use, one long probe of a bisection, a closed-form map that
    reports once at its end -- still shows a bar whose elapsed time runs, not a silent
    terminal. Before the first report the bar has no total (rich's pulsing bar).
    """

    def __init__(self, label: str, enabled: bool = True, *, points: bool = False, delay=None, stream=None):
        if delay is None:
            delay = float(os.environ.get("STICKSLIP_PROGRESS_DELAY", "1.0"))
        self.label, self.points, self.delay = label, points, delay
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled and self.stream.isatty()
        self.start = time.perf_counter()
        self.bar = None
        self.task = None
        self.seen: tuple[float, float] | None = None  # the last (done, total) reported
        self.lock = threading.Lock()  # the timer thread and the engine's reports
        self.timer: threading.Timer | None = None
        self.closed = False

    def __enter__(self) -> ProgressBar:
        self.start = time.perf_counter()
        self.closed = False
        if self.enabled and self.delay <= 0.0:  # no delay: at once (no thread to wait for)
            self._on_time()
        elif self.enabled:
            self.timer = threading.Timer(self.delay, self._on_time)
            self.timer.daemon = True
            self.timer.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __call__(self, done: float, total: float) -> None:
        check_deadline()  # --max-time (stickslip.solvers.progress.deadline)
        if not self.enabled:
            return
        with self.lock:
            self.seen = (done, total)
            if self.closed:
                return
            elapsed = time.perf_counter() - self.start
            if self.bar is None:
                if elapsed <= self.delay:
                    return
                self._open(total)
            self._update(done, total, elapsed)

    def _on_time(self) -> None:
        """The timer's end: open the bar (with the last report, if any) unless done."""
        with self.lock:
            if self.closed or self.bar is not None:
                return
            total = None if self.seen is None else self.seen[1]
            self._open(total)
            if self.seen is not None:
                self._update(*self.seen, time.perf_counter() - self.start)

    def _update(self, done: float, total: float, elapsed: float) -> None:
        if self.points:
            rate = done / max(elapsed, 1e-9)
            self.bar.update(self.task, completed=done, total=total, rate=f"{rate:.3g}")
        else:
            self.bar.update(self.task, completed=done, total=total)

    def _open(self, total: float | None) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TaskProgressColumn,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        counts = (MofNCompleteColumn(), TextColumn("{task.fields[rate]} points/s")) if self.points else ()
        self.bar = Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            *(counts or (TaskProgressColumn(),)),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=Console(file=self.stream),
            transient=False,
        )
        self.bar.start()
        self.task = self.bar.add_task(self.label, total=total, rate="—")

    def close(self) -> None:
        timer = self.timer
        if timer is not None:
            timer.cancel()
        with self.lock:
            self.closed = True
            if self.bar is not None:
                self.bar.stop()
                self.bar = None
        if timer is not None and timer is not threading.current_thread():
            timer.join()
        self.timer = None


def writing(what: str, quiet: bool) -> ProgressBar:
    """The bar of a command's last stage, writing its files (a dataset, CSV, figures: over a
    second on a loaded machine): no total, shown after the delay like every bar."""
    return ProgressBar(f"{what}: writing files", not quiet)


@contextlib.contextmanager
def resumable(store: Path):
    """Ctrl-C in a resumable study: say where the finished chunks are and exit 130."""
    try:
        yield
    except KeyboardInterrupt:
        typer.echo(f"interrupted: finished chunks are kept in {store}/; rerun the same command to resume", err=True)
        raise typer.Exit(130) from None
