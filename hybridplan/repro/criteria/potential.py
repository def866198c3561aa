"""Criteria of the artificial potential field targets: the classic APF's traps and the improved APF.

Paper 000, section 2.2 and 3.1 (eqs. 2-9, Figs. 2-6); paper 001, section 2.2 (Figs. 4-5).  The measures
behind the evidence are in :mod:`hybridplan.repro.apf_traps`.
"""

from __future__ import annotations

from ...analysis.statistics import GridCount, SuccessRate, grid_count, success_rate
from . import criterion, parts_verdict, rate_verdict


def _holds(rate: SuccessRate, at_least: float = 0.5) -> bool:
    """The whole 95 % interval of the share at or above ``at_least``."""
    return rate_verdict(rate, at_least) == "reproduced"


def _grid_holds(grid: GridCount, at_least: float = 0.5) -> bool:
    """At least ``at_least`` of a designed grid's settings show it (a count, no interval)."""
    return grid.total > 0 and grid.count >= at_least * grid.total


@criterion(
    "T000-F2",
    """On the scene's own query (robot, obstacle and goal on one line, y = 25, which is a symmetry axis of the
    rasterised disc) the classic APF must end `stalled` while its last window of positions brackets a zero of
    the resultant (the force's component towards the goal takes both signs there). Because that start lies on
    the symmetry axis, 30 seeded queries with the start and the goal each moved by up to 5 m along and 2 m
    across the line are run too; a run counts when it stops short (`stalled` or `oscillating`). Reproduced: the
    on-axis run stalls at a balance point and the off-axis share's 95 % interval lies at or above 50 % (the trap
    is a basin, not a knife edge); partly: the on-axis run stalls at a balance point but the off-axis share does
    not; not reproduced: the on-axis run does not.""",
    examples={
        "reproduced": dict(on_axis_stalled=True, balance=True, off_axis=success_rate(20, 24)),
        "partly": dict(on_axis_stalled=True, balance=True, off_axis=success_rate(5, 24)),
        "not reproduced": dict(on_axis_stalled=True, balance=False, off_axis=success_rate(20, 24)),
    },
    provenance=("written after the numbers: the rule entered the registry after the notebook had already "
                "printed the numbers it judges (issue 34, point 2); it states the test the notebook was making then, "
                "in the same terms; the off-axis queries were added because the scene's start lies on a symmetry axis"),
)
def _t000_f2(on_axis_stalled: bool, balance: bool, off_axis: SuccessRate) -> str:
    if not (on_axis_stalled and balance):
        return "not reproduced"
    return "reproduced" if _holds(off_axis) else "partly"


@criterion(
    "T001-F5a",
    """Robot, obstacle and goal on one line: a run counts when it ends `stalled`, its last window brackets a
    zero of the resultant, the force across the line is below 1e-9 of the attraction there (zero up to
    rounding) and the robot stays (its last window spans at most two steps). Runs: the scene's own query and 27
    collinear variants (obstacle radius 4, 6, 8 m; start x 4, 8, 14 m; goal x 62, 70, 76 m, all on y = 25).
    The variants are a designed grid, not a sample: they are counted (no interval) and the grid part holds when
    at least half of them count. Reproduced: the scene's query counts and the grid part holds; partly: only one
    of the two; not reproduced: neither. Off the line the claim is T000-F2's.""",
    examples={
        "reproduced": dict(scene=True, collinear=grid_count(27, 27, what="variants")),
        "partly": dict(scene=True, collinear=grid_count(5, 27, what="variants")),
        "not reproduced": dict(scene=False, collinear=grid_count(2, 27, what="variants")),
    },
    provenance=("revised after the numbers: first written after the notebook had printed the numbers it judges "
                "(issue 34, point 2), stating the test the notebook was making then; then (issue 34, point 3) the 27 "
                "collinear variants are a designed grid (mirror-symmetric variants of one geometry), so the Wilson interval over them is "
                "replaced by a count, and the grid part holds when at least half count (the old threshold, 50 %, "
                "without the interval); with 27 of 27 counting the verdict is unchanged"),
)
def _t001_f5a(scene: bool, collinear: GridCount) -> str:
    return parts_verdict({"scene": scene, "collinear variants": _grid_holds(collinear)})


