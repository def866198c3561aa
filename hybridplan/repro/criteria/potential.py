"""Criteria of the artificial potential field targets: the classic APF's traps and the improved APF.

Paper 000, section 2.2 and 3.1 (eqs. 2-9); paper 001, section 2.2 (Figs. 4-5).
"""

from __future__ import annotations

from ...analysis.statistics import SuccessRate, success_rate
from . import criterion, parts_verdict


@criterion(
    "T000-F2",
    """On the scene's own query (robot, obstacle and goal on one line) the classic APF must end `stalled`
    with |F| below 0.1 of the attraction at its last position. Because that start lies exactly on the symmetry
    axis, starts moved off the axis are run too. Reproduced: the on-axis run stalls at a balance point and at
    least one off-axis start stalls as well (the trap is a basin, not a knife edge); partly: only the on-axis
    run stalls; not reproduced: the on-axis run does not stall at a balance point.""",
    examples={
        "reproduced": dict(outcome="stalled", force_ratio=0.05, off_axis=success_rate(3, 6)),
        "partly": dict(outcome="stalled", force_ratio=0.05, off_axis=success_rate(0, 6)),
        "not reproduced": dict(outcome="reached", force_ratio=0.0, off_axis=success_rate(3, 6)),
    },
)
def _t000_f2(outcome: str, force_ratio: float, off_axis: SuccessRate) -> str:
    if not (outcome == "stalled" and force_ratio < 0.1):
        return "not reproduced"
    return "reproduced" if off_axis.successes > 0 else "partly"


@criterion(
    "T000-F4",
    """The heading change is measured on the path the robot drives (a turn in place and the move after it are
    one corner), for each steering limit theta1, over the scene's query and perturbed ones. Clip: a theta1
    passes when on every run the largest driven corner is at most theta1. Purpose: the share of runs that reach
    the goal with a path paper 000's car can drive has a 95 % interval whose lower end is at least 50 % for some
    theta1. Reproduced: the clip passes for every theta1 and the purpose holds; partly: the clip passes for
    some theta1, or the purpose holds; not reproduced: neither.""",
    examples={
        "reproduced": dict(clip={10: success_rate(13, 13), 30: success_rate(13, 13)},
                           purpose={10: success_rate(13, 13), 30: success_rate(12, 13)}),
        "partly": dict(clip={10: success_rate(5, 13), 30: success_rate(13, 13)},
                       purpose={10: success_rate(0, 13), 30: success_rate(1, 13)}),
        "not reproduced": dict(clip={10: success_rate(0, 13), 30: success_rate(0, 13)},
                               purpose={10: success_rate(0, 13), 30: success_rate(0, 13)}),
    },
)
def _t000_f4(clip: dict, purpose: dict) -> str:
    every = [r.successes == r.trials for r in clip.values()]
    purpose_ok = any(r.low >= 0.5 for r in purpose.values())
    if all(every) and purpose_ok:
        return "reproduced"
    return "partly" if any(every) or purpose_ok else "not reproduced"
