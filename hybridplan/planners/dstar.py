"""D* Lite: incremental replanning when obstacles appear (paper 000's "D*", Fig. 8).

S. Koenig and M. Likhachev, "D* Lite", AAAI 2002 (the optimised version, with
the key modifier ``k_m``).  The search runs backwards from the goal over the
same graph as :func:`hybridplan.planners.grid_search.astar` with eight directions and no
corner cutting, so after any change to the map its path has the length a
fresh A* would find.  Each edit touches only the cells whose costs changed.

The loop is plain Python with :mod:`heapq` over flat lists: D* Lite's value
is in the replanning, and the planner is meant for the robot-sized maps of the
papers (a 100 x 50 map plans from scratch in tens of milliseconds, a repair
after a small edit in about a millisecond).
"""

from __future__ import annotations

import heapq
import math
import time

import numpy as np

from ..world.grid import GridMap
from ..paths import cells_length
from .result import PlanResult
from ..planners.grid_search import DIRECTIONS

__all__ = ["DStarLite", "dstar", ]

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
    >>> from hybridplan.planners.dstar import DStarLite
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
        #: The edited map (True = blocked); :meth:`set_blocked` keeps it and the flat copy below in step.
        self.blocked = grid.occupancy.copy()
        h, w = self.blocked.shape
        self._w = w
        # Flat Python lists indexed by r * w + c: the loop reads them millions of times, and a NumPy
        # scalar read costs several times a list read.
        self._b = self.blocked.ravel().tolist()
        self._g = [_INF] * (h * w)
        self._rhs = [_INF] * (h * w)
        self._nbrs: list = [None] * (h * w)
        self._goal = self._flat(self.goal)
        self._rhs[self._goal] = 0.0
        self.km = 0.0
        self.last = self.start
        self._s = self._flat(self.start)
        self.heap: list = []
        self.in_open: dict = {}
        self._push(self._goal)
        self.expanded = 0
        self.replans = -1

    @property
    def g(self) -> np.ndarray:
        """Cost-to-goal estimates, ``(H, W)``, in cells (``inf`` where unknown)."""
        return np.asarray(self._g).reshape(self.blocked.shape) / _UNIT

    @property
    def rhs(self) -> np.ndarray:
        """One-step lookahead values, ``(H, W)``, in cells."""
        return np.asarray(self._rhs).reshape(self.blocked.shape) / _UNIT

    # -- the graph -------------------------------------------------------------
    def _flat(self, cell) -> int:
        return int(cell[0]) * self._w + int(cell[1])

    def _h(self, a: int, b: int) -> float:
        w = self._w
        dr, dc = abs(a // w - b // w), abs(a % w - b % w)
        lo, hi = (dr, dc) if dr < dc else (dc, dr)
        return (hi - lo) * _UNIT + lo * _DIAG

    def _neighbours(self, u: int) -> list:
        """``(v, step cost, side cell, side cell)`` for each in-bounds neighbour, in DIRECTIONS order."""
        nb = self._nbrs[u]
        if nb is None:
            h, w = self.blocked.shape
            r, c = divmod(u, w)
            nb = []
            for dr, dc in DIRECTIONS.tolist():
                rr, cc = r + dr, c + dc
                if 0 <= rr < h and 0 <= cc < w:
                    if dr and dc:  # no corner cutting: both cells beside a diagonal must be free
                        nb.append((rr * w + cc, _DIAG, (r + dr) * w + c, r * w + c + dc))
                    else:
                        nb.append((rr * w + cc, _UNIT, -1, -1))
            self._nbrs[u] = nb
        return nb

    def _cost(self, u: int, v: int, step: float, s1: int, s2: int) -> float:
        b = self._b
        if b[u] or b[v] or (s1 >= 0 and (b[s1] or b[s2])):
            return _INF
        return step

    # -- the priority queue (lazy deletion) -----------------------------------
    def _key(self, u: int):
        m = min(self._g[u], self._rhs[u])
        return (m + self._h(self._s, u) + self.km, m)

    def _push(self, u: int):
        k = self._key(u)
        self.in_open[u] = k
        heapq.heappush(self.heap, (k, u))

    def _top(self):
        heap, in_open = self.heap, self.in_open
        while heap:
            k, u = heap[0]
            if in_open.get(u) == k:
                return k, u
            heapq.heappop(heap)
        return (_INF, _INF), None

    def _update(self, u: int):
        g, cost = self._g, self._cost
        if u != self._goal:
            best = _INF
            for v, step, s1, s2 in self._neighbours(u):
                c = cost(u, v, step, s1, s2) + g[v]
                if c < best:
                    best = c
            self._rhs[u] = best
        self.in_open.pop(u, None)
        if g[u] != self._rhs[u]:
            self._push(u)

    def _compute(self):
        g, rhs, s = self._g, self._rhs, self._s
        while True:
            k_old, u = self._top()
            if u is None or (k_old >= self._key(s) and rhs[s] == g[s]):
                return
            heapq.heappop(self.heap)
            del self.in_open[u]
            self.expanded += 1
            k_new = self._key(u)
            if k_old < k_new:
                self._push(u)
            elif g[u] > rhs[u]:
                g[u] = rhs[u]
                for v, *_ in self._neighbours(u):
                    self._update(v)
            else:
                g[u] = _INF
                self._update(u)
                for v, *_ in self._neighbours(u):
                    self._update(v)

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
                self._b[self._flat((r, c))] = bool(blocked)
                changed.append(self._flat((r, c)))
        touched = set(changed)
        for u in changed:
            touched.update(v for v, *_ in self._neighbours(u))
        for u in sorted(touched):
            self._update(u)
        return self

    def move_to(self, cell) -> "DStarLite":
        """The robot now stands on ``cell`` (a free cell); later plans start there."""
        cell = (int(cell[0]), int(cell[1]))
        if self.blocked[cell]:
            raise ValueError(f"cell {cell} is blocked")
        u = self._flat(cell)
        self.km += self._h(self._flat(self.last), u)
        self.last = self.start = cell
        self._s = u
        return self

    def plan(self) -> PlanResult:
        """Bring the search up to date and return the path from the robot's cell to the goal."""
        t0 = time.perf_counter()
        before = self.expanded
        self._compute()
        self.replans += 1
        info = {"moves": 8, "replans": self.replans, "expanded_this_plan": self.expanded - before}
        if not math.isfinite(self._g[self._s]):
            return PlanResult("dstar", False, "no_path", expanded=self.expanded - before,
                              time_ms=(time.perf_counter() - t0) * 1e3, info=info)
        g, cost = self._g, self._cost
        path = [self._s]
        u = self._s
        for _ in range(len(g)):
            if u == self._goal:
                break
            best, nxt = _INF, None
            for v, step, s1, s2 in self._neighbours(u):  # the first of equal neighbours, in DIRECTIONS order
                c = cost(u, v, step, s1, s2) + g[v]
                if c < best:
                    best, nxt = c, v
            u = nxt
            path.append(u)
        cells = np.array([divmod(v, self._w) for v in path], dtype=np.int64)
        length = cells_length(cells) * self.grid.resolution
        return PlanResult("dstar", True, "reached", cells=cells, points=self.grid.cell_to_world(cells), length=length,
                          expanded=self.expanded - before, time_ms=(time.perf_counter() - t0) * 1e3, info=info)


def dstar(grid, start, goal) -> PlanResult:
    """Plan once with D* Lite (the planner registry's ``dstar``); use :class:`DStarLite` to replan."""
    return DStarLite(grid, start, goal).plan()

