"""Verdict records, the REPRODUCTION.md report, and `hybridplan reproduce` on a tiny notebook."""

import json

import nbformat
import pytest

from hybridplan.repro.criteria import get
from hybridplan.repro.report import collect_verdicts, read_targets, report_target, write_report
from hybridplan.repro.reproduce import reproduce


def example(target, verdict):
    """Evidence on which ``target``'s registered criterion gives ``verdict``."""
    return get(target).examples[verdict]


def test_report_target_takes_evidence_never_a_verdict_and_checks_ids():
    with pytest.raises(TypeError, match="never given"):
        report_target("T000-F2", "c", {}, "reproduced")
    with pytest.raises(ValueError, match="target id"):
        report_target("F1", "c", {}, example("T000-F2", "partly"))
    with pytest.raises(KeyError, match="no criterion"):
        report_target("T999-F1", "c", {}, {})


def test_report_target_prints_and_appends_results(tmp_path, capsys):
    f = tmp_path / "res.jsonl"
    report_target("T000-F4a", "claim text", {"nodes": 12, "ratio": 1.23456}, example("T000-F4a", "partly"), note="n",
                  results_file=str(f))
    report_target("T000-F2", "other", {"x": 1}, example("T000-F2", "reproduced"), results_file=str(f))
    out = capsys.readouterr().out
    assert "T000-F4a: PARTLY" in out and "ratio = 1.235" in out
    recs = [json.loads(line) for line in f.read_text().splitlines()]
    assert [r["target"] for r in recs] == ["T000-F4a", "T000-F2"]
    # the file keeps numbers whole (sweeps compute with them); the printout rounds
    assert recs[0]["measured"] == [["nodes", 12], ["ratio", 1.23456]]


def test_record_numbers_appends_without_a_verdict(tmp_path, capsys):
    from hybridplan.repro.report import record_numbers

    f = tmp_path / "res.jsonl"
    record_numbers("summary", {"rate (%)": 64.25, "n": 3}, str(f))
    assert "summary: rate (%) = 64.25" in capsys.readouterr().out
    rec = json.loads(f.read_text())
    assert rec["verdict"] is None and rec["measured"] == [["rate (%)", 64.25], ["n", 3]]
    with pytest.raises(ValueError):
        record_numbers("", {"x": 1})


def test_read_targets_parses_the_table(tmp_path):
    p = tmp_path / "T.md"
    p.write_text("| id | fig | claim |\n|---|---|---|\n| T000-F1 | Fig. 1 | paths keep clear |\n| x | y | z |\n")
    assert read_targets(p) == {"T000-F1": "paths keep clear"}


def test_write_report_orders_rows_and_lists_missing(tmp_path):
    targets = tmp_path / "T.md"
    targets.write_text("| T000-F10 | a | c10 |\n| T000-F2 | b | c2 |\n| T001-F1 | c | c1 |\n")
    recs = [dict(target=t, claim="nb claim", verdict="reproduced", note="", measured=[["m", "1"]], notebook="n")
            for t in ("T000-F10", "T000-F2")]
    text = write_report(recs, tmp_path / "R.md", targets).read_text()
    assert text.index("T000-F2") < text.index("T000-F10")
    assert "| c2 |" in text  # the claim comes from the targets file
    assert "Not yet covered by a notebook: T001-F1" in text


