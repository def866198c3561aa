"""Criteria of paper 003's 2 m world: T003-F1, F3, T1.

Paper 003 (UCSD CSE276A HW4): section 1 and Fig. 1 (the world), Fig. 3 (the
A* and APF paths) and Table 1 (A* 1.582 m, APF 1.740 m).
"""

from __future__ import annotations

from ...analysis.statistics import SuccessRate, success_rate
from . import criterion, parts_verdict, rate_verdict

#: How far (relative) a figure's length may be from the paper's Table 1 and still count as the same number.
FIGURE_TOLERANCE = 0.05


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
)
def _t003_f1(world: bool, box: bool, start: bool, goal: bool) -> str:
    return parts_verdict({"world": world, "box": box, "start": start, "goal": goal})


@criterion(
    "T003-F3",
    """Two tests. Shape: on the scene's query, A* (8 directions, Euclidean heuristic, box dilated by 0.3 m) passes
    less than one cell outside the dilated box (tangent to it), and the grid APF with the larger repulsion is longer
    and keeps further from the box; the same test is run on queries with start and goal shifted (seeded), and its
    share must have a 95 % interval whose lower end is at least 50 %. Lengths: the figure's A* and APF lengths
    (raw grid paths from the exact poses) are each within 5 % of the paper's 1.582 m and 1.740 m. Reproduced: the
    shape holds on the scene and over the shifted queries, and both lengths match; partly: the shape holds (on the
    scene, with a share whose interval is not wholly below 50 %) but a length does not match, or the lengths match and the shape does not;
    not reproduced: neither.""",
    examples={
        "reproduced": dict(shape=True, shifted=success_rate(28, 30), astar_error=0.01, apf_error=-0.02),
        "partly": dict(shape=True, shifted=success_rate(28, 30), astar_error=0.15, apf_error=0.19),
        "not reproduced": dict(shape=True, shifted=success_rate(3, 30), astar_error=0.15, apf_error=0.19),
    },
)
def _t003_f3(shape: bool, shifted: SuccessRate, astar_error: float, apf_error: float) -> str:
    share = rate_verdict(shifted, 0.5)
    lengths_ok = abs(astar_error) <= FIGURE_TOLERANCE and abs(apf_error) <= FIGURE_TOLERANCE
    if shape and share == "reproduced" and lengths_ok:
        return "reproduced"
    return "partly" if ((shape and share != "not reproduced") or lengths_ok) else "not reproduced"


@criterion(
    "T003-T1",
    """Each of Table 1's lengths (A* 1.582 m, APF 1.740 m) counts as matched when some setting of the sweeps gives a
    grid path, raw or smoothed, within 1 % of it (A*: dilation 0-0.35 m by 1 cm, cells 1-10 cm; APF: k_rep and d0
    over the grid of the notebook, 5 cm cells), and as matched at the stated radius when such a path also keeps at
    least 0.3 m from the box. Reproduced: both numbers are matched at the stated radius; partly: at least one number
    is matched by some setting (at any radius); not reproduced: no setting matches either.""",
    examples={
        "reproduced": dict(astar_at_radius=2, astar_any=20, apf_at_radius=1, apf_any=15),
        "partly": dict(astar_at_radius=0, astar_any=20, apf_at_radius=0, apf_any=15),
        "not reproduced": dict(astar_at_radius=0, astar_any=0, apf_at_radius=0, apf_any=0),
    },
)
def _t003_t1(astar_at_radius: int, astar_any: int, apf_at_radius: int, apf_any: int) -> str:
    if astar_at_radius > 0 and apf_at_radius > 0:
        return "reproduced"
    return "partly" if (astar_any > 0 or apf_any > 0) else "not reproduced"
