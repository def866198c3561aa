"""Parameter sweeps: a planner over many scenes, or a notebook through papermill.

A sweep is the product of parameter values, run once per combination (and
per scene), with one row of results per run.  Two kinds share one engine:

* :func:`sweep` calls a planner through :func:`hybridplan.planners.plan_scene`
  on scene files, scene mappings or generated random scenes
  (:func:`hybridplan.scene.random_scene_dict`);
* :func:`notebook_sweep` executes a notebook with papermill, passing the
  parameters and a ``results_file`` path; the notebook's
  :func:`hybridplan.report.report_target` calls append their measured
  numbers to that file, and the sweep turns them into columns.

Runs go serially, on a Dask ``LocalCluster`` (``workers=N``) or on a running
Dask scheduler (``scheduler="tcp://HOST:PORT"``); the sweep's code is the same.

Storage is resumable and lossless.  Each finished run is appended, as one
JSON line, to ``OUT/runs.jsonl`` and flushed at once; its key is a hash of
what defines the run (kind, planner or notebook, scene, parameters).  Started
again, a sweep reads the journal, cuts off a line torn by a kill, and runs
only the keys that are missing.  The table ``OUT/results.csv`` (or
``.parquet``) is rewritten from the journal through a temporary file and an
atomic rename, so it never holds a half-written or duplicate row.  A lock on
``OUT/.lock`` stops two sweeps from writing the same folder at once.
"""

from __future__ import annotations

import fcntl
import functools
import hashlib
import itertools
import json
import math
import os
import time
import traceback
from pathlib import Path

import pandas as pd

from .exceptions import HybridPlanError, ParameterError

__all__ = ["parameter_grid", "run_key", "sweep", "notebook_sweep", "plan_tasks", "scene_specs", "ResultStore",
           "RESULT_COLUMNS"]

#: Columns every planner-sweep row has, besides its parameters.
RESULT_COLUMNS = ("key", "planner", "scene", "reached", "length", "time_ms", "outcome", "expanded",
                  "min_clearance", "turning_points", "max_turn_deg", "run_ms", "error")


def parameter_grid(params) -> list[dict]:
    """Every combination of the values, in order (the last name varies fastest).

    Examples
    --------
    >>> parameter_grid({"k_att": [1, 2], "k_rep": [10]})
    [{'k_att': 1, 'k_rep': 10}, {'k_att': 2, 'k_rep': 10}]
    >>> parameter_grid({})
    [{}]
    """
    params = dict(params or {})
    for name, values in params.items():
        if not isinstance(name, str) or not name.isidentifier():
            raise ParameterError(f"parameter names must be Python identifiers, got {name!r}")
        if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
            raise ParameterError(f"parameter {name!r} needs a list of values, got {values!r}")
        if len(list(values)) == 0:
            raise ParameterError(f"parameter {name!r} has no values")
    names = list(params)
    return [dict(zip(names, combo)) for combo in itertools.product(*(list(params[n]) for n in names))]


def _canonical(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)


def run_key(*parts) -> str:
    """A 16-hex-digit key for a run, from JSON-able parts (order matters, dict order does not).

    Numbers compare by value, so ``1`` and ``1.0`` differ (they reach a
    planner as different types); the CLI reads ``1`` as an int on every run.

    Examples
    --------
    >>> run_key("astar", "a.yaml", {"w": 1, "m": 8}) == run_key("astar", "a.yaml", {"m": 8, "w": 1})
    True
    """
    return hashlib.sha1(_canonical(parts).encode()).hexdigest()[:16]


# ---------------------------------------------------------------- storage


