"""The test that decides each reproduction target's verdict, with an honest record of when it was written.

Every target of the project's list (``hybridplan/repro/targets.csv``) has one
:class:`Criterion`: a sentence saying what is measured, on which runs and
against which threshold, and a function that turns the measured evidence into
a verdict.  A notebook passes its evidence to
:func:`~hybridplan.repro.report.report_target`, which looks the criterion up
here, computes the verdict and writes the criterion's sentence into the
record; no notebook writes a verdict as a literal.

Most of these criteria were *not* declared before any number was seen: the
registry was written after the notebooks had printed their numbers, and some
rules were changed once the numbers were known.  Each criterion says so in its
``provenance``: ``"declared before the run"`` only where that is true,
otherwise ``"written after the numbers: ..."`` or ``"revised after the
numbers: <what changed, why>"``.  From the freeze on
(:mod:`hybridplan.repro.freeze`, ``criteria/frozen.json``) every change to a
criterion's code or text must be said in its provenance and re-frozen, and
the confirmatory pass (``hybridplan reproduce --confirm SEED``) re-runs the
notebooks on seeds chosen after the freeze.

Each criterion also carries ``examples``: one evidence set per verdict it can
return, synthetic (made-up numbers near the rule's edges, not the measured
ones).  ``tests/test_criteria.py`` runs them, so every criterion is shown to be
able to say each of its verdicts (a test that can only pass is no test).

The modules group the targets by subject, in the order of the data path:

* :mod:`.dilation`: T000-F1;
* :mod:`.potential`: the classic APF's traps and the improved APF
  (T000-F2, F3, F4, F5, E8; T001-F4, F5a, F5b);
* :mod:`.baselines`: RRT, D* and the planners' clearance (T000-F7, F8, F9);
* :mod:`.hybrid`: the IAPF to IA* hybrid and the comparison tables (T000-F12, T1; T001-F10);
* :mod:`.grid_search`: A*'s directions and heuristics (T001-F2, E2);
* :mod:`.fusion`: the A*-APF fusion (T001-E12, F7, F9);
* :mod:`.smoothing`: curve fitting (T000-F13, T004-F1);
* :mod:`.paper003`: the 2 m world (T003-F1, F3, T1a, T1b).

Examples
--------
>>> from hybridplan.repro.criteria import decide, rate_verdict
>>> from hybridplan.analysis import success_rate
>>> rate_verdict(success_rate(18, 20), at_least=0.5)
'reproduced'
>>> rate_verdict(success_rate(9, 20), at_least=0.5)
'partly'
>>> rate_verdict(success_rate(1, 20), at_least=0.5)
'not reproduced'
"""

from __future__ import annotations

import importlib
import inspect
import re
from dataclasses import dataclass, field
from typing import Callable, Mapping

from ...analysis.statistics import SuccessRate

__all__ = ["Criterion", "criterion", "get", "decide", "registry", "parts_verdict", "rate_verdict", "share_examples",
           "check_provenance", "VERDICTS", "SUBJECTS", "PROVENANCE"]

VERDICTS = ("reproduced", "partly", "not reproduced")
SUBJECTS = ("dilation", "potential", "baselines", "hybrid", "grid_search", "fusion", "smoothing", "paper003")

_REGISTRY: dict[str, "Criterion"] = {}


@dataclass(frozen=True)
class Criterion:
    """One target's decision rule.

    Attributes
    ----------
    target : str
        Target id, with a letter for a sub-claim (``"T001-F5a"``).
    text : str
        What is measured, on which runs, which threshold; what each verdict needs.
    decide : callable
        Keyword evidence -> one of :data:`VERDICTS`.
    examples : dict
        Verdict -> evidence that yields it; one entry per verdict the rule can return.
    provenance : str
        When the rule was written relative to the numbers it judges:
        ``"declared before the run"`` (only where true), ``"written after the
        numbers: ..."`` or ``"revised after the numbers: <what changed,
        why>"`` (:data:`PROVENANCE`).
    """

    target: str
    text: str
    decide: Callable[..., str]
    examples: Mapping[str, Mapping] = field(default_factory=dict)
    provenance: str = ""

    @property
    def verdicts(self) -> tuple[str, ...]:
        """The verdicts this rule can return, in :data:`VERDICTS` order."""
        return tuple(v for v in VERDICTS if v in self.examples)

    def __call__(self, **evidence) -> str:
        names = set(inspect.signature(self.decide).parameters)
        missing, extra = names - set(evidence), set(evidence) - names
        if missing or extra:
            raise TypeError(f"{self.target}: evidence needs {sorted(names)}; missing {sorted(missing)}, "
                            f"unexpected {sorted(extra)}")
        verdict = self.decide(**evidence)
        if verdict not in VERDICTS:
            raise ValueError(f"{self.target}: criterion returned {verdict!r}, not one of {VERDICTS}")
        return verdict


