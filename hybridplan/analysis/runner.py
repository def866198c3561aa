"""The one experiment runner: planners x parameters x scenes x queries x seeds -> one table.

Every "run many, tabulate" question in the project goes through
:func:`run_experiment`: the comparison (:func:`hybridplan.analysis.comparison`), the
planner sweeps (:func:`hybridplan.analysis.sweeps`), the studies' length grids and the
notebooks.  One row per run, with one schema (:data:`ROW_COLUMNS`): the run's
identity, the swept parameter values, the planner's
:class:`~hybridplan.planners.result.PathMetrics` and the run's own time and
error.  Runs go serially, on a Dask ``LocalCluster`` or a running scheduler,
into memory or a resumable journal (:mod:`.backends`, :mod:`.journal`).

* A planner is a registered name, or ``label -> name`` or
  ``label -> (name, {params})`` in a mapping.  Its parameters, fixed and swept,
  are bound and checked before anything runs.
* Deterministic planners run ``runs`` times (the rows differ only in time);
  seeded planners once per seed in ``seeds`` (default ``1 .. runs``).
* A run that raises becomes a row with ``outcome = "error"`` and the message
  in ``error`` (or, with ``errors="raise"``, stops the experiment).
* ``length`` is NaN for every run that did not reach the goal.
"""

from __future__ import annotations

import itertools
import json
import math
import threading
import time
from collections import OrderedDict
from collections.abc import Mapping
from pathlib import Path

import pandas as pd

from ..checks import as_path, choice, number, whole
from ..exceptions import ParameterError
from ..planners.problem import Problem
from ..planners.registry import as_problem, get_spec, plan
from ..planners.result import METRIC_COLUMNS
from ..text import label_text, shown
from ..world.scene import Scene, load_scene, scene_from_dict, scene_inputs
from .backends import run_tasks
from .journal import canonical, files_digest, run_key
from .records import check_plan_row
from ..text import excerpt

__all__ = ["run_experiment", "experiment_tasks", "parameter_grid", "scene_specs", "planner_entries",
           "ROW_COLUMNS", "IDENTITY_COLUMNS", "MAX_RUNS"]

#: The columns that say which run a row is.
IDENTITY_COLUMNS = ("key", "scene", "query", "planner", "algorithm", "run", "seed")
#: Every row's columns: identity, (swept parameters), metrics, (info columns), then these.
ROW_COLUMNS = IDENTITY_COLUMNS + METRIC_COLUMNS + ("run_ms", "error")

#: The most runs one experiment (or sweep) may make: its task list is built before the first run.
MAX_RUNS = 1_000_000

_ERROR_METRICS = {"reached": False, "outcome": "error", "length": math.nan, "turning_points": 0, "sharp_turns": 0,
                  "max_turn_deg": math.nan, "heading_reversals": 0, "start_turn_deg": math.nan,
                  "min_clearance": math.nan, "feasible": False, "max_curvature": math.nan, "expanded": 0,
                  "time_ms": math.nan}


def parameter_grid(params) -> list[dict]:
    """Every combination of the values, in order (the last name varies fastest).

    Examples
    --------
    >>> from hybridplan.analysis.runner import parameter_grid
    >>> parameter_grid({"k_att": [1, 2], "k_rep": [10]})
    [{'k_att': 1, 'k_rep': 10}, {'k_att': 2, 'k_rep': 10}]
    >>> parameter_grid({})
    [{}]
    """
    if params is not None and not isinstance(params, Mapping):  # a list was a TypeError from dict()
        raise ParameterError(f"params must map parameter names to lists of values, got {excerpt(params)}")
    params = dict(params or {})
    size = 1
    for name, values in params.items():
        if not isinstance(name, str) or not name.isidentifier():
            raise ParameterError(f"parameter names must be Python identifiers, got {excerpt(name)}")
        if isinstance(values, (str, bytes, Mapping)) or not hasattr(values, "__iter__"):
            raise ParameterError(f"parameter {name!r} needs a list of values, got {excerpt(values)}")
        if len(list(values)) == 0:
            raise ParameterError(f"parameter {name!r} has no values")
        size *= len(list(values))
    if size > MAX_RUNS:
        raise ParameterError(f"the parameter values make {size} combinations, more than the {MAX_RUNS} runs an "
                             f"experiment may have")
    names = list(params)
    return [dict(zip(names, combo)) for combo in itertools.product(*(list(params[n]) for n in names))]


