"""The freeze of the criteria: a hash of each criterion's code and text, and the committed list of frozen hashes.

A criterion is *frozen* once its hash is in ``criteria/frozen.json`` with the
freeze date.  :func:`~hybridplan.repro.report.report_target` records the
criterion's hash and whether it is unchanged since the freeze, and
``tests/test_freeze.py`` fails when a criterion's code or text differs from
its frozen hash, and when an entry frozen after the first freeze does not say
in its provenance that it was revised after the freeze.  A change to a
criterion is therefore three edits: the code or text, its ``provenance``
("revised after the freeze (<date>): <what changed, why>"), and the frozen
file, rewritten by ``python -m hybridplan.repro.criteria TARGET ...``.

The hash covers the decision function's own source (from its ``def``, without
the decorator that holds the text, the examples and the provenance), the
source of every function of the criteria package it names (helpers such as
``rate_verdict``, recursively), the value of every constant it names
(``GRID_TOLERANCE``), and the criterion's text.

Examples
--------
>>> from hybridplan.repro.criteria import get
>>> h = criterion_sha256(get("T003-F1"))
>>> len(h), h == criterion_sha256(get("T003-F1"))
(64, True)
>>> freeze_status(get("T003-F1"))["unchanged_since_freeze"]
True
"""

from __future__ import annotations

import ast
import hashlib
import inspect
import json
import textwrap
import types
from datetime import date
from pathlib import Path

__all__ = ["criterion_code", "criterion_sha256", "frozen", "freeze_status", "update_frozen", "FROZEN_FILE"]

FROZEN_FILE = Path(__file__).resolve().parent / "criteria" / "frozen.json"
_PACKAGE = "hybridplan.repro.criteria"


def _def_source(fn) -> str:
    src = textwrap.dedent(inspect.getsource(fn))
    node = ast.parse(src).body[0]
    return "\n".join(src.splitlines()[node.lineno - 1:])  # from the ``def``: the decorator is not the code


def _names(code: types.CodeType):
    yield from code.co_names
    for const in code.co_consts:
        if isinstance(const, types.CodeType):  # lambdas, comprehensions
            yield from _names(const)


def criterion_code(fn) -> str:
    """The code a criterion's verdict depends on: its function, the criteria helpers and constants it names."""
    seen, parts, todo = set(), [], [fn]
    while todo:
        f = todo.pop(0)
        if f.__qualname__ in seen:
            continue
        seen.add(f.__qualname__)
        parts.append(_def_source(f))
        for name in sorted(set(_names(f.__code__))):
            obj = f.__globals__.get(name)
            if inspect.isfunction(obj) and (obj.__module__ or "").startswith(_PACKAGE):
                todo.append(obj)
            elif isinstance(obj, (bool, int, float, str, tuple)) and not name.startswith("__"):
                parts.append(f"{name} = {obj!r}")
    return "\n".join(parts)


def criterion_sha256(rule) -> str:
    """sha256 of a criterion's code (:func:`criterion_code`) and its text."""
    return hashlib.sha256((criterion_code(rule.decide) + "\n--\n" + rule.text).encode("utf-8")).hexdigest()


def frozen(path=FROZEN_FILE) -> dict:
    """The committed freeze: ``{"frozen": date, "criteria": {target: {"sha256", "frozen", "provenance"}}}``."""
    p = Path(path)
    if not p.exists():
        return {"frozen": None, "criteria": {}}
    return json.loads(p.read_text())


def freeze_status(rule, path=FROZEN_FILE) -> dict:
    """The record's freeze fields: the criterion's hash, the freeze date, and whether it is unchanged since.

    ``unchanged_since_freeze`` is ``None`` for a criterion that was never
    frozen, ``False`` when its hash differs from the frozen one.
    """
    data = frozen(path)
    entry = data["criteria"].get(rule.target)
    sha = criterion_sha256(rule)
    return {"criterion_sha256": sha, "freeze_date": entry["frozen"] if entry else None,
            "unchanged_since_freeze": None if entry is None else entry["sha256"] == sha}


def update_frozen(targets=None, when: str | None = None, path=FROZEN_FILE) -> dict:
    """Freeze ``targets`` (default: every criterion not frozen yet) at their current hash and provenance.

    The first freeze sets the file's own date; an entry frozen later keeps
    that later date, so the test can ask its provenance to say so.
    """
    from .criteria import registry

    rules = registry()
    when = when or date.today().isoformat()
    data = frozen(path)
    data["frozen"] = data["frozen"] or when
    names = list(targets) if targets else [t for t in rules if t not in data["criteria"]]
    unknown = [t for t in names if t not in rules]
    if unknown:
        raise KeyError(f"no criterion for {', '.join(unknown)}; known: {', '.join(sorted(rules))}")
    for t in names:
        data["criteria"][t] = {"sha256": criterion_sha256(rules[t]), "frozen": when,
                               "provenance": rules[t].provenance}
    data["criteria"] = {t: data["criteria"][t] for t in sorted(data["criteria"]) if t in rules}
    Path(path).write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n")
    return data