#: The three forms a criterion's provenance takes; the last two say what, and why, after a colon.
PROVENANCE = ("declared before the run", "written after the numbers: ", "revised after the numbers: ")


def check_provenance(target: str, provenance: str) -> str:
    """``provenance`` with its whitespace folded, or ``ValueError`` unless it has one of the forms of :data:`PROVENANCE`.

    >>> check_provenance("T000-F1", "revised after the numbers:  the threshold moved")
    'revised after the numbers: the threshold moved'
    """
    text = " ".join(str(provenance).split())
    ok = text == PROVENANCE[0] or any(re.match(re.escape(p.strip()) + r" \S", text) for p in PROVENANCE[1:])
    if not ok:
        raise ValueError(f"{target}: provenance must be {PROVENANCE[0]!r}, or start with {PROVENANCE[1]!r} or "
                         f"{PROVENANCE[2]!r} and say what and why; got {provenance!r}")
    return text


def criterion(target: str, text: str, examples: Mapping[str, Mapping], *, provenance: str):
    """Register the decorated function as ``target``'s criterion (one registration per target).

    ``provenance`` is required: when the rule was written relative to the
    numbers (:func:`check_provenance`).
    """
    def register(fn):
        if target in _REGISTRY:
            raise ValueError(f"{target} already has a criterion")
        unknown = set(examples) - set(VERDICTS)
        if unknown or len(examples) < 2:
            raise ValueError(f"{target}: examples must name at least two of {VERDICTS}, got {sorted(examples)}")
        _REGISTRY[target] = Criterion(target, " ".join(text.split()), fn, dict(examples),
                                      check_provenance(target, provenance))
        return fn
    return register


def registry() -> dict[str, Criterion]:
    """Every registered criterion, by target id (imports the subject modules)."""
    for name in SUBJECTS:
        importlib.import_module(f"{__name__}.{name}")
    return dict(_REGISTRY)


def get(target: str) -> Criterion:
    """The criterion of ``target`` (``KeyError`` naming the known ids if there is none)."""
    known = registry()
    if target not in known:
        raise KeyError(f"no criterion for {target}; known: {', '.join(sorted(known))}")
    return known[target]


def decide(target: str, **evidence) -> str:
    """The verdict ``target``'s criterion gives on ``evidence``."""
    return get(target)(**evidence)


# -- shapes shared by many criteria -------------------------------------------------------------

def parts_verdict(parts: Mapping[str, bool]) -> str:
    """Every part holds: reproduced; some: partly; none: not reproduced.

    >>> parts_verdict({"stalls": True, "inside": False})
    'partly'
    """
    held = [bool(v) for v in parts.values()]
    if not held:
        raise ValueError("no parts to judge")
    return "reproduced" if all(held) else "partly" if any(held) else "not reproduced"


def rate_verdict(rate: SuccessRate, at_least: float = 0.5) -> str:
    """Judge a share of runs by its confidence interval against ``at_least``.

    The whole interval at or above ``at_least``: reproduced; the whole
    interval below it: not reproduced; an interval that straddles it: partly
    (the runs cannot tell).
    """
    if rate.low >= at_least:
        return "reproduced"
    if rate.high < at_least:
        return "not reproduced"
    return "partly"


def share_examples(name: str, trials: int) -> dict:
    """The three example evidence sets of a rule judged by one share ``name`` with :func:`rate_verdict` at 50 %.

    >>> {v: str(e["holds"]).split(" (")[0] for v, e in share_examples("holds", 20).items()}
    {'reproduced': '18 of 20', 'partly': '10 of 20', 'not reproduced': '0 of 20'}
    """
    from ...analysis.statistics import success_rate

    return {"reproduced": {name: success_rate(round(0.9 * trials), trials)},
            "partly": {name: success_rate(trials // 2, trials)},
            "not reproduced": {name: success_rate(0, trials)}}
