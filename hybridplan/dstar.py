"""D* Lite: incremental replanning when obstacles appear (paper 000's "D*", Fig. 8).

S. Koenig and M. Likhachev, "D* Lite", AAAI 2002 (the optimised version, with
the key modifier ``k_m``).  The search runs backwards from the goal over the
same graph as :func:`hybridplan.search.astar` with eight directions and no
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

from .maps import GridMap
from .result import PlanResult
from .search import DIRECTIONS

__all__ = ["DStarLite", "dstar", "replan_with_obstacle_ahead"]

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
        d = np.abs(np.diff(cells, axis=0)).sum(axis=1)
        length = float((d == 1).sum() + _SQRT2 * (d == 2).sum()) * self.grid.resolution
        return PlanResult("dstar", True, "reached", cells=cells, points=self.grid.cell_to_world(cells), length=length,
                          expanded=self.expanded - before, time_ms=(time.perf_counter() - t0) * 1e3, info=info)


def dstar(grid, start, goal) -> PlanResult:
    """Plan once with D* Lite (the planner registry's ``dstar``); use :class:`DStarLite` to replan."""
    return DStarLite(grid, start, goal).plan()


def replan_with_obstacle_ahead(grid, start, goal, *, at: float = 0.3, ahead: int = 3, half_width: int = 1) -> dict:
    """Drive part of D* Lite's path, let an obstacle appear on the path ahead, and replan.

    The robot follows the first plan for the fraction ``at`` of its moves.
    Then every free cell within ``half_width`` cells (a square) of the path
    cell ``ahead`` moves further on becomes blocked, except the robot's cell
    and the goal, and D* Lite replans from where the robot stands.

    Parameters
    ----------
    grid : GridMap or array_like of bool
    start, goal : (int, int)
        Cells ``(row, col)``.
    at : float
        Fraction of the first path driven before the obstacle appears, in ``[0, 1)``.
    ahead : int
        How many path cells ahead of the robot the obstacle is centred (>= 1).
    half_width : int
        The obstacle is a square of ``2 * half_width + 1`` cells a side.

    Returns
    -------
    dict
        ``first`` and ``replanned`` (:class:`PlanResult`), ``driven`` (the
        cells driven, start to robot), ``robot`` (its cell), ``heading`` (of
        its last move, radians, world frame), ``blocked`` (the new obstacle
        cells), ``executed`` (world points: the driven part, then the new
        plan), ``edited`` (a :class:`GridMap` of the edited map) and
        ``planner`` (the :class:`DStarLite`, for further edits).

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.dstar import replan_with_obstacle_ahead
    >>> out = replan_with_obstacle_ahead(np.zeros((9, 20), dtype=bool), (4, 0), (4, 19), at=0.25, ahead=3)
    >>> out["robot"], len(out["blocked"]), round(out["first"].length, 3), round(out["replanned"].length, 3)
    ((4, 4), 9, 19.0, 17.243)
    """
    if not 0 <= at < 1:
        raise ValueError(f"at must be in [0, 1), got {at!r}")
    if int(ahead) != ahead or ahead < 1 or int(half_width) != half_width or half_width < 0:
        raise ValueError(f"ahead must be a whole number >= 1 and half_width >= 0, got {ahead!r}, {half_width!r}")
    d = DStarLite(grid, start, goal)
    first = d.plan()
    out = {"first": first, "planner": d}
    if not first.reached:
        raise ValueError("the first plan found no path; nothing to drive along")
    k = min(int(at * (len(first.cells) - 1)), len(first.cells) - 2)
    driven = first.cells[: k + 1]
    robot = (int(driven[-1][0]), int(driven[-1][1]))
    d.move_to(robot)
    cr, cc = first.cells[min(k + int(ahead), len(first.cells) - 1)]
    blocked = [(r, c) for r in range(cr - half_width, cr + half_width + 1)
               for c in range(cc - half_width, cc + half_width + 1)
               if d.grid.in_bounds((r, c)) and not d.blocked[r, c] and (r, c) not in (robot, d.goal)]
    replanned = d.set_blocked(blocked).plan()
    step = driven[-1] - driven[-2] if len(driven) > 1 else np.array([0, 1])
    executed = np.vstack([d.grid.cell_to_world(driven), replanned.points[1:]]) if replanned.reached else \
        d.grid.cell_to_world(driven)
    out.update(replanned=replanned, driven=driven, robot=robot, heading=math.atan2(step[0], step[1]),
               blocked=blocked, executed=executed, edited=d.grid.replace(occupancy=d.blocked.copy()))
    return out
