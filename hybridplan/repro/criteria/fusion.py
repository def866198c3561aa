"""Criteria of the A*-APF fusion (paper 001, section 3): T001-E12, F7, F9.

Paper 001, eqs. 12-13 (A* whose evaluation adds the potential P(n)), Fig. 7a
(the global path's inflection points as the APF's virtual goals) and Figs. 7b
and 9 with Table 3 (moving obstacles).
"""

from __future__ import annotations

from ...analysis.statistics import SuccessRate, success_rate
from . import criterion, rate_verdict


@criterion(
    "T001-E12",
    """Plain A* and the A*_APF search (k_att = 0, k_rep = 5 per square cell) plan the same query on the same
    dilated grid, on four scenes treated as rooms (border: wall, so the map's edge is an obstacle and no path buys
    clearance by running along it): each scene's own query and 15 seeded random queries per scene. A run is
    'further' when the path's mean clearance to the real obstacles (walls included, sampled along the path) is
    higher than A*'s on that query and its smallest clearance is not lower. Reproduced: the share of 'further'
    queries for P in f, as the paper writes it, has a 95 % Wilson interval whose lower end is at least 50 %;
    partly: that interval straddles 50 %, or only the variant with P as a cost of each cell reaches it;
    not reproduced: neither variant does.""",
    examples={
        "reproduced": dict(further_f=success_rate(50, 64), further_cost=success_rate(60, 64)),
        "partly": dict(further_f=success_rate(20, 64), further_cost=success_rate(60, 64)),
        "not reproduced": dict(further_f=success_rate(10, 64), further_cost=success_rate(12, 64)),
    },
    provenance=("written after the numbers: the rule entered the registry after the notebook had already "
                "printed the numbers it judges (issue 34, point 2); it states the test the notebook was making then, "
                "in the same terms"),
)
def _t001_e12(further_f: SuccessRate, further_cost: SuccessRate) -> str:
    as_written = rate_verdict(further_f, 0.5)
    if as_written == "reproduced":
        return "reproduced"
    if as_written == "partly" or rate_verdict(further_cost, 0.5) == "reproduced":
        return "partly"
    return "not reproduced"


# revised after the numbers (issue 34): the runs are now paper 001's own law (eqs. 7-10, eta = 2 as eq. 7 prints
# it) for the APF alone and for the fusion's legs; paper 000's law, which the row ran before, is reported beside it
# and as an alternative. The rule is unchanged. eta = 2 was fixed from the equation after both eta = 2 (19 of 30)
# and Tables 2-3's 0.5 (30 of 30) had been run; the notebook prints both.
@criterion(
    "T001-F7",
    """With Table 1's parameters (m = 15, k = 50, influence distance 2.5, step 0.2) and paper 001's own force law
    (eqs. 7-10: the repulsion scaled by the distance to the current goal, with eq. 7's power eta = 2) on the U-trap
    treated as a room, that APF alone and the fusion (the global A* path's inflection points as the APF's goals in
    turn, each reached within the influence distance) run the scene's own query (on the trap's symmetry axis) and
    150 seeded off-axis queries, each a start in front of the U's opening and a goal behind it. A trapped query is
    one where the APF alone does not reach the goal. Reproduced: on the own query the APF alone is trapped and the
    fusion reaches the goal, and among the trapped perturbed queries the share the fusion reaches has a 95 % Wilson
    interval whose lower end is at least 50 %; partly: only one of the two holds; not reproduced: neither.""",
    examples={
        "reproduced": dict(own_alone="stalled", own_fusion="reached", trapped_reached=success_rate(25, 27)),
        "partly": dict(own_alone="stalled", own_fusion="reached", trapped_reached=success_rate(8, 27)),
        "not reproduced": dict(own_alone="reached", own_fusion="reached", trapped_reached=success_rate(3, 27)),
    },
    provenance=("written after the numbers: the rule entered the registry after the notebook had already "
                "printed the numbers it judges (issue 34, point 2); it states the test the notebook was making then, "
                "in the same terms. Then revised after the numbers (issue 34, point 4): the runs became paper 001's "
                "own law (eqs. 7-10, eta = 2 as eq. 7 prints it) instead of paper 000's, which is kept as an "
                "alternative; the rule is unchanged; eta = 2 was fixed from the equation after both eta = 2 and "
                "Tables 2-3's 0.5 had been run (the notebook prints both). Revised after the freeze (2026-12-22): "
                "the off-axis queries went from 30 to 150 after the confirmatory pass (seed 20261222) gave partly "
                "where the notebook's seed and four others gave reproduced (21-22 of 30); "
                "at the old number the interval's half width (up to 18 points at 30) could not tell a share "
                "near the line from 50 %, so the confirmatory pass's seed and the notebook's gave different "
                "verdicts; 150 (each query runs two potential fields of up to 5000 steps) is the number at "
                "which the 95 % interval's half width is at most 8 points; the rule and its threshold are "
                "unchanged"),
)
def _t001_f7(own_alone: str, own_fusion: str, trapped_reached: SuccessRate) -> str:
    own = own_alone != "reached" and own_fusion == "reached"
    perturbed = rate_verdict(trapped_reached, 0.5) == "reproduced"
    if own and perturbed:
        return "reproduced"
    return "partly" if own or perturbed else "not reproduced"


