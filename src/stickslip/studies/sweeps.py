"""Operating maps and parameter sweeps of any model, in parallel and resumable.

:func:`sweep` evaluates a case over a grid of one or two parameters
(:mod:`stickslip.studies.parameters`) and returns an :class:`xarray.Dataset` with, per point,
what :func:`stickslip.analysis.outcome.summarise` reports after the transient (second half of a
run of the case's duration): ``stick_slip`` (1 / 0, -1 if the point failed),
``regime``, ``severity``, ``period``, slip/stick durations, ``stick_fraction``,
``cycles``, bit-speed extremes, ``peak_bit_speed``, ``speed_ratio``,
``critical_wob`` and a ``status`` (0 ok, 1 input error, 2 solver error, 3 other
error; a failed point never stops the sweep, its message is kept in the attributes).

How points are evaluated:

* the Coulomb pendulum under a prescribed speed, released from break-away, is evaluated
  for whole chunks at once in closed form (:mod:`stickslip.analysis.pendulum_map`), with the
  exact critical WOB per point; its rare corners (zeta >= 1, phi = 0) run the exact
  event solver one by one;
* every other model, friction law or top boundary runs ``build_model(case).simulate()``
  per point (:mod:`stickslip.models`), with the critical WOB by bisection if asked.

Points are cut into fixed chunks (independent of the worker count), which run serially,
in local worker processes (``workers``) or on a Dask cluster (``scheduler`` address,
client or cluster, or ``dask_local`` workers started here). Every chunk runs the same
deterministic code with single-threaded BLAS, so the dataset is bit for bit the same on
every backend (on machines of one CPU kind: BLAS picks its kernels by CPU). With a
``store`` folder each finished chunk is saved as it completes (:mod:`stickslip.studies.store`);
rerunning the same sweep computes only the missing chunks.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import math
import os
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis.outcome import REGIMES, STICK_SLIP_REGIMES
from ..analysis.pendulum_map import case_primitives, evaluate
from ..config.case import Case
from ..errors import InputError, PhysicsWarning, SolverError, quiet_physics
from ..models.defaults import CRITICAL_RTOL
from ..models.resources import check_study
from ..solvers.progress import as_callback
from ..units import KINDS
from .parameters import Parameter, apply_values, parameter
from .store import ChunkStore, fingerprint

#: Output variables: name -> (dtype, units, long name).
VARIABLES = {
    "stick_slip": ("int8", "1", "stick-slip after the transient (1 yes, 0 no, -1 failed point)"),
    "regime": ("int8", "1", "regime after the transient"),
    "status": ("int8", "1", "point status"),
    "severity": ("float64", "1", "bit-speed swing / (2 |rotary speed|) after the transient"),
    "period": ("float64", "s", "mean stick-slip period"),
    "slip_duration": ("float64", "s", "slip time of the last complete cycle"),
    "stick_duration": ("float64", "s", "stick time of the last complete cycle"),
    "stick_fraction": ("float64", "1", "fraction of the window the bit is stuck"),
    "cycles": ("int32", "1", "break-aways in the window"),
    "max_bit_speed": ("float64", "rad/s", "highest bit speed in the window"),
    "min_bit_speed": ("float64", "rad/s", "lowest bit speed in the window"),
    "peak_bit_speed": ("float64", "rad/s", "peak bit speed in the table's direction"),
    "speed_ratio": ("float64", "1", "peak bit speed / |rotary speed|"),
    "critical_wob": ("float64", "N", "critical weight on bit at this point"),
}
STATUS = ("ok", "input-error", "solver-error", "error")
VECTOR_CHUNK = 1 << 16  # points per chunk of the closed-form pendulum
POINT_CHUNK = 4  # points per chunk of simulated models


@dataclass(frozen=True)
class Axis:
    """One swept parameter: its :class:`~stickslip.studies.parameters.Parameter` and SI values."""

    parameter: Parameter
    values: np.ndarray

    @property
    def name(self) -> str:
        return self.parameter.name

    def coordinate(self) -> tuple:
        """(dims, values, attrs) of this axis as a dataset coordinate (SI, display unit in attrs)."""
        par = self.parameter
        return (
            self.name,
            self.values,
            {
                "units": si_units(par),
                "long_name": par.description,
                "display_unit": par.unit,
                "display_scale": par.scale,
                # the CSV column's name: never a unit word other than its own unit (the
                # ``rpm`` axis holds rad/s, so its column is rotary_speed_rad_s)
                "column_name": par.description.replace(" ", "_") if par.name == par.unit else par.name,
            },
        )


def parse_axis(spec: str | Axis, field: str = "--x") -> Axis:
    """Parse ``name=start:stop:count`` (linear, ends included), ``name=start:stop:count:log``
    or ``name=v1,v2,...``; values may carry units (``wob=50kN:250kN:201``, bare numbers as
    in case files, rpm for speed). A bare start takes the stop's unit (``wob=50:250 kN:5``).
    """
    if isinstance(spec, Axis):
        return spec
    text = str(spec)
    if "=" not in text:
        raise InputError(field, text, "NAME=START:STOP:COUNT or NAME=V1,V2,..., e.g. wob=50kN:250kN:201")
    name, _, body = text.partition("=")
    par = parameter(name, field)
    body = body.strip()
    where = f"{field} {par.name}"
    if ":" in body:
        parts = [p.strip() for p in body.split(":")]
        spacing = "linear"
        if len(parts) == 4:
            spacing = parts.pop().lower()
            if spacing not in ("linear", "log"):
                raise InputError(field, text, "a spacing of 'linear' or 'log' after START:STOP:COUNT")
        if len(parts) != 3:
            raise InputError(field, text, "START:STOP:COUNT, e.g. wob=50kN:250kN:201")
        start_text, stop_text, count_text = parts
        try:
            count = int(count_text)
        except ValueError:
            raise InputError(field, text, "a whole-number COUNT >= 1 after START:STOP:") from None
        if count < 1 or count > 10_000_000:
            raise InputError(field, text, "a COUNT from 1 to 1e7")
        stop = par.parse(where, stop_text)
        start_text = _borrow_unit(start_text, stop_text)
        start = par.parse(where, start_text)
        if spacing == "log":
            if start <= 0 or stop <= 0:
                raise InputError(field, text, "positive START and STOP for log spacing")
            values = np.geomspace(start, stop, count)
        else:
            values = np.linspace(start, stop, count)
    else:
        items = [p.strip() for p in body.split(",") if p.strip()]
        if not items:
            raise InputError(field, text, "at least one value after '='")
        values = np.array([par.parse(where, item) for item in items], dtype=float)
    if par.integer:
        values = np.round(values)
    if len(np.unique(values)) != values.size:
        raise InputError(field, text, "distinct values (the grid repeats a value)")
    return Axis(par, np.asarray(values, dtype=float))


def _borrow_unit(start: str, stop: str) -> str:
    try:
        float(start)
    except ValueError:
        return start
    tail = stop.lstrip("+-0123456789.eE ")
    try:
        float(stop)
        return start
    except ValueError:
        return f"{start} {tail}" if tail else start


# -- evaluating points -------------------------------------------------------------------
@dataclass(frozen=True)
class PointTask:
    """What a worker needs to evaluate points (small and picklable)."""

    case: Case
    model: str
    vectorised: bool
    critical: bool
    variables: tuple[str, ...] | None = None  # a subset of VARIABLES to return (default all)


def _empty(n: int) -> dict[str, np.ndarray]:
    out = {}
    for name, (dtype, _, _) in VARIABLES.items():
        fill = -1 if name in ("stick_slip", "regime") else (0 if dtype.startswith("int") else np.nan)
        out[name] = np.full(n, fill, dtype=dtype)
    return out


def _point_values(assignments: dict[str, np.ndarray], i: int) -> dict[str, float]:
    return {name: float(values[i]) for name, values in assignments.items()}


def _describe(values: dict[str, float]) -> str:
    return ", ".join(f"{k}={v:.6g}" for k, v in values.items())


def _run_point(task: PointTask, values: dict[str, float], out: dict, i: int, failures: list) -> None:
    from ..models import build_model
    from ..models.regimes import probe

    try:
        with quiet_physics():
            case = apply_values(task.case, values)
            model = build_model(case, task.model)
            found = probe(case, task.model)  # the rule of `critical`: cycle and steady rotation
            summary = found.summary
            closed = model.name == "pendulum" and model.closed_form
            wc = model.critical_wob() if (closed or task.critical) else math.nan
    except Exception as exc:  # noqa: BLE001 -- a failed point must never stop the sweep
        if isinstance(exc, InputError):
            status, text = 1, str(exc)
        elif isinstance(exc, SolverError):
            status, text = 2, str(exc)
        else:
            status, text = 3, f"{type(exc).__name__}: {exc}"
        out["status"][i] = status  # STATUS names the codes
        failures.append(f"{_describe(values)}: {text}")
        return
    record = summary.to_dict()
    out["status"][i] = 0
    out["stick_slip"][i] = int(found.stick_slip)
    out["regime"][i] = REGIMES.index(found.regime)
    for name in (
        "severity",
        "period",
        "slip_duration",
        "stick_duration",
        "stick_fraction",
        "max_bit_speed",
        "min_bit_speed",
        "peak_bit_speed",
        "speed_ratio",
    ):
        value = record[name]
        out[name][i] = np.nan if value is None else value
    out["cycles"][i] = summary.cycles
    out["critical_wob"][i] = wc


def primitives(case: Case, assignments: dict[str, np.ndarray]) -> tuple[dict[str, np.ndarray], np.ndarray, list]:
    """Closed-form pendulum inputs at every point: (arrays, bad-point mask, messages).

    Parameters that set a kernel input (``Parameter.primitive``) are used as arrays;
    the others are applied to the case once per distinct combination of their values.
    """
    n = len(next(iter(assignments.values())))
    base = case_primitives(case)
    prims = {k: np.full(n, v, dtype=float) for k, v in base.items()}
    bad = np.zeros(n, dtype=bool)
    messages: list[str] = []
    others = [name for name in assignments if parameter(name).primitive is None]
    if others:
        stack = np.column_stack([assignments[name] for name in others])
        rows, inverse = np.unique(stack, axis=0, return_inverse=True)
        inverse = inverse.ravel()
        table = {k: np.full(len(rows), np.nan) for k in base}
        for r, row in enumerate(rows):
            values = dict(zip(others, (float(v) for v in row)))
            try:
                with quiet_physics():
                    found = case_primitives(apply_values(case, values))
            except InputError as exc:
                bad[inverse == r] = True
                messages.append(f"{_describe(values)}: {exc}")
                continue
            for k, v in found.items():
                table[k][r] = v
        for k in base:
            prims[k] = table[k][inverse]
    checks = {
        "wob": (0.0, True),
        "mu_static": (0.0, True),
        "mu_kinetic": (0.0, True),
        "damping_ratio": (0.0, True),
        "damping_coefficient": (0.0, True),
        "inertia": (0.0, False),
        "stiffness": (0.0, False),
        "bit_radius": (0.0, False),
        "duration": (0.0, False),
        "rotary_speed": (-math.inf, True),
    }
    for name, values in assignments.items():
        par = parameter(name)
        if par.primitive is None:
            continue
        prims[par.primitive] = np.asarray(values, dtype=float)
        if par.primitive == "damping_ratio":
            prims["damping_coefficient"] = np.full(n, np.nan)
        elif par.primitive == "damping_coefficient":
            prims["damping_ratio"] = np.full(n, np.nan)
        low, inclusive = checks[par.primitive]
        v = prims[par.primitive]
        wrong = ~np.isfinite(v) | ((v < low) if inclusive else (v <= low))
        if wrong.any():
            bad |= wrong
            what = ">= 0" if inclusive and low == 0 else ("> 0" if low == 0 else "finite")
            messages.append(
                f"{name} = {v[wrong][0]:.6g} (and {int(wrong.sum()) - 1} more) is not allowed: a finite number {what}"
            )
    return prims, bad, messages


def evaluate_points(task: PointTask, assignments: dict[str, np.ndarray]) -> tuple[dict[str, np.ndarray], list]:
    """Evaluate the points given by ``assignments`` (name -> SI values, one per point).

    Returns the :data:`VARIABLES` arrays and the failure messages. BLAS runs on one
    thread here, in every backend: a threaded BLAS sums in another order (results then
    differ in the last bits between a serial run and workers), and N workers on N cores
    with threaded BLAS each would oversubscribe the machine.
    """
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        return _evaluate_points(task, assignments)


def _evaluate_points(task: PointTask, assignments: dict[str, np.ndarray]) -> tuple[dict[str, np.ndarray], list]:
    n = len(next(iter(assignments.values()))) if assignments else 1
    out = _empty(n)
    failures: list[str] = []
    if not task.vectorised:
        for i in range(n):
            _run_point(task, _point_values(assignments, i), out, i, failures)
        return _subset(task, out), failures
    prims, bad, failures = primitives(task.case, assignments)
    good = ~bad
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        result = evaluate({k: v[good] for k, v in prims.items()}, task.case.damping_model)
    index = np.flatnonzero(good)
    out["status"][bad] = 1
    keep = ~result["fallback"]
    fine = index[keep]
    for name in VARIABLES.keys() & result.keys():  # cast on assignment (stick_slip: bool -> int8)
        out[name][fine] = result[name][keep]
    out["status"][fine] = 0
    for i in index[result["fallback"]]:
        _run_point(
            dataclasses.replace(task, vectorised=False), _point_values(assignments, int(i)), out, int(i), failures
        )
    return _subset(task, out), failures


_NONNEGATIVE = ("severity", "period", "slip_duration", "stick_duration", "stick_fraction", "critical_wob")


def chunk_is_valid(task: PointTask, arrays: dict[str, np.ndarray], rows: int) -> bool:
    """True if a stored chunk has this task's schema: the variables it returns
    (:data:`VARIABLES`, or the task's subset) and no others, one dimension of ``rows``
    values of the declared dtype, flags and codes in range (stick_slip -1/0/1, a regime
    and status code, cycles >= 0), floats NaN or finite with the non-negative ones >= 0,
    (critical_wob may be +inf: no WOB gives stick-slip), and a failed point (status > 0)
    marked stick_slip = -1."""
    names = task.variables if task.variables is not None else tuple(VARIABLES)
    if set(arrays) != set(names):
        return False
    for name, values in arrays.items():
        if values.shape != (rows,) or values.dtype != np.dtype(VARIABLES[name][0]):
            return False
    with np.errstate(invalid="ignore"):
        checks = {
            "stick_slip": lambda v: np.isin(v, (-1, 0, 1)).all(),
            "regime": lambda v: ((v >= -1) & (v < len(REGIMES))).all(),
            "status": lambda v: ((v >= 0) & (v < len(STATUS))).all(),
            "cycles": lambda v: (v >= 0).all(),
        }
        for name, values in arrays.items():
            if name in checks and not checks[name](values):
                return False
            if values.dtype.kind == "f":
                if name != "critical_wob" and np.isinf(values).any():  # inf: no WOB gives stick-slip
                    return False
                if name in _NONNEGATIVE and (values < 0).any():
                    return False
        if "stick_fraction" in arrays and (arrays["stick_fraction"] > 1.0).any():
            return False
        if "status" in arrays and "stick_slip" in arrays:
            failed = arrays["status"] > 0
            if (arrays["stick_slip"][failed] != -1).any() or (arrays["stick_slip"][~failed] == -1).any():
                return False
    return True


def _subset(task: PointTask, out: dict) -> dict:
    return out if task.variables is None else {k: out[k] for k in task.variables}


# -- running chunks ----------------------------------------------------------------------
def _dask_client(scheduler, dask_local):
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover -- a dependency of stickslip
        raise InputError(
            "--scheduler", scheduler, "dask[distributed] installed (pip install 'stickslip[dask]')"
        ) from None
    if dask_local is not None:
        cluster = LocalCluster(
            n_workers=int(dask_local), threads_per_worker=1, processes=True, dashboard_address=None, host="127.0.0.1"
        )
        return Client(cluster), cluster
    if isinstance(scheduler, Client):
        return scheduler, None
    if hasattr(scheduler, "scheduler_address"):  # a cluster object
        return Client(scheduler), None
    try:
        return Client(str(scheduler), timeout="20s"), None
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError("--scheduler", scheduler, f"the address of a running Dask scheduler ({exc})") from None


def _watch_parent(parent: int) -> None:
    """In a worker process: exit as soon as the sweep's process is gone (killed with
    SIGKILL, it cannot tell its workers; they would otherwise wait for work forever)."""
    import threading

    def watch():
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def check_backend(workers, scheduler, dask_local) -> None:
    """Refuse impossible backend choices (one process count, one Dask backend) before any work."""
    for flag, value in (("--workers", workers), ("--dask-local", dask_local)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1):
            raise InputError(flag, value, "a whole number of workers >= 1")
    if scheduler is not None and dask_local is not None:
        raise InputError(
            "--scheduler", scheduler, "either a scheduler or a local Dask cluster (--dask-local), not both"
        )


def local_workers(workers: int | None, task: PointTask, chunks: int) -> int:
    """Worker processes to use: ``workers`` if given, else the default of :func:`sweep`."""
    if workers is not None:
        return int(workers)
    if task.vectorised:
        return 1
    return max(1, min(os.cpu_count() or 1, chunks))


def run_chunks(
    task: PointTask,
    assignments: dict[str, np.ndarray],
    *,
    chunk_size: int,
    store=None,
    workers: int | None = None,
    scheduler=None,
    dask_local: int | None = None,
    progress=None,
    label: str = "sweep",
) -> tuple[dict[str, np.ndarray], list[str], dict]:
    """Evaluate all points in chunks on the chosen backend, saving each chunk to ``store``.

    ``progress``: a callable ``progress(points done, points)`` called as chunks finish
    (resumed chunks count as done at once), True for a plain-text line on stderr
    (:func:`stickslip.solvers.progress.stderr_progress`, titled ``label``), None/False none.

    Returns (flat arrays, failure messages, stats with ``computed``/``resumed`` chunk counts).
    """
    n = len(next(iter(assignments.values())))
    count = max(1, math.ceil(n / chunk_size))
    bounds = [(k * chunk_size, min(n, (k + 1) * chunk_size)) for k in range(count)]

    def valid(k: int, arrays: dict, failures: list) -> bool:
        return chunk_is_valid(task, arrays, bounds[k][1] - bounds[k][0])

    results: dict[int, tuple[dict, list]] = store.load(count, valid) if store is not None else {}
    finished = set(results)
    todo = [k for k in range(count) if k not in finished]
    report = as_callback(progress, label)
    done_points = sum(bounds[k][1] - bounds[k][0] for k in finished)
    if report is not None:
        report(done_points, n)

    def piece(k):
        a, b = bounds[k]
        return {name: values[a:b] for name, values in assignments.items()}

    def done(k, result):
        nonlocal done_points
        results[k] = result
        if store is not None:
            store.write(k, *result)
        done_points += bounds[k][1] - bounds[k][0]
        if report is not None:
            report(done_points, n)

    if todo and (scheduler is not None or dask_local is not None):
        client, cluster = _dask_client(scheduler, dask_local)
        futures = {}
        try:
            from distributed import as_completed

            futures = {client.submit(evaluate_points, task, piece(k), pure=False): k for k in todo}
            for future in as_completed(futures):
                done(futures[future], future.result())
        except BaseException:
            client.cancel(list(futures))
            raise
        finally:
            if cluster is not None:
                client.close()
                cluster.close()
    elif todo and (workers := local_workers(workers, task, len(todo))) > 1:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        pool = ProcessPoolExecutor(
            max_workers=int(workers),
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_watch_parent,
            initargs=(os.getpid(),),
        )
        try:
            futures = {pool.submit(evaluate_points, task, piece(k)): k for k in todo}
            for future in as_completed(futures):
                done(futures[future], future.result())
        except BaseException:  # Ctrl-C: drop the queued and running chunks, keep the finished ones
            workers_alive = list((getattr(pool, "_processes", None) or {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for process in workers_alive:
                process.terminate()
            raise
        pool.shutdown()
    else:
        for k in todo:
            done(k, evaluate_points(task, piece(k)))
    flat = {name: np.concatenate([results[k][0][name] for k in range(count)]) for name in results[0][0]}
    failures = [msg for k in range(count) for msg in results[k][1]]
    return flat, failures, {"chunks": count, "computed": len(todo), "resumed": len(finished)}


# -- the public sweep --------------------------------------------------------------------
def resolve_case(case, sets=None, model: str | None = None) -> Case:
    """A :class:`Case` from a case, a built-in name or a TOML path (with ``--set`` overrides)."""
    if not isinstance(case, Case):
        from ..config.casefile import load_case

        case = load_case(case, sets)
    elif sets:
        raise InputError("sets", sets, "overrides only with a case name or file (apply them to the Case directly)")
    if model is not None:
        case = case.replace(model=model)
    return case


def is_vectorised(case: Case, samples: list[dict[str, float]]) -> bool:
    """True when the closed-form pendulum kernel applies to every point (module doc)."""
    from ..models import build_model

    if case.model != "pendulum" or case.initial_state is not None:
        return False
    for values in samples:
        with quiet_physics():
            probe = apply_values(case, values)
        if not build_model(probe).closed_form:
            return False
    return True


def case_description(case: Case) -> dict:
    """The case as plain data (for fingerprints and dataset metadata)."""
    return json.loads(json.dumps(case.flat_values(), default=repr))


def si_units(par: Parameter) -> str:
    """The SI unit of a parameter's values ("1" for a pure number)."""
    return KINDS[par.kind].si_unit if par.kind else "1"


