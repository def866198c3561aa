"""Criteria of curve fitting of planned paths (paper 000, section 3.3; paper 004): T000-F13, T004-F1.

Paper 000 (eqs. 13-15, Figs. 13-16) compares a polyline, one Bezier curve and
a quasi-uniform B-spline through the planned waypoints; paper 004 (eqs. 2-7,
Fig. 1) fits one least-squares polynomial to the A* path and fits it again.
Both claims are run over seeded random start/goal queries, and every share is
a :class:`~hybridplan.analysis.SuccessRate` with its Wilson interval.
"""

from __future__ import annotations

from ...analysis.statistics import SuccessRate, success_rate
from . import criterion, parts_verdict


def _most(rate: SuccessRate) -> bool:
    """Most runs show it: the 95 % interval's lower end is at least one half."""
    return rate.low >= 0.5


@criterion(
    "T000-F13",
    """Paper 000's IA* (six moves, Manhattan) on random start/goal queries of its 100 x 50 map (seeded, paths with
    at least two corners); on each, the polyline, one Bezier with every waypoint as a control point and the clamped
    B-spline of order 4 with every waypoint as a control point. Five parts, each a share of the queries with its 95 %
    interval. Bezier smoothest: its mean curvature (total turning per metre) is below the polyline's and the
    B-spline's and its largest curvature below the B-spline's, on most queries (interval's lower end at least 50 %).
    Bezier leaves the path: its largest distance from the path exceeds the B-spline's on most queries. Bezier can
    hit: on at least one query the robot's body on the Bezier overlaps a real obstacle (clearance below the radius).
    B-spline local and shorter: moving the middle waypoint by 1 m moves a smaller share of the B-spline than of the
    Bezier by more than 1 cm, and the B-spline is shorter than the path, each on most queries. B-spline
    collision-free: every B-spline of order 3 to 6 through the waypoints stays out of the dilated map on every query
    (a safety rule holds on every run or not at all). Reproduced: all five hold; partly: some; not reproduced: none.
    The B-spline's largest curvature against paper 000's car (1/R_min) is measured on the same queries and reported
    beside the verdict without entering it: the claim says collision-free, not drivable.""",
    examples={
        "reproduced": dict(smoothest=success_rate(30, 36), leaves=success_rate(33, 36), hits=success_rate(4, 36),
                           local=success_rate(34, 36), shorter=success_rate(31, 36), clear=success_rate(144, 144)),
        "partly": dict(smoothest=success_rate(30, 36), leaves=success_rate(33, 36), hits=success_rate(0, 36),
                       local=success_rate(34, 36), shorter=success_rate(31, 36), clear=success_rate(141, 144)),
        "not reproduced": dict(smoothest=success_rate(9, 36), leaves=success_rate(6, 36), hits=success_rate(0, 36),
                               local=success_rate(11, 36), shorter=success_rate(12, 36), clear=success_rate(90, 144)),
    },
    provenance=("written after the numbers: the rule entered the registry after the notebook had already "
                "printed the numbers it judges (issue 34, point 2); it states the test the notebook was making then, "
                "in the same terms. The rule is unchanged after the freeze (2026-12-22), but its instances are not: "
                "the survey went from 40 to 150 queries after the second confirmatory pass (seed 31337) gave partly "
                "where the notebook's seed gave reproduced ('Bezier smoothest' on 26 of 40, the interval's lower end "
                "just below 50 %, against 31 of 40); at 150 the interval is at most 8 points either side"),
)
def _t000_f13(smoothest: SuccessRate, leaves: SuccessRate, hits: SuccessRate, local: SuccessRate,
              shorter: SuccessRate, clear: SuccessRate) -> str:
    return parts_verdict({
        "Bezier smoothest": _most(smoothest),
        "Bezier leaves the path": _most(leaves),
        "Bezier can hit an obstacle": hits.successes > 0,
        "B-spline local and shorter": _most(local) and _most(shorter),
        "B-spline collision-free": clear.successes == clear.trials,
    })


@criterion(
    "T004-F1",
    """A* (eight moves, octile) on the fire floor's own query and on 40 random start/goal queries of it (seeded,
    paths with at least two corners), each path fitted by x(t), y(t) least-squares polynomials of its chord-length
    parameter t, centred on [-1, 1]. The paper's method can fit the degrees from 3 up to the highest at which its
    normal equations (eq. 6) agree with numpy to 1 mm on the floor's path (measured first, up to degree 20).
    Smoothness and collision-freedom are judged on the same fit: a query passes when one degree the paper's method
    can fit gives a first fit that has fewer turning points (bends of 10 degrees or more) and a lower mean curvature
    than the A* path and has no point in the dilated map. Smoothing alone: the degree-5 fit is smoother than the A*
    path in the same sense, as first fitted and after 3 refits. Each share has its 95 % Wilson interval.
    Reproduced: the passing share's interval lies at or above 50 %; not reproduced: the degree-5 first fit's
    smoothing share's interval lies wholly below 50 %; partly: otherwise (then the collision test is what decides
    against the claim). How far the curve leaves the path and how refits move it are reported beside.""",
    examples={
        "reproduced": dict(passes=success_rate(30, 36), smoother_first=success_rate(33, 36),
                           smoother_refit=success_rate(32, 36)),
        "partly": dict(passes=success_rate(6, 36), smoother_first=success_rate(33, 36),
                       smoother_refit=success_rate(32, 36)),
        "not reproduced": dict(passes=success_rate(2, 36), smoother_first=success_rate(6, 36),
                               smoother_refit=success_rate(30, 36)),
    },
    provenance=("revised after the numbers: first written for every degree from 3 to 20, then narrowed to the "
                "degrees the normal equations solve on a parameter scaled to [0, 1] (up to 9) once the runs showed "
                "that the fits clear of the dilated map were of degree 12 and above (the notebook said so). "
                "Revised again for issue 34: that degree cut came from the parameter's scaling (centred on [-1, 1] "
                "the normal equations agree with numpy up to degree 20), so the scaling is now a declared reading "
                "with [0, 1] as its alternative, and smoothness and collision-freedom are judged on the same fit "
                "instead of on different degrees"),
)
def _t004_f1(passes: SuccessRate, smoother_first: SuccessRate, smoother_refit: SuccessRate) -> str:
    if smoother_first.high < 0.5:
        return "not reproduced"
    return "reproduced" if _most(passes) else "partly"
