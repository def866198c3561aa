"""What a journal record of a run must hold before a rerun trusts it.

A sweep's ``runs.jsonl`` lives in a folder others may write to, and lines can
be cut or edited; a rerun takes a record instead of running again only when
it is a whole, plausible record of the very run it claims to be: the run's
identity and swept values equal the task's, and every metric has its type and
range (``reached`` true or false, a length of at least 0 metres exactly when
the goal was reached, counts whole numbers >= 0, ...).  Each check returns
what is wrong, or ``None``; :class:`~hybridplan.analysis.journal.ResultStore`
names the line and computes the run again.

Examples
--------
>>> from hybridplan.analysis.records import check_plan_row
>>> task = {"key": "k", "scene": "s", "query": 0, "planner": "astar", "algorithm": "astar", "run": 0,
...         "seed": None, "swept": {}, "effort_unit": "nodes", "info_columns": ()}
>>> check_plan_row({"key": "k", "reached": "yes"}, task)
'scene is missing'
"""

from __future__ import annotations

import json
import math

from ..checks import is_number
from ..text import excerpt, strict_json

__all__ = ["check_plan_row", "check_notebook_row"]

_COUNTS = ("turning_points", "sharp_turns", "heading_reversals", "expanded")
#: Measured numbers (null where there is none) and the least each may be.
_MEASURES = {"max_turn_deg": 0.0, "start_turn_deg": 0.0, "min_clearance": -math.inf, "max_curvature": 0.0,
             "time_ms": 0.0}


def _same(row, name, want) -> str | None:
    if name not in row:
        return f"{name} is missing"
    got, want = row[name], json.loads(strict_json(want))  # the value as the journal holds it
    if type(got) is not type(want) or got != want:  # 1 and 1.0, true and 1 are other runs
        return f"{name} is {excerpt(got)}, the run's is {excerpt(want)}"
    return None


def _number_or_null(row, name, low=-math.inf) -> str | None:
    v = row.get(name)
    if v is None:
        return None
    if not is_number(v) or (math.isfinite(v) and v < low):
        return f"{name} must be a number >= {low:g} or null, got {excerpt(v)}"
    return None


def _first(*found):
    return next((f for f in found if f), None)


def check_plan_row(row: dict, task: dict) -> str | None:
    """What is wrong with ``row`` as the record of planner run ``task`` (:func:`.runner.experiment_tasks`)."""
    wrong = _first(*(_same(row, k, task[k]) for k in ("scene", "query", "planner", "algorithm", "run", "seed")),
                   *(_same(row, k, v) for k, v in task["swept"].items()))
    if wrong:
        return wrong
    for name in ("reached", "feasible"):
        if type(row.get(name)) is not bool:
            return f"{name} must be true or false, got {excerpt(row.get(name))}"
    for name in ("outcome", "error"):
        if not isinstance(row.get(name), str):
            return f"{name} must be text, got {excerpt(row.get(name))}"
    if row.get("effort_unit") != task["effort_unit"]:
        return f"effort_unit is {excerpt(row.get('effort_unit'))}, the planner's is {task['effort_unit']!r}"
    for name in _COUNTS:
        v = row.get(name)
        if not is_number(v) or not float(v).is_integer() or v < 0:
            return f"{name} must be a whole number >= 0, got {excerpt(v)}"
    wrong = _first(*(_number_or_null(row, k, low) for k, low in _MEASURES.items()),
                   _number_or_null(row, "run_ms", 0.0), _number_or_null(row, "length", 0.0))
    if wrong:
        return wrong
    length = row.get("length")
    has_length = length is not None and math.isfinite(length)
    if row["reached"] != has_length:
        return (f"length {excerpt(length)} with reached {str(row['reached']).lower()} (a run has a length "
                f"exactly when it reached the goal)")
    if row.get("run_ms") is None:
        return "run_ms is missing"
    missing = [k for k in task.get("info_columns", ()) if k not in row]
    if missing:
        return f"{missing[0]} is missing"
    return None


def check_notebook_row(row: dict, task: dict) -> str | None:
    """What is wrong with ``row`` as the record of notebook run ``task`` (:func:`.sweeps.notebook_sweep`)."""
    wrong = _first(_same(row, "notebook", task["name"]), *(_same(row, k, v) for k, v in task["params"].items()))
    if wrong:
        return wrong
    if row.get("status") not in ("ok", "error"):
        return f"status must be 'ok' or 'error', got {excerpt(row.get('status'))}"
    if not isinstance(row.get("error"), str):
        return f"error must be text, got {excerpt(row.get('error'))}"
    if row.get("time_s") is None:
        return "time_s is missing"
    wrong = _number_or_null(row, "time_s", 0.0)
    if wrong:
        return wrong
    for name, v in row.items():  # what the notebook measured: one number, truth value or text a column
        if not (v is None or isinstance(v, (bool, str)) or is_number(v)):
            return f"{excerpt(name)} must be a number, true/false, text or null, got {excerpt(v)}"
    return None
