"""Issue 34's verdict infrastructure: sensitivity by the criterion, provenance, the freeze, confirmations, targets."""

import json
from pathlib import Path

import nbformat
import pytest

from hybridplan.analysis import success_rate
from hybridplan.repro import criteria
from hybridplan.repro.confirm import confirm, merge_confirmations, notebook_seed
from hybridplan.repro.freeze import criterion_sha256, freeze_status, frozen
from hybridplan.repro.report import (Setting, collect_verdicts, confirmed_cell, package_targets, read_targets,
                                     report_target, verdict_cell, write_report)
from hybridplan.repro.reproduce import load_confirmations
from hybridplan.repro.seeds import derive_seeds

ROOT = Path(__file__).resolve().parents[1]
SHARED_TARGETS = ROOT.parent / "shared" / "REPRODUCTION-TARGETS.md"
RULES = criteria.registry()


def f3(k, n=25, scene=True):
    return {"scene": scene, "shifted": success_rate(k, n)}


def test_sensitivity_is_decided_by_the_criterion_for_every_alternative(capsys):
    rec = report_target("T003-F3", "claim", {"x": 1}, f3(12), sensitivity=[
        Setting("d0", "0.5 m", {"0.4 m": f3(22), "0.45 m": f3(13), "0.6 m": f3(22, scene=False), "0.7 m": None},
                note="0.7 m: the APF stalls at the start"),
        Setting("k_rep", "1", {"0.5": f3(11), "2": f3(14)})])
    assert rec["verdict"] == "partly"
    d0, k = rec["sensitivity"]
    assert d0["alternatives"] == [["0.4 m", "reproduced"], ["0.45 m", "partly"], ["0.6 m", "not reproduced"],
                                  ["0.7 m", None]]
    assert d0["summary"] == "flips to reproduced at 0.4 m; flips to not reproduced at 0.6 m; undefined at 0.7 m"
    assert k["summary"] == "holds"
    cell = verdict_cell(rec)
    assert cell == "partly (flips to reproduced at d0 0.4 m; flips to not reproduced at d0 0.6 m)"
    out = capsys.readouterr().out
    assert "T003-F3: PARTLY (flips to reproduced at d0 0.4 m" in out
    assert "  sensitivity: k_rep (chosen 1; 0.5: partly, 2: partly): holds" in out
    # a setting that only holds keeps the verdict cell plain
    assert verdict_cell(report_target("T003-F3", "c", {}, f3(12), sensitivity=[Setting("k_rep", "1", {"2": f3(14)})])) == "partly"


def test_a_setting_takes_evidence_never_a_verdict():
    with pytest.raises(TypeError, match="never given"):
        Setting("d0", "0.5 m", {"0.4 m": "reproduced"})
    with pytest.raises(ValueError, match="not an alternative to itself"):
        Setting("d0", "0.5 m", {"0.5 m": f3(3)})
    with pytest.raises(ValueError, match="non-empty"):
        Setting("d0", "0.5 m", {})
    with pytest.raises(TypeError, match="missing"):  # the alternative's evidence goes through the same criterion
        report_target("T003-F3", "c", {}, f3(12), sensitivity=[Setting("d0", "0.5 m", {"0.4 m": {"scene": True}})])


def test_a_record_may_say_what_is_not_varied_and_why_but_not_with_nothing(tmp_path, capsys):
    rec = report_target("T003-F3", "c", {}, f3(22), sensitivity="the gains are fixed by the paper")
    assert "sensitivity" not in rec and rec["sensitivity_fixed"] == "the gains are fixed by the paper"
    assert "  sensitivity: not varied: the gains are fixed by the paper" in capsys.readouterr().out
    row = next(line for line in write_report([dict(rec, notebook="n.ipynb")], tmp_path / "R.md").read_text().splitlines()
               if line.startswith("| T003-F3 |"))
    assert "| not varied: the gains are fixed by the paper |" in row and "none declared" not in row
    with pytest.raises(ValueError, match="not varied"):
        report_target("T003-F3", "c", {}, f3(22), sensitivity="  ")