class ResultStore:
    """The journal and the table of a sweep folder.

    Parameters
    ----------
    out : path
        The sweep's folder (created).
    table : {"csv", "parquet"}
        Format of ``results.<table>``.

    Notes
    -----
    Use it as a context manager: entering takes an exclusive lock on the
    folder and repairs the journal's tail.
    """

    def __init__(self, out, table: str = "csv"):
        if table not in ("csv", "parquet"):
            raise ParameterError(f"table format must be 'csv' or 'parquet', got {table!r}")
        self.dir = Path(out)
        self.journal = self.dir / "runs.jsonl"
        self.table = self.dir / f"results.{table}"
        self.format = table
        self._fd = None
        self._lock = None

    def __enter__(self):
        self.dir.mkdir(parents=True, exist_ok=True)
        self._lock = open(self.dir / ".lock", "w")
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._lock.close()
            raise HybridPlanError(f"another sweep is writing {self.dir}; wait for it or use another folder") from None
        self._repair()
        # one unbuffered O_APPEND write per run: a line is in the OS as soon as the call returns
        self._fd = os.open(self.journal, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        return self

    def __exit__(self, *exc):
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
        if self._lock:
            self._lock.close()  # closing releases the lock
        return False

    def _repair(self):
        """Cut a torn last line (a run killed mid-write) off the journal."""
        if not self.journal.exists():
            return
        data = self.journal.read_bytes()
        if data and not data.endswith(b"\n"):
            with open(self.journal, "r+b") as fh:
                fh.truncate(data.rfind(b"\n") + 1)

    def rows(self) -> dict:
        """Finished runs by key (the first row of a key wins; later copies are ignored)."""
        out = {}
        if not self.journal.exists():
            return out
        with open(self.journal, encoding="utf-8") as fh:
            for line in fh:
                if not line.endswith("\n"):
                    break  # torn tail of a writer that is not us; never read half a row
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:
                    continue
                out.setdefault(row.get("key"), row)
        return out

    def append(self, row: dict):
        """Write one finished run and flush it to the OS (a kill of this process cannot lose it)."""
        data = (json.dumps(row, default=_json_default) + "\n").encode()
        while data:  # a regular file takes it whole; loop in case the OS takes a part
            data = data[os.write(self._fd, data):]

    def write_table(self, df: pd.DataFrame):
        """Replace the table atomically (temporary file, then rename)."""
        tmp = self.table.with_name(self.table.name + ".tmp")
        if self.format == "csv":
            df.to_csv(tmp, index=False)
        else:
            df.to_parquet(tmp, index=False)
        os.replace(tmp, self.table)


def _json_default(v):
    if hasattr(v, "item"):  # numpy scalars
        return v.item()
    return str(v)


def _frame(rows: list[dict], first: list[str]) -> pd.DataFrame:
    df = pd.DataFrame(rows)
    cols = [c for c in first if c in df.columns] + [c for c in df.columns if c not in first]
    return df[cols] if len(df.columns) else df


# ---------------------------------------------------------------- the engine


def progress_bar(*, disable=False, **kw):
    """A tqdm bar: a widget in Jupyter when ipywidgets is there, text otherwise, without warnings."""
    import warnings

    if disable:
        from tqdm import tqdm
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # tqdm.auto warns when ipywidgets is missing, then falls back
            from tqdm.auto import tqdm
    return tqdm(disable=disable, **kw)


def _chunks(seq, n):
    return [seq[i:i + n] for i in range(0, len(seq), n)]


def _run_batch(fn, tasks):
    return [fn(t) for t in tasks]


def _execute(tasks, fn, store: ResultStore, table_of, *, workers=None, scheduler=None, progress=True,
             desc="runs", table_every: float = 5.0):
    """Run the ``tasks`` (dicts with a ``key``) that the store lacks; return (table, computed)."""
    done = store.rows()
    todo = [t for t in tasks if t["key"] not in done]
    bar = progress_bar(total=len(tasks), initial=len(tasks) - len(todo), desc=desc, unit="run",
                       disable=not progress, smoothing=0.05)
    due, every = time.monotonic() + table_every, table_every

    def finished(row):
        nonlocal due, every
        store.append(row)
        done[row["key"]] = row
        bar.update(1)
        if time.monotonic() > due:
            t0 = time.monotonic()
            store.write_table(table_of(done))
            # a big table takes a while to write: keep that under 5 % of the sweep's time
            every = max(table_every, 20 * (time.monotonic() - t0))
            due = time.monotonic() + every

    try:
        if todo and (workers or scheduler):
            _execute_dask(todo, fn, finished, workers, scheduler)
        else:
            for t in todo:
                finished(fn(t))
    finally:
        bar.close()
        final = table_of(done)
        store.write_table(final)
    return final, len(todo)


def local_cluster(workers: int):
    """A Dask ``LocalCluster`` of single-threaded worker processes, tuned for many short runs.

    Each worker's event loop wakes far less often: the statistical profiler
    (100 stack samples a second) is off, and the loop's tick and the memory
    and system monitors run every few seconds instead of every 20-500 ms.
    Each wake-up takes the GIL from the run; on this project's 2-CPU machine
    the defaults made a 2-worker sweep of millisecond-long runs slower than a
    serial one, and these settings give it a 1.5x speed-up
    (``benchmarks/bench_sweep.py``).
    """
    import dask
    from dask.distributed import LocalCluster

    quiet = {"distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s",
             "distributed.admin.system-monitor.interval": "5s", "distributed.worker.memory.monitor-interval": "5s"}
    with dask.config.set(quiet):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)


