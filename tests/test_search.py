"""A* against independent oracles.

The oracle for every optimality claim is ``scipy.sparse.csgraph.dijkstra`` on
a graph built here, cell by cell, from the rules stated in the search module's
docs (move sets, the no-corner-cutting rule, relative turns over
``(cell, heading)`` states).  Nothing in this file reuses the planner's move
tables; expected numbers are either oracle outputs or derived by hand.
"""

from __future__ import annotations

import json
import math

from functools import partial

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from hybridplan import read_movingai_scen
from hybridplan.exceptions import InvalidEndpointError, ParameterError
from hybridplan.world.grid import GridMap, random_free_pairs
from hybridplan.world.dilation import dilate
from hybridplan.planners import _search_workspace as buffers
from hybridplan.planners.grid_search import DIRECTIONS, astar, jps
from hybridplan.paths import count_turns

from oracles import CCW, MOVE_SETS, move_ok, oracle_distance

SQRT2 = math.sqrt(2.0)
SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])

STEER_TURNS = (0, 45, -45, 90, -90, 180)


# ---------------------------------------------------------------------------
# Oracles
# ---------------------------------------------------------------------------
def heading_graph_distance(occ, start, goal, turns_deg, start_heading_index=None):
    """Shortest length over (cell, heading) states; heading 8 = no move yet.

    From heading h the move in direction d (index into CCW) is allowed when
    (d - h) mod 8 is one of the allowed turns in 45-degree units.
    """
    h, w = occ.shape
    allowed = {int(round(t / 45.0)) % 8 for t in turns_deg}
    n = h * w * 9
    src, dst, wt = [], [], []
    for r in range(h):
        for c in range(w):
            if occ[r, c]:
                continue
            ok_dirs = [d for d, (dr, dc) in enumerate(CCW) if move_ok(occ, r, c, dr, dc, False)]
            for head in range(9):
                for d in ok_dirs:
                    if head < 8 and (d - head) % 8 not in allowed:
                        continue
                    dr, dc = CCW[d]
                    src.append((r * w + c) * 9 + head)
                    dst.append(((r + dr) * w + (c + dc)) * 9 + d)
                    wt.append(math.hypot(dr, dc))
    if tuple(start) == tuple(goal):
        return 0.0
    g = csr_matrix((wt, (src, dst)), shape=(n, n))
    s0 = (start[0] * w + start[1]) * 9 + (8 if start_heading_index is None else start_heading_index)
    dist = dijkstra(g, directed=True, indices=s0)
    gcell = goal[0] * w + goal[1]
    return float(dist[gcell * 9: gcell * 9 + 8].min())


def check_path(res, grid, start, goal, moves, corner_cutting=False):
    """The returned path is a chain of allowed moves on free cells whose step costs sum to its length."""
    occ = grid.occupancy
    cells = np.asarray(res.cells)
    assert cells.ndim == 2 and cells.shape[1] == 2 and len(cells) >= 1
    assert tuple(cells[0]) == tuple(start)
    assert tuple(cells[-1]) == tuple(goal)
    assert all(grid.in_bounds(tuple(p)) and not occ[p[0], p[1]] for p in cells)
    total = 0.0
    for (r, c), (nr, nc) in zip(cells[:-1], cells[1:]):
        dr, dc = int(nr - r), int(nc - c)
        assert (dr, dc) in moves, f"step {(dr, dc)} from {(r, c)} is not an allowed move"
        assert move_ok(occ, r, c, dr, dc, corner_cutting), f"step {(dr, dc)} from {(r, c)} cuts a corner"
        total += math.hypot(dr, dc)
    assert res.length == pytest.approx(total * grid.resolution, rel=1e-12, abs=1e-12)
    np.testing.assert_allclose(res.points, grid.cell_to_world(cells), rtol=0, atol=1e-12)
    return cells


def step_directions(cells):
    return [CCW.index((int(b[0] - a[0]), int(b[1] - a[1]))) for a, b in zip(cells[:-1], cells[1:])]


