"""The confirmatory pass: the notebooks re-run with a seed chosen after the criteria were frozen.

The committed notebooks are the exploratory runs: their criteria were written
after their numbers (each criterion's provenance says so).  Once the criteria
are frozen (:mod:`hybridplan.repro.freeze`), ``hybridplan reproduce --confirm
SEED`` executes every notebook that has a ``seed`` parameter again with that
seed, into a temporary folder (never over the committed notebooks or
figures), and records per target whether the verdict came out the same, in
``figures/confirmations.json``; ``REPRODUCTION.md``'s ``confirmed`` column
reads it ("confirmed with seed N", "changed to X with seed N").

A notebook's ``seed`` must drive all of its random instances
(:func:`hybridplan.repro.seeds.derive_seeds`), and the seed must be new: the
notebook's own seed is refused, since its numbers are the ones the criterion
was written after.
"""

from __future__ import annotations

import ast
import json
import os
import tempfile
from datetime import date
from pathlib import Path

from ..checks import whole
from ..exceptions import HybridPlanError
from .freeze import frozen
from .report import collect_verdicts
from .reproduce import CONFIRMATIONS, ROOT, execute_notebooks, load_confirmations, report_from_notebooks

__all__ = ["notebook_seed", "confirm", "merge_confirmations"]


def notebook_seed(path) -> int | None:
    """The value of ``seed`` in a notebook's cell tagged ``parameters``, or ``None`` when it has none.

    >>> import json, tempfile, pathlib
    >>> nb = {"cells": [{"cell_type": "code", "metadata": {"tags": ["parameters"]}, "source": ["seed = 7\\n"]}]}
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "x.ipynb"; _ = p.write_text(json.dumps(nb))
    >>> notebook_seed(p)
    7
    """
    nb = json.loads(Path(path).read_text())
    for cell in nb.get("cells", []):
        if cell.get("cell_type") == "code" and "parameters" in cell.get("metadata", {}).get("tags", []):
            source = "".join(cell.get("source", []))
            for node in ast.parse(source).body:
                if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "seed" for t in node.targets):
                    value = ast.literal_eval(node.value)
                    return value if isinstance(value, int) else None
    return None


def merge_confirmations(old: dict, new_runs: list[dict]) -> dict:
    """``old``'s runs with ``new_runs`` added, replacing a run of the same target, notebook and seed."""
    keys = {(r["target"], r["notebook"], r["seed"]) for r in new_runs}
    kept = [r for r in old.get("runs", []) if (r["target"], r["notebook"], r["seed"]) not in keys]
    runs = sorted(kept + new_runs, key=lambda r: (r["notebook"], r["target"], r["seed"]))
    return {"runs": runs}


def confirm(seed: int, notebooks=None, notebooks_dir=None, figures_dir=None, jobs=None, progress=True) -> dict:
    """Re-run notebooks with ``seed`` into a temporary folder and record whether each verdict was confirmed.

    Parameters
    ----------
    seed : int
        The confirmatory seed, chosen after the freeze; not a notebook's own.
    notebooks : list of paths, optional
        Default: every notebook in ``notebooks_dir`` with a ``seed`` parameter.

    Returns
    -------
    dict
        ``{"report": path, "runs": [...]}``: the rewritten ``REPRODUCTION.md``
        and this pass's runs (target, notebook, seed, verdict, verdict of the
        committed run, criterion hash, date).

    Raises
    ------
    HybridPlanError
        A notebook named without a ``seed`` parameter, or the seed is the
        notebook's own.
    """
    seed = whole(seed, "--confirm", low=0)
    nb_dir = Path(notebooks_dir or ROOT / "notebooks").resolve()
    fig_dir = Path(figures_dir or ROOT / "figures").resolve()
    if notebooks:
        paths = [Path(p).resolve() for p in notebooks]
        for p in paths:
            if not p.is_file():
                raise HybridPlanError(f"{p.name}: no such notebook")
            if notebook_seed(p) is None:
                raise HybridPlanError(f"{p.name}: has no seed parameter in its parameters cell; a confirmatory pass "
                                      "re-runs a notebook's random instances with a new seed")
    else:
        paths = [p for p in sorted(nb_dir.glob("*.ipynb")) if notebook_seed(p) is not None]
        if not paths:
            raise HybridPlanError(f"{nb_dir}: no notebook with a seed parameter")
    for p in paths:
        if notebook_seed(p) == seed:
            raise HybridPlanError(f"--confirm {seed}: {p.name} was run with that seed (its numbers are the ones its "
                                  "criteria were written after); choose a seed not used before")
    freeze_date = frozen()["frozen"]
    today = date.today().isoformat()
    with tempfile.TemporaryDirectory(prefix="hybridplan-confirm-") as tmp:
        outs = [Path(tmp) / p.name for p in paths]
        figs = Path(tmp) / "figures"
        figs.mkdir()
        params = [{"figures_dir": os.path.relpath(figs, p.parent), "seed": seed} for p in paths]
        execute_notebooks(paths, outs, params, jobs=jobs, progress=progress)
        runs = []
        for p, out in zip(paths, outs):
            committed = {r["target"]: r for r in collect_verdicts(p)}
            for r in collect_verdicts(out):
                runs.append({"target": r["target"], "notebook": p.name, "seed": seed, "verdict": r["verdict"],
                             "committed_verdict": committed.get(r["target"], {}).get("verdict"),
                             "criterion_sha256": r.get("criterion_sha256"), "date": today,
                             "after_freeze": bool(freeze_date) and today >= freeze_date})
    merged = merge_confirmations(load_confirmations(fig_dir), runs)
    (fig_dir / CONFIRMATIONS).write_text(json.dumps(merged, indent=1, ensure_ascii=False) + "\n")
    report = report_from_notebooks(sorted(nb_dir.glob("*.ipynb")), fig_dir)
    return {"report": report, "runs": runs}
