"""D* Lite: incremental replanning when obstacles appear (paper 000's "D*", Fig. 8).

S. Koenig and M. Likhachev, "D* Lite", AAAI 2002 (the optimised version, with
the key modifier ``k_m``).  The search runs backwards from the goal over the
same graph as :func:`hybridplan.planners.grid_search.astar` with eight directions and no
corner cutting, so after any change to the map its path has the length a
fresh A* would find.  Each edit touches only the cells whose costs changed.

The search itself (``UpdateVertex``, ``ComputeShortestPath`` and the open
list) is compiled: :mod:`hybridplan.planners._dstar_kernel`.  This class
keeps its state between plans and edits.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..world.grid import GridMap
from ..paths import cells_length
from .result import PlanResult
from .warmup import register_warmup, warm_up
from ._dstar_kernel import FULL, UNIT, compute, extract_path, heuristic, update_vertex

__all__ = ["DStarLite", "dstar", ]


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
        warm_up("dstar")
        grid = grid if isinstance(grid, GridMap) else GridMap(np.asarray(grid))
        self.grid = grid
        self.start = grid.check_free(start, "start")
        self.goal = grid.check_free(goal, "goal")
        #: The edited map (True = blocked), which :meth:`set_blocked` edits; the kernel reads it through a flat view.
        self.blocked = grid.occupancy.copy()
        h, w = self.blocked.shape
        self._h, self._w = h, w
        self._b = self.blocked.reshape(-1)
        self._g = np.full(h * w, np.inf)
        self._rhs = np.full(h * w, np.inf)
        self._goal = self._flat(self.goal)
        self._rhs[self._goal] = 0.0
        self.km = 0.0
        self.last = self.start
        self._s = self._flat(self.start)
        # the open list: a heap of (k1, k2, vertex), and each vertex's open flag and key (_dstar_kernel)
        cap = 1024
        self._q = (np.empty(cap), np.empty(cap), np.empty(cap, dtype=np.int64), np.zeros(1, dtype=np.int64))
        self._open = (np.zeros(h * w, dtype=np.bool_), np.empty(h * w), np.empty(h * w))
        self._count = np.zeros(1, dtype=np.int64)
        self.replans = -1
        self._update([self._goal])

    @property
    def expanded(self) -> int:
        """Vertices expanded so far, over every plan."""
        return int(self._count[0])

    @property
    def g(self) -> np.ndarray:
        """Cost-to-goal estimates, ``(H, W)``, in cells (``inf`` where unknown)."""
        return self._g.reshape(self.blocked.shape) / UNIT

    @property
    def rhs(self) -> np.ndarray:
        """One-step lookahead values, ``(H, W)``, in cells."""
        return self._rhs.reshape(self.blocked.shape) / UNIT

    def _flat(self, cell) -> int:
        return int(cell[0]) * self._w + int(cell[1])

    def _state(self):
        """The kernel's arguments after the vertex, in its order."""
        return (self._g, self._rhs, self._b, self._w, self._h, self._s, self._goal, self.km, *self._q, *self._open)

    def _grow(self, room: int):
        """Make the heap hold ``room`` more entries than it does."""
        k1, k2, u, size = self._q
        if size[0] + room <= len(u):
            return
        cap = max(2 * len(u), int(size[0]) + room)
        self._q = tuple(np.concatenate((a, np.empty(cap - len(a), dtype=a.dtype))) for a in (k1, k2, u)) + (size,)

    def _update(self, cells):
        self._grow(len(cells))  # an update pushes at most once
        state = self._state()
        for u in cells:  # a few cells an edit: called one by one, and one kernel fewer to compile
            update_vertex(int(u), *state)

    def _compute(self):
        while compute(*self._state(), self._count) == FULL:
            self._grow(len(self._q[2]))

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
                changed.append(self._flat((r, c)))
        touched = set(changed)
        for u in changed:
            r, c = divmod(u, self._w)
            touched.update(rr * self._w + cc for rr in range(max(r - 1, 0), min(r + 2, self._h))
                           for cc in range(max(c - 1, 0), min(c + 2, self._w)))
        self._update(sorted(touched))
        return self

    def move_to(self, cell) -> "DStarLite":
        """The robot now stands on ``cell`` (a free cell); later plans start there."""
        cell = (int(cell[0]), int(cell[1]))
        if self.blocked[cell]:
            raise ValueError(f"cell {cell} is blocked")
        u = self._flat(cell)
        self.km += heuristic(self._flat(self.last), u, self._w)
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
        path = extract_path(self._g, self._b, self._w, self._h, self._s, self._goal)
        cells = np.stack(np.divmod(path, self._w), axis=1)
        length = cells_length(cells) * self.grid.resolution
        return PlanResult("dstar", True, "reached", cells=cells, points=self.grid.cell_to_world(cells), length=length,
                          expanded=self.expanded - before, time_ms=(time.perf_counter() - t0) * 1e3, info=info)


def dstar(grid, start, goal) -> PlanResult:
    """Plan once with D* Lite (the planner registry's ``dstar``); use :class:`DStarLite` to replan."""
    return DStarLite(grid, start, goal).plan()


@register_warmup("dstar")
def _warm_kernels():
    d = DStarLite(np.array([[False, False], [False, True]]), (0, 0), (1, 0))
    d.plan()
    d.set_blocked([(0, 1)]).move_to((0, 0)).plan()