def test_reproduce_runs_a_notebook_and_gathers_its_verdict(tmp_path):
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    params = nbformat.v4.new_code_cell('figures_dir = "nowhere"')
    params.metadata["tags"] = ["parameters"]
    nb.cells = [params, nbformat.v4.new_code_cell(
        "import pathlib\nfrom hybridplan.repro.report import report_target\n"
        "from hybridplan.repro.criteria import get\n"
        "pathlib.Path(figures_dir, 'f.txt').write_text('x')\n"
        "report_target('T000-F2', 'lengths', {'A* (m)': 1.5}, get('T000-F2').examples['not reproduced'], note='why');")]
    nb_dir = tmp_path / "nbs"
    nb_dir.mkdir()
    path = nb_dir / "tiny.ipynb"
    nbformat.write(nb, path)
    figs = tmp_path / "figs"
    report = reproduce(notebooks=[path], figures_dir=figs, progress=False)
    assert (figs / "f.txt").exists()  # the notebook got the figures folder as a parameter
    assert collect_verdicts(path)[0]["measured"] == [["A* (m)", "1.5"]]  # executed in place
    text = report.read_text()
    assert "T000-F2" in text and "not reproduced" in text and "tiny.ipynb" in text
    # an executed notebook beside it that is not run again keeps its rows in the report
    other = json.loads(path.read_text().replace('"T000-F2"', '"T000-F3"'))
    (nb_dir / "other.ipynb").write_text(json.dumps(other))
    before = (nb_dir / "other.ipynb").read_text()
    text = reproduce(notebooks=[path], figures_dir=figs, progress=False).read_text()
    assert "| T000-F3 |" in text and "other.ipynb" in text and "| T000-F2 |" in text
    assert (nb_dir / "other.ipynb").read_text() == before  # read, not run


def test_tidy_notebook_drops_what_changes_on_every_run(tmp_path):
    import nbformat

    from hybridplan.repro.reproduce import tidy_notebook

    nb = nbformat.v4.new_notebook()
    nb.metadata["papermill"] = {"start_time": "t0", "end_time": "t1", "duration": 1.5, "parameters": {"a": 1},
                                "input_path": "/somewhere/x.ipynb", "output_path": "/elsewhere/x.ipynb"}
    cell = nbformat.v4.new_code_cell("a = 1", metadata={"tags": ["injected-parameters"], "execution": {"t": "now"},
                                                        "papermill": {"duration": 0.1, "status": "completed"}})
    nb.cells = [cell, nbformat.v4.new_code_cell("print(a)")]
    path = tmp_path / "x.ipynb"
    nbformat.write(nb, path)
    tidy_notebook(path)
    once = path.read_text()
    out = nbformat.reads(once, as_version=4)
    assert out.metadata["papermill"] == {"parameters": {"a": 1}, "input_path": "x.ipynb", "output_path": "x.ipynb"}
    assert out.cells[0].id == "injected-parameters" and "execution" not in out.cells[0].metadata
    assert out.cells[0].metadata["papermill"] == {"status": "completed"}
    tidy_notebook(path)
    assert path.read_text() == once


def test_save_figure_shows_the_saved_image_once_under_the_inline_backend(tmp_path, monkeypatch):
    import IPython.display
    import matplotlib
    import matplotlib.pyplot as plt
    from PIL import Image

    from hybridplan.viz import save_figure

    shown = []
    monkeypatch.setattr(IPython.display, "display", lambda data, **kw: shown.append((data, kw)))
    fig, ax = plt.subplots(figsize=(4, 3), dpi=100)
    ax.plot([0, 1], [0, 1])
    path = save_figure(fig, "a.png", tmp_path, dpi=150)
    assert not shown and plt.fignum_exists(fig.number)  # Agg: saved only, the figure stays open
    monkeypatch.setattr(matplotlib, "get_backend", lambda: "inline")
    path = save_figure(fig, "b.png", tmp_path, dpi=150)
    assert len(shown) == 1 and not plt.fignum_exists(fig.number)  # closed: plt.show() draws it no more
    data, kw = shown[0]
    assert data["image/png"] == path.read_bytes() and data["text/plain"] == repr(fig)
    size = Image.open(path).size
    meta = kw["metadata"]["image/png"]
    assert (meta["width"], meta["height"]) == (round(size[0] * 100 / 150), round(size[1] * 100 / 150))
    assert size[0] > 4 * 150 * 0.8  # the file keeps its own resolution
