"""The compiled loops of :func:`hybridplan.planners.grid_batch.astar_many`: many queries on one map in one call.

Each loop runs the single-query kernels of :mod:`._search_kernel` query after query, so a query costs its search
and nothing of Python's (argument checks, a result object, a call into numba).  A loop stops early when a buffer
is full and says where; the caller grows the buffer and resumes at that query.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ._search_kernel import TAG_STRIDE, astar_kernel, bucket_astar_kernel, trace, trace_jumps, trace_tags

#: Why a batch loop returned: every query answered, the search's open list full, the path buffer full.
DONE, OPEN_FULL, PATHS_FULL = 0, 1, 2


@nb.njit(cache=True)
def first_blocked(cells, occupancy):
    """The first row of ``cells`` (``(N, 2)`` of ``(row, col)``) off the map or on an obstacle, or -1."""
    h, w = occupancy.shape
    for i in range(cells.shape[0]):
        r, c = cells[i, 0], cells[i, 1]
        if r < 0 or r >= h or c < 0 or c >= w or occupancy[r, c]:
            return i
    return -1


@nb.njit(cache=True)
def _keep_path(path, cells, pos):
    """Copy ``path`` (``(K, 2)``) into ``cells`` from row ``pos``; the row after it, or -1 if it does not fit."""
    k = path.shape[0]
    if pos + k > cells.shape[0]:
        return -1
    cells[pos:pos + k] = path
    return pos + k


@nb.njit(cache=True, error_model="numpy")
def bucket_batch(moves_ok, width, starts, goals, dir_mask, hcode, h_weight, g, tag, e_state, e_g, e_next, head,
                 base, first, steps, expanded, cells, ends):
    """Queries ``first..`` by :func:`bucket_astar_kernel`: ``steps[i]`` the path's cost in cells (``nan`` when the
    goal is unreachable), ``expanded[i]``, and, when ``cells`` has rows, the path in ``cells[ends[i-1]:ends[i]]``.
    Returns ``(next query, tag base, status)``."""
    pos = ends[first - 1] if first > 0 else 0
    want_paths = cells.shape[0] > 0
    for i in range(first, starts.shape[0]):
        base += TAG_STRIDE
        if base >= 2**31 - TAG_STRIDE:  # the tags' stamps wrap: clear them once
            tag[:] = 0
            base = TAG_STRIDE
        goal, ex = bucket_astar_kernel(moves_ok, width, starts[i], goals[i], dir_mask, hcode, h_weight, g, tag,
                                       e_state, e_g, e_next, head, base)
        if goal == -2:
            return i, base, OPEN_FULL
        expanded[i] = ex
        if goal < 0:
            steps[i] = np.nan
        else:
            steps[i] = g[goal]
            if want_paths:
                pos = _keep_path(trace_tags(tag, goal, width, base), cells, pos)
                if pos < 0:
                    return i, base, PATHS_FULL
        ends[i] = pos
    return starts.shape[0], base, DONE


@nb.njit(cache=True, error_model="numpy")
def heap_batch(moves_ok, width, starts, goals, dir_mask, hcode, h_weight, jump, bias, cost, g, parent, stamp, came,
               heap_key, heap_state, cur, scanned, first, steps, expanded, n_scanned, cells, ends):
    """Queries ``first..`` by :func:`astar_kernel` with one state per cell (A* on the heap, or jump point search
    when ``jump``); outputs as :func:`bucket_batch`'s, and ``n_scanned[i]`` the cells JPS's jumps walked.
    Returns ``(next query, stamp, status)``."""
    pos = ends[first - 1] if first > 0 else 0
    want_paths = cells.shape[0] > 0
    for i in range(first, starts.shape[0]):
        cur += 1
        if cur >= 2**31 - 1:
            stamp[:] = 0
            cur = 1
        scanned[0] = 0
        goal, ex, _ = astar_kernel(moves_ok, width, starts[i], goals[i], 1, 8, dir_mask, 0xFF, hcode, h_weight,
                                   bias, cost, jump, g, parent, stamp, came, heap_key, heap_state, cur, 0, 0, scanned)
        if goal == -2:
            return i, cur, OPEN_FULL
        expanded[i] = ex
        n_scanned[i] = scanned[0]
        if goal < 0:
            steps[i] = np.nan
        else:
            steps[i] = g[goal]
            if want_paths:
                if jump:
                    path = trace_jumps(parent, goal, width)
                else:
                    flat = trace(parent, goal, 1)
                    path = np.empty((flat.shape[0], 2), dtype=np.int64)
                    path[:, 0] = flat // width
                    path[:, 1] = flat - path[:, 0] * width
                pos = _keep_path(path, cells, pos)
                if pos < 0:
                    return i, cur, PATHS_FULL
        ends[i] = pos
    return starts.shape[0], cur, DONE