def check_turns(cells, turns_deg, start_heading_index=None):
    allowed = {int(round(t / 45.0)) % 8 for t in turns_deg}
    dirs = step_directions(cells)
    if start_heading_index is not None and dirs:
        assert (dirs[0] - start_heading_index) % 8 in allowed, "first move breaks the start heading"
    for a, b in zip(dirs[:-1], dirs[1:]):
        assert (b - a) % 8 in allowed, f"turn {(b - a) % 8 * 45} deg is not allowed"


def sides(max_side):
    """Grid side lengths: the full range, and (half the time) the upper half, so big grids are common."""
    return st.integers(1, max_side) | st.integers(max(1, max_side // 2), max_side)


@st.composite
def problems(draw, max_side=25, max_density=0.45):
    """(GridMap, start, goal): random shape, density and resolution; start and goal free."""
    h = draw(sides(max_side))
    w = draw(sides(max_side))
    density = draw(st.floats(0.0, max_density))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    occ = rng.random((h, w)) < density
    free = np.argwhere(~occ)
    if len(free) == 0:
        occ[0, 0] = False
        free = np.argwhere(~occ)
    start, goal = (tuple(int(v) for v in free[i]) for i in rng.integers(0, len(free), 2))
    res = draw(st.sampled_from([1.0, 0.25, 0.1, 3.0]))
    return GridMap(occ, resolution=res), start, goal


def assert_matches_oracle(res, want, grid):
    if math.isinf(want):
        assert not res.reached and res.outcome == "no_path"
        assert math.isnan(res.length) and len(res.cells) == 0
    else:
        assert res.reached and res.outcome == "reached"
        assert res.length == pytest.approx(want * grid.resolution, rel=1e-9, abs=1e-12)


# ---------------------------------------------------------------------------
# 1. cell search vs Dijkstra
# ---------------------------------------------------------------------------
def test_direction_table_is_counter_clockwise_from_east():
    assert [tuple(int(v) for v in d) for d in DIRECTIONS] == CCW


CELL_CONFIGS = {
    "8-octile": (dict(moves=8, heuristic="octile"), "8", False),
    "4-manhattan": (dict(moves=4, heuristic="manhattan"), "4", False),
    "6-hex": (dict(moves=6, six="hex"), "hex", False),
    "8-corner-cutting": (dict(moves=8, corner_cutting=True), "8", True),
    "8-zero": (dict(moves=8, heuristic="zero"), "8", False),
    "8-euclidean": (dict(moves=8, heuristic="euclidean"), "8", False),
    "8-chebyshev": (dict(moves=8, heuristic="chebyshev"), "8", False),
    "4-octile": (dict(moves=4), "4", False),
    "8-heap": (dict(moves=8, open_list="heap"), "8", False),
    "4-euclidean": (dict(moves=4, heuristic="euclidean"), "4", False),
    "8-euclidean-w0.5": (dict(moves=8, heuristic="euclidean", weight=0.5), "8", False),
    "hex-corner-cutting": (dict(moves=6, six="hex", corner_cutting=True, heuristic="euclidean"), "hex", True),
}


@pytest.mark.parametrize("config", list(CELL_CONFIGS), ids=list(CELL_CONFIGS))
@SETTINGS
@given(problem=problems())
def test_astar_matches_dijkstra(config, problem):
    kwargs, move_set, cc = CELL_CONFIGS[config]
    grid, start, goal = problem
    res = astar(grid, start, goal, **kwargs)
    want = oracle_distance(grid.occupancy, start, goal, MOVE_SETS[move_set], cc)
    assert_matches_oracle(res, want, grid)
    if res.reached:
        check_path(res, grid, start, goal, MOVE_SETS[move_set], cc)
    assert res.expanded >= 0 and res.planner == "astar"


@pytest.mark.parametrize("alias,canonical", [("dijkstra", "zero"), ("none", "zero"), ("euclid", "euclidean"),
                                             ("diagonal", "octile"), ("OCTILE", "octile")])
def test_heuristic_aliases(alias, canonical):
    occ = np.zeros((6, 7), bool)
    occ[1:5, 3] = True
    res = astar(occ, (2, 0), (2, 6), heuristic=alias)
    assert res.info["heuristic"] == canonical
    assert res.length == pytest.approx(oracle_distance(occ, (2, 0), (2, 6), CCW))


def test_known_small_case_by_hand():
    # A wall in column 2, rows 1..3 of a 5 x 5 map; from (2, 0) to (2, 4).
    occ = np.zeros((5, 5), dtype=bool)
    occ[1:4, 2] = True
    # Without corner cutting the diagonal past the wall end is forbidden:
    # (2,0)-(3,1) diag, (4,1) up, (4,2), (4,3) straight, (3,4) diag, (2,4) down = 4 + 2 sqrt 2.
    res = astar(occ, (2, 0), (2, 4))
    assert res.reached and res.length == pytest.approx(4 + 2 * SQRT2) and len(res.cells) == 7
    # With corner cutting: four diagonals round the wall end, 4 sqrt 2.
    res = astar(occ, (2, 0), (2, 4), corner_cutting=True)
    assert res.length == pytest.approx(4 * SQRT2) and len(res.cells) == 5
    # Four moves: 2 up, 4 across, 2 down.
    assert astar(occ, (2, 0), (2, 4), moves=4).length == 8.0


# ---------------------------------------------------------------------------
# 2. heading-state search vs Dijkstra over (cell, heading)
# ---------------------------------------------------------------------------
turn_sets = st.sets(st.sampled_from([45, -45, 90, -90, 135, -135, 180, 270, -270]), max_size=6).map(
    lambda s: tuple(sorted(s | {0})))
start_headings = st.none() | st.tuples(st.integers(0, 7), st.floats(-0.3, 0.3), st.integers(-1, 1))


def _heading(spec):
    """(radians passed to astar, expected heading index) from (k, noise, turns of 2 pi)."""
    if spec is None:
        return None, None
    k, noise, wraps = spec
    return k * math.pi / 4 + noise + wraps * 2 * math.pi, k


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problem=problems(max_side=16), heading=start_headings)
def test_steer_matches_heading_state_dijkstra(problem, heading):
    grid, start, goal = problem
    theta, k = _heading(heading)
    res = astar(grid, start, goal, moves=6, six="steer", start_heading=theta)
    want = heading_graph_distance(grid.occupancy, start, goal, STEER_TURNS, k)
    assert_matches_oracle(res, want, grid)
    if res.reached:
        cells = check_path(res, grid, start, goal, CCW, False)
        check_turns(cells, STEER_TURNS, k)
        # no turn sharper than a right angle except a full reversal
        dirs = step_directions(cells)
        assert all((b - a) % 8 not in (3, 5) for a, b in zip(dirs[:-1], dirs[1:]))
    assert res.info["six"] == "steer"


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problem=problems(max_side=16), turns=turn_sets, heading=start_headings)
def test_custom_turns_match_heading_state_dijkstra(problem, turns, heading):
    grid, start, goal = problem
    theta, k = _heading(heading)
    res = astar(grid, start, goal, allowed_turns=turns, start_heading=theta)
    want = heading_graph_distance(grid.occupancy, start, goal, turns, k)
    assert_matches_oracle(res, want, grid)
    if res.reached:
        cells = check_path(res, grid, start, goal, CCW, False)
        check_turns(cells, turns, k)
    assert res.info["six"] == "custom"


