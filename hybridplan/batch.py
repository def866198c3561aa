"""Many queries at once, as a pandas table: the shape notebooks and sweeps compare planners in."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .maps import GridMap
from .metrics import count_turns, max_turn_deg
from .search import astar

__all__ = ["astar_batch"]


def astar_batch(grid: GridMap, pairs, **astar_kwargs) -> pd.DataFrame:
    """Run :func:`~hybridplan.search.astar` on every ``(start, goal)`` pair.

    Parameters
    ----------
    grid : GridMap
    pairs : array_like, shape (N, 2, 2)
        Cells ``[[start_row, start_col], [goal_row, goal_col]]``, e.g. from
        :func:`hybridplan.maps.random_free_pairs`.
    **astar_kwargs
        Passed on (``moves``, ``heuristic``, ``weight``, ...).

    Returns
    -------
    DataFrame
        One row per query: ``query``, ``reached``, ``length`` (m),
        ``expanded``, ``turning_points``, ``max_turn_deg``, ``time_ms``.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.maps import GridMap
    >>> from hybridplan.batch import astar_batch
    >>> grid = GridMap(np.zeros((6, 6), dtype=bool))
    >>> astar_batch(grid, [[[0, 0], [5, 5]], [[0, 0], [0, 5]]])["length"].round(3).tolist()
    [7.071, 5.0]
    """
    rows = []
    for i, (s, g) in enumerate(np.asarray(pairs, dtype=np.int64)):
        r = astar(grid, tuple(s), tuple(g), **astar_kwargs)
        rows.append({"query": i, "reached": r.reached, "length": r.length, "expanded": r.expanded,
                     "turning_points": count_turns(r.points), "max_turn_deg": max_turn_deg(r.points),
                     "time_ms": r.time_ms})
    return pd.DataFrame(rows)