def _execute_dask(todo, fn, finished, workers, scheduler):
    try:
        from dask.distributed import Client, as_completed
    except ImportError as e:  # pragma: no cover - dask is in environment.txt
        raise HybridPlanError(f"parallel sweeps need dask[distributed]: {e}") from None
    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        cluster = local_cluster(int(workers))
        client = Client(cluster)
    try:
        n = max(1, sum(client.nthreads().values()))
        # a few batches per worker: cheap runs do not pay the scheduler's per-task cost each,
        # and a killed sweep loses at most the batches in flight
        size = max(1, min(64, math.ceil(len(todo) / (8 * n))))
        futures = [client.submit(_run_batch, fn, b, pure=False) for b in _chunks(todo, size)]
        for fut in as_completed(futures):
            for row in fut.result():
                finished(row)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# ---------------------------------------------------------------- planner sweeps


def scene_specs(scenes=None, random: int | None = None, seed: int = 0, scene_options: dict | None = None) -> list:
    """Scene descriptions a sweep task can carry to a worker.

    ``scenes`` are scene file paths or scene mappings; ``random`` adds that
    many generated scenes, the ``i``-th from seed ``[seed, i]`` with
    ``scene_options`` passed to :func:`hybridplan.scene.random_scene_dict`.
    Each spec is ``(label, identity, (kind, payload))``: the label names the scene in
    the table, the identity (a file's content hash, a mapping's hash, the
    seed and options) goes into the run key.
    """
    specs = []
    for s in scenes or []:
        if isinstance(s, dict):
            specs.append((str(s.get("name", "scene")), ["dict", run_key(s)], ("dict", s)))
            continue
        p = Path(s)
        if not p.is_file():
            raise HybridPlanError(f"scene file not found: {p}")
        digest = hashlib.sha1(p.read_bytes()).hexdigest()[:12]
        specs.append((p.stem, ["file", p.name, digest], ("file", str(p.resolve()))))
    if random is not None:
        if int(random) != random or random < 0:
            raise ParameterError(f"random must be a whole number of scenes >= 0, got {random!r}")
        opts = dict(scene_options or {})
        if random:
            from .scene import random_scene_dict

            random_scene_dict([int(seed), 0], **opts)  # bad options fail here, not in every run
        for i in range(int(random)):
            specs.append((f"random-{seed}-{i}", ["random", int(seed), i, opts], ("random", [[int(seed), i], opts])))
    if not specs:
        raise ParameterError("a sweep needs scenes: files, mappings, or random=N")
    return specs


@functools.lru_cache(maxsize=64)
def _scene_cached(kind, payload_json):
    from .scene import load_scene, random_scene, scene_from_dict

    payload = json.loads(payload_json)
    if kind == "file":
        return load_scene(payload)
    if kind == "dict":
        return scene_from_dict(payload)
    seed, opts = payload
    return random_scene(seed, **opts)


def _plan_task(task) -> dict:
    """One planner run; errors become a row (outcome ``"error"``), never an exception."""
    from .planners import plan_scene

    row = {"key": task["key"], "planner": task["planner"], "scene": task["scene"], **task["params"]}
    t0 = time.perf_counter()
    try:
        kind, payload = task["spec"]
        scene = _scene_cached(kind, _canonical(payload))
        res = plan_scene(scene, task["planner"], **task["params"])
        row.update(reached=bool(res.reached), length=float(res.length) if res.reached else math.nan,
                   time_ms=round(float(res.time_ms), 4), outcome=res.outcome, expanded=int(res.expanded),
                   min_clearance=float(res.info.get("min_clearance", math.nan)),
                   turning_points=int(res.info.get("turning_points", 0)),
                   max_turn_deg=float(res.info.get("max_turn_deg", math.nan)), error="")
    except Exception as e:  # a run that fails is a row saying why
        row.update(reached=False, length=math.nan, time_ms=math.nan, outcome="error", expanded=0,
                   min_clearance=math.nan, turning_points=0, max_turn_deg=math.nan,
                   error=f"{type(e).__name__}: {e}".replace("\n", " "))
    row["run_ms"] = round((time.perf_counter() - t0) * 1e3, 4)
    return row