# revised after the numbers (issue 34): the row used to count "keeps near" over the runs that reached only (17 of
# 23) and judged avoiding alone, which gave "reproduced"; the claim is one conjunction per run, counted over all
# runs (17 of 31 on the earlier runs), and the paper's "smooth path, without polygonal path" is now judged
# against the global A* path's turning per metre. Chosen law: paper 001's with Table 3's eta = 0.5 and virtual
# point gravity 0.5, the one reading that uses every number of Table 3 (its numbers were seen before the choice).
@criterion(
    "T001-F9",
    """On the 12 m room of Table 3 (17 static squares, 7 moving discs, goal (10, 10), border: wall) the fusion runs
    with Table 3's numbers (repulsion 0.75, gravity 1.5, virtual point gravity 0.5 towards the inflection points,
    influence 2 m, eta = 0.5 in paper 001's law, step 0.1) and the discs' clocks shifted by 30 seeded random phases
    (plus the file's own phases). A run passes when it reaches the goal, the robot's body (radius 0.2 m) never
    overlaps a disc (the body-edge to disc-edge distance, checked four times per step, stays above 0) and no point
    of it is more than 1 m (half the influence distance) from the global A* path: one conjunction per run, counted
    over all runs. A run is smooth when it reaches with a turning per metre (the mean curvature) no larger than the
    global A* path's, the polygonal path the paper says the fusion avoids. Control: the same robot blind to the
    discs, checked against where they really were, must overlap one in at least a fifth of the instances, or the
    discs were never in the way. Reproduced: the pass share and the smooth share both have 95 % Wilson intervals
    with lower ends of at least 50 %, and the control holds; not reproduced: the pass share's interval lies below
    50 %; partly otherwise.""",
    examples={
        "reproduced": dict(passes=success_rate(28, 31), smooth=success_rate(27, 31), blind_overlapped=success_rate(19, 31)),
        "partly": dict(passes=success_rate(28, 31), smooth=success_rate(1, 31), blind_overlapped=success_rate(19, 31)),
        "not reproduced": dict(passes=success_rate(4, 31), smooth=success_rate(27, 31),
                               blind_overlapped=success_rate(19, 31)),
    },
    provenance=("revised after the numbers: (issue 34, point 1 and the row's own point) the row used to count "
                "'keeps near' over the runs that reached only and judged avoiding alone (reproduced); now one "
                "conjunction per run over all runs, smoothness judged against the global A* path's turning per "
                "metre, and Table 3 read whole (paper 001's law with eta = 0.5 and virtual point gravity 0.5), a "
                "reading chosen after its numbers had been seen"),
)
def _t001_f9(passes: SuccessRate, smooth: SuccessRate, blind_overlapped: SuccessRate) -> str:
    held = rate_verdict(passes, 0.5)
    if held == "not reproduced":
        return "not reproduced"
    if held == "reproduced" and rate_verdict(smooth, 0.5) == "reproduced" and blind_overlapped.rate >= 0.2:
        return "reproduced"
    return "partly"