def test_steer_reverses_instead_of_a_sharp_turn():
    # Free cells (1, 0), (1, 1), (2, 1) of a solid 3 x 3 map: an L.  The diagonal (1,0)->(2,1)
    # cuts the corner of (2, 0), so the only route is east then north (a +90 turn), length 2.
    occ = np.ones((3, 3), dtype=bool)
    occ[1, 0] = occ[1, 1] = occ[2, 1] = False
    res = astar(occ, (1, 0), (2, 1), moves=6, six="steer", start_heading=0.0)
    assert res.reached and res.length == pytest.approx(2.0)
    # Heading west at the start, with turns of 0 and 180 only, the robot must reverse first:
    # (1,0) -> (1,1) is a 180 turn relative to west, then +90 is not allowed: no path.
    res = astar(occ, (1, 0), (2, 1), allowed_turns=(0, 180), start_heading=math.pi)
    assert not res.reached and res.outcome == "no_path"
    # With 0, 180 and 90 it is reachable again: reverse (east), then turn left.
    res = astar(occ, (1, 0), (2, 1), allowed_turns=(0, 180, 90), start_heading=math.pi)
    assert res.reached and res.length == pytest.approx(2.0)


def test_allowed_turns_validation():
    occ = np.zeros((3, 3), bool)
    with pytest.raises(ParameterError, match="multiples of 45"):
        astar(occ, (0, 0), (2, 2), allowed_turns=(0, 30))
    with pytest.raises(ParameterError, match="include 0"):
        astar(occ, (0, 0), (2, 2), allowed_turns=(45, 90))
    with pytest.raises(ParameterError, match="six"):
        astar(occ, (0, 0), (2, 2), moves=6, six="square")


