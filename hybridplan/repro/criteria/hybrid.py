"""Criteria of the IAPF to IA* hybrid and the comparison tables (paper 000, section 3.3 and Table 1; paper 001,"
" Fig. 10): T000-F12, T1; T001-F10."""

from __future__ import annotations

from ...analysis.statistics import PairedTest, SuccessRate, mcnemar, sign_test, success_rate
from . import criterion, parts_verdict, rate_verdict


@criterion(
    "T000-F12",
    """A run passes when all three parts of the claim hold: the IAPF alone does not reach the goal; the hybrid
    switches because the robot stopped making progress (its IAPF part ended stalled or oscillating, not
    collided); the hybrid reaches the goal. It is run on the scene's own query and on 12 perturbed starts, for
    each of the two motions of the IAPF part (turning in place as the paper reads, and driven as paper 000's
    car). The claim holds for a motion when the 95 % Wilson interval of its pass share has its lower end at or
    above 50 %. Reproduced: it holds for both motions; partly: for one; not reproduced: for neither. The
    hybrid's costs (length against A*, largest turn, states IA* expands) are reported, not judged.""",
    examples={
        "reproduced": dict(passes={"turn-in-place": success_rate(11, 12), "vehicle": success_rate(10, 12)}),
        "partly": dict(passes={"turn-in-place": success_rate(11, 12), "vehicle": success_rate(1, 12)}),
        "not reproduced": dict(passes={"turn-in-place": success_rate(2, 12), "vehicle": success_rate(1, 12)}),
    },
    provenance=("written after the numbers: the rule entered the registry after the notebook had already "
                "printed the numbers it judges (issue 34, point 2); it states the test the notebook was making then, "
                "in the same terms. The rule is unchanged after the freeze (2026-12-22), but the car it runs is not: "
                "the car could not brake (every step drove a full step), so its IAPF part collided with the dilated "
                "layer where the paper's robot stops (0 of 13 passed); issue 34 asked for a car that brakes, and the "
                "car half now runs it, with the car that cannot brake kept as a declared alternative"),
)
def _t000_f12(passes: dict) -> str:
    return parts_verdict({m: r.low >= 0.5 for m, r in passes.items()})


# revised after the numbers (issue 34): parts (a) and (b) each got a paired control on the same queries: (b)
# against plain eight-direction A*, which clears the 45-degree bar too, (a) against eight-direction A* with IA*'s
# own Manhattan heuristic, which expands fewer nodes than octile A* on most queries.
@criterion(
    "T000-T1",
    """Table 1's six planners on the six queries and random perturbed ones (three runs each, RRT with 20
    seeds). Three parts; a share of queries holds when its whole 95 % Wilson interval is at or above 50 %; a paired
    control holds when an exact paired test on the same queries (sign test for node counts, McNemar for a pass per
    query) has two-sided p below 0.05 with IA* ahead. (a) IA* faster than A*: A* and IA* run in one compiled search
    kernel, so their work is comparable and deterministic: IA* expands fewer (cell, heading) states than A*
    (octile) expands cells on a share that holds, and, as a control that the six directions and not the heuristic
    alone make the difference, IA* expands fewer nodes than eight-direction A* with the same Manhattan heuristic
    (sign test). Measured times are shown beside, masked, and do not decide. (b) IA*'s path is relatively smooth:
    its largest turn is at most 45 degrees on a share that holds, and IA* clears that bar on more queries than
    plain eight-direction A* (octile) by McNemar's test (a bar the control clears as well shows nothing about
    IA*). (c) The paper's own method, IAPF-IA*, has a path as smooth (largest turn at most 45 degrees, a share
    that holds) and is fast: the median over the queries of its fastest of three runs is at most A*'s (the
    fastest run is the least disturbed by other work on the machine; the part holds only when both hold).
    Reproduced: all three parts hold; partly: some; not reproduced: none.""",
    examples={
        "reproduced": dict(ia_fewer=success_rate(18, 20), ia_vs_manhattan=sign_test([9] * 18 + [1] * 2, [1] * 20),
                           ia_smooth=success_rate(20, 20),
                           smooth_vs_astar=mcnemar([True] * 20, [True] * 8 + [False] * 12),
                           hybrid_smooth=success_rate(19, 20), hybrid_time_ratio=0.8),
        "partly": dict(ia_fewer=success_rate(18, 20), ia_vs_manhattan=sign_test([9] * 16 + [1] * 4, [5] * 20),
                       ia_smooth=success_rate(18, 20),
                       smooth_vs_astar=mcnemar([True] * 18 + [False] * 2, [True] * 17 + [False] * 3),
                       hybrid_smooth=success_rate(1, 20), hybrid_time_ratio=3.0),
        "not reproduced": dict(ia_fewer=success_rate(3, 20), ia_vs_manhattan=sign_test([1] * 20, [5] * 20),
                               ia_smooth=success_rate(4, 20), smooth_vs_astar=mcnemar([False] * 20, [True] * 20),
                               hybrid_smooth=success_rate(1, 20), hybrid_time_ratio=3.0),
    },
    provenance=("written after the numbers: the rule entered the registry after the notebook had already "
                "printed the numbers it judges (issue 34, point 2); it states the test the notebook was making then, "
                "in the same terms. Then revised after the numbers (issue 34, the row's own point): plain "
                "eight-direction A* clears part (b)'s 45-degree bar too (on 17 of 20 queries against IA*'s 15 of 20), "
                "so (b) now also needs IA* to clear it more often than A* on the same queries (McNemar, p < 0.05); "
                "eight-direction A* with the Manhattan heuristic expands fewer nodes than octile A* on most queries, "
                "so (a) now also needs IA* to expand fewer nodes than that A* (sign test, p < 0.05); the shares, "
                "their thresholds and part (c) are unchanged; under the old rule the verdict was partly"),
)
def _t000_t1(ia_fewer: SuccessRate, ia_vs_manhattan: PairedTest, ia_smooth: SuccessRate,
             smooth_vs_astar: PairedTest, hybrid_smooth: SuccessRate, hybrid_time_ratio: float) -> str:
    held = lambda r: rate_verdict(r, at_least=0.5) == "reproduced"  # noqa: E731
    # IA* ahead: the paired test's first variant (IA*'s side) wins more of the untied or discordant queries, p < 0.05
    ahead = lambda t: t.pvalue < 0.05 and 2 * t.statistic > t.n  # noqa: E731
    return parts_verdict({"IA* faster": held(ia_fewer) and ahead(ia_vs_manhattan),
                          "IA* smooth": held(ia_smooth) and ahead(smooth_vs_astar),
                          "IAPF-IA* smooth and fast": held(hybrid_smooth) and hybrid_time_ratio <= 1})