def planner_entries(planners) -> list[tuple[str, str, dict]]:
    """``planners`` as ``[(label, name, params), ...]``, every name checked against the registry."""
    if isinstance(planners, str):
        planners = [planners]
    items = planners.items() if isinstance(planners, Mapping) else ((p, p) for p in planners)
    out = []
    for label, entry in items:
        if isinstance(entry, str):
            name, params = entry, {}
        elif isinstance(entry, (tuple, list)) and len(entry) == 2 and isinstance(entry[0], str) \
                and isinstance(entry[1], Mapping):
            name, params = entry[0], dict(entry[1])
        else:
            raise ParameterError(f"planner {label!r}: give a planner name or (name, {{params}}), got {excerpt(entry)}")
        spec = get_spec(name)
        if spec.seeded and "seed" in params:
            raise ParameterError(f"planner {label!r}: pass seeds through seeds=, not in its parameters")
        out.append((str(label), name, params))
    if not out:
        raise ParameterError("no planners to run")
    labels = [e[0] for e in out]
    if len(set(labels)) != len(labels):
        raise ParameterError(f"planner labels must be distinct, got {labels}")
    return out


def scene_specs(scenes=None, random: int | None = None, seed: int = 0, scene_options: dict | None = None) -> list:
    """Scene descriptions a task can carry to a worker: ``(label, identity, (kind, payload))``.

    ``scenes`` are scene files, scene mappings, :class:`Scene` or
    :class:`Problem` objects; ``random`` adds that many generated scenes, the
    ``i``-th from seed ``[seed, i]`` with ``scene_options`` passed to
    :func:`hybridplan.world.random_scenes.random_scene_dict`.  The identity (a
    file's content hash, a mapping's hash, the seed and options) goes into the
    run key, so a journal recognises the same run again.  A file scene's
    identity hashes the content of every file it reads (:func:`~hybridplan.world.scene.scene_inputs`: its
    ``map:`` file and a map_server image too), so an edited map is a new run.  Labels are text any table can
    hold (:func:`label_text`).
    """
    specs = []
    if isinstance(scenes, (str, Path, Mapping, Scene, Problem)):
        scenes = [scenes]
    for i, s in enumerate(scenes or []):
        if isinstance(s, Mapping):  # a map: file it names is read too, so its content is in the key
            specs.append((label_text(s.get("name", "scene")),
                          ["dict", run_key(dict(s)), files_digest(scene_inputs(dict(s)))], ("dict", dict(s))))
        elif isinstance(s, (Scene, Problem)):
            specs.append((label_text(s.name or f"problem-{i}"), ["object", s.name, i], ("object", s)))
        else:
            p = Path(as_path(s, "scene"))
            if p.is_dir():
                raise ParameterError(f"{shown(p)}: is a directory; give the scene file")
            if not p.is_file():
                raise ParameterError(f"scene file not found: {shown(p)}")
            # the content of everything the run reads: the scene file, its map file and a map_server image
            digest = files_digest(scene_inputs(p))
            specs.append((label_text(p.stem), ["file", p.name, digest], ("file", str(p.resolve()))))
    if random is not None:
        random = whole(random, "random (a number of scenes)", low=0, high=MAX_RUNS)
        seed = whole(seed, "seed (of the random scenes)", low=0)
        opts = dict(scene_options or {})
        if random:
            from ..world.random_scenes import random_scene_dict

            random_scene_dict([int(seed), 0], **opts)  # bad options fail here, not in every run
        for i in range(random):
            specs.append((f"random-{seed}-{i}", ["random", int(seed), i, opts], ("random", [[int(seed), i], opts])))
    if not specs:
        raise ParameterError("an experiment needs scenes: files, mappings, Scene or Problem objects, or random=N")
    return specs


