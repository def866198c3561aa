"""Verdicts of reproduction targets, and the report gathered from notebooks.

A notebook states each verdict with :func:`report_target`: it passes the
evidence, the target's criterion (:mod:`hybridplan.repro.criteria`) computes the
verdict, and it prints the claim, the criterion, the measured numbers and the
verdict (so ``pytest --nbval`` compares them), and attaches the same record as
machine-readable output that
:func:`collect_verdicts` reads back from the executed notebook.  ``hybridplan
reproduce`` turns those records into ``figures/REPRODUCTION.md``.
"""

from __future__ import annotations

import importlib
import json
import re
import sys
from pathlib import Path

from ..text import strict_json
from .criteria import VERDICTS, get

__all__ = ["report_target", "record_numbers", "collect_verdicts", "write_report", "read_targets", "VERDICTS", "MIME"]

MIME = "application/vnd.hybridplan.verdict+json"


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _raw(v):
    if hasattr(v, "item") and getattr(v, "ndim", 1) == 0:  # numpy scalar
        v = v.item()
    return v if isinstance(v, (bool, int, float)) else str(v)


def report_target(target: str, claim: str, measured: dict, evidence: dict, note: str = "",
                  figure: str | None = None, results_file: str | None = None, *,
                  robustness: str | None = None) -> dict:
    """State the verdict on one reproduction target.

    Parameters
    ----------
    target : str
        Target id from ``REPRODUCTION-TARGETS.md`` (``"T000-F1"``), with a
        letter for a sub-claim that has its own criterion (``"T001-F5a"``).
    claim : str
        The paper's claim, in the notebook's words.
    measured : dict
        Name -> rounded number or short text; what backs the verdict.
    evidence : dict
        Keyword arguments of the target's criterion
        (:mod:`hybridplan.repro.criteria`); the verdict is what it returns,
        and the record carries the criterion's text.  There is no way to
        give a verdict directly.
    robustness : str, optional
        The claim over perturbed instances, for example a
        :class:`~hybridplan.analysis.SuccessRate` as text.
    note : str
        What differs, or why not.
    figure : str, optional
        File name of the figure in ``figures/``.
    results_file : str, optional
        If given, the record is also appended to this JSON-lines file (the
        hook parameter sweeps use), with numbers as given, not formatted.

    Returns
    -------
    dict
        The record.
    """
    if not re.fullmatch(r"T\d{3}-[A-Z]+\d+[a-z]?", target):
        raise ValueError(f"target id must look like T000-F1, got {target!r}")
    if not isinstance(evidence, dict):
        raise TypeError(f"{target}: evidence must be a dict of the criterion's arguments, got {type(evidence).__name__}"
                        " (a verdict is computed, never given)")
    rule = get(target)
    verdict = rule(**evidence)
    # measured as [name, value] pairs: notebook JSON sorts mapping keys, and the order is the author's
    record = {"target": target, "claim": claim, "verdict": verdict, "note": note,
              "figure": figure, "measured": [[k, _fmt(v)] for k, v in measured.items()],
              "criterion": rule.text}
    if robustness:
        record["robustness"] = robustness
    text = "\n".join(
        [f"{target}: {verdict.upper()}", f"  claim:    {claim}"]
        + [f"  criterion: {rule.text}"]
        + [f"  measured: {k} = {v}" for k, v in record["measured"]]
        + ([f"  robust:   {robustness}"] if robustness else [])
        + ([f"  note:     {note}"] if note else [])
        + ([f"  figure:   figures/{figure}"] if figure else [])
    )
    # in a notebook kernel IPython is already imported; outside one, there is no display to reach
    ipython = sys.modules.get("IPython")
    in_kernel = ipython is not None and ipython.get_ipython() is not None
    if in_kernel:
        importlib.import_module("IPython.display").display({"text/plain": text, MIME: record}, raw=True)
    else:
        print(text)
    if results_file:
        # sweeps read this file: numbers go in unrounded, as numbers
        raw = dict(record, measured=[[k, _raw(v)] for k, v in measured.items()])
        with open(results_file, "a") as fh:
            fh.write(strict_json(raw) + "\n")  # a NaN as null: strict JSON
    return record


