"""Criteria of paper 003's 2 m world: T003-F1, F3, T1.

Paper 003 (UCSD CSE276A HW4): section 1 and Fig. 1 (the world), Fig. 3 (the
A* and APF paths) and Table 1 (A* 1.582 m, APF 1.740 m), judged as two findings:
T003-T1a (A*'s number against the stated radius) and T003-T1b (APF's).
"""

from __future__ import annotations

from ...analysis.statistics import SuccessRate, success_rate
from . import criterion, parts_verdict, rate_verdict

@criterion(
    "T003-F1",
    """The scene file is loaded and four parts are compared with section 1 of the paper: the world's extent
    (2.0 x 2.0 m), the box (0.3 x 0.3 m centred at (1.0, 1.0)), the start pose (1.5, 0.5, 90 deg) and the goal
    pose (0.55, 1.55, 180 deg), each within 1 mm and 0.1 deg. Reproduced: all four agree; partly: some do; not
    reproduced: none does.""",
    examples={
        "reproduced": dict(world=True, box=True, start=True, goal=True),
        "partly": dict(world=True, box=False, start=True, goal=True),
        "not reproduced": dict(world=False, box=False, start=False, goal=False),
    },
    provenance=("written after the numbers: the rule entered the registry (commit 166868a) after the notebook had "
                "already printed the numbers it judges (issue 34, point 2); it states the test the notebook was "
                "making then, in the same terms"),
)
def _t003_f1(world: bool, box: bool, start: bool, goal: bool) -> str:
    return parts_verdict({"world": world, "box": box, "start": start, "goal": goal})


@criterion(
    "T003-F3",
    """Shape only. On the scene's query A* (8 directions, Euclidean heuristic, box dilated by 0.3 m, 5 cm cells,
    exact end poses) passes less than one cell outside the dilated box (tangent to it), and the grid APF with the
    larger repulsion (on the undilated box) reaches the goal, is longer than A* and keeps further from the box. The
    same test runs on 400 queries with start and goal each moved by up to 0.1 m in x and y (seeded), and the share
    that holds is judged by its 95 % Wilson interval against 50 %. Reproduced: the scene's query holds and the
    share's interval lies at or above 50 %; partly: the scene's query holds but the share's interval does not lie
    at or above 50 %; not reproduced: the scene's query does not hold. The lengths are not judged here (T003-T1):
    at the stated 0.3 m no path is within 5 % of 1.582 m, since the exact optimum, 1.731 m, is 9.4 % above it.""",
    examples={
        "reproduced": dict(scene=True, shifted=success_rate(22, 25)),
        "partly": dict(scene=True, shifted=success_rate(12, 25)),
        "not reproduced": dict(scene=False, shifted=success_rate(22, 25)),
    },
    provenance=("revised after the numbers: the registry's first rule (commit 166868a) was written after the "
                "notebook had printed its numbers and, with the re-measured paths from the exact poses, added a "
                "partly for a shifted share whose interval straddles 50 % (14 of 30); the notebook did not say so. "
                "Revised again for issue 34: the 5 % length test is dropped, because at the stated radius it could "
                "never pass (the exact optimum 1.731 m is above 1.05 x 1.582 m), and the shape is reported over the "
                "APF gains as a sensitivity; on the numbers before this revision the verdict was partly as well. "
                "Revised after the freeze (2026-12-22): the shifted queries went from 30 to 400 after the "
                "confirmatory pass (seed 20261222) gave reproduced where the notebook's seed gave partly (12 of 30); "
                "at the old number the interval's half width (up to 18 points at 30) could not tell a share "
                "near the line from 50 %, so the confirmatory pass's seed and the notebook's gave different "
                "verdicts; 400 is the number at which the 95 % interval's half width is at most 5 points; the "
                "rule and its threshold are unchanged"),
)
def _t003_f3(scene: bool, shifted: SuccessRate) -> str:
    if not scene:
        return "not reproduced"
    return "reproduced" if rate_verdict(shifted, 0.5) == "reproduced" else "partly"


#: Table 1's lengths are given to the millimetre: a number this much below the exact optimum still counts as equal.
ROUNDING = 0.001
#: How far (relative) a grid path's length may be from Table 1's number and still count as the same path.
GRID_TOLERANCE = 0.05
#: The robot radius paper 003 states.
STATED_RADIUS = 0.3


def _length_finding(paper_length: float, floor: float, grid_length: float, grid_clearance: float) -> str:
    """Consistent with the stated radius (no shorter than the exact optimum); and a grid path that has it."""
    if paper_length < floor * (1 - ROUNDING):
        return "not reproduced"
    grid = grid_clearance >= STATED_RADIUS - 1e-9 and abs(grid_length / paper_length - 1) <= GRID_TOLERANCE
    return "reproduced" if grid else "partly"


_LENGTH_RULE = """Consistent: the number is no shorter than the exact shortest length of any path keeping the stated
    0.3 m from the box (the box grown by a disc of 0.3 m, the tangent-arc-tangent length in closed form, 1.731 m),
    less 0.1 % for the paper's rounding to 1 mm. Grid: {grid} reaches the goal, keeps at least 0.3 m from the box and
    is within 5 % of the number. Reproduced: consistent and grid; partly: consistent, but the grid path is not within
    5 %; not reproduced: not consistent (no path that keeps the stated radius, grid or smooth, is that short). No
    grid of settings is searched for a match: other resolutions, gains and shapes are declared alternatives, and the
    verdict is re-computed under each."""


@criterion(
    "T003-T1a",
    "A*'s 1.582 m at the stated radius. " + _LENGTH_RULE.format(
        grid="A* (8 directions, Euclidean heuristic, exact end poses) on the box dilated by 0.3 m with the figure's "
             "5 cm cells"),
    examples={
        "reproduced": dict(paper_length=1.60, floor=1.55, grid_length=1.64, grid_clearance=0.31),
        "partly": dict(paper_length=1.60, floor=1.55, grid_length=1.80, grid_clearance=0.31),
        "not reproduced": dict(paper_length=1.50, floor=1.55, grid_length=1.52, grid_clearance=0.31),
    },
    provenance=("revised after the numbers: split from T003-T1 for issue 34, after its numbers were known; the "
                "old rule (partly when any of 879 swept settings landed within 1 % of a number, at any radius) "
                "was a fit of free parameters"),
)
def _t003_t1a(paper_length: float, floor: float, grid_length: float, grid_clearance: float) -> str:
    return _length_finding(paper_length, floor, grid_length, grid_clearance)


@criterion(
    "T003-T1b",
    "APF's 1.740 m at the stated radius. " + _LENGTH_RULE.format(
        grid="the grid APF with Fig. 3's gains (k_att = 1, k_rep = 1, d0 = 0.5 m, undilated box, 5 cm cells)"),
    examples={
        "reproduced": dict(paper_length=1.80, floor=1.70, grid_length=1.84, grid_clearance=0.35),
        "partly": dict(paper_length=1.80, floor=1.70, grid_length=1.84, grid_clearance=0.20),
        "not reproduced": dict(paper_length=1.60, floor=1.70, grid_length=1.62, grid_clearance=0.35),
    },
    provenance=("revised after the numbers: split from T003-T1 for issue 34, after its numbers were known; the "
                "old rule (partly when any of 879 swept settings landed within 1 % of a number, at any radius) "
                "was a fit of free parameters"),
)
def _t003_t1b(paper_length: float, floor: float, grid_length: float, grid_clearance: float) -> str:
    return _length_finding(paper_length, floor, grid_length, grid_clearance)