def experiment_tasks(planners, scenes=None, *, params=None, queries=None, runs: int = 1, seeds=None,
                     random: int | None = None, seed: int = 0, scene_options: dict | None = None,
                     dilation: float | None = None) -> list[dict]:
    """The runs :func:`run_experiment` makes, in its order, each a small picklable dict.

    Order: planners, then scenes, then parameter combinations, then queries,
    then runs or seeds (the last varies fastest).  Every planner's parameters (fixed and swept) are
    bound here, so a bad name or value fails before anything runs.
    """
    entries = planner_entries(planners)
    grid = parameter_grid(params)
    runs = whole(runs, "runs", low=1, high=MAX_RUNS)
    swept_seed = bool(grid) and "seed" in grid[0]
    if swept_seed and seeds is not None:
        raise ParameterError("give the seeds as seeds= or as a swept parameter 'seed', not both")
    seeds = list(range(1, runs + 1)) if seeds is None else [whole(s, "seed", low=0) for s in seeds]
    if not seeds:
        raise ParameterError("seeds is empty")
    if dilation is not None:
        dilation = number(dilation, "dilation", low=0, unit=" of metres")
    for p in grid:  # a swept dilation is checked like a planner's parameter: before any run
        if "dilation" in p:
            number(p["dilation"], "dilation", low=0, unit=" of metres")
    qs = [None] if queries is None else [(q[0], q[1]) for q in queries]
    if not qs:
        raise ParameterError("queries is empty; pass None for each scene's own start and goal")
    specs = scene_specs(scenes, random, seed, scene_options)
    count = len(entries) * len(specs) * len(grid) * len(qs) * max(runs, len(seeds))
    if count > MAX_RUNS:
        raise ParameterError(f"the experiment would make {count} runs, more than the {MAX_RUNS} allowed")
    tasks = []
    for label, name, fixed in entries:
        spec = get_spec(name)
        if swept_seed and not spec.seeded:
            raise ParameterError(f"planner {label!r} ({name}) is not seeded; it takes no 'seed'")
        # a seeded planner runs once per seed, from seeds= or, when it is swept, from the parameter
        plan_runs = [(0, None)] if swept_seed else list(enumerate(seeds)) if spec.seeded else \
            [(r, None) for r in range(runs)]
        units = []
        for p in grid:  # bind every combination now: a bad name or value fails before any run
            swept = {k: v for k, v in p.items() if k != "dilation"}
            seed0 = {"seed": seeds[0]} if spec.seeded and not swept_seed else {}
            units.append(spec.effort_unit(spec.bind({**fixed, **swept, **seed0})))
        for scene_label, identity, scene_spec in specs:
            for p, unit in zip(grid, units):
                swept = {k: v for k, v in p.items() if k != "dilation"}
                r = p.get("dilation", dilation)
                for q, query in enumerate(qs):
                    for run, s in plan_runs:
                        call = {**fixed, **swept, **({} if s is None else {"seed": s})}
                        key = run_key("plan", name, identity, call, r, query, run)
                        tasks.append({"key": key, "scene": scene_label, "query": q, "planner": label,
                                      "algorithm": name, "run": run, "seed": call.get("seed") if spec.seeded
                                      else None, "swept": p, "params": call,
                                      "dilation": r, "endpoints": query, "spec": scene_spec, "effort_unit": unit,
                                      "scene_id": identity})
    if len({t["key"] for t in tasks}) != len(tasks):
        raise ParameterError("the experiment names the same run twice (a scene, planner or value repeated)")
    return tasks


#: Cells of the scenes a worker keeps loaded (with their dilated grids and fields): a sweep of a few hundred
#: small scenes stays loaded from one planner to the next, a few large maps do too, and memory stays bounded.
SCENE_CACHE_CELLS = 4_000_000
_SCENES: OrderedDict = OrderedDict()
_SCENES_LOCK = threading.Lock()


def _cached_scene(kind, payload_json, identity_json="") -> Scene:
    from ..world.random_scenes import random_scene

    key = (kind, payload_json, identity_json)  # the identity hashes the files' content: an edited map is reloaded
    with _SCENES_LOCK:
        if key in _SCENES:
            _SCENES.move_to_end(key)
            return _SCENES[key]
    payload = json.loads(payload_json)
    if kind == "file":
        scene = load_scene(payload)
    elif kind == "dict":
        scene = scene_from_dict(payload)
    else:
        seed, opts = payload
        scene = random_scene(seed, **opts)
    with _SCENES_LOCK:
        _SCENES[key] = scene
        cells = sum(s.grid.height * s.grid.width for s in _SCENES.values())
        while len(_SCENES) > 1 and cells > SCENE_CACHE_CELLS:
            _, old = _SCENES.popitem(last=False)
            cells -= old.grid.height * old.grid.width
    return scene


def task_problem(task) -> Problem:
    """The :class:`Problem` one task plans on (scenes are loaded once per worker and kept)."""
    kind, payload = task["spec"]
    where = payload if kind == "object" else _cached_scene(kind, canonical(payload), canonical(task.get("scene_id")))
    problem = as_problem(where, dilation=task["dilation"])
    return problem if task["endpoints"] is None else problem.with_endpoints(*task["endpoints"])


def plan_task(task) -> dict:
    """One run as a row; a run that raises is a row saying why (unless the task says to raise)."""
    row = {k: task[k] for k in IDENTITY_COLUMNS}
    row.update(task["swept"])
    t0 = time.perf_counter()
    try:
        res = plan(task_problem(task), task["algorithm"], **task["params"])
        row.update(res.metrics.to_row())
        row.update({k: res.info.get(k) for k in task.get("info_columns", ())})
        row["error"] = ""
        if task.get("keep_results"):
            row["result"] = res
    except Exception as e:  # a run that fails is a row saying why
        if task.get("raise"):
            raise
        row.update(_ERROR_METRICS, effort_unit=task["effort_unit"],
                   error=label_text(f"{type(e).__name__}: {e}".replace("\n", " ")))
        row.update({k: None for k in task.get("info_columns", ())})
        if task.get("keep_results"):
            row["result"] = None
    row["run_ms"] = round((time.perf_counter() - t0) * 1e3, 4)
    return row


