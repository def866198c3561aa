"""The compiled collision checks of a point's square and of a straight motion on a grid (numba).

:func:`square_free` is the state check of the sampling baselines and of Hybrid A*; :func:`segment_checks` is OMPL's
discrete motion check of a straight segment, state for state, so a planner that calls it once a motion gets the
answer its Python state check would give after a dozen calls.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np


@nb.njit(cache=True, inline="always")
def square_free(occ, x, y, half, res, ox, oy):
    """No obstacle cell (and not off the map) within the square of half-width ``half`` around ``(x, y)``."""
    c0 = int(math.floor((x - half - ox) / res))
    c1 = int(math.floor((x + half - ox) / res))
    r0 = int(math.floor((y - half - oy) / res))
    r1 = int(math.floor((y + half - oy) / res))
    if r0 < 0 or c0 < 0 or r1 >= occ.shape[0] or c1 >= occ.shape[1]:
        return False
    for r in range(r0, r1 + 1):
        for c in range(c0, c1 + 1):
            if occ[r, c]:
                return False
    return True


@nb.njit(cache=True)
def segment_checks(occ, x1, y1, x2, y2, n_seg, half, res, ox, oy):
    """Is the straight motion from ``(x1, y1)`` to ``(x2, y2)`` free, and how many states were checked.

    The states and their order are those of OMPL's ``DiscreteMotionValidator``
    on a real vector space: the end first, then, for ``n_seg >= 2``, the
    points ``j / n_seg`` of the way for ``j = 1 .. n_seg - 1``, the middle of
    each remaining run of indices first (breadth first), stopping at the first
    state that is not free.  The start is taken as free, as OMPL does.  Each
    state passes when :func:`square_free` holds for it.
    """
    if not square_free(occ, x2, y2, half, res, ox, oy):
        return False, 1
    checked = 1
    if n_seg < 2:
        return True, checked
    lo = np.empty(n_seg, dtype=np.int64)  # a queue of index runs [lo, hi]; each run checks one state
    hi = np.empty(n_seg, dtype=np.int64)
    lo[0], hi[0] = 1, n_seg - 1
    head, tail = 0, 1
    dx, dy = x2 - x1, y2 - y1
    while head < tail:
        a, b = lo[head], hi[head]
        head += 1
        mid = (a + b) // 2
        t = mid / n_seg
        checked += 1
        if not square_free(occ, x1 + dx * t, y1 + dy * t, half, res, ox, oy):
            return False, checked
        if a < mid:
            lo[tail], hi[tail] = a, mid - 1
            tail += 1
        if b > mid:
            lo[tail], hi[tail] = mid + 1, b
            tail += 1
    return True, checked
