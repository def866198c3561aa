"""Parameter sweeps: a planner over many scenes, or a notebook through papermill.

A sweep is the product of parameter values, run once per combination (and
per scene), with one row of results per run.  Both kinds use the same
back ends and journal (:mod:`.backends`, :mod:`.journal`):

* :func:`sweep` is the experiment runner
  (:func:`~hybridplan.analysis.runner.run_experiment`) for one planner over
  scene files, scene mappings or generated random scenes;
* :func:`notebook_sweep` executes a notebook with papermill, passing the
  parameters and a ``results_file`` path; the notebook's
  :func:`hybridplan.repro.report.report_target` calls append their measured
  numbers to that file, and the sweep turns them into columns.

Runs go serially, on a Dask ``LocalCluster`` (``workers=N``) or on a running
Dask scheduler (``scheduler="tcp://HOST:PORT"``).  With ``out`` every finished
run is journaled at once and a rerun computes only what is missing.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
import traceback
from pathlib import Path

import pandas as pd

from ..checks import as_path
from ..exceptions import HybridPlanError, ParameterError
from ..optional import require
from ..safefiles import open_file, refuse_link
from ..text import encodable, excerpt, label_text, shown
from ..world.scene import scene_inputs
from .backends import run_tasks
from .journal import files_digest, run_key
from .records import check_notebook_row
from .runner import parameter_grid, run_experiment
from .statistics import SuccessRate, success_rate

__all__ = ["sweep", "notebook_sweep", "success_table", "intervals_overlap"]


def sweep(planner: str, scenes=None, params=None, *, random: int | None = None, seed: int = 0,
          scene_options: dict | None = None, out=None, workers: int | None = None,
          scheduler: str | None = None, table: str = "csv", progress: bool = True) -> pd.DataFrame:
    """Run a planner over scenes and every combination of parameter values.

    Parameters
    ----------
    planner : str
        A registered planner (:data:`hybridplan.planners.registry.PLANNERS`).
    scenes : list of path or dict, optional
        Scene files or scene mappings.
    params : dict of name -> list, optional
        Values to sweep; each combination is passed to the planner
        (``dilation`` re-dilates the scene).  Every value is checked
        against the planner's spec before anything runs.
    random, seed, scene_options
        Add ``random`` generated scenes (:func:`~hybridplan.analysis.runner.scene_specs`).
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
        The runner's rows, in the order of the sweep (scenes outer, then the
        parameter grid), with a column per swept parameter.
        ``df.attrs["computed"]`` is how many runs this call computed.

    Examples
    --------
    >>> from hybridplan import data_path, sweep
    >>> df = sweep("astar", [data_path("u-trap.yaml")], {"weight": [1.0, 2.0]}, progress=False)
    >>> df[["weight", "reached", "outcome"]].values.tolist()
    [[1.0, True, 'reached'], [2.0, True, 'reached']]
    """
    if not isinstance(planner, str):
        raise HybridPlanError(f"sweep takes one planner name, got {excerpt(planner)}; use run_experiment for several")
    return run_experiment(planner, scenes, params=params, random=random, seed=seed, scene_options=scene_options,
                          out=out, workers=workers, scheduler=scheduler, table=table, progress=progress,
                          desc=f"{planner} runs")


def success_table(runs: pd.DataFrame, by, column: str = "reached", confidence: float = 0.95) -> pd.DataFrame:
    """The share of successful runs per group of a sweep, each with its Wilson interval.

    A success rate over a few dozen scenes is uncertain by several scenes
    either way; this table gives every group's rate with its interval
    (:func:`~hybridplan.analysis.statistics.success_rate`), so that two
    groups are only called different when their intervals do not overlap.

    Parameters
    ----------
    runs : DataFrame
        A sweep's rows.
    by : str or list of str
        The column(s) to group by; a ``None`` value (a nullable parameter
        left at ``null``, such as ``m_d`` for the classic repulsion) is a
        group of its own.
    column : str
        The boolean column counted as success.
    confidence : float
        Of the intervals.

    Returns
    -------
    DataFrame
        Indexed by the groups: ``successes``, ``runs``, ``rate (%)``,
        ``low (%)``, ``high (%)`` (rounded to 0.1) and ``interval``, the
        rate as text (``"30 of 40 (75 %, 95 % interval 60-86 %)"``); the
        :class:`SuccessRate` objects are in ``attrs["rates"]``.

    Raises
    ------
    ParameterError
        A column that is not in ``runs``, or a success column that is not boolean.

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"m_d": [None, None, 0.6, 0.6], "reached": [True, False, True, True]})
    >>> t = success_table(df, "m_d")
    >>> list(t.index), t["successes"].tolist(), t["rate (%)"].tolist()
    ([None, 0.6], [1, 2], [50.0, 100.0])
    >>> t.loc[0.6, "interval"]
    '2 of 2 (100 %, 95 % interval 34-100 %)'
    """
    keys = [by] if isinstance(by, str) else list(by)
    missing = [c for c in keys + [column] if c not in runs.columns]
    if missing:
        raise ParameterError(f"success_table: no column {missing} in the runs; they have {list(runs.columns)}")
    if runs[column].dtype != bool:
        raise ParameterError(f"success_table: column {column!r} must be boolean, got {runs[column].dtype}")
    rows, rates = [], {}
    for key, group in runs.groupby(keys if len(keys) > 1 else keys[0], sort=False, dropna=False):
        r = success_rate(group[column].to_numpy(), confidence=confidence)
        key = None if not isinstance(key, tuple) and pd.isna(key) else key
        rates[key] = r
        rows.append({"successes": r.successes, "runs": r.trials, "rate (%)": round(100 * r.rate, 1),
                     "low (%)": round(100 * r.low, 1), "high (%)": round(100 * r.high, 1), "interval": str(r)})
    index = pd.MultiIndex.from_tuples(list(rates), names=keys) if len(keys) > 1 else pd.Index(
        list(rates), name=keys[0], dtype=object if any(k is None for k in rates) else None)
    table = pd.DataFrame(rows, index=index)
    table.attrs["rates"] = rates
    return table


def intervals_overlap(a: SuccessRate, b: SuccessRate) -> bool:
    """Whether two success rates' confidence intervals overlap (the runs cannot tell them apart).

    >>> intervals_overlap(success_rate(30, 40), success_rate(23, 40))
    True
    >>> intervals_overlap(success_rate(36, 40), success_rate(12, 40))
    False
    """
    if not (isinstance(a, SuccessRate) and isinstance(b, SuccessRate)):
        raise ParameterError(f"intervals_overlap takes two SuccessRate, got {type(a).__name__}, {type(b).__name__}")
    return a.low <= b.high and b.low <= a.high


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
    """Execute one notebook run with papermill; an error in a cell becomes the row's ``error``.

    The run writes its results file and executed notebook in a private folder of its own (made by
    :func:`tempfile.mkdtemp`, so nobody can plant a link there), and the notebook is then renamed into
    ``OUT/notebooks/``, which replaces whatever name is there instead of writing through it.
    """
    pm = require("papermill", "sweep", "a notebook sweep")

    nb = Path(task["notebook"])
    figures = Path(task["figures_dir"])
    row = {"key": task["key"], "notebook": task["name"], **task["params"], "status": "ok", "error": ""}
    t0 = time.perf_counter()
    work = Path(tempfile.mkdtemp(prefix=".run-", dir=Path(task["output"]).parent.parent))
    results = work / "results.jsonl"
    try:
        for folder in (figures.parent, figures):
            refuse_link(folder)
        figures.mkdir(parents=True, exist_ok=True)
        from ..repro.kernels import papermill_options  # jupyter_client comes with papermill

        pm.execute_notebook(str(nb), str(work / "run.ipynb"), cwd=str(nb.parent), progress_bar=False,
                            parameters={**task["params"], "results_file": str(results),
                                        "figures_dir": str(figures)}, **papermill_options())
    except Exception as e:
        ename = getattr(e, "ename", type(e).__name__)
        evalue = getattr(e, "evalue", str(e))
        row.update(status="error", error=label_text(f"{ename}: {evalue}".replace("\n", " ")[:500]))
        if not hasattr(e, "ename"):
            row["error"] += " | " + label_text(traceback.format_exc(limit=1).replace("\n", " ")[:300])
    row["time_s"] = round(time.perf_counter() - t0, 3)
    try:
        if (work / "run.ipynb").exists():
            os.replace(work / "run.ipynb", task["output"])
        if results.exists():
            with os.fdopen(open_file(results, os.O_RDONLY), "rb") as fh:
                text = fh.read().decode("utf-8", errors="replace")
            for n, line in enumerate(text.splitlines(), start=1):
                try:
                    rec = json.loads(line)
                    measured = [(label_text(name), value) for name, value in rec["measured"]]
                    target, verdict = label_text(rec["target"]), rec.get("verdict")
                except (ValueError, TypeError, KeyError, AttributeError, RecursionError):
                    row.update(status="error", error=f"results_file:{n}: not a record of report_target")
                    continue
                if verdict is not None:
                    row[f"{target} verdict"] = label_text(verdict)
                for name, value in measured:
                    value = _number(value)
                    row[f"{target}: {name}"] = label_text(value) if isinstance(value, str) else value
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return row


#: Parameters a notebook sweep gives every run itself.
RESERVED_PARAMS = ("results_file", "figures_dir")


def _inputs_digest(notebook: Path, params: dict) -> str:
    """The content of what a run reads: the notebook, and every parameter that names a file (from the
    notebook's folder, where it runs), a scene with its map files."""
    files = [notebook]
    for value in params.values():
        if isinstance(value, str) and value and "\0" not in value:
            f = notebook.parent / value
            if f.is_file():
                files += scene_inputs(f) if f.suffix.lower() in (".yaml", ".yml") else [f]
    return files_digest(files)


def notebook_sweep(notebook, params, out, *, workers: int | None = None, scheduler: str | None = None,
                   table: str = "csv", progress: bool = True) -> pd.DataFrame:
    """Execute a notebook once per combination of parameter values.

    Each run gets its parameters, ``results_file`` (where the notebook's
    :func:`~hybridplan.repro.report.report_target` calls append their records) and
    ``figures_dir`` (its own folder, so runs do not overwrite each other's or
    the project's figures); those two names are the sweep's, not a parameter.
    The executed notebooks are kept as ``OUT/notebooks/<name>-<key>.ipynb``.
    A run's key hashes the notebook's content, not its name, and the content of
    every file a parameter names (a scene with its map), so an edited notebook
    or map is run again.

    Returns
    -------
    pandas.DataFrame
        One row per run: ``key``, ``notebook``, the parameters, ``status``
        (``"ok"`` or ``"error"``), ``error``, ``time_s`` and, for each target
        the notebook reports, ``"<target> verdict"`` and one column
        ``"<target>: <measured name>"`` per measured number.
    """
    nb = Path(as_path(notebook, "notebook", error=HybridPlanError))
    if not nb.is_file() or nb.suffix != ".ipynb":
        raise HybridPlanError(f"{shown(nb)}: not a notebook file (.ipynb)")
    for name in RESERVED_PARAMS:
        if name in (params or {}):
            raise ParameterError(f"{name}: the sweep gives each run its own {name}; it cannot be swept")
    for name, values in (params or {}).items():
        for v in values if isinstance(values, (list, tuple)) else []:
            if isinstance(v, str) and not encodable(v):
                raise ParameterError(f"{name}: {excerpt(v)} is not text a notebook can hold (a lone surrogate: "
                                     f"bytes that are not UTF-8?)")
    grid = parameter_grid(params)
    out = Path(as_path(out, "out (the sweep's folder)", error=HybridPlanError)).resolve()
    tasks = []
    for p in grid:
        key = run_key("notebook", _inputs_digest(nb, p), p)
        tasks.append({"key": key, "notebook": str(nb.resolve()), "name": label_text(nb.name), "params": p,
                      "output": str(out / "notebooks" / f"{nb.stem}-{key}.ipynb"),
                      "figures_dir": str(out / "figures" / key)})
    out.mkdir(parents=True, exist_ok=True)
    for folder in ("notebooks", "figures"):
        refuse_link(out / folder)
    (out / "notebooks").mkdir(exist_ok=True)
    first = ["key", "notebook", *(grid[0] if grid else {}), "status", "error", "time_s"]
    return run_tasks(tasks, _notebook_task, first, out, table, workers, scheduler, progress, f"{nb.stem} runs",
                     check=check_notebook_row)
