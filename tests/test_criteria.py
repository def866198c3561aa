"""Every reproduction criterion can return each of its verdicts, and the notebooks report by them."""

import json
from pathlib import Path

import pytest

from hybridplan.repro import criteria
from hybridplan.repro.report import report_target

RULES = criteria.registry()
NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))


@pytest.mark.parametrize("target", sorted(RULES))
def test_each_criterion_returns_each_of_its_verdicts(target):
    rule = RULES[target]
    assert len(rule.verdicts) >= 2
    for verdict, evidence in rule.examples.items():
        assert rule(**evidence) == verdict, (target, verdict)


def test_a_criterion_refuses_incomplete_evidence():
    rule = next(iter(RULES.values()))
    evidence = dict(next(iter(rule.examples.values())))
    evidence.pop(next(iter(evidence)))
    with pytest.raises(TypeError, match="missing"):
        rule(**evidence)


def test_a_criterion_cannot_be_registered_twice_or_without_two_verdicts():
    target = next(iter(RULES))
    with pytest.raises(ValueError, match="already"):
        criteria.criterion(target, "x", {"reproduced": {}, "partly": {}}, provenance="declared before the run")(lambda: "partly")
    with pytest.raises(ValueError, match="at least two"):
        criteria.criterion("T999-F1", "x", {"reproduced": {}}, provenance="declared before the run")(lambda: "reproduced")


def test_the_record_carries_the_criterion_and_the_computed_verdict(capsys):
    target, rule = next(iter(RULES.items()))
    for verdict, evidence in rule.examples.items():
        rec = report_target(target, "claim", {"n": 1}, evidence=evidence, robustness="3 of 6")
        assert rec["verdict"] == verdict and rec["criterion"] == rule.text and rec["robustness"] == "3 of 6"
    out = capsys.readouterr().out
    assert out.index("criterion:") < out.index("measured:")
    with pytest.raises(TypeError, match="never given"):
        report_target(target, "claim", {}, "reproduced")


def _records(nb_path):
    nb = json.loads(nb_path.read_text())
    for cell in nb["cells"]:
        for o in cell.get("outputs", []):
            rec = o.get("data", {}).get("application/vnd.hybridplan.verdict+json")
            if rec is not None:
                yield json.loads(rec) if isinstance(rec, str) else rec


@pytest.mark.parametrize("nb_path", NOTEBOOKS, ids=lambda p: p.stem)
def test_committed_notebooks_state_the_registered_criterion(nb_path):
    # a notebook executed before its criterion changed would print a stale rule
    for rec in _records(nb_path):
        assert rec["target"] in RULES, f"{rec['target']} has no registered criterion"
        assert rec.get("criterion") == RULES[rec["target"]].text, f"{rec['target']}: stale criterion text"


def _base(target):
    return target.rstrip("abcdefghijklmnopqrstuvwxyz")


def test_every_target_of_the_papers_has_a_criterion():
    targets = Path(__file__).resolve().parents[2] / "shared" / "REPRODUCTION-TARGETS.md"
    if not targets.exists():
        pytest.skip("no ../shared/REPRODUCTION-TARGETS.md beside the checkout")
    from hybridplan.repro.report import read_targets

    missing = set(read_targets(targets)) - {_base(t) for t in RULES}
    assert not missing, f"targets without a criterion: {sorted(missing)}"


def test_every_target_is_reported_by_a_notebook():
    reported = {rec["target"] for nb in NOTEBOOKS for rec in _records(nb)}
    assert set(RULES) <= reported, f"criteria no notebook reports: {sorted(set(RULES) - reported)}"


@pytest.mark.parametrize("nb_path", NOTEBOOKS, ids=lambda p: p.stem)
def test_the_criterion_is_stated_in_markdown_before_the_numbers(nb_path):
    # each cell that reports a verdict has, since the previous such cell, a markdown cell stating the criterion
    cells = json.loads(nb_path.read_text())["cells"]
    stated = False
    for cell in cells:
        if cell["cell_type"] == "markdown" and "**Criterion" in "".join(cell["source"]):
            stated = True
        reports = [o for o in cell.get("outputs", []) if "application/vnd.hybridplan.verdict+json" in o.get("data", {})]
        if reports:
            assert stated, f"{nb_path.name}: a verdict cell with no **Criterion paragraph before it"
            stated = False
