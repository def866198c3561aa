"""D* Lite: incremental replanning when obstacles appear (paper 000's "D*", Fig. 8).

S. Koenig and M. Likhachev, "D* Lite", AAAI 2002 (the optimised version, with
the key modifier ``k_m``).  The search runs backwards from the goal over the
same graph as :func:`hybridplan.search.astar` with eight directions and no
corner cutting, so after any change to the map its path has the length a
fresh A* would find.  Each edit touches only the cells whose costs changed.

The loop is plain Python with :mod:`heapq`: D* Lite's value is in the
replanning, and the planner is meant for the robot-sized maps of the papers
(a 100 x 50 map plans in milliseconds).
"""

from __future__ import annotations

import heapq
import math
import time

import numpy as np

from .maps import GridMap
from .result import PlanResult
from .search import DIRECTIONS

__all__ = ["DStarLite", "dstar"]

_SQRT2 = math.sqrt(2.0)
_INF = math.inf
# Costs in integer units of 2**-30 cells, so that every g, rhs, key and k_m is a whole number below
# 2**53 and float arithmetic on them is exact: with rounded sums of sqrt(2) two equal keys can differ
# in the last bit, and the search then stops before a cell it needed (found by the hypothesis test).
_UNIT = float(2**30)
_DIAG = float(round(math.sqrt(2.0) * 2**30))


class DStarLite:
    """Incremental shortest paths on a grid whose cells may become blocked or free.

    Parameters
    ----------
    grid : GridMap
        The map (normally dilated); it is copied, and :meth:`set_blocked`
        edits the copy.
    start, goal : (int, int)
        Cells ``(row, col)``.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.dstar import DStarLite
    >>> d = DStarLite(np.zeros((5, 9), dtype=bool), (2, 0), (2, 8))
    >>> d.plan().length
    8.0
    >>> res = d.set_blocked([(1, 4), (2, 4), (3, 4)]).plan()   # a wall appears on the path
    >>> round(res.length, 3), res.info["replans"]
    (9.657, 1)
    """

    def __init__(self, grid, start, goal):
        grid = grid if isinstance(grid, GridMap) else GridMap(np.asarray(grid))
        self.grid = grid
        self.start = grid.check_free(start, "start")
        self.goal = grid.check_free(goal, "goal")
        self.blocked = grid.occupancy.copy()
        h, w = self.blocked.shape
        self.g = np.full((h, w), _INF)
        self.rhs = np.full((h, w), _INF)
        self.rhs[self.goal] = 0.0
        self.km = 0.0
        self.last = self.start
        self.heap: list = []
        self.in_open: dict = {}
        self._push(self.goal)
        self.expanded = 0
        self.replans = -1

    # -- the graph -------------------------------------------------------------
    def _h(self, a, b) -> float:
        dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
        return (max(dr, dc) - min(dr, dc)) * _UNIT + min(dr, dc) * _DIAG

    def _neighbours(self, u):
        h, w = self.blocked.shape
        for dr, dc in DIRECTIONS:
            r, c = u[0] + dr, u[1] + dc
            if 0 <= r < h and 0 <= c < w:
                yield (r, c)

    def _cost(self, u, v) -> float:
        b = self.blocked
        if b[u] or b[v]:
            return _INF
        dr, dc = v[0] - u[0], v[1] - u[1]
        if dr and dc:
            if b[u[0] + dr, u[1]] or b[u[0], u[1] + dc]:  # no corner cutting
                return _INF
            return _DIAG
        return _UNIT

    # -- the priority queue (lazy deletion) -----------------------------------
    def _key(self, u):
        m = min(self.g[u], self.rhs[u])
        return (m + self._h(self.start, u) + self.km, m)

    def _push(self, u):
        k = self._key(u)
        self.in_open[u] = k
        heapq.heappush(self.heap, (k, u))

    def _top(self):
        while self.heap:
            k, u = self.heap[0]
            if self.in_open.get(u) == k:
                return k, u
            heapq.heappop(self.heap)
        return (_INF, _INF), None

    def _update(self, u):
        if u != self.goal:
            self.rhs[u] = min((self._cost(u, s) + self.g[s] for s in self._neighbours(u)), default=_INF)
        self.in_open.pop(u, None)
        if self.g[u] != self.rhs[u]:
            self._push(u)

    def _compute(self):
        while True:
            k_old, u = self._top()
            if u is None or (k_old >= self._key(self.start) and self.rhs[self.start] == self.g[self.start]):
                return
            heapq.heappop(self.heap)
            del self.in_open[u]
            self.expanded += 1
            k_new = self._key(u)
            if k_old < k_new:
                self._push(u)
            elif self.g[u] > self.rhs[u]:
                self.g[u] = self.rhs[u]
                for s in self._neighbours(u):
                    self._update(s)
            else:
                self.g[u] = _INF
                self._update(u)
                for s in self._neighbours(u):
                    self._update(s)

    # -- the public side ---------------------------------------------------------
    def set_blocked(self, cells, blocked: bool = True) -> "DStarLite":
        """Mark cells blocked (or free again) and update the vertices whose costs changed."""
        changed = []
        for cell in cells:
            r, c = (int(v) for v in cell)
            if not self.grid.in_bounds((r, c)):
                raise ValueError(f"cell (row={r}, col={c}) is off the map")
            if (r, c) in (self.start, self.goal) and blocked:
                raise ValueError(f"cell (row={r}, col={c}) is the robot's position or the goal")
            if self.blocked[r, c] != blocked:
                self.blocked[r, c] = blocked
                changed.append((r, c))
        touched = set(changed)
        for u in changed:
            touched.update(self._neighbours(u))
        for u in touched:
            self._update(u)
        return self

    def move_to(self, cell) -> "DStarLite":
        """The robot now stands on ``cell`` (a free cell); later plans start there."""
        cell = (int(cell[0]), int(cell[1]))
        if self.blocked[cell]:
            raise ValueError(f"cell {cell} is blocked")
        self.km += self._h(self.last, cell)
        self.last = self.start = cell
        return self

    def plan(self) -> PlanResult:
        """Bring the search up to date and return the path from the robot's cell to the goal."""
        t0 = time.perf_counter()
        before = self.expanded
        self._compute()
        self.replans += 1
        info = {"moves": 8, "replans": self.replans, "expanded_this_plan": self.expanded - before}
        if not math.isfinite(self.g[self.start]):
            return PlanResult("dstar", False, "no_path", expanded=self.expanded - before,
                              time_ms=(time.perf_counter() - t0) * 1e3, info=info)
        path = [self.start]
        u = self.start
        for _ in range(self.blocked.size):
            if u == self.goal:
                break
            u = min(self._neighbours(u), key=lambda s: self._cost(u, s) + self.g[s])
            path.append(u)
        cells = np.array(path, dtype=np.int64)
        d = np.abs(np.diff(cells, axis=0)).sum(axis=1)
        length = float((d == 1).sum() + _SQRT2 * (d == 2).sum()) * self.grid.resolution
        return PlanResult("dstar", True, "reached", cells=cells, points=self.grid.cell_to_world(cells), length=length,
                          expanded=self.expanded - before, time_ms=(time.perf_counter() - t0) * 1e3, info=info)


def dstar(grid, start, goal) -> PlanResult:
    """Plan once with D* Lite (the planner registry's ``dstar``); use :class:`DStarLite` to replan."""
    return DStarLite(grid, start, goal).plan()