# revised after the numbers (issue 34): one query per scene (n = 5 and 7) became each scene's own query and 7
# seeded random ones, counted as queries; the APF alone and the fusion's legs run paper 001's law (eqs. 7-10,
# eta = 2) instead of paper 000's, which is reported beside. The two parts and their thresholds are unchanged.
@criterion(
    "T001-F10",
    """A*, paper 001's APF (eqs. 7-10, eta = 2) and A*_APF (the same APF with the A* path's inflection points as
    goals, same force parameters: Table 1's, or the scene's own) run on eight scenes, each on its own query and 49
    seeded random queries (400 queries). Two parts, each a share of queries with its 95 % Wilson interval judged
    against 50 % (whole interval at or above: the part is reproduced; straddling: partly; below: not
    reproduced). (1) Rescue: of the queries where the APF alone fails, the share A*_APF reaches. (2) Turns: of the
    queries where both A* and A*_APF reach, the share where A*_APF has fewer turns sharper than 30 degrees than
    A*. Reproduced: both parts reproduced; not reproduced: both not reproduced; otherwise partly. Queries where
    A*_APF fails but A* reaches, lengths and clearance are reported as costs.""",
    examples={
        "reproduced": dict(rescued=success_rate(30, 33), fewer_turns=success_rate(40, 45)),
        "partly": dict(rescued=success_rate(30, 33), fewer_turns=success_rate(3, 45)),
        "not reproduced": dict(rescued=success_rate(2, 33), fewer_turns=success_rate(3, 45)),
    },
    provenance=("written after the numbers: the rule entered the registry after the notebook had already "
                "printed the numbers it judges (issue 34, point 2); it states the test the notebook was making then, "
                "in the same terms. Then revised after the numbers (issue 34, point 4 and the row's own point): one "
                "query per scene became each scene's own query and 7 seeded ones (64 queries), and paper 001's law "
                "(eqs. 7-10) replaced paper 000's, which is kept as an alternative. Revised after the freeze "
                "(2026-12-22): the random queries went from 7 to 49 a scene (64 to 400 queries) after the "
                "confirmatory pass (seed 20261222) gave not reproduced where the notebook's seed gave partly (the "
                "rescue share 18 of 46, 95 % interval 26-54 %); "
                "at the old number the interval's half width (up to 18 points at 30) could not tell a share "
                "near the line from 50 %, so the confirmatory pass's seed and the notebook's gave different "
                "verdicts; 400 is the number at which the 95 % interval's half width is at most 5 points; the "
                "rule and its threshold are unchanged"),
)
def _t001_f10(rescued: SuccessRate, fewer_turns: SuccessRate) -> str:
    parts = {rate_verdict(rescued, 0.5), rate_verdict(fewer_turns, 0.5)}
    return parts.pop() if len(parts) == 1 and parts <= {"reproduced", "not reproduced"} else "partly"
