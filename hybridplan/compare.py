"""Planners x runs (or seeds) x queries -> one tidy pandas table.

The comparison notebooks (paper 000's Table 1, paper 001's Fig. 10) and the
OMPL benchmark all ask the same question: run these planners, each several
times, on these start/goal queries of one scene, and tabulate what came out.
:func:`compare_planners` does that and nothing else; :func:`summarise`
reduces its table to one row a planner.

* A planner is named as in :data:`hybridplan.planners.PLANNERS` (``"astar"``,
  ``"rrt"``, ``"iapf-ia*"``, ...), optionally with parameters, under a label
  of the caller's choosing (``"IA*"`` for six-direction Manhattan A*, say).
* Deterministic planners run ``runs`` times (the rows differ only in their
  time); seeded planners (the OMPL ones) run once per seed in ``seeds``.
* A planner that raises on a query (a start inside its dilation layer, say)
  becomes a row with ``outcome="error"`` and the message in ``error``; the
  comparison goes on.  An unknown planner name is a :class:`ParameterError`
  before anything runs.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from .baselines import OMPL_PLANNERS
from .exceptions import ParameterError
from .metrics import count_turns
from .planners import PLANNERS, plan_scene
from .scene import Scene, load_scene

__all__ = ["compare_planners", "summarise", "with_endpoints", "start_turn_deg", "SEEDED", "COLUMNS"]

#: Planners that take a ``seed`` and differ from seed to seed.
SEEDED = frozenset(OMPL_PLANNERS)

#: The columns of :func:`compare_planners`'s table, in order.
COLUMNS = ["scene", "query", "planner", "algorithm", "run", "seed", "reached", "outcome", "time_ms", "length",
           "simplified_length", "expanded", "turning_points", "sharp_turns", "max_turn_deg", "start_turn_deg",
           "min_clearance", "error"]


def with_endpoints(scene: Scene, start, goal) -> Scene:
    """A copy of ``scene`` with another start and goal (world ``(x, y)`` or ``(x, y, heading)``).

    The copy shares the scene's grids, including its cache of dilated grids,
    so many queries on one scene dilate its map once.
    """
    out = copy.copy(scene)
    out.start = tuple(float(v) for v in start)
    out.goal = tuple(float(v) for v in goal)
    if not (2 <= len(out.start) <= 3 and len(out.goal) in (2, 3)):
        raise ParameterError(f"a query is ((x, y[, heading]), (x, y)), got start {start!r}, goal {goal!r}")
    return out


def _planner_specs(planners) -> list[tuple[str, str, dict]]:
    """Normalise ``planners`` to ``[(label, name, params), ...]`` and check every name."""
    if isinstance(planners, str):
        planners = [planners]
    items = planners.items() if isinstance(planners, Mapping) else ((p, p) for p in planners)
    specs = []
    for label, spec in items:
        if isinstance(spec, str):
            name, params = spec, {}
        elif isinstance(spec, (tuple, list)) and len(spec) == 2 and isinstance(spec[0], str) \
                and isinstance(spec[1], Mapping):
            name, params = spec[0], dict(spec[1])
        else:
            raise ParameterError(f"planner {label!r}: give a planner name or (name, {{params}}), got {spec!r}")
        if name not in PLANNERS:
            raise ParameterError(f"unknown planner {name!r} (label {label!r}); choose from {sorted(PLANNERS)}")
        if "seed" in params:
            raise ParameterError(f"planner {label!r}: pass seeds through seeds=, not in its parameters")
        specs.append((str(label), name, params))
    if not specs:
        raise ParameterError("no planners to compare")
    labels = [s[0] for s in specs]
    if len(set(labels)) != len(labels):
        raise ParameterError(f"planner labels must be distinct, got {labels}")
    return specs


def _queries(scene: Scene, queries) -> list[Scene]:
    if queries is None:
        return [scene]
    out = [with_endpoints(scene, s, g) for s, g in queries]
    if not out:
        raise ParameterError("queries is empty; pass None for the scene's own start and goal")
    return out


def start_turn_deg(points, heading) -> float:
    """Heading change (degrees, in ``[0, 180]``) from ``heading`` (radians) to the path's first move.

    NaN when there is no heading or the path does not move.

    Examples
    --------
    >>> from hybridplan.compare import start_turn_deg
    >>> start_turn_deg([(0, 0), (0, 0), (0, 1), (1, 1)], 0.0)
    90.0
    """
    if heading is None:
        return math.nan
    p = np.asarray(points, dtype=float)
    d = np.diff(p, axis=0) if len(p) > 1 else np.empty((0, 2))
    d = d[np.hypot(d[:, 0], d[:, 1]) > 1e-12]
    if not len(d):
        return math.nan
    a = math.atan2(d[0, 1], d[0, 0]) - float(heading)
    return abs(math.degrees((a + math.pi) % (2 * math.pi) - math.pi))


def _row(res, heading, sharp_deg: float, info_columns) -> dict:
    info = res.info
    row = {"reached": bool(res.reached), "outcome": res.outcome, "time_ms": float(res.time_ms),
           "length": float(res.length), "simplified_length": float(info.get("simplified_length", math.nan)),
           "expanded": int(res.expanded), "turning_points": int(info.get("turning_points", 0)),
           "sharp_turns": count_turns(res.points, tol_deg=sharp_deg) if len(res.points) else 0,
           "max_turn_deg": float(info.get("max_turn_deg", math.nan)),
           "start_turn_deg": start_turn_deg(res.points, heading),
           "min_clearance": float(info.get("min_clearance", math.nan)), "error": ""}
    row.update({k: info.get(k) for k in info_columns})
    return row


def _error_row(exc: Exception, info_columns) -> dict:
    return {"reached": False, "outcome": "error", "time_ms": math.nan, "length": math.nan,
            "simplified_length": math.nan, "expanded": 0, "turning_points": 0, "sharp_turns": 0,
            "max_turn_deg": math.nan, "start_turn_deg": math.nan, "min_clearance": math.nan,
            "error": f"{type(exc).__name__}: {exc}",
            **{k: None for k in info_columns}}


def compare_planners(scene, planners, *, queries=None, runs: int = 3, seeds=None, dilation: float | None = None,
                     sharp_deg: float = 30.0, info_columns=(), keep_results: bool = False, warm_up: bool = True,
                     errors: str = "record") -> pd.DataFrame:
    """Run every planner ``runs`` times (seeded ones once per seed) on every query; one row per run.

    Parameters
    ----------
    scene : Scene or str or Path
        The scene, or its YAML file.
    planners : sequence of str, or mapping label -> name or (name, params)
        Planner names from :data:`hybridplan.planners.PLANNERS`.  A mapping
        gives each its label in the table and its parameters, e.g.
        ``{"A*": "astar", "IA*": ("astar", {"moves": 6, "heuristic": "manhattan"})}``.
    queries : sequence of (start, goal), optional
        World points ``(x, y)`` or ``(x, y, heading)``; default the scene's own
        start and goal (query 0).
    runs : int
        Repetitions of each deterministic planner (paper 000 ran three).
    seeds : sequence of int, optional
        The seeds of the seeded planners (:data:`SEEDED`); default
        ``1 .. runs``.
    dilation : float, optional
        Passed to :func:`~hybridplan.planners.plan_scene` (default the scene's).
    sharp_deg : float
        Column ``sharp_turns`` counts the path's vertices that turn by more
        than this many degrees (default 30, the improved APF's steering
        limit per step, paper 000, eq. 7).
    info_columns : sequence of str
        Keys of ``PlanResult.info`` to add as columns (``None`` where a
        planner does not set them), e.g. ``("validity_checks", "solve_ms")``
        for the OMPL planners.
    keep_results : bool
        Add a column ``result`` holding each run's
        :class:`~hybridplan.result.PlanResult` (``None`` for an error row),
        for figures.
    warm_up : bool
        Run each planner once, untimed, on the first query before recording,
        so that no row pays for loading compiled code.
    errors : {"record", "raise"}
        What a planner that raises does: become a row with
        ``outcome="error"`` (default), or stop the comparison.

    Returns
    -------
    DataFrame
        Columns :data:`COLUMNS`: ``scene``, ``query`` (index into
        ``queries``), ``planner`` (the label), ``algorithm`` (the planner
        name), ``run``, ``seed`` (``<NA>`` for deterministic planners),
        ``reached``, ``outcome``, ``time_ms`` (the planner's own time),
        ``length`` (m), ``simplified_length`` (OMPL's shortcut path, else
        NaN), ``expanded``, ``turning_points``, ``sharp_turns``,
        ``max_turn_deg``, ``start_turn_deg`` (from the query's start heading
        to the first move; NaN without a heading), ``min_clearance`` (m, to
        the real obstacles) and ``error`` (empty unless the run raised); then
        the ``info_columns``, and ``result`` with ``keep_results``.

    Examples
    --------
    >>> from hybridplan import data_path
    >>> from hybridplan.compare import compare_planners
    >>> df = compare_planners(data_path("u-trap.yaml"), {"A*": "astar", "RRT": "rrt"}, runs=2, seeds=[1, 2, 3])
    >>> df.groupby("planner").size().to_dict()
    {'A*': 2, 'RRT': 3}
    >>> bool(df["reached"].all()), df.loc[df["planner"] == "A*", "length"].round(2).unique().tolist()
    (True, [86.6])
    """
    if errors not in ("record", "raise"):
        raise ParameterError(f"errors must be 'record' or 'raise', got {errors!r}")
    if int(runs) != runs or runs < 1:
        raise ParameterError(f"runs must be a whole number >= 1, got {runs!r}")
    seeds = list(range(1, int(runs) + 1)) if seeds is None else [int(s) for s in seeds]
    if not seeds:
        raise ParameterError("seeds is empty")
    info_columns = [str(k) for k in info_columns]
    clash = set(info_columns) & {*COLUMNS, "result"}
    if clash:
        raise ParameterError(f"info_columns {sorted(clash)} would overwrite standard columns")
    specs = _planner_specs(planners)
    if not isinstance(scene, Scene):
        scene = load_scene(Path(scene))
    scenes = _queries(scene, queries)
    rows = []
    for label, name, params in specs:
        plan_runs = list(enumerate(seeds)) if name in SEEDED else [(i, None) for i in range(int(runs))]
        if warm_up:
            try:
                plan_scene(scenes[0], name, dilation=dilation, **params,
                           **({"seed": seeds[0]} if name in SEEDED else {}))
            except Exception:  # the recorded runs below report it
                pass
        for q, sc in enumerate(scenes):
            for run, seed in plan_runs:
                try:
                    res = plan_scene(sc, name, dilation=dilation, **params, **({} if seed is None else {"seed": seed}))
                    row = _row(res, sc.start_heading, sharp_deg, info_columns)
                except Exception as exc:
                    if errors == "raise":
                        raise
                    res, row = None, _error_row(exc, info_columns)
                if keep_results:
                    row["result"] = res
                rows.append({"scene": scene.name, "query": q, "planner": label, "algorithm": name, "run": run,
                             "seed": seed, **row})
    df = pd.DataFrame(rows, columns=COLUMNS + list(info_columns) + (["result"] if keep_results else []))
    df["seed"] = df["seed"].astype("Int64")
    return df


def summarise(table: pd.DataFrame, by="planner") -> pd.DataFrame:
    """One row per ``by`` group of a :func:`compare_planners` table.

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
    >>> from hybridplan.compare import summarise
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