def sweep(planner: str, scenes=None, params=None, *, random: int | None = None, seed: int = 0,
          scene_options: dict | None = None, out=None, workers: int | None = None,
          scheduler: str | None = None, table: str = "csv", progress: bool = True) -> pd.DataFrame:
    """Run a planner over scenes and every combination of parameter values.

    Parameters
    ----------
    planner : str
        A name from :data:`hybridplan.planners.PLANNERS`.
    scenes : list of path or dict, optional
        Scene files or scene mappings.
    params : dict of name -> list, optional
        Values to sweep; each combination is passed to ``plan_scene`` as
        keyword arguments (``dilation`` included).
    random, seed, scene_options
        Add ``random`` generated scenes (see :func:`scene_specs`).
    out : path, optional
        Folder for ``runs.jsonl`` and ``results.csv``; with it the sweep
        resumes where an earlier one with the same folder stopped.  Without
        it the runs are kept in memory only.
    workers : int, optional
        Run on a Dask ``LocalCluster`` of that many single-threaded processes.
    scheduler : str, optional
        Address of a running Dask scheduler; its workers need hybridplan.
    table : {"csv", "parquet"}
    progress : bool
        Show a tqdm bar with the count and the time left.

    Returns
    -------
    pandas.DataFrame
        One row per run, in the order of the sweep (scenes outer, then the
        parameter grid): ``key``, ``planner``, ``scene``, the parameters,
        ``reached``, ``length`` (m, NaN when not reached), ``time_ms`` (the
        planner's own time), ``outcome``, ``expanded``, ``min_clearance``,
        ``turning_points``, ``max_turn_deg``, ``run_ms`` (the whole run in
        the worker) and ``error`` (empty, or why the run failed).
        ``df.attrs["computed"]`` is how many runs this call computed.

    Examples
    --------
    >>> from hybridplan import data_path
    >>> from hybridplan.sweep import sweep
    >>> df = sweep("astar", [data_path("u-trap.yaml")], {"weight": [1.0, 2.0]}, progress=False)
    >>> df[["weight", "reached", "outcome"]].values.tolist()
    [[1.0, True, 'reached'], [2.0, True, 'reached']]
    """
    tasks = plan_tasks(planner, scenes, params, random=random, seed=seed, scene_options=scene_options)
    first = ["key", "planner", "scene", *tasks[0]["params"]] + list(RESULT_COLUMNS[3:])
    return _run_tasks(tasks, _plan_task, first, out, table, workers, scheduler, progress, f"{planner} runs")


def plan_tasks(planner: str, scenes=None, params=None, *, random: int | None = None, seed: int = 0,
               scene_options: dict | None = None) -> list[dict]:
    """The runs :func:`sweep` makes, in its order, each a small picklable dict.

    Each has ``key``, ``planner``, ``scene`` (the label), ``params`` and
    ``spec`` (how a worker gets the scene); ``_plan_task(task)`` runs one.
    """
    from .planners import PLANNERS

    if planner not in PLANNERS:
        raise ParameterError(f"unknown planner {planner!r}; choose from {sorted(PLANNERS)}")
    grid = parameter_grid(params)
    tasks = [{"key": run_key("plan", planner, identity, p), "planner": planner, "scene": label, "params": p,
              "spec": spec}
             for label, identity, spec in scene_specs(scenes, random, seed, scene_options) for p in grid]
    if len({t["key"] for t in tasks}) != len(tasks):
        raise ParameterError("the sweep names the same run twice (a scene or a parameter value repeated)")
    return tasks


def _run_tasks(tasks, fn, first, out, table, workers, scheduler, progress, desc):
    if workers is not None and (isinstance(workers, bool) or int(workers) != workers or workers < 1):
        raise ParameterError(f"workers must be a whole number >= 1, got {workers!r}")
    if workers and scheduler:
        raise ParameterError("give workers (a local cluster) or scheduler (a running one), not both")
    order = [t["key"] for t in tasks]

    def table_of(done):
        return _frame([done[k] for k in order if k in done], first)

    kw = dict(workers=workers, scheduler=scheduler, progress=progress, desc=desc)
    if out is None:
        df, computed = _execute(tasks, fn, _MemoryStore(), table_of, **kw)
    else:
        with ResultStore(out, table) as store:
            df, computed = _execute(tasks, fn, store, table_of, **kw)
    df.attrs["computed"] = computed
    return df


