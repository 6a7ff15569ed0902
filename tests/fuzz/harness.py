"""The fault-and-fuzz harness (issue #15 item 6): run one random CLI or API case, classify
what happened and count it.

Outcomes of a case:

* ``ok``: it ran, or refused the input the documented way (API: an
  :class:`~stickslip.errors.InputError` or :class:`~stickslip.errors.SolverError`; CLI:
  exit 0, or exit 1/2 with one ``error:`` line on stderr);
* ``traceback``: any other exception (API), or a traceback / another exit code / a
  multi-line error (CLI) -- an undocumented exception;
* ``hang``: it ran past :data:`DEADLINE` seconds of wall time (the CLI calls carry
  ``--max-time``, so only a computation that never reports progress can get there);
* ``violation``: it ran but broke an invariant (non-finite samples or JSON, phases that
  do not tile the run, a moving stuck bit, a verdict against the regime rules);
* ``memory``: it needed more memory than the resource estimates allow a run
  (:func:`stickslip.models.resources.limits`): every case runs under an address-space
  limit (RLIMIT_AS) of the process's size at its start plus that allowance
  (:func:`memory_cap`), so a case that outgrows its estimate fails by name (a MemoryError,
  or the CLI's "out of memory" line) instead of growing until the kernel kills the whole
  session (one full fuzz run was OOM-killed at 24 GB with the case unknown, stop 18).

:data:`COUNTS` gathers them per session; ``tests/fuzz/conftest.py`` prints them.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import resource
import sys
import time
import warnings
from collections import Counter

import numpy as np

from stickslip.errors import InputError, SolverError

DEADLINE = 60.0  # s of wall time per case: past it a case is a hang (the CLI gets --max-time 20)
COUNTS: Counter = Counter()
EXAMPLES: list[str] = []  # the first few bad cases, for the report


def record(kind: str, outcome: str, detail: str = "") -> None:
    COUNTS["cases"] += 1
    COUNTS[f"cases {kind}"] += 1
    COUNTS[outcome] += 1
    if outcome != "ok":
        COUNTS[f"{outcome} {kind}"] += 1
        if len(EXAMPLES) < 20:
            EXAMPLES.append(f"{outcome} ({kind}): {detail}")


class Violation(AssertionError):
    """An invariant broken by a run that finished."""


def _address_space() -> int:
    """This process's virtual size [bytes] (VmSize of /proc/self/status; 0 if unknown)."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("VmSize:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


@contextlib.contextmanager
def memory_cap():
    """Run the block under RLIMIT_AS = the process's size now + the memory a run may be
    estimated to need (module doc); the soft limit is restored afterwards. Where the
    process's size cannot be read, the block runs uncapped."""
    from stickslip.models.resources import limits

    size = _address_space()
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    if not size:
        yield
        return
    cap = size + int(limits()[0])
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def run_cli(arguments: list[str]) -> tuple[int, str, str, float]:
    """Run ``stickslip ARGUMENTS`` in this process: (exit code, stdout, stderr, seconds)."""
    from stickslip.cli.app import main

    out, err = io.StringIO(), io.StringIO()
    argv = sys.argv
    sys.argv = ["stickslip", *arguments]
    start = time.perf_counter()
    code = 0
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), warnings.catch_warnings():
            main()
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    finally:
        sys.argv = argv
    return code, out.getvalue(), err.getvalue(), time.perf_counter() - start