def test_records_without_sensitivity_or_provenance_still_render(tmp_path):
    old = dict(target="T000-F2", claim="c", verdict="partly", note="", measured=[["m", "1"]], notebook="n.ipynb")
    text = write_report([old], tmp_path / "R.md").read_text()
    row = next(line for line in text.splitlines() if line.startswith("| T000-F2 |"))
    assert "none declared" in row and "not run" in row and "predates" in row
    assert RULES["T000-F2"].provenance.split(":")[0] in row


def test_the_record_carries_provenance_and_the_freeze():
    rec = report_target("T003-F1", "c", {}, RULES["T003-F1"].examples["reproduced"])
    assert rec["provenance"] == RULES["T003-F1"].provenance
    assert rec["criterion_sha256"] == criterion_sha256(RULES["T003-F1"])
    assert rec["unchanged_since_freeze"] is True and rec["freeze_date"] == frozen()["frozen"]


def test_confirmed_cell_compares_the_run_with_the_record():
    rec = {"target": "T003-F3", "notebook": "a.ipynb", "verdict": "partly", "criterion_sha256": "h"}
    runs = {"runs": [{"target": "T003-F3", "notebook": "a.ipynb", "seed": 11, "verdict": "partly", "criterion_sha256": "h"},
                     {"target": "T003-F3", "notebook": "a.ipynb", "seed": 12, "verdict": "reproduced",
                      "criterion_sha256": "h"},
                     {"target": "T003-F3", "notebook": "a.ipynb", "seed": 13, "verdict": "partly", "criterion_sha256": "old"},
                     {"target": "T003-F3", "notebook": "b.ipynb", "seed": 14, "verdict": "partly", "criterion_sha256": "h"}]}
    assert confirmed_cell(rec, runs) == ("confirmed with seed 11; changed to reproduced with seed 12; "
                                         "stale (seed 13 ran another version of the criterion)")
    assert confirmed_cell(rec, None) == "not run"
    merged = merge_confirmations(runs, [dict(runs["runs"][1], verdict="partly")])
    assert len(merged["runs"]) == 4 and confirmed_cell(rec, merged).startswith("confirmed with seed 11; confirmed with seed 12")


def test_derived_seeds_are_independent_streams():
    import numpy as np

    s = derive_seeds(2024, "scenes", "heat")
    assert s["scenes"] != s["heat"] and all(0 <= v < 2 ** 31 for v in s.values())
    a, b = np.random.default_rng(s["scenes"]).random(50), np.random.default_rng(derive_seeds(2025, "scenes")["scenes"]).random(50)
    assert not np.allclose(a, b)
    with pytest.raises(Exception, match="distinct"):
        derive_seeds(1, "a", "a")


def test_every_shared_target_is_in_the_package_list_in_the_projects_own_words():
    ours = package_targets()
    assert {t.rstrip("abcdefghijklmnopqrstuvwxyz") for t in RULES} <= {t.rstrip("abcdefghijklmnopqrstuvwxyz") for t in ours}
    assert set(RULES) <= set(ours), f"criteria without a row in targets.csv: {sorted(set(RULES) - set(ours))}"
    if not SHARED_TARGETS.exists():
        pytest.skip("no ../shared/REPRODUCTION-TARGETS.md beside the checkout")
    shared = read_targets(SHARED_TARGETS)
    assert set(shared) <= set(ours), f"shared targets missing from targets.csv: {sorted(set(shared) - set(ours))}"
    for tid, claim in shared.items():
        # facts carry over, sentences do not: no clause of eight words or more is the shared list's
        words = claim.split()
        clauses = {" ".join(words[i:i + 8]) for i in range(max(len(words) - 7, 0))}
        copied = [c for c in clauses if c in ours[tid]["claim"]]
        assert not copied, f"{tid}: copied from the shared list: {copied[:2]}"


