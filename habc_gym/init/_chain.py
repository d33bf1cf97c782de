"""The path of a grid search (A*, Dijkstra) from its predecessor array, shared by the roadmap's
grid route and the coarse first paths."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def unwind(came: np.ndarray, end: int, width: int) -> np.ndarray:
    """The ``(row, col)`` cells from the search's root to ``end``, root first: ``came[k]`` is the
    flat index (``row * width + col``) of ``k``'s predecessor, ``-1`` at the root."""
    length = 1
    k = end
    while came[k] >= 0:
        k = came[k]
        length += 1
    out = np.empty((length, 2), dtype=np.int64)
    k = end
    for i in range(length - 1, -1, -1):
        out[i, 0] = k // width
        out[i, 1] = k - (k // width) * width
        k = came[k]
    return out