def run_experiment(planners, scenes=None, *, params=None, queries=None, runs: int = 1, seeds=None,
                   random: int | None = None, seed: int = 0, scene_options: dict | None = None,
                   dilation: float | None = None, out=None, workers: int | None = None, scheduler: str | None = None,
                   table: str = "csv", progress: bool = False, warm_up: bool = False, keep_results: bool = False,
                   errors: str = "record", info_columns=(), desc: str | None = None) -> pd.DataFrame:
    """Run planners over scenes, parameter values, queries and seeds; one row per run.

    Parameters
    ----------
    planners : str, sequence of str, or mapping label -> name or (name, params)
        Registered planners (:data:`hybridplan.planners.registry.PLANNERS`), e.g.
        ``{"A*": "astar", "IA*": ("astar", {"moves": 6, "heuristic": "manhattan"})}``.
    scenes : path, mapping, Scene or Problem, or a list of them
    params : dict of name -> list, optional
        Values to sweep; each combination goes to every planner (``dilation``
        included, which re-dilates the scene).  Swept names become columns.
    queries : sequence of (start, goal), optional
        World ``(x, y)`` or ``(x, y, heading)``; default each scene's own (query 0).
    runs, seeds
        Repetitions of deterministic planners; seeds of the seeded ones (default ``1 .. runs``).
    random, seed, scene_options
        Add ``random`` generated scenes (:func:`scene_specs`).
    dilation : float, optional
        Dilation radius for every scene (default each scene's own).
    out : path, optional
        A folder for the journal and the table; a rerun computes only the missing runs.
    workers, scheduler
        Run on a local Dask cluster of ``workers`` processes, or on a running scheduler.
    table : {"csv", "parquet"}
    progress : bool
        A tqdm bar with the count and the time left.
    warm_up : bool
        Run each planner once, untimed, before recording (no row pays for loading code).
    keep_results : bool
        Add a column ``result`` with each run's :class:`PlanResult` (in memory only).
    errors : {"record", "raise"}
    info_columns : sequence of str
        Keys of ``PlanResult.info`` to add as columns (``None`` where absent).

    Returns
    -------
    DataFrame
        :data:`IDENTITY_COLUMNS`, the swept parameters, the metrics
        (:data:`~hybridplan.planners.result.METRIC_COLUMNS`), the
        ``info_columns``, ``run_ms`` (the whole run) and ``error``.
        ``df.attrs["computed"]`` is how many runs this call computed.

    Examples
    --------
    >>> from hybridplan import data_path
    >>> from hybridplan.analysis.runner import run_experiment
    >>> df = run_experiment(["astar", "jps"], data_path("u-trap.yaml"), params={"dilation": [1.0, 1.5]})
    >>> df[["planner", "dilation", "reached", "effort_unit"]].values.tolist()
    [['astar', 1.0, True, 'nodes'], ['astar', 1.5, True, 'nodes'], ['jps', 1.0, True, 'jump points'], ['jps', 1.5, True, 'jump points']]
    """
    choice(errors, ("record", "raise"), "errors")
    if keep_results and out is not None:
        raise ParameterError("keep_results keeps PlanResult objects in memory; it does not go with out=")
    info_columns = tuple(str(k) for k in info_columns)
    clash = set(info_columns) & {*ROW_COLUMNS, "result"}
    if clash:
        raise ParameterError(f"info_columns {sorted(clash)} would overwrite standard columns")
    tasks = experiment_tasks(planners, scenes, params=params, queries=queries, runs=runs, seeds=seeds,
                             random=random, seed=seed, scene_options=scene_options, dilation=dilation)
    for t in tasks:
        t.update(info_columns=info_columns, keep_results=keep_results, **{"raise": errors == "raise"})
    if warm_up:
        _warm_up_planners(tasks)
    swept = list(tasks[0]["swept"])
    first = list(IDENTITY_COLUMNS) + swept + list(METRIC_COLUMNS) + list(info_columns) + ["run_ms", "error"]
    what = desc or f"{', '.join(dict.fromkeys(t['planner'] for t in tasks))} runs"
    df = run_tasks(tasks, plan_task, first, out, table, workers, scheduler, progress, what,
                   check=check_plan_row)
    if "seed" in df:
        df["seed"] = df["seed"].astype("Int64")
    if keep_results and "result" in df:
        df = df[[c for c in df.columns if c != "result"] + ["result"]]
    return df


def _warm_up_planners(tasks):
    seen = set()
    for t in tasks:
        if t["planner"] not in seen:
            seen.add(t["planner"])
            try:
                plan(task_problem(t), t["algorithm"], **t["params"])
            except Exception:  # the recorded run reports it
                pass
