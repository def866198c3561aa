"""Compare planners on one scene: a thin front end of the experiment runner.

The comparison notebooks (paper 000's Table 1, paper 001's Fig. 10) and the
OMPL benchmark ask one question: run these planners, each several times, on
these start/goal queries of one scene, and tabulate what came out.
:func:`compare` asks :func:`~hybridplan.analysis.runner.run_experiment` with the
comparison's defaults (three runs as paper 000 did, a warm-up so no row pays
for loading compiled code); :func:`summarise` reduces its table to one row a
planner.
:func:`effort_columns` splits the runner's one ``expanded`` count into one
column per unit (cells, (cell, heading) states, APF steps, validity checks),
which are not one axis; :func:`time_text` writes a timing in the form the notebooks' output
comparison masks.
"""

from __future__ import annotations

import math
from typing import Mapping

import pandas as pd

from ..exceptions import ParameterError
from .runner import run_experiment
from ..text import excerpt

__all__ = ["compare", "summarise", "effort_columns", "time_text"]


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



def effort_columns(table: pd.DataFrame, units: Mapping) -> pd.DataFrame:
    """The work of each run in its own unit: one column per unit, missing where a planner has none of it.

    A compare table has one ``expanded`` count per run, but it counts
    different things: cells popped by A* and D* Lite, (cell, heading) states
    by IA* (paper 000, eq. 12), steps by the potential-field planners,
    validity checks by OMPL.  Set side by side they are not one axis.

    Parameters
    ----------
    table : DataFrame
        A :func:`compare` table (columns ``planner`` and ``expanded``, and the
        info columns ``units`` names).
    units : mapping
        Planner label -> a unit name (the whole ``expanded`` count is in that
        unit) or a mapping unit name -> column of ``table`` (a hybrid whose
        parts count in different units, e.g. IAPF-IA*'s ``apf_steps`` and
        ``astar_expanded`` info columns).

    Returns
    -------
    DataFrame
        Indexed as ``table``; one nullable-integer column per unit, in the
        order the units first appear in ``units``.

    Raises
    ------
    ParameterError
        A planner of ``table`` not in ``units``, or a column ``units`` names that
        ``table`` does not have.

    Examples
    --------
    >>> import pandas as pd
    >>> from hybridplan.analysis.comparison import effort_columns
    >>> t = pd.DataFrame({"planner": ["A*", "IAPF-IA*"], "expanded": [1323, 293],
    ...                   "apf_steps": [None, 163], "astar_expanded": [None, 130]})
    >>> effort_columns(t, {"A*": "cells", "IAPF-IA*": {"APF steps": "apf_steps", "states": "astar_expanded"}})
       cells  APF steps  states
    0   1323       <NA>    <NA>
    1   <NA>        163     130
    """
    missing = sorted(set(table["planner"]) - set(units))
    if missing:
        raise ParameterError(f"effort_columns: no unit for planner(s) {missing}")
    names: list[str] = []
    for spec in units.values():
        for unit in ([spec] if isinstance(spec, str) else list(spec)):
            if unit not in names:
                names.append(unit)
    out = pd.DataFrame({u: pd.array([pd.NA] * len(table), dtype="Int64") for u in names}, index=table.index)
    for label, spec in units.items():
        rows = table["planner"] == label
        if not rows.any():
            continue
        parts = {spec: "expanded"} if isinstance(spec, str) else dict(spec)
        for unit, column in parts.items():
            if column not in table.columns:
                raise ParameterError(f"effort_columns: {label}'s {unit!r} needs column {column!r}, which the table lacks")
            values = pd.to_numeric(table.loc[rows, column], errors="coerce").fillna(0).round().astype("Int64")
            out.loc[rows, unit] = values
    return out


def time_text(ms) -> str:
    """A time in ms as ``"<3 significant digits> ms"``, the form ``tests/nbval_sanitize.cfg`` masks.

    Print it in running text, not in an aligned table: a table pads the
    column to the number's length, and the padding survives the mask.

    >>> time_text(0.509), time_text(107.2), time_text(float("nan"))
    ('0.509 ms', '107 ms', 'n/a')
    """
    try:
        value = float(ms)
    except (TypeError, ValueError):
        raise ParameterError(f"time_text: a time in ms must be a number, got {excerpt(ms)}") from None
    return "n/a" if math.isnan(value) else f"{value:.3g} ms"
