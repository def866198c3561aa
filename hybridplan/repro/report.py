"""Verdicts of reproduction targets, and the report gathered from notebooks.

A notebook states each verdict with :func:`report_target`: it passes the
evidence, the target's criterion (:mod:`hybridplan.repro.criteria`) computes the
verdict, and it prints the claim, the criterion, its provenance and freeze
state, the measured numbers, the verdict and its sensitivity (so ``pytest
--nbval`` compares them), and attaches the same record as machine-readable
output that :func:`collect_verdicts` reads back from the executed notebook.
``hybridplan reproduce`` turns those records into ``figures/REPRODUCTION.md``,
with the claims from the project's own target list (:func:`package_targets`,
``hybridplan/repro/targets.csv``) and the confirmatory pass's outcomes
(``figures/confirmations.json``, written by ``hybridplan reproduce --confirm``).

Examples
--------
A verdict with one chosen setting varied (each alternative's evidence goes
through the same criterion):

>>> rec = report_target(
...     "T003-F3", "A* runs tangent to the grown box; the APF is longer and further away",
...     {"shifted queries holding": "12 of 25"},
...     evidence={"scene": True, "shifted": success_rate(12, 25)},
...     sensitivity=[Setting("APF influence range d0", "0.5 m",
...                          {"0.4 m": {"scene": True, "shifted": success_rate(22, 25)},
...                           "0.6 m": None}, note="at 0.6 m the APF stalls on the scene's query")])
... # doctest: +ELLIPSIS
T003-F3: PARTLY (flips to reproduced at APF influence range d0 0.4 m)
  claim:    A* runs tangent to the grown box; the APF is longer and further away
  ...
  sensitivity: APF influence range d0 (chosen 0.5 m; 0.4 m: reproduced, 0.6 m: undefined): flips to reproduced at 0.4 m; undefined at 0.6 m [at 0.6 m the APF stalls on the scene's query]
>>> rec["sensitivity"][0]["summary"], rec["provenance"].split(":")[0]
('flips to reproduced at 0.4 m; undefined at 0.6 m', 'revised after the numbers')
"""

from __future__ import annotations

import csv
import importlib
import json
import re
import sys
from pathlib import Path

from ..analysis.statistics import success_rate  # noqa: F401  (the module example uses it)
from ..text import strict_json
from .criteria import VERDICTS, get
from .freeze import freeze_status
from .sensitivity import Setting, flips_phrase, judge_setting, sensitivity_cell, sensitivity_lines

__all__ = ["report_target", "record_numbers", "collect_verdicts", "write_report", "read_targets", "package_targets",
           "verdict_cell", "confirmed_cell", "Setting", "VERDICTS", "MIME", "TARGETS_FILE"]