# ---------------------------------------------------------------------------
# 3. weighted and inadmissible heuristics
# ---------------------------------------------------------------------------
@SETTINGS
@given(problem=problems(), weight=st.floats(1.0, 5.0, exclude_min=True))
def test_weighted_astar_is_bounded_suboptimal(problem, weight):
    grid, start, goal = problem
    res = astar(grid, start, goal, weight=weight)
    opt = oracle_distance(grid.occupancy, start, goal, CCW)
    if math.isinf(opt):
        assert not res.reached
        return
    assert res.reached
    check_path(res, grid, start, goal, CCW)
    length = res.length / grid.resolution
    assert length >= opt - 1e-9
    # weighted A* with a consistent heuristic, even without re-expansions, is within gamma of optimal
    assert length <= weight * opt * (1 + 1e-8) + 1e-9


@SETTINGS
@given(problem=problems())
def test_manhattan_with_eight_moves_is_never_shorter_than_optimal(problem):
    grid, start, goal = problem
    res = astar(grid, start, goal, moves=8, heuristic="manhattan")
    opt = oracle_distance(grid.occupancy, start, goal, CCW)
    assert res.reached == (not math.isinf(opt))
    if res.reached:
        check_path(res, grid, start, goal, CCW)
        assert res.length / grid.resolution >= opt - 1e-9


