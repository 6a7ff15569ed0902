"""Phase bookkeeping shared by the event solvers: which phase holds a time."""

from __future__ import annotations

import numpy as np


def phase_index(phases, t) -> np.ndarray:
    """Index into ``phases`` (sorted by ``start``) of the phase holding each time ``t``
    (times before the first phase or after the last take the nearest one)."""
    starts = np.array([ph.start for ph in phases])
    return np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(phases) - 1)
