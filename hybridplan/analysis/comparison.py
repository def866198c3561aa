"""Compare planners on one scene: a thin front end of the experiment runner.

The comparison notebooks (paper 000's Table 1, paper 001's Fig. 10) and the
OMPL benchmark ask one question: run these planners, each several times, on
these start/goal queries of one scene, and tabulate what came out.
:func:`compare` asks :func:`~hybridplan.analysis.runner.run_experiment` with the
comparison's defaults (three runs as paper 000 did, a warm-up so no row pays
for loading compiled code); :func:`summarise` reduces its table to one row a
planner.
"""

from __future__ import annotations

import pandas as pd

from .runner import run_experiment

__all__ = ["compare", "summarise"]


def compare(scene, planners, *, queries=None, runs: int = 3, seeds=None, dilation: float | None = None,
            info_columns=(), keep_results: bool = False, warm_up: bool = True, errors: str = "record",
            workers: int | None = None) -> pd.DataFrame:
    """Run every planner ``runs`` times (seeded ones once per seed) on every query of ``scene``; one row per run.

    Parameters
    ----------
    scene : Scene, Problem or path
    planners : sequence of str, or mapping label -> name or (name, params)
        E.g. ``{"A*": "astar", "IA*": ("astar", {"moves": 6, "heuristic": "manhattan"})}``.
    queries : sequence of (start, goal), optional
        World ``(x, y)`` or ``(x, y, heading)``; default the scene's own (query 0).
    runs : int
        Repetitions of each deterministic planner (paper 000 ran three).
    seeds : sequence of int, optional
        Seeds of the seeded planners; default ``1 .. runs``.
    dilation, info_columns, keep_results, warm_up, errors, workers
        As in :func:`~hybridplan.analysis.runner.run_experiment`.

    Returns
    -------
    DataFrame
        The runner's rows (:data:`~hybridplan.analysis.runner.ROW_COLUMNS`):
        ``planner`` is the label, ``algorithm`` the registered name.

    Examples
    --------
    >>> from hybridplan import compare, data_path
    >>> df = compare(data_path("u-trap.yaml"), {"A*": "astar", "RRT": "rrt"}, runs=2, seeds=[1, 2, 3])
    >>> df.groupby("planner").size().to_dict()
    {'A*': 2, 'RRT': 3}
    >>> bool(df["reached"].all()), df.loc[df["planner"] == "A*", "length"].round(2).unique().tolist()
    (True, [86.62])
    """
    return run_experiment(planners, scene, queries=queries, runs=runs, seeds=seeds, dilation=dilation,
                          info_columns=info_columns, keep_results=keep_results, warm_up=warm_up, errors=errors,
                          workers=workers)


def summarise(table: pd.DataFrame, by="planner") -> pd.DataFrame:
    """One row per ``by`` group of a :func:`compare` table.

    Returns
    -------
    DataFrame
        ``runs``, ``reached`` (how many), ``median_ms``, ``length_median``,
        ``length_min``, ``length_max`` (of the runs that reached),
        ``expanded_median``, ``turning_points_median``, ``max_turn_deg``
        (the largest), ``min_clearance`` (the smallest), in the groups' order
        of first appearance.

    Examples
    --------
    >>> import pandas as pd
    >>> from hybridplan.analysis.comparison import summarise
    >>> t = pd.DataFrame({"planner": ["a", "a", "b"], "reached": [True, False, True], "time_ms": [1.0, 3.0, 2.0],
    ...                   "length": [5.0, float("nan"), 7.0], "expanded": [10, 12, 3], "turning_points": [1, 0, 2],
    ...                   "max_turn_deg": [45.0, float("nan"), 90.0], "min_clearance": [2.0, float("nan"), 1.0]})
    >>> summarise(t)[["planner", "runs", "reached", "median_ms", "length_median"]].to_dict("records")
    [{'planner': 'a', 'runs': 2, 'reached': 1, 'median_ms': 2.0, 'length_median': 5.0}, {'planner': 'b', 'runs': 1, 'reached': 1, 'median_ms': 2.0, 'length_median': 7.0}]
    """
    keys = [by] if isinstance(by, str) else list(by)
    ok = table[table["reached"]]
    g_all = table.groupby(keys, sort=False)
    g_ok = ok.groupby(keys, sort=False)
    out = pd.DataFrame({
        "runs": g_all.size(),
        "reached": g_all["reached"].sum().astype(int),
        "median_ms": g_all["time_ms"].median(),
        "length_median": g_ok["length"].median(),
        "length_min": g_ok["length"].min(),
        "length_max": g_ok["length"].max(),
        "expanded_median": g_ok["expanded"].median(),
        "turning_points_median": g_ok["turning_points"].median(),
        "max_turn_deg": g_ok["max_turn_deg"].max(),
        "min_clearance": g_ok["min_clearance"].min(),
    })
    out = out.reindex(g_all.size().index)
    return out.reset_index()

