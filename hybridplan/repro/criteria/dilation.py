"""Criteria of obstacle dilation (paper 000, section 2.1, Fig. 1): T000-F1."""

from __future__ import annotations

from ...analysis.statistics import SuccessRate, success_rate
from . import criterion, parts_verdict


@criterion(
    "T000-F1",
    """A* (8 directions, octile) runs on the real map and on the map dilated by the scene's dilation radius, on random
    free queries of the dilated map (seeded; the scene's own query is the figure). Clearance: on every query that
    reaches the goal on the dilated map, the path keeps at least the robot radius from every real obstacle (a rule,
    so every run must hold).
    Fewer nodes: the share of queries where A* expands fewer nodes on the dilated map than on the real one has a
    95 % interval whose lower end is at least 50 %. Reproduced: both hold; partly: one holds; not reproduced:
    neither.""",
    examples={
        "reproduced": dict(clearance=success_rate(300, 300), fewer_nodes=success_rate(250, 300)),
        "partly": dict(clearance=success_rate(300, 300), fewer_nodes=success_rate(34, 300)),
        "not reproduced": dict(clearance=success_rate(290, 300), fewer_nodes=success_rate(34, 300)),
    },
    provenance=("written after the numbers: the rule entered the registry after the notebook had already "
                "printed the numbers it judges (issue 34, point 2); it states the test the notebook was making then, "
                "in the same terms"),
)
def _t000_f1(clearance: SuccessRate, fewer_nodes: SuccessRate) -> str:
    return parts_verdict({"clearance": clearance.trials > 0 and clearance.successes == clearance.trials,
                          "fewer nodes": fewer_nodes.low >= 0.5})