@criterion(
    "T000-F3",
    """Two parts. U: a run is enclosed when it does not reach the goal and ends inside the U's outer box; the
    scene's own query must be enclosed and so must a share of 30 seeded queries (start moved by up to 5 x 7 m,
    goal by up to 7 x 12 m) whose 95 % interval lies at or above 50 %. Gap: walls with a gap of width 2, 3, 4 m
    (below the robot's 5 m diameter) and 6, 8 m (above it), centred at y = 15, 20, 25, 30, 35 m, start and goal
    on the gap's line; the narrow gaps must be passed on the real map and not on the dilated one, and the wide
    gaps passed on the dilated map (so that the dilation closes only what the robot cannot pass). The gaps are a
    designed grid (the five centres are translations of one geometry per width, not independent samples): each of
    the two is counted over its cells (no interval) and holds when at least half of them show it. Reproduced:
    both parts hold; partly: one; not reproduced: neither.""",
    examples={
        "reproduced": dict(u_scene=True, u_perturbed=success_rate(24, 28), gap_closed=grid_count(14, 15, what="gaps"),
                           gap_open=grid_count(9, 10, what="gaps")),
        "partly": dict(u_scene=True, u_perturbed=success_rate(24, 28), gap_closed=grid_count(14, 15, what="gaps"),
                       gap_open=grid_count(1, 10, what="gaps")),
        "not reproduced": dict(u_scene=False, u_perturbed=success_rate(24, 28), gap_closed=grid_count(3, 15, what="gaps"),
                               gap_open=grid_count(9, 10, what="gaps")),
    },
    provenance=("revised after the numbers: first written after the notebook had printed the numbers it judges "
                "(issue 34, point 2), stating the test the notebook was making then; the gap widths are the "
                "notebook's own, chosen around the robot's 5 m diameter; then (issue 34, point 3) the gaps' five centres are translations of one "
                "geometry (pseudo-replicates), so the gap part counts the designed grid (at least half of its "
                "cells, no interval) instead of a Wilson interval over them; with 15 of 15 and 10 of 10 the verdict "
                "is unchanged"),
)
def _t000_f3(u_scene: bool, u_perturbed: SuccessRate, gap_closed: GridCount, gap_open: GridCount) -> str:
    return parts_verdict({"U": u_scene and _holds(u_perturbed),
                          "gap": _grid_holds(gap_closed) and _grid_holds(gap_open)})


@criterion(
    "T000-F4a",
    """The mechanism. For each steering limit theta1 (5, 10, 20, 30, 45 deg), on the scene's query, the same
    start facing away from the goal, and seeded perturbed ones, the corners of normal driving are measured on
    the path the robot drives: the heading change between consecutive moves and from the start heading to the
    first move, leaving out the corners that contain a turn in place (the paper exempts turning on the spot). A
    theta1 passes when on every run the largest such corner is at most theta1. Reproduced: every theta1 passes;
    partly: some theta1 passes; not reproduced: none does.""",
    examples={
        "reproduced": dict(clip={10: success_rate(13, 13), 30: success_rate(13, 13)}),
        "partly": dict(clip={10: success_rate(5, 13), 30: success_rate(13, 13)}),
        "not reproduced": dict(clip={10: success_rate(0, 13), 30: success_rate(12, 13)}),
    },
    provenance=("revised after the numbers: split from T000-F4 (issue 34), whose clip counted a turn in place and "
                "the move after it as one corner and so failed on the in-place turns the paper itself allows; this "
                "part keeps only the corners of normal driving, and T000-F4's drivability part is T000-F4b"),
)
def _t000_f4a(clip: dict) -> str:
    every = [r.successes == r.trials for r in clip.values()]
    if not every:
        raise ValueError("T000-F4a needs at least one steering limit")
    return "reproduced" if all(every) else "partly" if any(every) else "not reproduced"


