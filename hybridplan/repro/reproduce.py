"""Execute the notebooks and gather their verdicts into ``figures/REPRODUCTION.md``.

The report's claims come from the project's own target list
(:func:`~hybridplan.repro.report.package_targets`), not from ``../shared/``, so a
clone alone writes the same report; its ``confirmed`` column from
``figures/confirmations.json`` (:mod:`hybridplan.repro.confirm`).
"""

from __future__ import annotations

import json
import os
import multiprocessing
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from ..checks import whole
from ..repro.report import collect_verdicts, write_report
from ..optional import require

__all__ = ["reproduce", "tidy_notebook", "shared_dir", "execute_notebooks", "report_from_notebooks",
           "load_confirmations", "ROOT", "CONFIRMATIONS"]

ROOT = Path(__file__).resolve().parents[2]
#: The confirmatory pass's runs, beside the report in ``figures/``.
CONFIRMATIONS = "confirmations.json"


def shared_dir() -> Path | None:
    """The project's ``shared/`` folder (``$HYBRIDPLAN_SHARED`` or ``../shared`` beside the repo)."""
    for cand in (os.environ.get("HYBRIDPLAN_SHARED"), ROOT.parent / "shared"):
        if cand and Path(cand).is_dir():
            return Path(cand)
    return None


_CLOCK = ("start_time", "end_time", "duration")


def tidy_notebook(path) -> None:
    """Drop what changes on every run though nothing did: timestamps, durations, machine paths, random ids.

    papermill stamps each cell and the notebook with clock times and the
    absolute input and output paths, and gives the cell it injects a fresh
    random id, and each live widget a random model id (its state is not
    stored, so the id names nothing); without them a re-run of an unchanged
    checkout leaves the committed notebooks as they were, but for what really
    changed (the printed timings).
    """
    nbformat = require("nbformat", "notebooks", "hybridplan reproduce")
    path = Path(path)
    nb = json.loads(path.read_text())
    meta = nb.get("metadata", {}).get("papermill", {})
    for key in _CLOCK:
        meta.pop(key, None)
    for key in ("input_path", "output_path"):
        if meta.get(key):
            meta[key] = Path(meta[key]).name
    widget = "application/vnd.jupyter.widget-view+json"
    for i, cell in enumerate(nb.get("cells", [])):
        for j, out in enumerate(cell.get("outputs", [])):
            view = out.get("data", {}).get(widget)
            if isinstance(view, dict) and "model_id" in view:
                # a random id of a widget whose state is not stored (store_widget_state=False): it names nothing
                view["model_id"] = f"{i:016x}{j:016x}"
        cell.get("metadata", {}).pop("execution", None)
        for key in _CLOCK:
            cell.get("metadata", {}).get("papermill", {}).pop(key, None)
        if "injected-parameters" in cell.get("metadata", {}).get("tags", []):
            cell["id"] = "injected-parameters"
    path.write_text(nbformat.writes(nbformat.from_dict(nb)))  # as papermill writes it


def _run_notebook(nb: str, out: str, parameters: dict) -> None:
    """Execute one notebook with papermill in this process, then tidy it (a worker of :func:`reproduce`)."""
    pm = require("papermill", "notebooks", "hybridplan reproduce")
    from . import kernels

    Path(out).parent.mkdir(parents=True, exist_ok=True)
    pm.execute_notebook(nb, out, cwd=str(Path(nb).parent), progress_bar=False,
                        parameters=parameters, **kernels.papermill_options(),
                        store_widget_state=False)  # an explorer's widget state is large and changes every run
    tidy_notebook(Path(out))


def execute_notebooks(paths, outs, parameters, jobs=None, progress=True) -> None:
    """Run each notebook of ``paths`` into ``outs`` with its ``parameters`` dict, one process per running notebook."""
    from . import kernels  # needs jupyter_client, which papermill brings
    from ..progress import progress_bar

    jobs = whole(jobs if jobs is not None else (os.cpu_count() or 1), "jobs", low=1, high=256)
    # One process per running notebook: papermill changes the working directory of its process
    # (``cwd=``), so two notebooks in threads of one process would race for it.  Each process forks its
    # notebooks' kernels from a zygote (repro/kernels.py) that it starts first, to import while papermill does.
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=min(jobs, len(paths)), mp_context=ctx,
                             initializer=kernels.start_zygote) as pool, \
            progress_bar(total=len(paths), desc="notebooks", unit="nb", disable=not progress) as bar:
        futures = [pool.submit(_run_notebook, str(nb), str(out), p) for nb, out, p in zip(paths, outs, parameters)]
        for _ in as_completed(futures):
            bar.update(1)
        for f in futures:
            f.result()  # the first failure, in the notebooks' order


def load_confirmations(figures_dir=None) -> dict:
    """The confirmatory pass's runs, ``figures/confirmations.json`` (empty when none has run)."""
    path = Path(figures_dir or ROOT / "figures") / CONFIRMATIONS
    return json.loads(path.read_text()) if path.exists() else {"runs": []}


def report_from_notebooks(notebooks, figures_dir=None) -> Path:
    """Write ``REPRODUCTION.md`` in ``figures_dir`` from the executed ``notebooks``, the package's targets and the confirmations."""
    fig_dir = Path(figures_dir or ROOT / "figures")
    records = [rec for nb in sorted(notebooks) for rec in collect_verdicts(nb)]
    return write_report(records, fig_dir / "REPRODUCTION.md", confirmations=load_confirmations(fig_dir))


def reproduce(notebooks=None, notebooks_dir=None, figures_dir=None, output_dir=None,
              progress=True, jobs=None) -> Path:
    """Run every notebook with papermill and write ``REPRODUCTION.md``.

    The report gathers the verdicts of every executed notebook in the folders the notebooks are written to, so
    running some of them again replaces their rows and keeps the rest.

    Parameters
    ----------
    notebooks : list of paths, optional
        Default: every ``*.ipynb`` in ``notebooks_dir`` (``<repo>/notebooks``).
    figures_dir : path, optional
        Where the notebooks save figures and the report goes (``<repo>/figures``);
        passed to each notebook as its ``figures_dir`` parameter.
    output_dir : path, optional
        Write the executed notebooks here; by default they replace the inputs,
        so the committed notebooks carry the fresh outputs.
    jobs : int, optional
        Notebooks run at once, each in its own kernel (default: one per
        core).  Every notebook is seeded and self-contained, so the order and
        the overlap change no output.

    Returns
    -------
    Path of the report.
    """
    require("papermill", "notebooks", "hybridplan reproduce")  # the one-line error, before any work
    nb_dir = Path(notebooks_dir or ROOT / "notebooks").resolve()
    fig_dir = Path(figures_dir or ROOT / "figures").resolve()
    paths = [Path(p).resolve() for p in notebooks] if notebooks else sorted(nb_dir.glob("*.ipynb"))
    if not paths:
        raise FileNotFoundError(f"no notebooks found in {nb_dir}")
    fig_dir.mkdir(parents=True, exist_ok=True)
    outs = [Path(output_dir).resolve() / nb.name if output_dir else nb for nb in paths]
    params = [{"figures_dir": os.path.relpath(fig_dir, nb.parent)} for nb in paths]
    execute_notebooks(paths, outs, params, jobs=jobs, progress=progress)
    # the report covers every executed notebook where these were written, not only the ones run now: running
    # one notebook again updates its rows and keeps the others'
    executed = sorted({nb for folder in {out.parent for out in outs} for nb in folder.glob("*.ipynb")})
    return report_from_notebooks(executed, fig_dir)
