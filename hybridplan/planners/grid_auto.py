"""How ``astar(method="auto")`` picks A* or jump point search, and the machine's work model it picks by.

Which exact eight-direction search is faster depends on the map: on randomly
blocked maps jump point search is 1.5 to two times slower than A* (every cell
is near an obstacle corner, so jumps stop after a step or two and each costs a
heap operation); on rooms and mazes it is up to four times faster (long jumps
replace thousands of expansions).  :func:`auto_method` solves a few
random queries of the map both ways and compares their work: A*'s
expansions against JPS's jump points and the cells its jumps walk, each
weighted by what it costs in A* expansions.

Those two weights are properties of the machine, not of the map: on one
machine of this project a scanned cell cost 0.21 expansions, on another 0.05-0.11,
enough to flip the choice on maps where the two methods are close.  So
:func:`jps_costs` measures them once per process (:func:`calibrate`, under a
tenth of a second here, on fixed generated maps), unless ``HYBRIDPLAN_AUTO_COSTS``
gives them (``"4.8,0.21"``): set it for the same choice on every machine.
Within a process the choice is fixed per map, and the result says which
method ran and by which weights (``info["method"]``, ``info["auto_costs"]``).

Examples
--------
>>> from hybridplan.planners.grid_auto import auto_method, jps_costs
>>> from hybridplan.world.map_families import random_blocking_map, room_map
>>> auto_method(room_map((256, 256), 32, seed=1)), auto_method(random_blocking_map((256, 256), 0.3))
('jps', 'astar')
>>> per_jump, per_cell = jps_costs()      # measured here: a jump point costs more than an expansion, a cell less
>>> per_jump > 1 > per_cell > 0
True
"""

from __future__ import annotations

import functools
import math
import os
import time

import numba
import numpy as np

from ..exceptions import MapError, ParameterError
from ..world.grid import GridMap, random_free_pairs
from ..text import excerpt

__all__ = ["auto_method", "auto_choice", "jps_costs", "calibrate", "fit_costs", "time_both", "AUTO_SAMPLE_QUERIES", "COSTS_ENV"]

#: Random queries (fixed seed) each map's choice is made on.
AUTO_SAMPLE_QUERIES = 8
#: ``"jump point cost,scanned cell cost"`` in A* expansions: fixes the weights instead of measuring them.
COSTS_ENV = "HYBRIDPLAN_AUTO_COSTS"

#: The two exact searches the choice is between, ``(astar, jps)``. :mod:`~hybridplan.planners.grid_search`, which
#: runs them and asks this module which to run, hands them over when it is imported (the planners package imports
#: it before any of its modules), so neither module imports the other.
_SEARCHES: list = []


def use_searches(astar, jps) -> None:
    """The A* and JPS functions the sample queries and the calibration run (grid_search's own)."""
    _SEARCHES[:] = [astar, jps]


def _searches():
    if not _SEARCHES:  # only a module loaded outside its package could get here
        raise RuntimeError("hybridplan.planners.grid_search has not handed its searches to grid_auto")
    return _SEARCHES

def auto_method(grid) -> str:
    """The faster exact eight-direction search on this map: ``"jps"`` or ``"astar"``.

    :data:`AUTO_SAMPLE_QUERIES` random queries (a fixed seed) are solved both
    ways once per map; JPS is chosen when its jump points and scanned cells,
    weighted by :func:`jps_costs`, add up to less than A*'s expansions.  Work
    is counted rather than timed, so the choice does not depend on the load
    while the sample runs; the weights carry the machine's own speeds.
    """
    return auto_choice(grid)[0]


def auto_choice(grid) -> tuple[str, tuple[float, float]]:
    """:func:`auto_method`'s choice for ``grid`` and the weights it was made by, made once per map."""
    grid = grid if isinstance(grid, GridMap) else GridMap(np.asarray(grid))
    return grid.cached("auto_method", lambda: _decide(grid))


def _decide(grid: GridMap) -> tuple[str, tuple[float, float]]:
    astar, jps = _searches()

    costs = jps_costs()
    try:
        sample = random_free_pairs(grid, AUTO_SAMPLE_QUERIES, seed=0)
    except MapError:  # no two free cells joined: nothing to compare, and any query is trivial
        return "astar", costs
    astar_work = jps_work = 0.0
    for a, b in sample:
        a, b = (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))
        astar_work += astar(grid, a, b).expanded
        j = jps(grid, a, b)
        jps_work += costs[0] * j.expanded + costs[1] * j.info["scanned"]
    return ("jps" if jps_work < astar_work else "astar"), costs


def jps_costs() -> tuple[float, float]:
    """``(jump point, scanned cell)``: what each costs JPS here, in A* expansions.

    From ``HYBRIDPLAN_AUTO_COSTS`` when it is set, else :func:`calibrate`'s
    measurement, made at the first call of the process and kept.

    Raises
    ------
    ParameterError
        ``HYBRIDPLAN_AUTO_COSTS`` is not two finite numbers > 0.
    """
    given = os.environ.get(COSTS_ENV)
    if given is not None:
        parts = given.split(",")
        try:
            costs = tuple(float(p) for p in parts)
        except ValueError:
            costs = ()
        if len(costs) != 2 or not all(math.isfinite(c) and c > 0 for c in costs):
            raise ParameterError(f"{COSTS_ENV}: two numbers > 0 are needed, a jump point's cost and a scanned "
                                 f"cell's in A* expansions (like 4.8,0.21), got {excerpt(given)}")
        return costs
    return _calibration()