#: parameters a model's runs do not depend on: an axis of them would repeat one point
IGNORED_BY_MODEL = {"pendulum": frozenset({"elements", "element_length"})}


def check_axes_used(case: Case, axes: list) -> None:
    """Refuse a map axis the case's model ignores (every point would be the same run)."""
    for ax, flag in zip(axes, ("--x", "--y")):
        if ax.name in IGNORED_BY_MODEL.get(case.model, ()):
            raise InputError(
                flag,
                ax.name,
                f"a parameter the {case.model} model depends on (it ignores {ax.name}; every point "
                "would be the same run: use --model lumped or distributed)",
            )


def sweep(
    case="tang2017",
    x=None,
    y=None,
    *,
    model: str | None = None,
    sets: list[str] | None = None,
    workers: int | None = None,
    scheduler=None,
    dask_local: int | None = None,
    store: str | Path | None = None,
    fresh: bool = False,
    progress=False,
    critical: bool = False,
    chunk_size: int | None = None,
    stats: dict | None = None,
    critical_rtol: float = CRITICAL_RTOL,
):
    """Operating map of ``case`` over one or two parameters -> :class:`xarray.Dataset`.

    Parameters
    ----------
    case : Case, str or Path
        A case, or a built-in case name / TOML file (``sets``: ``table.key=value`` overrides).
    x, y : str or Axis
        Axes, e.g. ``"wob=50kN:250kN:201"``, ``"rpm=20:200:181"`` (:func:`parse_axis`);
        ``y`` optional (a one-parameter sweep).
    model : str, optional
        ``pendulum``, ``lumped`` or ``distributed`` (default: the case's).
    workers : int, optional
        Local worker processes (1: run here). Default: one process for the closed-form
        pendulum (its chunks take milliseconds; processes would only add start-up), all
        cores for simulated models (as many as there are chunks to run).
    scheduler : str, distributed.Client or cluster, optional
        Run on this Dask scheduler instead. ``dask_local``: start a local Dask cluster
        of this many worker processes for the sweep.
    store : path, optional
        Resumable chunk store (:mod:`stickslip.studies.store`); ``fresh`` discards one of another sweep.
    progress : callable or bool
        ``progress(points done, points)`` as chunks finish (:mod:`stickslip.solvers.progress`;
        the command line draws a bar from it); True: a plain-text line on stderr for
        sweeps that run over a second.
    critical : bool
        Also find each point's critical WOB by bisection (always exact, and cheap, for
        the closed-form pendulum). On a simulated map with a WOB axis: the critical WOB and
        every regime transition of each line of the other axis, bisected between the map's
        own cells by the function `critical` uses (:func:`_critical_lines`); the
        transitions are the attribute ``transitions`` (JSON), drawn by
        :func:`stickslip.plotting.maps.map_figures`.
    critical_rtol : float
        Relative tolerance of those bisections (0 < rtol < 1; default that of `critical`).
    chunk_size : int, optional
        Points per chunk (default 65536 closed form, 4 simulated); part of the store's identity.
    stats : dict, optional
        Filled with the chunk counts (``chunks``, ``computed``, ``resumed``).

    Returns
    -------
    xarray.Dataset
        Dimensions named after the axes (SI coordinates), variables of :data:`VARIABLES`.
    """
    import xarray as xr

    from .._version import __version__

    check_backend(workers, scheduler, dask_local)
    if not (isinstance(critical_rtol, int | float) and 0.0 < critical_rtol < 1.0):
        raise InputError("critical_rtol", critical_rtol, "a relative tolerance 0 < rtol < 1")
    case = resolve_case(case, sets, model)
    if x is None:
        raise InputError("x", None, "an axis such as wob=50kN:250kN:201")
    axes = [parse_axis(x, "--x")] + ([parse_axis(y, "--y")] if y is not None else [])
    if len(axes) == 2 and axes[0].name == axes[1].name:
        raise InputError("--y", axes[1].name, "a parameter other than the x axis's")
    corners = []
    for ax in axes:  # every axis value must give a valid case (clear error before any work)
        for value in ax.values:
            with quiet_physics():
                apply_values(case, {ax.name: float(value)})
        corners.append((float(ax.values[0]), float(ax.values[-1])))
    probes = [dict(zip([a.name for a in axes], combo)) for combo in _combinations(corners)]
    vectorised = is_vectorised(case, probes)
    check_axes_used(case, axes)
    with quiet_physics():
        corner_cases = [apply_values(case, p) for p in probes]
    warn_below_survey(corner_cases)
    check_study("map", math.prod(ax.values.size for ax in axes), corner_cases, vectorised, workers)
    grids = np.meshgrid(*(ax.values for ax in axes), indexing="ij")
    assignments = {ax.name: g.ravel() for ax, g in zip(axes, grids)}
    size = chunk_size or (VECTOR_CHUNK if vectorised else POINT_CHUNK)
    # a critical WOB does not depend on the WOB: bisect it once per value of the other axis
    per_line = bool(critical) and not vectorised and "wob" in assignments
    task = PointTask(case, case.model, vectorised, bool(critical) and not per_line)
    description = {
        "kind": "map",
        "case": case_description(case),
        "model": case.model,
        "critical": bool(critical),
        "axes": {ax.name: [repr(float(v)) for v in ax.values] for ax in axes},
        "chunk_size": size,
        "vectorised": vectorised,
        "version": __version__,
    }
    with ChunkStore(store, description, fresh) if store is not None else contextlib.nullcontext() as chunk_store:
        flat, failures, counts = run_chunks(
            task,
            assignments,
            chunk_size=size,
            store=chunk_store,
            workers=workers,
            scheduler=scheduler,
            dask_local=dask_local,
            progress=progress,
            label=f"map {case.name} ({case.model})",
        )
        transitions = None
        if per_line:
            flat["critical_wob"], transitions = _critical_lines(case, axes, assignments, flat["regime"], critical_rtol)
    if stats is not None:
        stats.update(counts)
    shape = tuple(ax.values.size for ax in axes)
    dims = tuple(ax.name for ax in axes)
    coords = {ax.name: ax.coordinate() for ax in axes}
    data = {name: (dims, flat[name].reshape(shape), _attrs(name)) for name in VARIABLES}
    method = (
        "closed form, vectorised (stickslip.analysis.pendulum_map); exact critical WOB"
        if vectorised
        else "one simulation per point (stickslip.models)"
        + (
            (
                (
                    "; critical WOB and every regime transition by bisection per value of the other axis"
                    f" between the map's cells (relative tolerance {critical_rtol:g})"
                )
                if per_line
                else "; critical WOB by bisection per point"
            )
            if critical
            else ""
        )
    )
    attrs = dataset_attrs(
        case,
        "operating map",
        flat["status"],
        failures,
        top=case.top.kind,
        damping_model=case.damping_model.name,
        method=method,
        window="second half of each run (stickslip.analysis.outcome)",
        duration_s=case.duration,
        **({} if transitions is None else {"transitions": json.dumps(transitions), "critical_rtol": critical_rtol}),
        fingerprint=fingerprint({k: v for k, v in description.items() if k != "chunk_size"}),
    )
    return xr.Dataset(data, coords=coords, attrs=attrs)


