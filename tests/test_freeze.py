"""The criteria are frozen: a change to one fails here until its provenance says so and frozen.json is updated."""

import re

import pytest

from hybridplan.repro import criteria
from hybridplan.repro.freeze import FROZEN_FILE, criterion_sha256, frozen

RULES = criteria.registry()
FROZEN = frozen()


def test_the_freeze_file_lists_every_criterion_and_nothing_else():
    assert re.fullmatch(r"\d{4}-\d{2}-\d{2}", FROZEN["frozen"] or "")
    assert set(FROZEN["criteria"]) == set(RULES), (
        f"frozen.json lacks {sorted(set(RULES) - set(FROZEN['criteria']))}, lists gone "
        f"{sorted(set(FROZEN['criteria']) - set(RULES))}: python -m hybridplan.repro.criteria TARGET")


@pytest.mark.parametrize("target", sorted(RULES))
def test_a_criterion_is_unchanged_since_its_freeze_or_says_why(target):
    rule, entry = RULES[target], FROZEN["criteria"].get(target)
    assert entry, f"{target} is not frozen: python -m hybridplan.repro.criteria {target}"
    assert criterion_sha256(rule) == entry["sha256"], (
        f"{target}'s code or text changed since it was frozen on {entry['frozen']}: say what and why in its "
        f"provenance ('revised after the freeze (<date>): ...') and run python -m hybridplan.repro.criteria {target} "
        f"({FROZEN_FILE.name})")
    assert rule.provenance == entry["provenance"], f"{target}: provenance changed without a re-freeze"
    if entry["frozen"] > FROZEN["frozen"]:
        assert "after the freeze" in rule.provenance, (
            f"{target} was re-frozen on {entry['frozen']}, after the freeze of {FROZEN['frozen']}: its provenance "
            "must say what changed after the freeze, and why")


def test_declared_before_the_run_is_rare_and_never_for_a_rule_revised_after_its_numbers():
    for t, rule in RULES.items():
        assert rule.provenance.startswith(criteria.PROVENANCE), t
    with pytest.raises(ValueError, match="provenance"):
        criteria.check_provenance("T000-F1", "declared before any number is seen")
    with pytest.raises(ValueError, match="say what and why"):
        criteria.check_provenance("T000-F1", "revised after the numbers:")
