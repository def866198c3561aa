"""Many shortest-path queries on one map in one compiled call: :func:`astar_many`.

:func:`~hybridplan.planners.grid_search.astar` answers one query and returns a
full :class:`~hybridplan.planners.result.PlanResult`; on a small map most of
its time is the call itself (about 20 microseconds on a 49x49 MovingAI map,
where the search takes four).  A benchmark or an oracle check over a
scenario file wants lengths of thousands of queries, so :func:`astar_many`
checks every endpoint at once, runs the same compiled searches query after
query without returning to Python, and gives arrays back.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..checks import choice
from ..exceptions import ParameterError
from ..world.grid import GridMap
from ._batch_kernel import DONE, OPEN_FULL, bucket_batch, first_blocked, heap_batch
from ._search_kernel import EMPTY, HEURISTICS, TIE
from ._search_workspace import Workspace, workspace
from .grid_auto import auto_choice
from .grid_search import (JPS_NEEDS, METHODS, checked_weight, heuristic_name, move_masks, neighbourhood,
                          plain_search, uses_buckets)
from .warmup import register_warmup, warm_up

__all__ = ["astar_many", "BatchResult"]


@dataclass(frozen=True)
class BatchResult:
    """The answers of :func:`astar_many`, one entry per query, in the queries' order.

    Attributes
    ----------
    starts, goals : ndarray of int, shape (N, 2)
        The queries' cells ``(row, col)``.
    reached : ndarray of bool, shape (N,)
    lengths : ndarray of float, shape (N,)
        Metres; ``nan`` where the goal cannot be reached.
    expanded : ndarray of int, shape (N,)
        Expansions per query (jump points for JPS, as in :func:`~hybridplan.planners.grid_search.jps`).
    method : str
        ``"astar"`` or ``"jps"``: what ran (``"auto"`` resolved).
    time_ms : float
        Wall-clock time of the whole batch (endpoint checks included).
    paths : tuple of ndarray or None
        With ``paths=True``: each query's cells ``(K, 2)``, start first (empty where unreached).
    info : dict
        The settings, the open list, and for JPS ``scanned`` (cells its jumps walked, per query).
    """

    starts: np.ndarray
    goals: np.ndarray
    reached: np.ndarray
    lengths: np.ndarray
    expanded: np.ndarray
    method: str
    time_ms: float
    paths: tuple | None = None
    info: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.lengths)

    def to_frame(self):
        """One row per query: endpoints, ``reached``, ``length`` and ``expanded`` (a pandas DataFrame)."""
        import pandas as pd

        return pd.DataFrame({"start_row": self.starts[:, 0], "start_col": self.starts[:, 1],
                             "goal_row": self.goals[:, 0], "goal_col": self.goals[:, 1],
                             "reached": self.reached, "length": self.lengths, "expanded": self.expanded})


def astar_many(grid, starts, goals, *, method="astar", moves=8, heuristic="octile", weight=1.0,
               corner_cutting=False, six="hex", open_list="auto", paths=False) -> BatchResult:
    """Shortest grid paths for many ``(start, goal)`` queries on one map, in one compiled loop.

    Every query gets the answer :func:`~hybridplan.planners.grid_search.astar`
    (or :func:`~hybridplan.planners.grid_search.jps`) gives it with the same
    settings: the same length, the same expansions.  Only searches with one
    state per cell are batched: no heading rule (``moves=6`` reads
    ``six="hex"`` here), no ``f_bias`` or ``cell_cost``.

    Parameters
    ----------
    grid : GridMap or array_like of bool
        Obstacles (``True``), indexed ``[row, col]``.
    starts, goals : array_like of int, shape (N, 2)
        Cells ``(row, col)``, one query per row; every one on the map and free.
    method : {"astar", "jps", "auto"}
        As in :func:`~hybridplan.planners.grid_search.astar`; ``"auto"``
        picks one method for the whole batch by the map.
    moves, heuristic, weight, corner_cutting, open_list
        As in :func:`~hybridplan.planners.grid_search.astar`.
    six : {"hex"}
        The six-direction reading; ``"steer"`` searches (cell, heading) states
        and is not batched.
    paths : bool
        Also return each query's path (the cells, start first).

    Returns
    -------
    BatchResult

    Raises
    ------
    InvalidEndpointError
        A start or goal off the map or inside an obstacle (the message names its row).
    ParameterError
        Endpoint arrays of the wrong shape or not whole numbers, or a bad setting.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.planners.grid_batch import astar_many
    >>> occ = np.zeros((5, 5), dtype=bool); occ[1:4, 2] = True
    >>> out = astar_many(occ, [(2, 0), (0, 0)], [(2, 4), (0, 4)], paths=True)
    >>> out.lengths.round(3).tolist(), out.reached.tolist(), len(out.paths[1])
    ([6.828, 4.0], [True, True], 5)
    >>> astar_many(occ, [(2, 0)], [(2, 4)], method="jps").lengths.round(3).tolist()
    [6.828]
    """
    t0 = time.perf_counter()
    grid = grid if isinstance(grid, GridMap) else GridMap(np.asarray(grid))
    starts = _endpoints(grid, starts, "starts")
    goals = _endpoints(grid, goals, "goals")
    if len(starts) != len(goals):
        raise ParameterError(f"starts and goals must have as many rows, got {len(starts)} and {len(goals)}")
    hname = heuristic_name(heuristic)
    method = choice(method, METHODS, "method")
    weight = checked_weight(weight)
    dir_mask, _, n_head = neighbourhood(moves, six)
    if n_head != 1:
        raise ParameterError("astar_many searches one state per cell: moves=6 with six='steer' follows a heading "
                             "rule; call astar per query for it")
    if method != "astar" and not plain_search(moves, hname, weight, corner_cutting):
        if method == "jps":
            raise ParameterError(JPS_NEEDS)
        method = "astar"  # "auto" falls back to A*, as astar() does
    info = {"moves": moves, "heuristic": hname, "weight": weight, "corner_cutting": bool(corner_cutting)}
    if method == "auto":
        method, info["auto_costs"] = auto_choice(grid)
    masks = move_masks(grid, bool(corner_cutting))
    w = grid.width
    s_flat, g_flat = starts[:, 0] * w + starts[:, 1], goals[:, 0] * w + goals[:, 1]
    use_buckets = method == "astar" and uses_buckets(open_list, hname, weight, dir_mask, 1)
    w0 = time.perf_counter()
    warm_up("grid batch")
    t0 += time.perf_counter() - w0  # a first call's compile is not the batch's time, as in astar
    ws = workspace(grid.height * w)
    n = len(starts)
    steps, expanded = np.empty(n), np.zeros(n, dtype=np.int64)
    scanned = np.zeros(n, dtype=np.int64)
    # room for 64 cells a query to start with, at most 16 MB: the buffer doubles when a path does not fit
    cells = np.empty((min(64 * n, 1 << 20) + 1024 if paths else 0, 2), dtype=np.int64)
    ends = np.zeros(n, dtype=np.int64)
    i = 0
    while i < n:
        if use_buckets:
            i, ws.base, status = bucket_batch(masks, w, s_flat, g_flat, dir_mask, HEURISTICS[hname], weight, ws.g,
                                              ws.tag, ws.e_state, ws.e_g, ws.e_next, ws.head, ws.base, i, steps,
                                              expanded, cells, ends)
        else:
            jump = method == "jps"
            i, ws.cur, status = heap_batch(masks, w, s_flat, g_flat, dir_mask, HEURISTICS[hname], weight + TIE,
                                           jump, EMPTY, EMPTY, ws.g, ws.parent, ws.stamp, ws.came, ws.heap_key,
                                           ws.heap_state, ws.cur, ws.scanned, i, steps, expanded, scanned,
                                           cells, ends)
        if status == DONE:
            break
        if status == OPEN_FULL and use_buckets:  # grow the open list and search query i again
            ws.grow_pool()
        elif status == OPEN_FULL:
            ws.grow_heap()
        else:  # the path buffer is full
            cells = np.concatenate((cells, np.empty_like(cells)))
    reached = ~np.isnan(steps)
    info["method"] = method
    info["open_list"] = "buckets" if use_buckets else "heap"
    if method == "jps":
        info["scanned"] = scanned
    kept = None
    if paths:
        starts_at = np.concatenate(([0], ends[:-1]))
        kept = tuple(cells[a:b].copy() for a, b in zip(starts_at.tolist(), ends.tolist()))
    return BatchResult(starts, goals, reached, steps * grid.resolution, expanded, method,
                       (time.perf_counter() - t0) * 1e3, kept, info)


def _endpoints(grid: GridMap, cells, what: str) -> np.ndarray:
    """``cells`` as an ``(N, 2)`` int64 array of free cells of ``grid``; a one-line error naming the first bad row."""
    try:
        arr = np.asarray(cells)
    except (ValueError, TypeError) as e:  # ragged rows
        raise ParameterError(f"{what} must be an (N, 2) array of (row, col) cells: {e}") from None
    if arr.size == 0 and arr.ndim <= 2:
        return np.empty((0, 2), dtype=np.int64)
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.dtype.kind not in "iuf":
        raise ParameterError(f"{what} must be an (N, 2) array of (row, col) cells, got shape {arr.shape} "
                             f"of {arr.dtype}")
    if arr.dtype.kind == "f":
        whole = (np.isfinite(arr) & (arr == np.floor(arr))).all(axis=1)
        if not whole.all():
            i = int(np.flatnonzero(~whole)[0])
            raise ParameterError(f"{what}[{i}] must be (row, col), two whole numbers, got {tuple(arr[i].tolist())}")
    top = max(grid.shape)  # floats and unsigned clipped before the cast: a huge value stays off the map
    if arr.dtype.kind == "i":
        rc = arr.astype(np.int64)  # a copy: the result keeps it
    elif arr.dtype.kind == "u":
        rc = np.minimum(arr, top).astype(np.int64)
    else:
        rc = np.maximum(np.minimum(arr, top), -1).astype(np.int64)
    i = first_blocked(rc, grid.occupancy)
    if i >= 0:
        grid.check_free((int(arr[i, 0]), int(arr[i, 1])), f"{what}[{i}]")  # raises, naming the problem
    return rc


@register_warmup("grid batch")
def _warm_batch():
    """Load (or compile) both batch loops and the endpoint check on a two-cell map."""
    first_blocked(np.zeros((1, 2), dtype=np.int64), np.zeros((1, 2), dtype=bool))
    masks, ws = move_masks(GridMap(np.zeros((1, 2), dtype=bool)), False), Workspace(2)
    one, out, ends = np.zeros(1, dtype=np.int64), np.empty(1), np.zeros(1, dtype=np.int64)
    for paths in (np.empty((0, 2), dtype=np.int64), np.empty((4, 2), dtype=np.int64)):
        bucket_batch(masks, 2, one, one + 1, 0xFF, 3, 1.0, ws.g, ws.tag, ws.e_state, ws.e_g, ws.e_next, ws.head,
                     ws.base, 0, out, one.copy(), paths, ends)
        for jump in (False, True):
            heap_batch(masks, 2, one, one + 1, 0xFF, 3, 1.0 + TIE, jump, EMPTY, EMPTY, ws.g, ws.parent, ws.stamp,
                       ws.came, ws.heap_key, ws.heap_state, ws.cur, ws.scanned, 0, out, one.copy(), one.copy(),
                       paths, ends)