class _MemoryStore:
    """A store for sweeps without a folder."""

    def __init__(self):
        self._rows = {}

    def rows(self):
        return dict(self._rows)

    def append(self, row):
        self._rows.setdefault(row["key"], row)

    def write_table(self, df):
        pass


# ---------------------------------------------------------------- notebook sweeps


def _number(v):
    """Text from a results file back to a number or bool where it is one."""
    if isinstance(v, str):
        if v in ("True", "False"):
            return v == "True"
        try:
            f = float(v)
        except ValueError:
            return v
        return int(f) if f.is_integer() and v.lstrip("-").isdigit() else f
    return v


def _notebook_task(task) -> dict:
    """Execute one notebook run with papermill; an error in a cell becomes the row's ``error``."""
    import papermill as pm

    nb = Path(task["notebook"])
    results = Path(task["results_file"])
    results.parent.mkdir(parents=True, exist_ok=True)
    results.unlink(missing_ok=True)  # a run killed before it finished left part of a file
    Path(task["figures_dir"]).mkdir(parents=True, exist_ok=True)
    row = {"key": task["key"], "notebook": nb.name, **task["params"], "status": "ok", "error": ""}
    t0 = time.perf_counter()
    try:
        pm.execute_notebook(str(nb), task["output"], cwd=str(nb.parent), progress_bar=False,
                            parameters={**task["params"], "results_file": str(results),
                                        "figures_dir": task["figures_dir"]})
    except Exception as e:
        ename = getattr(e, "ename", type(e).__name__)
        evalue = getattr(e, "evalue", str(e))
        row.update(status="error", error=f"{ename}: {evalue}".replace("\n", " ")[:500])
        if not hasattr(e, "ename"):
            row["error"] += " | " + traceback.format_exc(limit=1).replace("\n", " ")[:300]
    row["time_s"] = round(time.perf_counter() - t0, 3)
    if results.exists():
        for line in results.read_text().splitlines():
            rec = json.loads(line)
            if rec.get("verdict") is not None:
                row[f"{rec['target']} verdict"] = rec["verdict"]
            for name, value in rec["measured"]:
                row[f"{rec['target']}: {name}"] = _number(value)
    return row


def notebook_sweep(notebook, params, out, *, workers: int | None = None, scheduler: str | None = None,
                   table: str = "csv", progress: bool = True) -> pd.DataFrame:
    """Execute a notebook once per combination of parameter values.

    Each run gets its parameters, ``results_file`` (where the notebook's
    :func:`~hybridplan.report.report_target` calls append their records) and
    ``figures_dir`` (its own folder, so runs do not overwrite each other's or
    the project's figures).  The executed notebooks are kept as
    ``OUT/notebooks/<name>-<key>.ipynb``.

    Returns
    -------
    pandas.DataFrame
        One row per run: ``key``, ``notebook``, the parameters, ``status``
        (``"ok"`` or ``"error"``), ``error``, ``time_s`` and, for each target
        the notebook reports, ``"<target> verdict"`` and one column
        ``"<target>: <measured name>"`` per measured number.
    """
    nb = Path(notebook)
    if not nb.is_file() or nb.suffix != ".ipynb":
        raise HybridPlanError(f"not a notebook file: {nb}")
    grid = parameter_grid(params)
    out = Path(out).resolve()
    tasks = []
    for p in grid:
        key = run_key("notebook", nb.name, p)
        tasks.append({"key": key, "notebook": str(nb.resolve()), "params": p,
                      "output": str(out / "notebooks" / f"{nb.stem}-{key}.ipynb"),
                      "results_file": str(out / "results" / f"{key}.jsonl"),
                      "figures_dir": str(out / "figures" / key)})
    (out / "notebooks").mkdir(parents=True, exist_ok=True)
    first = ["key", "notebook", *(grid[0] if grid else {}), "status", "error", "time_s"]
    return _run_tasks(tasks, _notebook_task, first, out, table, workers, scheduler, progress, f"{nb.stem} runs")