def dataset_attrs(case: Case, what: str, status: np.ndarray, failures: list[str], **extra) -> dict:
    """Attributes of a map or risk dataset: title, conventions, version, the case (name,
    model, friction law, whole case as JSON), failed points (the first 50 messages), ``extra``."""
    from .._version import __version__

    return {
        "title": f"stickslip {what}: {case.name}",
        "Conventions": "CF-1.8",
        "stickslip_version": __version__,
        "case": case.name,
        "model": case.model,
        "friction_law": case.law.name,
        **extra,
        "case_json": json.dumps(case_description(case), sort_keys=True),
        "failed_points": int((status != 0).sum()),
        "failures": json.dumps(failures[:50]),
    }


def _critical_lines(case, axes, assignments, regimes, rtol: float = CRITICAL_RTOL) -> tuple[np.ndarray, list[dict]]:
    """Critical WOB per value of the non-WOB axis (broadcast over the WOB axis) and every
    regime transition of each line, from the map's own cells.

    Each line of constant other-axis value is handed to
    :func:`stickslip.models.regimes.wob_transitions` -- the function `critical` reports its
    transitions with -- with the line's cells as the scan and their regimes as already
    probed (``known``): every change between neighbouring cells (steady -> bistable ->
    stick-slip -> stuck, ...) is bisected to ``rtol`` with the same probe the cells were
    classified by (same rule, start states and run lengths), so each drawn boundary lies
    between two cells the map paints differently and is the transition `critical` finds
    there. A line whose lowest cell already has a cycle is looked at below it (halving
    the WOB, up to 6 times; 0 if still a cycle). The critical WOB is the transitions'
    (:attr:`stickslip.models.regimes.Transitions.critical_wob`): NaN on a line whose
    sticking is only transient, inf on a line without any.

    Returns (critical WOB per point [N], transitions: one dict per transition with the
    other axis's value under its name, ``wob_N``, ``low_N``, ``error_N``, ``below``,
    ``above``).
    """
    from threadpoolctl import threadpool_limits

    wob = assignments["wob"]
    others = [a for a in axes if a.name != "wob"]
    key = assignments[others[0].name] if others else np.zeros(wob.size)
    out = np.full(wob.size, np.nan)
    rows: list[dict] = []
    with quiet_physics(), threadpool_limits(limits=1):
        for value in np.unique(key):
            idx = np.flatnonzero(key == value)
            order = idx[np.argsort(wob[idx], kind="stable")]
            line = apply_values(case, {others[0].name: float(value)}) if others else case
            onset, found = _line_transitions(line, wob[order], regimes[order], rtol)
            out[idx] = onset
            for tr in found:
                row = {others[0].name: float(value)} if others else {}
                rows.append({**row, **tr.to_dict(), "low_N": tr.low})
    return out, rows