@functools.cache
def _calibration() -> tuple[float, float]:
    """:func:`calibrate`'s weights, measured once per process."""
    return calibrate()


def fit_costs(astar_rows, jps_rows) -> tuple[float, float]:
    """The two JPS weights, by least squares, from timed runs of both methods.

    ``astar_rows`` are ``(expansions, seconds)``, ``jps_rows`` ``(jump
    points, scanned cells, seconds)``.  One fit of both: a run costs ``c +
    a1 * expansions`` by A* and ``c + j1 * jumps + j2 * cells`` by JPS, with
    the same fixed cost ``c`` of a call (checking the query, building the
    result); the weights are ``j1 / a1`` and ``j2 / a1``.  The rows should mix
    maps where jumps are long (open or roomy) with maps where they are short
    (random blocking), or the two JPS terms cannot be told apart.

    Examples
    --------
    >>> import numpy as np
    >>> n = np.array([100.0, 4000.0, 9000.0]); jumps = np.array([10.0, 800.0, 50.0]); cells = np.array([900.0, 3000.0, 60000.0])
    >>> a_rows = np.column_stack([n, 3e-5 + 6e-8 * n])
    >>> j_rows = np.column_stack([jumps, cells, 3e-5 + 3e-7 * jumps + 6e-9 * cells])
    >>> [round(v, 3) for v in fit_costs(a_rows, j_rows)]
    [5.0, 0.1]
    """
    a = np.asarray(astar_rows, dtype=float).reshape(-1, 2)
    j = np.asarray(jps_rows, dtype=float).reshape(-1, 3)
    design = np.zeros((len(a) + len(j), 4))
    design[:, 0] = 1.0
    design[: len(a), 1] = a[:, 0]
    design[len(a):, 2:] = j[:, :2]
    (_, a1, j1, j2), *_ = np.linalg.lstsq(design, np.r_[a[:, 1], j[:, 2]], rcond=None)
    return float(j1 / a1), float(j2 / a1)


#: Used when a calibration fails (a fitted weight not finite and > 0, which a badly disturbed run can give):
#: the fit of ``benchmarks/fit_auto.py`` on the machine the weights were first fitted on.
FALLBACK_COSTS = (4.8, 0.21)


def calibrate(size: int = 256, runs: int = 5) -> tuple[float, float]:
    """Measure :func:`jps_costs`'s two weights on this machine.

    Both methods solve the same fixed queries on three generated maps of
    ``size`` x ``size`` cells (empty: long jumps and few jump points; rooms of
    16 cells; 35 % random blocking: short jumps), each query timed ``runs``
    times and its best kept, and :func:`fit_costs` turns the times into the
    weights.  Returns :data:`FALLBACK_COSTS` when a weight comes out not
    finite and > 0.  With numba's JIT off (``NUMBA_DISABLE_JIT=1``, for
    debugging) the searches run as Python, so each query is timed once.
    """
    from ..world.map_families import random_blocking_map, room_map

    if numba.config.DISABLE_JIT:
        runs = 1
    n = int(size)
    empty = GridMap(np.zeros((n, n), dtype=bool))
    workloads = [(empty, [((0, 0), (n - 1, n // 2)), ((n - 1, 3), (2, n - 1))])]
    for grid, count in ((room_map((n, n), 16, seed=3), 2), (random_blocking_map((n, n), 0.35, seed=3), 3)):
        workloads.append((grid, random_free_pairs(grid, count, seed=1)))
    rows = [time_both(grid, queries, runs) for grid, queries in workloads]
    costs = fit_costs(np.vstack([r[0] for r in rows]), np.vstack([r[1] for r in rows]))
    return costs if all(math.isfinite(c) and c > 0 for c in costs) else FALLBACK_COSTS


def time_both(grid, queries, runs: int = 3):
    """Each query ``(start, goal)`` solved by A* and by JPS, each ``runs`` times: the best times and the work.

    Returns ``(astar_rows, jps_rows)`` as :func:`fit_costs` takes them: ``(expansions, seconds)`` and
    ``(jump points, scanned cells, seconds)`` per query.
    """
    astar, jps = _searches()

    def best(fn):
        out, t_best = None, math.inf
        for _ in range(runs):
            t = time.perf_counter()
            out = fn()
            t_best = min(t_best, time.perf_counter() - t)
        return out, t_best

    a_rows, j_rows = [], []
    for a, b in queries:
        a, b = (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))
        ra, ta = best(lambda a=a, b=b: astar(grid, a, b))
        rj, tj = best(lambda a=a, b=b: jps(grid, a, b))
        a_rows.append((ra.expanded, ta))
        j_rows.append((rj.expanded, rj.info["scanned"], tj))
    return np.array(a_rows, dtype=float).reshape(-1, 2), np.array(j_rows, dtype=float).reshape(-1, 3)