def classify_cli(arguments: list[str]) -> tuple[str, str]:
    """(outcome, detail) of one CLI case (module doc)."""
    try:
        with memory_cap():
            code, stdout, stderr, seconds = run_cli(arguments)
    except MemoryError:
        return "memory", f"{arguments!r}: MemoryError past the estimates' allowance"
    except Exception as exc:  # noqa: BLE001 -- escaped main(): an undocumented exception
        return "traceback", f"{arguments!r}: {type(exc).__name__}: {exc}"
    shown = f"{arguments!r} -> {code}: {stderr.strip()[-300:]}"
    if seconds > DEADLINE:
        return "hang", f"{shown} ({seconds:.0f} s)"
    if "out of memory" in stderr:  # the CLI's one line for a MemoryError: past the allowance
        return "memory", shown
    if "Traceback" in stderr or code not in (0, 1, 2):
        return "traceback", shown
    lines = [line for line in stderr.strip().splitlines() if line.strip()]
    if code != 0:
        errors = [line for line in lines if line.startswith("error:")]
        others = [line for line in lines if not line.startswith(("error:", "warning:", "note:"))]
        if len(errors) != 1 or others:
            return "traceback", shown
    elif "--json" in arguments:
        try:
            json.loads(stdout, parse_constant=lambda name: (_ for _ in ()).throw(ValueError(name)))
        except ValueError as exc:
            return "violation", f"{shown}: stdout is not strict JSON ({exc})"
    return "ok", ""


# -- API: random pendulums ------------------------------------------------------------
def pendulum_invariants(pendulum, duration: float) -> None:
    """Run the closed form and check the run and its summary (module doc); raises
    :class:`Violation`, or the documented errors."""
    from stickslip.analysis.outcome import WINDOW_FRACTION, summarise
    from stickslip.solvers.closed_form import simulate

    run = simulate(pendulum, duration)
    phases = run.phases
    if not phases or phases[0].start != 0.0 or phases[-1].end != duration:
        raise Violation("phases do not start at 0 and end at the duration")
    for a, b in zip(phases, phases[1:]):
        if a.end != b.start or b.end < b.start:
            raise Violation(f"phases do not tile the run at t = {a.end}")
    if any(ph.kind == "stick" and ph.bit_speed != 0.0 for ph in phases):
        raise Violation("a stick phase starts with a moving bit")
    t = np.linspace(0.0, duration, 501)
    samples = run.sample(t)
    for key, values in samples.items():
        if key != "stuck" and not np.isfinite(values).all():
            raise Violation(f"non-finite {key}")
    if np.any(samples["bit_speed"][samples["stuck"]] != 0.0):
        raise Violation("a stuck bit moves")
    summary = summarise(run, pendulum.rotary_speed, 2.0 * math.pi / pendulum.natural_frequency)
    for key, value in summary.to_dict().items():
        if isinstance(value, float) and not math.isfinite(value) and key != "critical_wob":
            raise Violation(f"summary {key} = {value}")
    if summary.severity is not None and summary.severity < 0:
        raise Violation("negative severity")
    # the regime rules (README "regimes"; analysis/outcome.py)
    start = duration * (1.0 - WINDOW_FRACTION)
    stuck_time = sum(max(0.0, ph.end - max(ph.start, start)) for ph in phases if ph.kind == "stick" and ph.end > start)
    if summary.stick_slip and not stuck_time > 0.0:
        raise Violation("verdict: stick-slip without a stick phase of nonzero length in the window")
    last = phases[-1]
    if last.kind == "stick" and last.start <= start and summary.regime != "stuck":
        raise Violation(f"verdict: stuck through the whole window, summarised as {summary.regime}")
    breaks = [ph for ph in phases if ph.kind == "slip" and ph.start > start and ph.bit_speed == 0.0]
    if summary.stick_slip and not breaks:
        raise Violation("verdict: stick-slip without a break-away in the window (one slip, then stuck: 'stuck')")


def classify_api(call) -> tuple[str, str]:
    """(outcome, detail) of ``call()``: documented errors are ``ok``."""
    start = time.perf_counter()
    try:
        with memory_cap(), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            call()
    except MemoryError:
        return "memory", f"{getattr(call, 'label', call)}: MemoryError past the estimates' allowance"
    except Violation as exc:
        return "violation", f"{getattr(call, 'label', call)}: {exc}"
    except (InputError, SolverError):
        pass
    except Exception as exc:  # noqa: BLE001 -- the point: anything else is undocumented
        return "traceback", f"{getattr(call, 'label', call)}: {type(exc).__name__}: {exc}"
    if time.perf_counter() - start > DEADLINE:
        return "hang", f"{getattr(call, 'label', call)}"
    return "ok", ""


def labelled(label: str, function):
    function.label = label
    return function
