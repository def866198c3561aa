"""Sensitivity of a verdict: the same criterion re-computed under every declared alternative of a chosen setting.

A verdict rests on choices the paper does not make (a car's steering limit,
a gain, the reading of an ambiguous sentence).  A notebook declares each such
choice as a :class:`Setting`: the value it chose, and for each plausible
alternative the evidence measured there, for the *same* criterion.
:func:`~hybridplan.repro.report.report_target` passes the settings here, the
target's criterion decides every alternative (a verdict under an alternative
is computed, never written), and the record says per setting whether the
verdict holds, where it flips and where it is undefined.

Examples
--------
>>> from hybridplan.repro.criteria import get
>>> rule = get("T003-F1")
>>> ok = dict(world=True, box=True, start=True, goal=True)
>>> s = Setting("box centre", "(1.0, 1.0)", {"(1.0, 1.05)": dict(ok, box=False), "(0.95, 1.0)": None},
...             note="(0.95, 1.0) is off the text's own centre: undefined")
>>> rec = judge_setting(rule, "reproduced", s)
>>> rec["summary"]
'flips to partly at (1.0, 1.05); undefined at (0.95, 1.0)'
>>> flips_phrase([rec])
'flips to partly at box centre (1.0, 1.05)'
"""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["Setting", "judge_setting", "flips_phrase", "sensitivity_lines", "sensitivity_cell"]


@dataclass(frozen=True)
class Setting:
    """One chosen setting of a target and its plausible alternatives, each with its evidence.

    Parameters
    ----------
    name : str
        What is chosen, as the paper would name it ("max steering",
        "APF influence range d0", "reading of theta").
    chosen : str
        The value the notebook's verdict uses, as a label ("30°").
    alternatives : dict
        Value label -> the evidence dict for the same criterion measured at
        that value (the keyword arguments of the target's criterion), or
        ``None`` where the criterion is undefined there (say why in ``note``).
        Every alternative listed is within the plausible range: if one flips
        the verdict, the report's verdict cell says so.
    note : str
        Why these alternatives, and why any is undefined.
    """

    name: str
    chosen: str
    alternatives: dict = field(default_factory=dict)
    note: str = ""

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValueError(f"a Setting needs a name, got {self.name!r}")
        if not isinstance(self.chosen, str) or not self.chosen.strip():
            raise ValueError(f"{self.name}: chosen must be the chosen value's label (a string), got {self.chosen!r}")
        if not isinstance(self.alternatives, dict) or not self.alternatives:
            raise ValueError(f"{self.name}: alternatives must be a non-empty dict of label -> evidence dict or None")
        for label, evidence in self.alternatives.items():
            if not isinstance(label, str) or not label.strip():
                raise ValueError(f"{self.name}: alternative labels must be strings, got {label!r}")
            if label == self.chosen:
                raise ValueError(f"{self.name}: the chosen value {label!r} is not an alternative to itself")
            if evidence is not None and not isinstance(evidence, dict):
                raise TypeError(f"{self.name} = {label}: the evidence must be a dict of the criterion's arguments or "
                                f"None (undefined), got {type(evidence).__name__} (a verdict is computed, never given)")
        if not isinstance(self.note, str):
            raise TypeError(f"{self.name}: note must be a string")


def judge_setting(rule, verdict: str, setting: Setting) -> dict:
    """Decide every alternative of ``setting`` with ``rule`` and summarise against ``verdict`` (the chosen one's).

    Returns the record's entry: ``setting``, ``chosen``, ``verdict`` (the chosen value's), ``note``,
    ``alternatives`` as ``[label, verdict or None]`` pairs in the declared
    order, and ``summary``: ``"holds"``, ``"flips to X at V"``, ``"undefined
    at V"``, or flips and undefined values joined by ``"; "``.
    """
    if not isinstance(setting, Setting):
        raise TypeError(f"sensitivity takes Setting objects, got {type(setting).__name__}")
    pairs = [[label, None if ev is None else rule(**ev)] for label, ev in setting.alternatives.items()]
    flips: dict[str, list[str]] = {}
    for label, v in pairs:
        if v is not None and v != verdict:
            flips.setdefault(v, []).append(label)
    undefined = [label for label, v in pairs if v is None]
    parts = [f"flips to {v} at {', '.join(labels)}" for v, labels in flips.items()]
    if undefined:
        parts.append(f"undefined at {', '.join(undefined)}")
    summary = "; ".join(parts) if flips else "; ".join(["holds"] + parts)
    return {"setting": setting.name, "chosen": setting.chosen, "verdict": verdict, "alternatives": pairs,
            "summary": summary, "note": setting.note}


def flips_phrase(entries) -> str:
    """The flips of a record's sensitivity, for the verdict cell: ``"flips to reproduced at max steering 45°"``."""
    phrases = []
    for e in entries or ():
        by: dict[str, list[str]] = {}
        for label, v in e["alternatives"]:
            if v is not None and v != e["verdict"]:
                by.setdefault(v, []).append(label)
        phrases += [f"flips to {v} at {e['setting']} {', '.join(labels)}" for v, labels in by.items()]
    return "; ".join(phrases)


def sensitivity_lines(entries) -> list[str]:
    """The printed lines of a record's sensitivity (one per setting), as nbval compares them."""
    return [f"  sensitivity: {e['setting']} (chosen {e['chosen']}; "
            + ", ".join(f"{label}: {v or 'undefined'}" for label, v in e["alternatives"])
            + f"): {e['summary']}" + (f" [{e['note']}]" if e.get("note") else "") for e in entries or ()]


def sensitivity_cell(entries, fixed: str | None = None) -> str:
    """The ``sensitivity`` column of REPRODUCTION.md; a record without any says so, or why nothing is varied."""
    if fixed:
        return f"not varied: {fixed}"
    if not entries:
        return "none declared"
    return "; ".join(f"{e['setting']} (chosen {e['chosen']}; tried {', '.join(label for label, _ in e['alternatives'])}): "
                     f"{e['summary']}" for e in entries)
