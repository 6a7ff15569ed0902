"""Peak traced memory of a call, for the tests that bound memory independently of the run length."""

from __future__ import annotations

import tracemalloc


def traced(fn, *args, **kwargs):
    """(result, peak bytes traced by :mod:`tracemalloc`) of ``fn(*args, **kwargs)``."""
    tracemalloc.start()
    try:
        result = fn(*args, **kwargs)
        return result, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
