"""Timing helper shared by the benchmark scripts (run them as ``python benchmarks/NAME.py``)."""

from __future__ import annotations

import time


def best_of(run, repeat: int = 1):
    """(shortest wall time of ``repeat`` calls of ``run()`` [s], the last call's result)."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = run()
        times.append(time.perf_counter() - start)
    return min(times), result


def best_cpu(run, repeat: int = 1):
    """(shortest CPU time of ``repeat`` calls of ``run()`` [s] (``time.process_time``: this
    process only, so a busy shared machine does not inflate it), the last call's result)."""
    best, result = float("inf"), None
    for _ in range(repeat):
        start = time.process_time()
        result = run()
        best = min(best, time.process_time() - start)
    return best, result