def test_weight_on_open_grids_expands_no_more():
    # Obstacle-free grids: the octile heuristic is exact, both searches go straight to the goal.
    for side in (5, 16, 40):
        occ = np.zeros((side, side), bool)
        for goal in [(side - 1, side - 1), (side - 1, side // 3), (0, side - 1)]:
            a = astar(occ, (0, 0), goal, weight=1.0)
            b = astar(occ, (0, 0), goal, weight=2.0)
            d = astar(occ, (0, 0), goal, heuristic="zero")
            assert b.expanded <= a.expanded <= d.expanded
            assert a.length == pytest.approx(oracle_distance(occ, (0, 0), goal, CCW))
    # A fixed family of sparse random 40 x 40 grids: on average weight 2 expands no more than weight 1,
    # and weight 1 no more than Dijkstra; weight 2's length stays within a factor 2 of optimal.
    rng = np.random.default_rng(12345)
    n1, n2, n0 = [], [], []
    for _ in range(40):
        occ = rng.random((40, 40)) < 0.2
        occ[0, 0] = occ[39, 39] = False
        a = astar(occ, (0, 0), (39, 39), weight=1.0)
        if not a.reached:
            continue
        b = astar(occ, (0, 0), (39, 39), weight=2.0)
        z = astar(occ, (0, 0), (39, 39), heuristic="zero")
        assert a.length - 1e-9 <= b.length <= 2 * a.length + 1e-9
        assert z.length == pytest.approx(a.length)
        n1.append(a.expanded)
        n2.append(b.expanded)
        n0.append(z.expanded)
    assert len(n1) >= 10
    assert np.mean(n2) <= np.mean(n1) <= np.mean(n0)


# ---------------------------------------------------------------------------
# cell_cost and f_bias
# ---------------------------------------------------------------------------
@SETTINGS
@given(problem=problems(max_side=18), data=st.data())
def test_cell_cost_matches_weighted_dijkstra(problem, data):
    grid, start, goal = problem
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    cost = rng.random(grid.shape) * data.draw(st.floats(0.0, 5.0))
    res = astar(grid, start, goal, cell_cost=cost)
    want = oracle_distance(grid.occupancy, start, goal, CCW, cost=cost)
    if math.isinf(want):
        assert not res.reached
        return
    assert res.reached
    cells = check_path(res, grid, start, goal, CCW)
    got = sum(math.hypot(*(b - a)) * (1.0 + cost[b[0], b[1]]) for a, b in zip(cells[:-1], cells[1:]))
    assert got == pytest.approx(want, rel=1e-9, abs=1e-12)


@SETTINGS
@given(problem=problems(max_side=18), data=st.data())
def test_f_bias(problem, data):
    grid, start, goal = problem
    opt = oracle_distance(grid.occupancy, start, goal, CCW)
    # a constant bias shifts every f equally: still optimal
    const = np.full(grid.shape, data.draw(st.floats(-10, 10)))
    res = astar(grid, start, goal, f_bias=const)
    assert_matches_oracle(res, opt, grid)
    # any bias: still a valid path when one exists, never shorter than optimal
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    bias = rng.random(grid.shape) * data.draw(st.floats(0.0, 20.0))
    res = astar(grid, start, goal, f_bias=bias)
    assert res.reached == (not math.isinf(opt))
    if res.reached:
        check_path(res, grid, start, goal, CCW)
        assert res.length / grid.resolution >= opt - 1e-9


def test_cell_array_validation():
    occ = np.zeros((3, 4), bool)
    for kw in ("f_bias", "cell_cost"):
        with pytest.raises(ParameterError, match=kw):
            astar(occ, (0, 0), (2, 3), **{kw: np.zeros((4, 3))})
        with pytest.raises(ParameterError, match="finite"):
            astar(occ, (0, 0), (2, 3), **{kw: np.full((3, 4), np.nan)})
    with pytest.raises(ParameterError, match=">= 0"):
        astar(occ, (0, 0), (2, 3), cell_cost=np.full((3, 4), -0.5))


# ---------------------------------------------------------------------------
# 6. safety on the dilated map (paper 000, Fig. 1)
# ---------------------------------------------------------------------------
def brute_square_distance(points, occupancy, resolution=1.0, origin=(0.0, 0.0)):
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    cells = np.argwhere(occupancy)
    if len(cells) == 0:
        return np.full(len(pts), np.inf)
    x0 = origin[0] + cells[:, 1] * resolution
    y0 = origin[1] + cells[:, 0] * resolution
    px, py = pts[:, 0:1], pts[:, 1:2]
    dx = np.maximum(np.maximum(x0[None] - px, px - (x0[None] + resolution)), 0.0)
    dy = np.maximum(np.maximum(y0[None] - py, py - (y0[None] + resolution)), 0.0)
    return np.sqrt(dx * dx + dy * dy).min(axis=1)


def densify(points, per_segment=40):
    p = np.asarray(points, dtype=float)
    if len(p) < 2:
        return p
    t = np.linspace(0.0, 1.0, per_segment + 1)[:, None]
    return np.vstack([a + t * (b - a) for a, b in zip(p[:-1], p[1:])])


@pytest.mark.parametrize("kwargs", [dict(moves=8), dict(moves=4), dict(moves=6, six="hex"),
                                    dict(moves=6, six="steer")], ids=["8", "4", "hex", "steer"])
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_path_on_dilated_map_keeps_radius(kwargs, data):
    h = data.draw(sides(25))
    w = data.draw(sides(25))
    density = data.draw(st.floats(0.0, 0.15))
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    occ = rng.random((h, w)) < density
    res_m = data.draw(st.sampled_from([1.0, 0.5, 0.1, 2.5]))
    origin = (data.draw(st.floats(-10, 10)), data.draw(st.floats(-10, 10)))
    radius = data.draw(st.floats(0.0, 3.0) | st.sampled_from([0.5, 1.0, 1.5, math.sqrt(0.5)])) * res_m
    grid = GridMap(occ, res_m, origin)
    dg = dilate(grid, radius)
    free = np.argwhere(~dg.occupancy)
    if len(free) == 0:
        return
    start, goal = (tuple(int(v) for v in free[i]) for i in rng.integers(0, len(free), 2))
    res = astar(dg, start, goal, **kwargs)
    if not res.reached:
        return
    pts = densify(res.points)
    d = brute_square_distance(pts, occ, res_m, origin)
    worst = int(np.argmin(d)) if len(d) else 0
    assert (d >= radius - 1e-9).all(), f"point {pts[worst]} is {d[worst]} from an obstacle, radius {radius}"


def test_corner_cutting_on_a_dilated_map_can_touch_an_obstacle():
    # Why the corner rule matters for the safety property: one obstacle square [1, 2] x [1, 2],
    # dilation 0.5 grows nothing (the neighbours' centres are exactly 0.5 away).  The diagonal
    # (0, 1) -> (1, 2) passes through the square's corner (2, 1).
    occ = np.zeros((3, 3), dtype=bool)
    occ[1, 1] = True
    grid = GridMap(occ)
    dg = dilate(grid, 0.5)
    assert dg.occupancy.sum() == 1
    cut = astar(dg, (0, 1), (1, 2), corner_cutting=True)
    assert cut.length == pytest.approx(SQRT2)
    assert brute_square_distance(densify(cut.points), occ).min() == pytest.approx(0.0)
    safe = astar(dg, (0, 1), (1, 2))
    assert safe.length == pytest.approx(2.0)  # (0,1) -> (0,2) -> (1,2)
    assert brute_square_distance(densify(safe.points), occ).min() >= 0.5 - 1e-9


# ---------------------------------------------------------------------------
# 9. bad input, unreachable goals, trivial queries
# ---------------------------------------------------------------------------
def test_endpoint_errors_name_the_endpoint():
    occ = np.zeros((4, 5), bool)
    occ[2, 3] = True
    with pytest.raises(InvalidEndpointError, match=r"start .*off the map"):
        astar(occ, (-1, 0), (0, 0))
    with pytest.raises(InvalidEndpointError, match=r"start .*off the map"):
        astar(occ, (0, 5), (0, 0))
    with pytest.raises(InvalidEndpointError, match=r"goal .*inside an obstacle"):
        astar(occ, (0, 0), (2, 3))
    with pytest.raises(InvalidEndpointError, match=r"goal .*off the map"):
        astar(occ, (0, 0), (4, 0))
    with pytest.raises(InvalidEndpointError, match=r"start .*inside an obstacle"):
        astar(occ, (2, 3), (0, 0))


@pytest.mark.parametrize("kwargs,match", [
    (dict(moves=5), "moves"), (dict(moves=0), "moves"), (dict(moves="8"), "moves"),
    (dict(heuristic="bogus"), "heuristic"), (dict(weight=-0.5), "weight"),
    (dict(weight=float("nan")), "weight"), (dict(weight=float("inf")), "weight"),
])
def test_bad_parameters(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        astar(np.zeros((3, 3), bool), (0, 0), (2, 2), **kwargs)


@pytest.mark.parametrize("kwargs", [dict(moves=8), dict(moves=4), dict(moves=6, six="hex"),
                                    dict(moves=6, six="steer"), dict(allowed_turns=(0, 90))])
def test_walled_off_goal_is_no_path_not_an_error(kwargs):
    occ = np.zeros((7, 7), bool)
    occ[2:5, 2:5] = True
    occ[3, 3] = False  # goal inside a closed 3 x 3 ring
    res = astar(occ, (0, 0), (3, 3), **kwargs)
    assert not res.reached and not res and res.outcome == "no_path"
    assert math.isnan(res.length) and len(res.cells) == 0
    # every free cell outside the ring (49 - 9 = 40) is reachable and expanded before giving up:
    # once each in a cell search, at least once in a heading search
    if "allowed_turns" not in kwargs and kwargs.get("six") != "steer":
        assert res.expanded == 40
    elif "allowed_turns" not in kwargs:
        assert res.expanded >= 40
    d = res.to_dict()
    assert d["length"] is None and d["reached"] is False
    json.dumps(d)


@pytest.mark.parametrize("kwargs", [dict(moves=8), dict(moves=4), dict(moves=6, six="steer", start_heading=1.0)])
def test_start_equals_goal(kwargs):
    occ = np.zeros((3, 3), bool)
    res = astar(GridMap(occ, resolution=0.5, origin=(1, 1)), (1, 2), (1, 2), **kwargs)
    assert res.reached and res.length == 0.0
    assert res.cells.tolist() == [[1, 2]]
    assert res.points.tolist() == [[2.25, 1.75]]


def test_turning_points_by_hand():
    # east, east, north, north, north-east: direction changes at the 3rd and 5th cells
    cells = [(0, 0), (0, 1), (0, 2), (1, 2), (2, 2), (3, 3)]
    assert count_turns(cells) == 2
    assert count_turns(cells[:3]) == 0
    assert count_turns(cells[:2]) == 0


# ---------------------------------------------------------------------------
# 4. MovingAI benchmark scenarios (optimal lengths from the files)
# ---------------------------------------------------------------------------
MOVINGAI_ROWS = 2000  # rows of one file the default suite solves


@pytest.mark.parametrize("planner", ["astar", "jps"])
def test_movingai_every_row(movingai_pair, planner, request):
    # astar's defaults are the files' rule: eight directions, octile heuristic, no corner cutting.
    # Every row of files up to MOVINGAI_ROWS rows, split over the machine's cores; a larger file (the
    # 512 x 512 maze has 9,730 rows, 4 minutes here) gets every k-th row, which still takes rows from each of
    # its length buckets of ten, unless slow tests are asked for (--runslow, HYBRIDPLAN_RUN_SLOW=1): then every row.
    import math
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor

    from oracles import movingai_disagreements

    map_path, scen_path = movingai_pair
    rows = read_movingai_scen(scen_path)  # read once here, not in every worker
    n = len(rows)
    assert n, f"{scen_path} has no scenario rows"
    every = request.config.getoption("--runslow") or os.environ.get("HYBRIDPLAN_RUN_SLOW") == "1"
    step = 1 if every else max(1, math.ceil(n / MOVINGAI_ROWS))
    rows = rows[::step]
    workers = max(1, min(os.cpu_count() or 1, 4))
    chunks = [rows[k::workers * 4] for k in range(workers * 4)]  # interleaved: each takes long and short rows
    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork")) as pool:
        parts = pool.map(movingai_disagreements, [map_path] * len(chunks), chunks, [planner] * len(chunks))
        bad = [row for part in parts for row in part]
    assert not bad, f"{len(bad)} of {len(rows)} rows (every {step}) disagree, e.g. {bad[:5]}"


# ---------------------------------------------------------------------------
# Jump point search and the search's own machinery
# ---------------------------------------------------------------------------
@SETTINGS
@given(problem=problems(max_side=30, max_density=0.5))
def test_jps_matches_dijkstra(problem):
    grid, start, goal = problem
    res = jps(grid, start, goal)
    assert_matches_oracle(res, oracle_distance(grid.occupancy, start, goal, MOVE_SETS["8"], False), grid)
    if res.reached:
        check_path(res, grid, start, goal, MOVE_SETS["8"], False)


def test_jps_expands_fewer_nodes_than_astar_on_open_ground():
    occ = np.zeros((60, 80), dtype=bool)
    occ[10:50, 40] = True
    a, j = astar(occ, (30, 5), (30, 75)), jps(occ, (30, 5), (30, 75))
    assert j.length == pytest.approx(a.length, rel=1e-12)
    assert j.expanded * 5 < a.expanded


@pytest.mark.parametrize("planner", [partial(astar, open_list="heap"), partial(astar, open_list="buckets"), jps],
                         ids=["astar-heap", "astar-buckets", "jps"])
def test_search_grows_a_full_heap_and_stays_exact(planner, monkeypatch):
    # A fresh workspace whose heap (or bucket entry pool) holds 16 entries: the search must grow it and resume.
    local = type(buffers._local)()
    monkeypatch.setattr(buffers, "_local", local)
    rng = np.random.default_rng(3)
    occ = rng.random((70, 70)) < 0.2
    occ[0, 0] = occ[69, 69] = False
    ws = buffers.workspace(occ.size)
    ws.heap_key, ws.heap_state = np.empty(16), np.empty(16, dtype=np.int32)
    ws.e_state, ws.e_g, ws.e_next = np.empty(16, dtype=np.int32), np.empty(16), np.empty(16, dtype=np.int32)
    res = planner(occ, (0, 0), (69, 69))
    assert len(ws.e_state if res.info.get("open_list") == "buckets" else ws.heap_key) > 16
    assert_matches_oracle(res, oracle_distance(occ, (0, 0), (69, 69), MOVE_SETS["8"], False), GridMap(occ))


def test_record_searched_gives_the_expanded_cells():
    occ = np.zeros((20, 20), dtype=bool)
    occ[3:17, 10] = True
    res = astar(occ, (10, 2), (10, 18), record_searched=True, open_list="heap")
    searched = res.arrays["searched"]
    assert len(searched) == res.expanded  # one state per cell without headings; the goal is not expanded
    fast = astar(occ, (10, 2), (10, 18), record_searched=True)
    assert fast.info["open_list"] == "buckets"  # counts a reopened cell once in searched, again in expanded
    assert 0 < len(fast.arrays["searched"]) <= fast.expanded and (10, 18) not in set(map(tuple, fast.arrays["searched"].tolist()))
    assert not occ[searched[:, 0], searched[:, 1]].any()
    assert (10, 18) not in set(map(tuple, searched.tolist())) and (10, 2) in set(map(tuple, searched.tolist()))
    assert "searched" not in res.to_dict()



def test_open_lists_and_methods_agree_and_say_which_ran():
    rng = np.random.default_rng(11)
    occ = rng.random((90, 120)) < 0.3
    pairs = random_free_pairs(GridMap(occ), 12, seed=2)
    for a, b in pairs:
        a, b = tuple(a), tuple(b)
        runs = {"buckets": astar(occ, a, b), "heap": astar(occ, a, b, open_list="heap"),
                "jps": astar(occ, a, b, method="jps"), "auto": astar(occ, a, b, method="auto")}
        assert runs["buckets"].info["open_list"] == "buckets" and runs["heap"].info["open_list"] == "heap"
        assert runs["jps"].info["method"] == "jps" and runs["auto"].info["method"] in ("astar", "jps")
        for r in runs.values():
            assert r.length == pytest.approx(runs["heap"].length, rel=1e-9)
            check_path(r, GridMap(occ), a, b, MOVE_SETS["8"], False)
    # where buckets do not apply, auto takes the heap and an explicit request is an error
    assert astar(occ, a, b, weight=1.5).info["open_list"] == "heap"
    assert astar(occ, a, b, moves=6).info["open_list"] == "heap"
    assert astar(occ, a, b, method="auto", moves=4).info["method"] == "astar"
    for bad in (dict(open_list="buckets", weight=2.0), dict(open_list="buckets", heuristic="manhattan"),
                dict(method="jps", moves=4), dict(method="jps", corner_cutting=True), dict(method="fast"),
                dict(open_list="list")):
        with pytest.raises(ParameterError):
            astar(occ, a, b, **bad)


def test_jps_on_open_ground_does_not_scan_the_map_for_a_short_query():
    # Unbounded diagonal jumps would scan nearly every cell of an empty map before popping a goal three cells away
    # (each of the four quadrants, row by row); bounded ones scan a few strips.  The answer stays the shortest.
    n = 300
    occ = np.zeros((n, n), dtype=bool)
    for start, goal in [((150, 150), (152, 151)), ((10, 290), (13, 288)), ((150, 150), (150, 153))]:
        res = jps(occ, start, goal)
        assert res.length == pytest.approx(oracle_distance(occ, start, goal, MOVE_SETS["8"], False), rel=1e-9)
        assert res.info["scanned"] < n * n / 4, res.info["scanned"]
    # a long diagonal run across open ground: the stops on the way add jump points, not length
    res = jps(occ, (0, 0), (n - 1, n - 1))
    assert res.length == pytest.approx((n - 1) * SQRT2, rel=1e-9) and len(res.cells) == n