def _line_transitions(case: Case, wobs: np.ndarray, codes: np.ndarray, rtol: float):
    """(critical WOB [N], transitions) of one map line (:func:`_critical_lines`)."""
    from ..models.regimes import probe, wob_transitions

    known = {float(w): REGIMES[int(c)] for w, c in zip(wobs, codes) if c >= 0}
    if not known:
        return math.nan, ()
    low = min(known)
    if known[low] in STICK_SLIP_REGIMES:  # a cycle in the lowest cell already: look below it
        for _ in range(6):
            low *= 0.5
            known[low] = probe(case.replace(wob=low)).regime
            if known[low] not in STICK_SLIP_REGIMES:
                break
        else:
            return 0.0, ()
    found = wob_transitions(case, rtol=rtol, wobs=sorted(known), known=known)
    return found.critical_wob, found.transitions


def warn_below_survey(cases: list[Case]) -> None:
    """Warn once, here in the sweep's process, if the deepest string of ``cases`` (the grid's
    corners: a length axis is monotonic, so its extremes are corners) runs below its survey TD.

    Each point's own case note (:meth:`stickslip.config.case.Case.warnings`) is silenced in
    the points (:func:`stickslip.errors.quiet_physics`) and, in worker processes, would
    never reach this process anyway."""
    surveyed = [c for c in cases if c.survey is not None and c.string is not None]
    if not surveyed:
        return
    deepest = max(surveyed, key=lambda c: c.string.length)
    td = deepest.survey.total_depth
    if deepest.string.length > td * (1 + 1e-6):  # Case.warnings' margin
        warnings.warn(
            f"the map's deepest string ({deepest.string.length:.2f} m) runs below the survey TD "
            f"({td:.2f} m MD): at the points below TD the hole is taken straight on in the last "
            "station's direction (extend the survey, or keep the length axis within TD)",
            PhysicsWarning,
            stacklevel=3,
        )


