"""Grid potentials (paper 003, eqs. 3-4) and steepest descent on them.

:func:`apf_grid` computes ``U = 1/2 k_att d_goal^2 + 1/2 k_rep (1/d_obs -
1/d0)^2`` on every cell (``d_obs`` from the exact clearance field) and walks
from the start to the lowest of the eight neighbours until the goal, or a cell
with no lower neighbour (a local minimum: ``"stalled"``).
"""

from __future__ import annotations

import time

import numba as nb
import numpy as np

from ..checks import number, whole
from ..world.grid import GridMap
from ..paths import polyline_length
from .result import PlanResult
from .warmup import register_warmup, warm_up
from ._potential_kernel import OUTCOMES, MAX_STEPS, REACHED, STALLED

__all__ = ["apf_grid", "attractive_potential", "repulsive_potential"]


def attractive_potential(grid: GridMap, goal, k_att: float) -> np.ndarray:
    """``U_att = 1/2 k_att d_goal^2`` at every cell centre (paper 003, eq. 3)."""
    rows, cols = np.indices(grid.shape)
    xy = grid.cell_to_world(np.stack([rows.ravel(), cols.ravel()], axis=1))
    d2 = ((xy - np.asarray(goal[:2], dtype=float)) ** 2).sum(axis=1)
    return (0.5 * k_att * d2).reshape(grid.shape)


def repulsive_potential(grid: GridMap, k_rep: float, d0: float) -> np.ndarray:
    """``U_rep = 1/2 k_rep (1/d_obs - 1/d0)^2`` within ``d0`` of an obstacle (paper 003, eq. 4).

    ``d_obs`` is the exact clearance field; obstacle cells get ``inf``.
    """
    d = grid.clearance
    with np.errstate(divide="ignore"):
        u = np.where(d <= d0, 0.5 * k_rep * (1.0 / d - 1.0 / d0) ** 2, 0.0)
    u[grid.occupancy] = np.inf
    return u




@nb.njit(cache=True)
def _descend(u, start, goal, max_steps):
    h, w = u.shape
    r = start[0]
    c = start[1]
    # the path grows as it is walked (doubling), never allocated by max_steps
    path = np.empty((min(max_steps, 1023) + 1, 2), dtype=np.int64)
    path[0, 0] = r
    path[0, 1] = c
    for it in range(1, max_steps + 1):
        if r == goal[0] and c == goal[1]:
            return path[:it], REACHED
        best = u[r, c]
        br = -1
        bc = -1
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                nr = r + dr
                nc = c + dc
                if (dr or dc) and 0 <= nr < h and 0 <= nc < w and u[nr, nc] < best:
                    if dr and dc and (not np.isfinite(u[r, nc]) or not np.isfinite(u[nr, c])):
                        continue  # no corner cutting
                    best = u[nr, nc]
                    br = nr
                    bc = nc
        if br < 0:
            return path[:it], STALLED
        r = br
        c = bc
        if it == len(path):
            bigger = np.empty((min(2 * len(path), max_steps + 1), 2), dtype=np.int64)
            for i in range(it):  # a loop, not a slice assignment: that one alone took 5 s to compile
                bigger[i, 0] = path[i, 0]
                bigger[i, 1] = path[i, 1]
            path = bigger
        path[it, 0] = r
        path[it, 1] = c
    if r == goal[0] and c == goal[1]:
        return path[:max_steps + 1], REACHED
    return path[:max_steps + 1], MAX_STEPS


@register_warmup("grid descent")
def _warm_kernels():
    _descend(np.array([[1.0, 0.0]]), np.array([0, 0]), np.array([0, 1]), 2)


def apf_grid(grid: GridMap, start, goal, *, k_att=1.0, k_rep=1.0, d0=0.5, max_steps=100000) -> PlanResult:
    """Steepest descent on the grid potential of paper 003 (eqs. 3-4).

    ``start`` and ``goal`` are cells ``(row, col)``.  Each step goes to the
    eight-neighbour with the lowest ``U_att + U_rep`` (no corner cutting); a
    cell with no lower neighbour that is not the goal ends the run as
    ``"stalled"``.  The potential is ``result.arrays["potential"]``.
    """
    warm_up("grid descent")
    t0 = time.perf_counter()
    start = grid.check_free(start, "start")
    goal = grid.check_free(goal, "goal")
    number(k_att, "k_att", low=0, low_open=True)
    number(d0, "d0", low=0, low_open=True)
    number(k_rep, "k_rep", low=0)
    max_steps = whole(max_steps, "max_steps", low=1)
    u = attractive_potential(grid, grid.cell_to_world(goal), k_att) + repulsive_potential(grid, k_rep, d0)
    cells, code = _descend(u, np.array(start), np.array(goal), int(max_steps))
    pts = grid.cell_to_world(cells)
    outcome = OUTCOMES[code]
    return PlanResult("apf-grid", outcome == "reached", outcome, cells=cells, points=pts,
                      length=polyline_length(pts), expanded=len(cells) - 1,
                      time_ms=(time.perf_counter() - t0) * 1e3,
                      info={"k_att": k_att, "k_rep": k_rep, "d0": d0}, arrays={"potential": u})