def record_numbers(label: str, measured: dict, results_file: str | None = None) -> dict:
    """Print a notebook's headline numbers and, for sweeps, append them to ``results_file``.

    For numbers that are not a verdict on a target (a sweep's summary): a
    notebook swept with ``hybridplan sweep`` gets one column
    ``"<label>: <name>"`` per number.  Nothing goes into ``REPRODUCTION.md``.

    Examples
    --------
    >>> rec = record_numbers("summary", {"success (%)": 64.2})
    summary: success (%) = 64.2
    """
    if not label or not isinstance(label, str):
        raise ValueError(f"label must be a non-empty string, got {label!r}")
    record = {"target": label, "verdict": None, "measured": [[k, _raw(v)] for k, v in measured.items()]}
    print("\n".join(f"{label}: {k} = {_fmt(v)}" for k, v in measured.items()))
    if results_file:
        with open(results_file, "a") as fh:
            fh.write(strict_json(record) + "\n")
    return record


def collect_verdicts(notebook_path) -> list[dict]:
    """The verdict records stored in an executed notebook's outputs."""
    nb = json.loads(Path(notebook_path).read_text())
    out = []
    for cell in nb.get("cells", []):
        for o in cell.get("outputs", []):
            rec = o.get("data", {}).get(MIME)
            if rec is not None:
                if isinstance(rec, str):
                    rec = json.loads(rec)
                out.append(dict(rec, notebook=Path(notebook_path).name))
    return out


def read_targets(path) -> dict[str, str]:
    """Target id -> claim, from the tables of ``REPRODUCTION-TARGETS.md``."""
    claims = {}
    for line in Path(path).read_text().splitlines():
        cols = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cols) >= 3 and re.fullmatch(r"T\d{3}-[A-Z]+\d+[a-z]?", cols[0]):
            claims[cols[0]] = cols[2]
    return claims


def _label(target: str) -> tuple[str, str]:
    """``"T001-F5a"`` -> (``"T001-F5"``, ``"T001-F5 (a)"``): the paper's id and the row's label."""
    m = re.fullmatch(r"(T\d{3}-[A-Z]+\d+)([a-z]?)", target)
    base, sub = (m.group(1), m.group(2)) if m else (target, "")
    return base, f"{base} ({sub})" if sub else base


def write_report(records: list[dict], out_path, targets_file=None) -> Path:
    """Write ``REPRODUCTION.md``: one row per target (or sub-claim), with its criterion and robustness."""
    claims = read_targets(targets_file) if targets_file and Path(targets_file).exists() else {}
    by_id: dict[str, list[dict]] = {}
    for r in records:
        by_id.setdefault(r["target"], []).append(r)

    def cell(s):
        return "" if s is None else str(s).replace("|", "\\|").replace("\n", " ")

    lines = [
        "# Reproduction report",
        "",
        "Generated by `hybridplan reproduce` from the executed notebooks' own outputs; do not edit by hand.",
        "Each verdict is computed from the criterion in its row (`hybridplan/repro/criteria/`); robustness is the",
        "claim over perturbed instances, with a 95 % Wilson interval.",
        "",
        "| id | claim | criterion | measured | robustness | verdict | note | notebook |",
        "|---|---|---|---|---|---|---|---|",
    ]

    def key(t):
        base, _ = _label(t)
        return (base[:4], base[5], int(re.sub(r"\D", "", base[6:]) or 0), t)

    for tid in sorted(by_id, key=key):
        base, label = _label(tid)
        for r in by_id[tid]:
            measured = "; ".join(f"{k} = {v}" for k, v in r["measured"])
            lines.append("| " + " | ".join(cell(x) for x in (
                label, claims.get(base, r["claim"]), r.get("criterion"), measured, r.get("robustness"),
                r["verdict"], r.get("note", ""), r.get("notebook", ""))) + " |")
    if claims:
        covered = {_label(t)[0] for t in by_id}
        missing = [t for t in claims if t not in covered]
        if missing:
            lines += ["", f"Not yet covered by a notebook: {', '.join(missing)}."]
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    return out