#: The project's own list of targets: id, source, claim (in the project's words).
TARGETS_FILE = Path(__file__).resolve().parent / "targets.csv"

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
                  robustness: str | None = None, sensitivity: list | str | None = None) -> dict:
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
    sensitivity : list of Setting, optional
        The target's chosen settings, each with its plausible alternatives and
        their evidence (:class:`~hybridplan.repro.sensitivity.Setting`).  The
        criterion decides every alternative; the record gets, per setting,
        the verdict at each alternative and a summary ("holds", "flips to X
        at V", "undefined at V"), and a flip is named beside the verdict.
        A string instead says what is chosen and why it is not varied
        ("the scene is the paper's one fixed world"); the report shows it as
        ``not varied: ...``.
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
        The record: target, claim, verdict, note, figure, measured, criterion,
        provenance, criterion_sha256, freeze_date, unchanged_since_freeze,
        robustness (when given) and sensitivity (when given).
    """
    if not re.fullmatch(r"T\d{3}-[A-Z]+\d+[a-z]?", target):
        raise ValueError(f"target id must look like T000-F1, got {target!r}")
    if not isinstance(evidence, dict):
        raise TypeError(f"{target}: evidence must be a dict of the criterion's arguments, got {type(evidence).__name__}"
                        " (a verdict is computed, never given)")
    rule = get(target)
    verdict = rule(**evidence)
    fixed = sensitivity if isinstance(sensitivity, str) else None
    if fixed is not None and not fixed.strip():
        raise ValueError(f"{target}: a sensitivity given as text must say what is not varied, and why")
    entries = [] if fixed is not None else [judge_setting(rule, verdict, s) for s in (sensitivity or [])]
    # measured as [name, value] pairs: notebook JSON sorts mapping keys, and the order is the author's
    record = {"target": target, "claim": claim, "verdict": verdict, "note": note,
              "figure": figure, "measured": [[k, _fmt(v)] for k, v in measured.items()],
              "criterion": rule.text, "provenance": rule.provenance, **freeze_status(rule)}
    if robustness:
        record["robustness"] = robustness
    if entries:
        record["sensitivity"] = entries
    if fixed is not None:
        record["sensitivity_fixed"] = fixed
    text = "\n".join(
        [f"{target}: {verdict.upper()}" + (f" ({flips_phrase(entries)})" if flips_phrase(entries) else ""),
         f"  claim:    {claim}"]
        + [f"  criterion: {rule.text}", f"  provenance: {rule.provenance}", f"  frozen:   {_frozen_text(record)}"]
        + [f"  measured: {k} = {v}" for k, v in record["measured"]]
        + ([f"  robust:   {robustness}"] if robustness else [])
        + sensitivity_lines(entries)
        + ([f"  sensitivity: not varied: {fixed}"] if fixed is not None else [])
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


def _frozen_text(r: dict) -> str:
    sha = r.get("criterion_sha256")
    if not sha:
        return "the record predates the freeze (no hash)"
    state = r.get("unchanged_since_freeze")
    if state is None:
        return f"criterion sha256 {sha[:12]}, not frozen"
    return (f"criterion sha256 {sha[:12]}, " + ("unchanged since" if state else "CHANGED after")
            + f" the freeze of {r.get('freeze_date')}")


def verdict_cell(record: dict) -> str:
    """The verdict, with any flip within the declared alternatives named: ``"partly (flips to reproduced at d0 0.4 m)"``."""
    flips = flips_phrase(record.get("sensitivity"))
    return f"{record['verdict']} ({flips})" if flips else record["verdict"]


def confirmed_cell(record: dict, confirmations: dict | None) -> str:
    """The ``confirmed`` column: the confirmatory runs of the record's target and notebook, against its verdict.

    ``confirmations`` is the content of ``figures/confirmations.json``
    (``{"runs": [{"target", "notebook", "seed", "verdict", "criterion_sha256", "date"}, ...]}``).  A run
    under a criterion other than the record's is stale and says so.
    """
    runs = [c for c in (confirmations or {}).get("runs", [])
            if c["target"] == record["target"] and c.get("notebook") == record.get("notebook")]
    if not runs:
        return "not run"
    out = []
    for c in sorted(runs, key=lambda c: c["seed"]):
        if record.get("criterion_sha256") and c.get("criterion_sha256") != record.get("criterion_sha256"):
            out.append(f"stale (seed {c['seed']} ran another version of the criterion)")
        elif c["verdict"] == record["verdict"]:
            out.append(f"confirmed with seed {c['seed']}")
        else:
            out.append(f"changed to {c['verdict']} with seed {c['seed']}")
    return "; ".join(out)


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


def package_targets(path=TARGETS_FILE) -> dict[str, dict]:
    """The project's own target list: id -> ``{"source", "claim"}``, from ``hybridplan/repro/targets.csv``.

    The claims are the project's wording of the papers' claims; the report
    takes them from here, so a clone without ``../shared/`` writes the same
    ``REPRODUCTION.md``.  Sub-claims with their own criterion (``T003-T1a``)
    have their own rows beside their paper's id.

    >>> t = package_targets()
    >>> t["T003-F1"]["source"]
    'paper 003, Fig. 1 (the world)'
    """
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    out = {}
    for i, row in enumerate(rows, start=2):
        tid = (row.get("id") or "").strip()
        if not re.fullmatch(r"T\d{3}-[A-Z]+\d+[a-z]?", tid) or not (row.get("claim") or "").strip():
            raise ValueError(f"{path}: line {i}: a row needs an id like T000-F1 and a claim, got {row!r}")
        if tid in out:
            raise ValueError(f"{path}: line {i}: {tid} is listed twice")
        out[tid] = {"source": row["source"].strip(), "claim": row["claim"].strip()}
    return out


def read_targets(path) -> dict[str, str]:
    """Target id -> claim, from the tables of ``REPRODUCTION-TARGETS.md`` (the shared list, checked against ours)."""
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


def _claims(targets) -> dict[str, str]:
    if targets is None:
        return {t: v["claim"] for t, v in package_targets().items()}
    if isinstance(targets, dict):
        return {t: (v["claim"] if isinstance(v, dict) else v) for t, v in targets.items()}
    path = Path(targets)
    if path.suffix == ".csv":
        return {t: v["claim"] for t, v in package_targets(path).items()}
    return read_targets(path)


def write_report(records: list[dict], out_path, targets=None, confirmations: dict | None = None) -> Path:
    """Write ``REPRODUCTION.md``: one row per target (or sub-claim).

    Parameters
    ----------
    records : list of dict
        Verdict records (:func:`collect_verdicts`).
    out_path : path
    targets : None, dict or path
        The claims: by default the project's own list (:func:`package_targets`);
        a dict id -> claim, a ``targets.csv`` or a ``REPRODUCTION-TARGETS.md``.
    confirmations : dict, optional
        The confirmatory pass's runs (``figures/confirmations.json``), for the
        ``confirmed`` column.

    A record without ``sensitivity`` or ``provenance`` (written before they
    existed) still renders: "none declared", and the registry's provenance.
    """
    claims = _claims(targets)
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
        "claim over perturbed instances, with a 95 % Wilson interval. Sensitivity: the verdict re-computed by the same",
        "criterion under each declared alternative of a chosen setting; a flip is named in the verdict cell. Confirmed:",
        "the verdict of a re-run with a seed chosen after the criteria were frozen (`hybridplan reproduce --confirm",
        "SEED`). Provenance: when the criterion was written, against the numbers, and whether it is unchanged since",
        "the freeze (`hybridplan/repro/criteria/frozen.json`). Claims are the project's wording (`hybridplan/repro/targets.csv`).",
        "",
        "| id | claim | criterion | measured | robustness | sensitivity | verdict | confirmed | provenance | note | notebook |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]

    def key(t):
        base, _ = _label(t)
        return (base[:4], base[5], int(re.sub(r"\D", "", base[6:]) or 0), t)

    for tid in sorted(by_id, key=key):
        base, label = _label(tid)
        for r in by_id[tid]:
            measured = "; ".join(f"{k} = {v}" for k, v in r["measured"])
            lines.append("| " + " | ".join(cell(x) for x in (
                label, claims.get(tid) or claims.get(base) or r["claim"], r.get("criterion"), measured,
                r.get("robustness"), sensitivity_cell(r.get("sensitivity"), r.get("sensitivity_fixed")), verdict_cell(r),
                confirmed_cell(r, confirmations), _provenance_cell(r), r.get("note", ""),
                r.get("notebook", ""))) + " |")
    if claims:
        covered = {t for t in by_id} | {_label(t)[0] for t in by_id}
        missing = [t for t in claims if t not in covered and not (t[-1].islower() and t[:-1] in covered)]
        if missing:
            lines += ["", f"Not yet covered by a notebook: {', '.join(missing)}."]
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    return out


def _provenance_cell(r: dict) -> str:
    prov = r.get("provenance")
    if not prov:
        try:
            prov = get(r["target"]).provenance + " (from the registry: the notebook's record predates provenance)"
        except KeyError:
            prov = "unknown: no criterion registered"
    return f"{prov}; {_frozen_text(r)}"