@criterion(
    "T000-F4b",
    """Drivable by paper 000's car. A steering limit can only make the path drivable when theta1 is below the
    car's own bend per step, step / R_min (13.8 deg at the 0.5 m step and R_min = 2.078 m); at or above it the
    limit allows bends the car cannot drive, so those theta1 test nothing here and are undefined. At the chosen
    theta1 (10 deg) the share of runs (the scene's query, its start facing away, seeded perturbed ones) that
    reach the goal with a path `feasible` for the car (curvature within 1/R_min, no turn in place, footprint
    clear), with its 95 % Wilson interval, is judged against 50 %: whole interval at or above: reproduced;
    straddling: partly; whole interval below: not reproduced.""",
    examples={
        "reproduced": dict(drivable=success_rate(13, 14)),
        "partly": dict(drivable=success_rate(6, 14)),
        "not reproduced": dict(drivable=success_rate(0, 14)),
    },
    provenance=("revised after the numbers: split from T000-F4 (issue 34), whose purpose part asked the same share "
                "to hold for some theta1 of 10-45 deg although at or above step / R_min (13.8 deg) no theta1 can make "
                "the path drivable; this part judges the limits below that value only, as a share with its interval"),
)
def _t000_f4b(drivable: SuccessRate) -> str:
    return rate_verdict(drivable, at_least=0.5)


@criterion(
    "T000-F5",
    """Scene: on the collinear scene's own query the classic APF stops short and the IAPF with the virtual
    target alone (no steering limit, no distance factor) reaches the goal. Perturbed: 30 seeded queries drawn as
    T000-F2's are (start and goal moved by up to 5 m along and 2 m across the line); over the queries on which
    the classic APF does not reach the goal (each query one instance), the share the virtual target placed at
    the planner's default distance (2 rho0 = 10 m) leads to the goal must have a 95 % interval at or above
    50 %; the other distances (2, 5, 20 m) are alternatives of that setting, judged alike. Reproduced: both
    hold; partly: one; not reproduced: neither.""",
    examples={
        "reproduced": dict(scene=True, escapes=success_rate(22, 24)),
        "partly": dict(scene=True, escapes=success_rate(9, 24)),
        "not reproduced": dict(scene=False, escapes=success_rate(2, 24)),
    },
    provenance=("revised after the numbers: it counted (query, distance) pairs, 93 of 100, which are not "
                "independent instances (issue 34, point 3); it now counts trapped queries, at the planner's default "
                "virtual distance, with the other distances as a declared setting; its queries are drawn from the "
                "notebook's seed, no longer T000-F2's own"),
)
def _t000_f5(scene: bool, escapes: SuccessRate) -> str:
    return parts_verdict({"scene": scene, "perturbed": _holds(escapes)})


@criterion(
    "T000-E8",
    """On 18 goals before the obstacle of goal-near-obstacle.yaml (1.5 to 6 m from its face, at y = 21, 25,
    29), count the goals each setting reaches. The distance factor gets its m_d x theta grid (6 x 3 = 18
    settings, k_rep = 400, rho0 = 8); the classic APF, as control, gets the same budget: rho0 = 8 / (1 + m_d)
    for the same six m_d (the reach the factor gives an obstacle ahead) times k_rep = 100, 200, 400. Since
    1/(k_d rho) - 1/rho0 = (1/k_d)(1/rho - k_d/rho0), the factor is close to that rescaling. Reproduced: the
    factor's best setting reaches more goals than the best retuned classic APF (some effect remains beyond
    the rescaling); partly: the paper's m_d = 0.6 (theta = pi/2) reaches more goals than the classic APF with
    the scene's gains, but not more than the retuned one; not reproduced: not even that.""",
    examples={
        "reproduced": dict(paper_factor=9, classic_scene=2, best_factor=14, best_classic=11),
        "partly": dict(paper_factor=9, classic_scene=2, best_factor=11, best_classic=12),
        "not reproduced": dict(paper_factor=2, classic_scene=2, best_factor=11, best_classic=12),
    },
    provenance=("written after the numbers: the rule entered the registry after the notebook had already "
                "printed the numbers it judges (issue 34, point 2); it states the test the notebook was making then, "
                "in the same terms; the reading of the paper's theta (pi/2 here) was chosen before the registry, and "
                "under the other reading (theta = pi) the paper's m_d reaches 0 of 18 (issue 34)"),
)
def _t000_e8(paper_factor: int, classic_scene: int, best_factor: int, best_classic: int) -> str:
    if paper_factor <= classic_scene:
        return "not reproduced"
    return "reproduced" if best_factor > best_classic else "partly"