def test_the_committed_report_is_what_reproduce_writes_from_the_committed_notebooks(tmp_path):
    notebooks = sorted((ROOT / "notebooks").glob("*.ipynb"))
    records = [rec for nb in notebooks for rec in collect_verdicts(nb)]
    fresh = write_report(records, tmp_path / "REPRODUCTION.md", confirmations=load_confirmations(ROOT / "figures"))
    assert (ROOT / "figures" / "REPRODUCTION.md").read_text() == fresh.read_text(), \
        "figures/REPRODUCTION.md is stale: regenerate it (hybridplan reproduce, or report_from_notebooks)"


def _seeded_notebook(path, seed):
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    params = nbformat.v4.new_code_cell(f'figures_dir = "nowhere"\nseed = {seed}')
    params.metadata["tags"] = ["parameters"]
    nb.cells = [params, nbformat.v4.new_code_cell(
        "from hybridplan.repro.report import report_target\nfrom hybridplan.analysis import success_rate\n"
        "k = 22 if seed % 2 else 12\n"
        "report_target('T003-F3', 'shape', {'k': k}, {'scene': True, 'shifted': success_rate(k, 25)});")]
    nbformat.write(nb, path)


def test_confirm_reruns_with_a_new_seed_elsewhere_and_records_the_outcome(tmp_path):
    nbs, figs = tmp_path / "nbs", tmp_path / "figs"
    nbs.mkdir(), figs.mkdir()
    nb = nbs / "seeded.ipynb"
    _seeded_notebook(nb, 4)
    from hybridplan.repro.reproduce import reproduce

    reproduce(notebooks=[nb], figures_dir=figs, progress=False)
    before = nb.read_text()
    assert notebook_seed(nb) == 4 and collect_verdicts(nb)[0]["verdict"] == "partly"
    done = confirm(5, notebooks_dir=nbs, figures_dir=figs, progress=False)
    assert nb.read_text() == before  # the committed notebook is not overwritten
    assert [(r["verdict"], r["committed_verdict"]) for r in done["runs"]] == [("reproduced", "partly")]
    confirm(6, notebooks_dir=nbs, figures_dir=figs, progress=False)
    runs = json.loads((figs / "confirmations.json").read_text())["runs"]
    assert [r["seed"] for r in runs] == [5, 6]
    row = next(line for line in (figs / "REPRODUCTION.md").read_text().splitlines() if line.startswith("| T003-F3 |"))
    assert "changed to reproduced with seed 5; confirmed with seed 6" in row


def test_freeze_status_sees_a_changed_criterion(monkeypatch):
    from dataclasses import replace

    rule = RULES["T003-T1a"]
    assert freeze_status(rule)["unchanged_since_freeze"] is True
    assert freeze_status(replace(rule, text=rule.text + " More.")) == dict(freeze_status(rule), unchanged_since_freeze=False,
                                                                           criterion_sha256=freeze_status(replace(rule, text=rule.text + " More."))["criterion_sha256"])
    # a constant the rule's helper names is part of the hash
    import hybridplan.repro.criteria.paper003 as p3

    monkeypatch.setattr(p3, "GRID_TOLERANCE", 0.10)
    assert freeze_status(rule)["unchanged_since_freeze"] is False


@pytest.mark.parametrize("argv, message", [
    (["--confirm", "-1"], "--confirm: must be a whole number"),
    (["--confirm", "x"], "--confirm"),
    (["--confirm", "5", "NB:explore.ipynb"], "explore.ipynb: has no seed parameter"),
    (["--confirm", "3", "NB:T003_2m_world.ipynb"], "was run with that seed"),
    (["--confirm", "5", "--output-dir", "elsewhere"], "--output-dir: a confirmatory pass"),
])
def test_confirm_refuses_bad_input_in_one_line(argv, message, capsys):
    from hybridplan.cli import main

    argv = [a.replace("NB:", str(ROOT / "notebooks") + "/") for a in argv]
    assert main(["reproduce", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("hybridplan: error: ") and message in err[0], err
