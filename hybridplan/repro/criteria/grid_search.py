"""Criteria of A*'s directions and heuristics (paper 001, section 2.1, eqs. 1-2, Fig. 2): T001-F2, E2."""

from __future__ import annotations

from ...analysis.statistics import SuccessRate, success_rate
from . import criterion, rate_verdict, share_examples


@criterion(
    "T001-F2",
    """Eight-direction A* with the paper's Euclidean heuristic runs on random free queries (seeded) of the dilated
    patrol map. A turning point (a vertex where the heading changes; the cells inside a straight run are not turning
    points and never count) is redundant when the straight segment between the vertices before and after it crosses
    free cells only, so it can be deleted without a collision (and the path gets shorter). The claim holds on a query
    when the path has at least two turning points and at least one of them is redundant. Verdict by the share of
    queries where it holds: its 95 % interval at or above 50 %: reproduced; straddling 50 %: partly; below:
    not reproduced.""",
    examples=share_examples("holds", 200),
    provenance=("written after the numbers: the rule entered the registry after the notebook had already "
                "printed the numbers it judges (issue 34, point 2); it states the test the notebook was making then, "
                "in the same terms"),
)
def _t001_f2(holds: SuccessRate) -> str:
    return rate_verdict(holds, at_least=0.5)


@criterion(
    "T001-E2",
    """h = gamma * Euclidean distance (eq. 2), eight directions, on random free queries (seeded) of the dilated patrol
    map, for gamma = 1 and the largest gamma of the sweep. Per query, fewer nodes: A* expands fewer nodes at the
    large gamma than at gamma = 1; cost: the path is longer than gamma = 1's (by more than 1e-9 m). The trade is
    shown when the fewer-nodes share has a 95 % interval at or above 50 % and the cost share is above zero (some
    paths pay with length; if none did, gamma would be a free win, not a trade). Reproduced: both; partly: fewer
    nodes on a share whose interval straddles 50 %, or fewer nodes without any cost; not reproduced: the fewer-nodes
    share's interval lies below 50 %.""",
    examples={
        "reproduced": dict(fewer_nodes=success_rate(190, 200), longer=success_rate(120, 200)),
        "partly": dict(fewer_nodes=success_rate(190, 200), longer=success_rate(0, 200)),
        "not reproduced": dict(fewer_nodes=success_rate(20, 200), longer=success_rate(120, 200)),
    },
    provenance=("written after the numbers: the rule entered the registry after the notebook had already "
                "printed the numbers it judges (issue 34, point 2); it states the test the notebook was making then, "
                "in the same terms"),
)
def _t001_e2(fewer_nodes: SuccessRate, longer: SuccessRate) -> str:
    nodes = rate_verdict(fewer_nodes, at_least=0.5)
    if nodes == "reproduced":
        return "reproduced" if longer.successes > 0 else "partly"
    return nodes