@criterion(
    "T001-F4",
    """Judged with paper 001's own Table 1 gains (k_att = 15, k_rep = 50, influence distance 2.5 m, step
    0.2 m). (a) goal next to an obstacle: the scene's own query must stop short of the goal, and so must a share,
    with its 95 % interval at or above 50 %, of 30 seeded queries whose goal lies within the influence distance
    of the (dilated) obstacle face (0.25 to 2.5 m from it, y moved by up to 8 m) and whose start is moved by up
    to 4 x 10 m; (b) U-shaped obstacle: the share of runs enclosed (not reached, ending inside the U's box) over
    the U scene's query and T000-F3's 30 perturbed ones must have its interval at or above 50 %. Reproduced:
    the three hold; partly: one or two; not reproduced: none.""",
    examples={
        "reproduced": dict(a_scene=True, a_perturbed=success_rate(25, 30), b_enclosed=success_rate(31, 31)),
        "partly": dict(a_scene=False, a_perturbed=success_rate(7, 30), b_enclosed=success_rate(31, 31)),
        "not reproduced": dict(a_scene=False, a_perturbed=success_rate(7, 30), b_enclosed=success_rate(3, 31)),
    },
    provenance=("written after the numbers: the rule entered the registry after the notebook had already "
                "printed the numbers it judges (issue 34, point 2); it states the test the notebook was making then, "
                "in the same terms"),
)
def _t001_f4(a_scene: bool, a_perturbed: SuccessRate, b_enclosed: SuccessRate) -> str:
    return parts_verdict({"(a) scene": a_scene, "(a) perturbed": _holds(a_perturbed), "(b)": _holds(b_enclosed)})


@criterion(
    "T001-F5b",
    """A run oscillates when the classic APF's path has at least 0.5 heading reversals (sign changes between
    successive turns above 10 deg) per metre of passage, counted at vertices inside the passage (x from 35 to
    55 m). Runs, at one passage width: seeded queries (start and goal moved by up to 4 x 4 m); only runs that
    enter the passage count, and the share counts queries. Control: the IAPF with the same 0.5 m step on the
    oscillating runs must enter the passage with fewer reversals (None when no run oscillates). Reproduced: the share of oscillating runs has
    its 95 % interval at or above 50 % and the IAPF damps the swing on a share with its interval at or above
    50 %; partly: the runs oscillate so but the control does not; not reproduced: they do not oscillate so.
    The verdict is the scene's own width (3 m); the other widths (2, 4, 5, 6 m) are the width Setting.""",
    examples={
        "reproduced": dict(oscillating=success_rate(6, 6), damped=success_rate(6, 6)),
        "partly": dict(oscillating=success_rate(6, 6), damped=success_rate(0, 6)),
        "not reproduced": dict(oscillating=success_rate(0, 6), damped=None),
    },
    provenance=("revised after the numbers: first written after the notebook had printed the numbers it judges "
                "(issue 34, point 2), stating the test the notebook was making then; then (issue 34, point 3) the old rule pooled five widths "
                "x six queries into one interval (six queries, not 30 instances) and asked that pool to hold; now the "
                "share counts the queries at one width, the scene's 3 m decides the verdict and the other widths are "
                "a Setting. This moves the verdict from partly to reproduced at 3 m (6 of 6 oscillate, 6 of 6 damped), "
                "with its flip to not reproduced at 4, 5 and 6 m said in the verdict cell: the change goes the "
                "project's way and is disclosed here"),
)
def _t001_f5b(oscillating: SuccessRate, damped: SuccessRate | None) -> str:
    if not _holds(oscillating):
        return "not reproduced"
    return "reproduced" if damped is not None and _holds(damped) else "partly"
