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
        "reproduced": dict(smoothest=success_rate(38, 40), leaves=success_rate(40, 40), hits=success_rate(13, 40),
                           local=success_rate(40, 40), shorter=success_rate(40, 40), clear=success_rate(160, 160)),
        "partly": dict(smoothest=success_rate(38, 40), leaves=success_rate(40, 40), hits=success_rate(0, 40),
                       local=success_rate(40, 40), shorter=success_rate(40, 40), clear=success_rate(158, 160)),
        "not reproduced": dict(smoothest=success_rate(10, 40), leaves=success_rate(5, 40), hits=success_rate(0, 40),
                               local=success_rate(12, 40), shorter=success_rate(15, 40), clear=success_rate(100, 160)),
    },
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
    """A* (eight moves, octile) on the fire floor's own query and on random start/goal queries of it (seeded), each
    path fitted by x(s), y(s) least-squares polynomials of the chord parameter s. Smoother: the degree-5 fit has
    fewer turning points (bends of 10 degrees or more) and a lower mean curvature than the A* path, both as first
    fitted and after 3 refits, on most queries (each 95 % interval's lower end at least 50 %). Collision-free: some
    degree the paper's method can fit (from 3 up to the highest at which its normal equations, eq. 6, still agree with
    numpy to 1 mm on the floor's path, measured first) keeps the first fit out of the dilated map, on most queries;
    higher degrees, fitted by numpy only, are reported beside it. Reproduced: smoother and
    collision-free; partly: smoother only, or the smoothing share's interval straddles 50 %; not reproduced: the
    first fit's smoothing share lies wholly below 50 %. How far the curve leaves the path and how refits move it are
    measured and reported beside the verdict.""",
    examples={
        "reproduced": dict(smoother_first=success_rate(40, 41), smoother_refit=success_rate(39, 41),
                           clear=success_rate(35, 41)),
        "partly": dict(smoother_first=success_rate(40, 41), smoother_refit=success_rate(39, 41),
                       clear=success_rate(3, 41)),
        "not reproduced": dict(smoother_first=success_rate(5, 41), smoother_refit=success_rate(39, 41),
                               clear=success_rate(35, 41)),
    },
)
def _t004_f1(smoother_first: SuccessRate, smoother_refit: SuccessRate, clear: SuccessRate) -> str:
    if smoother_first.high < 0.5:
        return "not reproduced"
    smooth = _most(smoother_first) and _most(smoother_refit)
    return "reproduced" if smooth and _most(clear) else "partly"
