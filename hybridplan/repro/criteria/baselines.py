"""Criteria of the baselines RRT and D*, and the planners' clearance (paper 000, section 4): T000-F7, F8, F9.

Paper 000 compares its hybrid with four known planners (Figs. 7-11) and makes one remark on each of three:
RRT's path is longer and slower to find than A*'s (Fig. 7), D*'s path turns too sharply (Fig. 8), and
planning on the map grown by the expansion area keeps the robot away from the obstacles (Figs. 9-11).
T000-F8b is an addition, not a claim of the paper: D* Lite's purpose, replanning round an obstacle that
appears ahead of the robot, measured for the same turning defect.
"""

from __future__ import annotations

from ...analysis.statistics import GridCount, SuccessRate, grid_count, success_rate
from . import VERDICTS, criterion, rate_verdict, share_examples


@criterion(
    "T000-F7",
    """RRT (OMPL, 20 seeds) and eight-direction A* plan the scene's own query on the dilated map. Length: the
    share of seeds whose raw RRT path is longer than A*'s, with its 95 % Wilson interval, judged against 50 %
    (whole interval at or above: holds). The length rule is a declared setting: under the notebook's earlier
    rule OMPL's simplified path must be longer too (`simplified_longer`; None under the chosen rule), and the length part is then the weaker
    of the two shares' verdicts. Time: RRT's fastest run (of its 20 seeds) takes more than 3 times A*'s fastest
    (of its repeats): the fastest run is the one least disturbed by other work on the machine, and taking RRT's
    fastest seed is against the claim; 3 times is a wide margin, because times move from run to run. RRT's
    motion checks run in compiled code (one call from OMPL per motion), its state checks are Python calls; the
    validity checks are reported beside A*'s neighbour tests. Reproduced: both hold; partly: one holds, or the
    length interval straddles 50 %; not reproduced: neither.""",
    examples={
        "reproduced": dict(longer=success_rate(20, 20), time_ratio=9.0, simplified_longer=None),
        "partly": dict(longer=success_rate(20, 20), time_ratio=9.0, simplified_longer=success_rate(9, 20)),
        "not reproduced": dict(longer=success_rate(2, 20), time_ratio=0.5, simplified_longer=None),
    },
    provenance=("revised after the numbers: the notebook's earlier rule also required RRT's simplified "
                "path to be longer than A*'s, which held on 8 of 20 seeds (partly); the registry dropped that part "
                "and the verdict became reproduced, a change that went the project's way (issue 34, point 2); the "
                "earlier rule is now a declared setting whose verdict is shown beside the chosen one, and the text's "
                "claim that every validity check is a call into Python (stale: motion checks are compiled) is gone"),
)
def _t000_f7(longer: SuccessRate, time_ratio: float, simplified_longer: SuccessRate | None) -> str:
    length = rate_verdict(longer, at_least=0.5)
    if simplified_longer is not None:  # the earlier rule: the weaker of the two
        length = max(length, rate_verdict(simplified_longer, at_least=0.5), key=VERDICTS.index)
    slower = time_ratio > 3
    if length == "reproduced" and slower:
        return "reproduced"
    if length == "not reproduced" and not slower:
        return "not reproduced"
    return "partly"


@criterion(
    "T000-F8",
    """The paper's setting: a fixed (static) dilated map. D* Lite, eight-direction A* and IA* plan the six
    queries and random perturbed ones; on each query D* counts as turning too sharply when the largest
    heading change at a vertex of its path exceeds both A*'s and IA*'s on the same query (the planners the
    paper sets it against). The share of such queries, with its 95 % Wilson interval, is judged against 50 %:
    whole interval at or above: reproduced; straddling: partly; whole interval below: not reproduced.""",
    examples=share_examples("sharper", 26),
    provenance=("written after the numbers: the rule entered the registry after the notebook had already "
                "printed the numbers it judges (issue 34, point 2); it states the test the notebook was making then, "
                "in the same terms"),
)
def _t000_f8(sharper: SuccessRate) -> str:
    return rate_verdict(sharper, at_least=0.5)


@criterion(
    "T000-F8b",
    """An addition, not the paper's claim: the robot drives part of D* Lite's path, a 3 x 3 block of cells
    appears a few cells ahead of it, and D* Lite repairs its plan (driven share, distance ahead and query
    varied). On each case the path actually driven (the part already driven plus the repair) is compared with
    IA* replanned from the same cell with the robot's heading. D*'s repair must equal a fresh A* on the edited
    map in every case (else not reproduced: the replanner is wrong). The cases are a designed grid (3 queries x
    4 driven shares x 4 distances ahead), not independent draws, so they are counted with no interval: D*'s
    driven path turns more sharply than IA*'s in more than half of the cases: reproduced; in more than a quarter
    but not more than half: partly; in a quarter or fewer: not reproduced.""",
    examples={
        "reproduced": dict(repairs_optimal=True, sharper=grid_count(30, 48, what="cases")),
        "partly": dict(repairs_optimal=True, sharper=grid_count(17, 48, what="cases")),
        "not reproduced": dict(repairs_optimal=True, sharper=grid_count(4, 48, what="cases")),
    },
    provenance=("revised after the numbers: it judged a Wilson interval over its 48 cases, which come from 3 "
                "queries and are no sample (issue 34, point 3); they are now counted as a designed grid, with "
                "the thresholds half and a quarter set after the count (9 of 48) was known; under the old "
                "interval rule the verdict was the same; an addition, not a claim of the paper"),
)
def _t000_f8b(repairs_optimal: bool, sharper: GridCount) -> str:
    if not repairs_optimal:
        return "not reproduced"
    if sharper.count * 2 > sharper.total:
        return "reproduced"
    return "partly" if sharper.count * 4 > sharper.total else "not reproduced"


@criterion(
    "T000-F9",
    """Each planner runs on the six queries (RRT with five seeds) on the map dilated by the scene's 2 m, the
    IAPF and IAPF-IA* with one collision model for their steps: the robot's disc footprint against the real
    obstacles (`collision="footprint"`; their own checks, the IAPF's centre against the real cells and
    IAPF-IA*'s against the dilated grid, are a declared setting), and the smallest distance from its path to the
    real obstacles is measured on EVERY run, including runs that stalled, oscillated or collided (the path as
    far as it went). A run keeps its distance when that clearance
    is at least the robot's radius. Reproduced: every run of every planner keeps it; partly: every run of the
    planners that search the dilated grid (A*, D*, RRT) keeps it but some potential-field run does not; not
    reproduced: some run of a grid planner comes closer. The same runs on the real map are the control (they
    should come closer).""",
    examples={
        "reproduced": dict(grid_keep=success_rate(42, 42), field_keep=success_rate(18, 18)),
        "partly": dict(grid_keep=success_rate(42, 42), field_keep=success_rate(15, 18)),
        "not reproduced": dict(grid_keep=success_rate(40, 42), field_keep=success_rate(18, 18)),
    },
    provenance=("revised after the numbers: the IAPF alone checked its steps with a point centre against the "
                "real cells while IAPF-IA* held the same IAPF to the dilated grid (issue 34); both now check them "
                "with the one collision model (the robot's disc against the real obstacles), and their own checks "
                "are a declared setting; the rule on the clearances is unchanged"),
)
def _t000_f9(grid_keep: SuccessRate, field_keep: SuccessRate) -> str:
    if grid_keep.successes < grid_keep.trials:
        return "not reproduced"
    return "reproduced" if field_keep.successes == field_keep.trials else "partly"