def _combinations(corners):
    out = [[]]
    for low, high in corners:
        out = [c + [v] for c in out for v in ((low, high) if low != high else (low,))]
    return out


def _attrs(name: str) -> dict:
    dtype, units, long_name = VARIABLES[name]
    attrs = {"units": units, "long_name": long_name}
    if name == "regime":
        attrs.update(
            flag_values=np.arange(len(REGIMES), dtype=np.int8),
            flag_meanings=" ".join(REGIMES),
            missing="-1: failed point",
        )
    if name == "status":
        attrs.update(flag_values=np.arange(len(STATUS), dtype=np.int8), flag_meanings=" ".join(STATUS))
    return attrs


def assignments_digest(assignments: dict[str, np.ndarray]) -> str:
    """SHA-256 of the point values (identity of a sampled sweep)."""
    digest = hashlib.sha256()
    for name in sorted(assignments):
        digest.update(name.encode())
        digest.update(np.ascontiguousarray(assignments[name], dtype=float).tobytes())
    return digest.hexdigest()


def critical_boundary(case: Case, axes: list[Axis], count: int = 400):
    """Exact critical-WOB boundary of a closed-form pendulum map, or None.

    For a map with a ``wob`` axis: (values of the other axis on ``count`` points
    between its ends, W_c at each) -- or, for a one-parameter WOB sweep, the scalar W_c.
    None when the map has no WOB axis (the figures then contour WOB / W_c - 1).
    """
    names = [a.name for a in axes]
    if "wob" not in names:
        return None
    others = [a for a in axes if a.name != "wob"]
    if not others:
        with quiet_physics():
            return case.critical_wob()
    other = others[0]
    values = np.linspace(other.values.min(), other.values.max(), count) if other.values.size > 1 else other.values
    if other.parameter.integer:
        values = np.unique(np.round(values))
    line = sweep(case, Axis(other.parameter, values))
    return values, line.critical_wob.values
