"""Tests of hybridplan.repro.paper003: paper 003's 2 m world, the length sweeps and the exact shortest length.

The exact length round a grown rectangle is checked against an independent
computation: the visibility graph of the obstacle's corners searched with
``scipy.sparse.csgraph.dijkstra``.  A square dilation is a polygon, so the
two must agree to rounding; a disc dilation is bracketed between the graphs
of an inscribed and a circumscribed polygon.  Grid A* is checked against the
exact octile length, which it must approach as the cells shrink and can
never undercut by more than the discretisation allows.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from hybridplan import data_path
from hybridplan.exceptions import InvalidEndpointError, ParameterError, SceneError
from hybridplan.world.grid import GridMap
from hybridplan.world.dilation import dilate
from hybridplan.repro.paper003 import apf_lengths, astar_2m, astar_lengths, dilation_for_length, exact_length_2m, planning_grid_2m, world_2m
from hybridplan.world.dilation import dilate_square
from hybridplan.repro.exact_length import octile_norm, shortest_length_around_rect

SQRT2 = math.sqrt(2.0)


# ---------------------------------------------------------------------------
# An independent oracle: visibility graph + Dijkstra round a convex polygon
# ---------------------------------------------------------------------------
def _enters_open_polygon(p, q, poly, eps=1e-9) -> bool:
    """Cyrus-Beck: does the segment p-q meet the interior of the convex polygon (anticlockwise vertices)?"""
    e = np.roll(poly, -1, axis=0) - poly
    n = np.stack([e[:, 1], -e[:, 0]], axis=1) / np.hypot(e[:, 0], e[:, 1])[:, None]  # outward normals
    num = np.einsum("ij,ij->i", n, poly) - eps - n @ p  # inside: n.(p + t d) < n.a - eps
    den = n @ (q - p)
    flat = np.abs(den) < 1e-15
    if (flat & (num <= 0)).any():
        return False
    t = num[~flat] / den[~flat]
    t1 = min(1.0, t[den[~flat] > 0].min(initial=np.inf))
    t0 = max(0.0, t[den[~flat] < 0].max(initial=-np.inf))
    return t1 - t0 > 1e-12


def _blocked_pairs(nodes, poly, eps=1e-9) -> np.ndarray:
    """``_enters_open_polygon`` for every pair of ``nodes`` at once (the same Cyrus-Beck clip, in arrays)."""
    e = np.roll(poly, -1, axis=0) - poly
    n = np.stack([e[:, 1], -e[:, 0]], axis=1) / np.hypot(e[:, 0], e[:, 1])[:, None]
    num = (np.einsum("ij,ij->i", n, poly) - eps)[None, :] - nodes @ n.T          # (node i, edge)
    den = (nodes @ n.T)[None, :, :] - (nodes @ n.T)[:, None, :]                 # (i, j, edge): n.(q - p)
    num = np.broadcast_to(num[:, None, :], den.shape)
    flat = np.abs(den) < 1e-15
    outside = (flat & (num <= 0)).any(axis=2)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(flat, np.nan, num / den)
    t1 = np.minimum(1.0, np.where(~flat & (den > 0), t, np.inf).min(axis=2))
    t0 = np.maximum(0.0, np.where(~flat & (den < 0), t, -np.inf).max(axis=2))
    return ~outside & (t1 - t0 > 1e-12)


def _vg_length(start, goal, poly, metric) -> float:
    nodes = np.vstack([start, goal, poly])
    d = nodes[None, :, :] - nodes[:, None, :]
    if metric == "euclidean":
        length = np.hypot(d[..., 0], d[..., 1])
    else:
        length = np.array([[octile_norm(v) for v in row] for row in d])
    blocked = _blocked_pairs(nodes, poly)
    w = np.where(blocked | np.eye(len(nodes), dtype=bool), 0.0, np.maximum(length, 1e-300))
    return float(dijkstra(csr_matrix(w), indices=0)[1])


def _rounded_rect_polygons(rect, rho, m=12):
    """An inscribed and a circumscribed polygon of the rectangle grown by a disc of radius rho."""
    x, y, w, h = rect
    corners = [(x + w, y, -math.pi / 2), (x + w, y + h, 0.0), (x, y + h, math.pi / 2), (x, y, math.pi)]
    inner, outer = [], []
    delta = (math.pi / 2) / m
    for cx, cy, th0 in corners:
        for j in range(m + 1):
            th = th0 + j * delta
            inner.append((cx + rho * math.cos(th), cy + rho * math.sin(th)))
        for j in range(m):
            th = th0 + (j + 0.5) * delta
            rr = rho / math.cos(delta / 2)
            outer.append((cx + rr * math.cos(th), cy + rr * math.sin(th)))
    return np.array(inner), np.array(outer)


def _random_cases(seed, n):
    """Rectangles, radii and endpoints round them, mostly on opposite sides (so the obstacle is in the way)."""
    rng = np.random.default_rng(seed)
    cases = []
    while len(cases) < n:
        rect = (rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(0.1, 1.5), rng.uniform(0.1, 1.5))
        rho = float(rng.choice([0.0, rng.uniform(0.0, 0.8)]))
        centre = np.array([rect[0] + rect[2] / 2, rect[1] + rect[3] / 2])
        a = rng.uniform(0, 2 * np.pi)
        b = a + np.pi + rng.uniform(-1.2, 1.2)
        p = centre + rng.uniform(0.5, 2.5) * np.array([np.cos(a), np.sin(a)])
        q = centre + rng.uniform(0.5, 2.5) * np.array([np.cos(b), np.sin(b)])
        try:
            shortest_length_around_rect(p, q, rect, rho)
            shortest_length_around_rect(p, q, rect, rho, shape="square")
        except InvalidEndpointError:
            continue
        cases.append((p, q, rect, rho))
    return cases


CASES = _random_cases(3, 150)


def test_random_cases_mostly_have_the_obstacle_in_the_way():
    # the comparison below is only worth something if most segments are blocked
    blocked = sum(shortest_length_around_rect(p, q, rect, rho) > np.hypot(*(q - p)) + 1e-9
                  for p, q, rect, rho in CASES)
    assert len(CASES) // 2 < blocked < len(CASES)  # and a few are not


@pytest.mark.parametrize("metric", ["euclidean", "octile"])
def test_square_dilation_equals_the_visibility_graph(metric):
    for p, q, (x, y, w, h), r in CASES:
        poly = np.array([(x - r, y - r), (x + w + r, y - r), (x + w + r, y + h + r), (x - r, y + h + r)])
        exact = shortest_length_around_rect(p, q, (x, y, w, h), r, shape="square", metric=metric)
        assert exact == pytest.approx(_vg_length(p, q, poly, metric), abs=1e-9)


@pytest.mark.parametrize("metric", ["euclidean", "octile"])
def test_disc_dilation_lies_between_inscribed_and_circumscribed_polygons(metric):
    for p, q, rect, rho in CASES[:80]:
        exact = shortest_length_around_rect(p, q, rect, rho, metric=metric)
        if rho == 0:
            x, y, w, h = rect
            poly = np.array([(x, y), (x + w, y), (x + w, y + h), (x, y + h)])
            assert exact == pytest.approx(_vg_length(p, q, poly, metric), abs=1e-9)
            continue
        inner, outer = _rounded_rect_polygons(rect, rho)
        lo_ = _vg_length(p, q, inner, metric)
        hi_ = _vg_length(p, q, outer, metric)
        if any(_enters_open_polygon(pt, pt + 1e-12, outer) for pt in (p, q)):
            hi_ = math.inf  # an endpoint within the polygon's sliver outside the disc: no upper bound
        assert lo_ - 1e-9 <= exact <= hi_ + 1e-9
        if math.isfinite(hi_):
            assert hi_ - lo_ < 0.01 * rho + 1e-9  # the bracket is tight, so the test has teeth


def test_exact_length_simple_facts():
    rect = (0.0, 0.0, 1.0, 1.0)
    # a quarter circle round a corner, and straight when nothing is in the way
    assert shortest_length_around_rect((1.0, -1.0), (2.0, 0.0), rect, 1.0) == pytest.approx(math.pi / 2)
    assert shortest_length_around_rect((-1.0, 2.0), (3.0, 2.0), rect, 0.5) == pytest.approx(4.0)
    # from corner to corner across the diagonal: along two sides
    assert shortest_length_around_rect((1.0, 0.0), (0.0, 1.0), rect) == pytest.approx(2.0)
    # a path straight across the square's middle: round two corners, both ways alike
    assert shortest_length_around_rect((-1.0, 0.5), (2.0, 0.5), rect) == pytest.approx(1.0 + 2 * math.hypot(1.0, 0.5))
    assert shortest_length_around_rect((-1.0, 0.5), (2.0, 0.5), rect, 0.5, shape="square") == pytest.approx(
        1.0 + 1.0 + 2 * math.hypot(0.5, 1.0))
    for p, q, rect_, rho in CASES[:40]:
        a = shortest_length_around_rect(p, q, rect_, rho)
        assert a == pytest.approx(shortest_length_around_rect(q, p, rect_, rho), abs=1e-12)  # symmetric
        assert a >= np.hypot(*(q - p)) - 1e-12
        assert shortest_length_around_rect(p, q, rect_, rho, shape="square") >= a - 1e-12  # the square holds the disc
        o = shortest_length_around_rect(p, q, rect_, rho, metric="octile")
        assert a - 1e-12 <= o <= a / math.cos(math.pi / 8) + 1e-12


def test_octile_arc_length_matches_quadrature():
    # Start and goal on the rounded corner itself: the shortest path is the arc between them, and its octile
    # length is the integral of the octile norm of the unit tangent (taken here by quadrature).
    from scipy.integrate import quad

    rect, rho = (0.0, 0.0, 1.0, 1.0), 0.7
    for t1, t2 in ((0.1, 0.7), (math.pi / 4 + 0.05, math.pi / 2 - 0.02), (0.3, 1.4), (0.0, math.pi / 2)):
        p = np.array([1.0, 1.0]) + rho * np.array([math.cos(t1), math.sin(t1)])
        q = np.array([1.0, 1.0]) + rho * np.array([math.cos(t2), math.sin(t2)])
        want = rho * quad(lambda t: octile_norm((-math.sin(t), math.cos(t))), t1, t2, points=[math.pi / 4])[0]
        assert shortest_length_around_rect(p, q, rect, rho, metric="octile") == pytest.approx(want, abs=1e-10)
        assert shortest_length_around_rect(p, q, rect, rho) == pytest.approx(rho * (t2 - t1), abs=1e-10)


def test_a_barely_blocked_segment_costs_barely_more_than_its_length():
    n, u = np.array([-1.0, -1.0]) / SQRT2, np.array([1.0, -1.0]) / SQRT2
    for depth in (2e-9, 1e-8, 1e-6):
        p, q = (0.5 - depth) * n + 2 * u, (0.5 - depth) * n - 2 * u  # cuts the rounded corner at (0, 0)
        assert shortest_length_around_rect(p, q, (0.0, 0.0, 1.0, 1.0), 0.5) == pytest.approx(4.0, abs=1e-3)


def test_exact_length_grows_with_the_radius_in_the_2m_world():
    radii = np.linspace(0.0, 0.45, 46)
    for shape in ("disc", "square"):
        lengths = [exact_length_2m(r, shape=shape) for r in radii if shape == "disc" or r <= 0.35]
        assert np.all(np.diff(lengths) > 0)
    assert exact_length_2m(0.0) == pytest.approx(math.hypot(0.35, 0.65) + math.hypot(0.6, 0.4))  # via (1.15, 1.15)
    assert exact_length_2m(0.3, shape="square") == pytest.approx(math.hypot(0.05, 0.95) + math.hypot(0.9, 0.1))


def test_dilation_for_length_inverts_the_exact_length():
    for metric in ("euclidean", "octile"):
        for shape in ("disc", "square"):
            r = dilation_for_length(1.7, shape=shape, metric=metric)
            assert 0 < r < 0.5
            assert exact_length_2m(r, shape=shape, metric=metric) == pytest.approx(1.7, abs=1e-9)
    with pytest.raises(ParameterError, match="no dilation gives"):
        dilation_for_length(1.4)
    with pytest.raises(ParameterError, match="no dilation gives"):
        dilation_for_length(float("nan"))


# ---------------------------------------------------------------------------
# The world on a grid
# ---------------------------------------------------------------------------
def test_scene_file_matches_the_papers_world():
    data = yaml.safe_load(data_path("ucsd-2m.yaml").read_text())
    res = data["resolution"]
    assert [s * res for s in data["size"]] == pytest.approx([2.0, 2.0])
    (obstacle,) = data["obstacles"]
    x, y, w, h = obstacle["rect"]
    assert (w, h) == pytest.approx((0.3, 0.3)) and (x + w / 2, y + h / 2) == pytest.approx((1.0, 1.0))
    assert data["start"] == pytest.approx([1.5, 0.5, math.pi / 2])
    assert data["goal"] == pytest.approx([0.55, 1.55, math.pi])
    assert data["robot_radius"] == pytest.approx(0.3)


@pytest.mark.parametrize("res", [0.1, 0.05, 0.03, 0.025, 0.0125])
def test_world_at_any_resolution_covers_the_obstacle_and_keeps_the_endpoints(res):
    s = world_2m(res)
    assert s.grid.resolution == res and s.grid.width == math.ceil(2.0 / res - 1e-9)
    assert s.grid.extent[1] >= 2.0 - 1e-12
    # conservative raster: every cell centre inside the obstacle is blocked, none beyond one cell from it
    centres = s.grid.cell_to_world(np.argwhere(np.ones(s.grid.shape, dtype=bool))).reshape(*s.grid.shape, 2)
    d = np.max(np.abs(centres - 1.0), axis=-1)
    assert s.grid.occupancy[d < 0.15].all() and not s.grid.occupancy[d > 0.15 + res].any()
    assert s.start_xy == (1.5, 0.5) and s.goal_xy == (0.55, 1.55)


def test_dilate_square_matches_brute_force():
    rng = np.random.default_rng(5)
    for _ in range(20):
        occ = rng.random((9, 11)) < 0.08
        grid = GridMap(occ, resolution=0.1)
        for r in (0.0, 0.05, 0.1, 0.16, 0.25):
            out = dilate_square(grid, r).occupancy
            want = occ.copy()
            obs = np.argwhere(occ)
            for cell in np.argwhere(~occ):
                if len(obs):
                    cheb = np.abs(obs - cell).max(axis=1) * 0.1 - 0.05  # centre to the square's edge
                    want[tuple(cell)] = cheb.min() < r - 1e-12
            assert (out == want).all()
            assert (dilate(grid, r).occupancy <= out).all()  # the disc lies within the square


def test_grid_astar_never_undercuts_the_exact_length_by_more_than_the_cells_allow():
    # Every free cell centre is >= r from the obstacle; a move's points are within res/sqrt2 of a free centre
    # (res/2 in the max norm), so the path clears the obstacle grown by r - res/sqrt2 (square: r - res/2).  Its
    # length is its octile length, and start and goal sit within res/2 per axis of their cell centres.
    for shape, slack in (("disc", 1 / SQRT2), ("square", 0.5)):
        df = astar_lengths([0.0, 0.05, 0.1, 0.2, 0.3], [0.1, 0.07, 0.05, 0.04, 0.03, 0.02, 0.01], shape=shape)
        df = df[df.reached]
        assert len(df) >= 30
        for row in df.itertuples():
            bound = exact_length_2m(max(row.dilation - slack * row.resolution, 0.0), shape=shape, metric="octile")
            assert row.length >= bound - SQRT2 * row.resolution - 1e-9, row
            assert row.length >= row.exact - SQRT2 * row.resolution - 1e-9  # and so the Euclidean optimum


@pytest.mark.parametrize("shape", ["disc", "square"])
def test_grid_astar_converges_to_the_octile_length_as_the_cells_shrink(shape):
    ress = [0.1, 0.05, 0.025, 0.01, 0.005]
    df = astar_lengths([0.0, 0.1, 0.2, 0.3], ress, shape=shape)
    err = (df["length"] - df["octile_limit"]).abs()
    assert (err <= 3.0 * df["resolution"]).all()
    finest = df["resolution"] == 0.005
    # the path runs from the exact poses: its end runs are straight chords, within 1.5 cells of the limit
    assert (err[finest] < 1.5 * 0.005).all()
    # ... and not to the Euclidean length: eight directions cannot draw the slanted tangents
    assert ((df["length"] - df["exact"])[finest] > 0.03).all()


def test_grid_astar_length_grows_with_the_dilation():
    df = astar_lengths(np.arange(0.0, 0.36, 0.02), [0.05, 0.02])
    for _, g in df.groupby("resolution"):
        assert g["reached"].all()
        assert np.all(np.diff(g["length"].to_numpy()) >= -1e-12)
        assert (g["min_clearance"] >= g["dilation"] - 1e-9).all()


def test_astar_2m_reports_blocked_endpoints_and_smoothing():
    row = astar_2m(0.05, 0.6)
    assert row["outcome"] == "endpoint_blocked" and not row["reached"] and math.isnan(row["length"])
    row = astar_2m(0.05, 0.3, smoothing="bspline", smoothing_params={"order": 4})
    assert row["reached"] and row["smoothed_length"] <= row["length"] + 1e-9
    assert set(row) >= {"smoothed_clearance", "smoothed_collides"}


def test_planning_grid_2m_shapes():
    s = world_2m(0.05)
    disc, square = planning_grid_2m(s, 0.3), planning_grid_2m(s, 0.3, "square")
    assert (disc.occupancy <= square.occupancy).all() and square.occupancy.sum() > disc.occupancy.sum()
    assert int(square.occupancy.sum()) == 18 * 18  # 0.3 m + 2 x 0.3 m, in 5 cm cells


def test_apf_lengths_rows():
    df = apf_lengths([0.001, 0.01, 1.0], [0.2, 0.5], resolution=0.05)
    assert list(df.columns) == ["k_rep", "d0", "outcome", "reached", "length", "min_clearance", "goal_distance"]
    assert len(df) == 6
    assert (df.loc[df.reached, "goal_distance"] == 0).all()
    assert (df.loc[~df.reached, "goal_distance"] > 0).all()
    # a stronger, wider repulsion keeps further away
    assert df.iloc[-1]["min_clearance"] > df.iloc[2]["min_clearance"]


# ---------------------------------------------------------------------------
# Bad input
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("res", [0.0, -0.05, float("nan"), float("inf"), "fine", 1.5])
def test_world_rejects_bad_resolutions(res):
    with pytest.raises(ParameterError, match="resolution"):
        world_2m(res)


@pytest.mark.parametrize("call", [
    lambda: world_2m(0.05, -0.1),
    lambda: astar_2m(0.05, -0.3),
    lambda: astar_lengths([0.1, -0.1], [0.05]),
    lambda: astar_lengths([], [0.05]),
    lambda: astar_lengths([0.1], [0.05, 0.0]),
    lambda: astar_lengths([0.1], [0.05], shape="hex"),
    lambda: apf_lengths([-1.0], [0.3]),
    lambda: apf_lengths([1.0], [0.0]),
    lambda: dilate_square(GridMap(np.zeros((3, 3), dtype=bool)), -1.0),
    lambda: shortest_length_around_rect((0, 0), (3, 3), (1, 1, 1, 1), -0.1),
    lambda: shortest_length_around_rect((0, 0), (3, 3), (1, 1, 0, 1)),
    lambda: shortest_length_around_rect((0, 0), (3, 3), (1, 1, 1)),
    lambda: shortest_length_around_rect((0, 0), (3, 3), (1, 1, 1, 1), metric="manhattan"),
    lambda: shortest_length_around_rect((0, float("nan")), (3, 3), (1, 1, 1, 1)),
    lambda: exact_length_2m(0.1, shape="round"),
])
def test_bad_parameters_raise_parameter_error(call):
    with pytest.raises(ParameterError):
        call()


def test_endpoint_inside_the_grown_obstacle_raises():
    with pytest.raises(InvalidEndpointError, match="start"):
        shortest_length_around_rect((1.5, 1.5), (3, 3), (1, 1, 1, 1))
    with pytest.raises(InvalidEndpointError, match="goal"):
        shortest_length_around_rect((0, 0), (2.2, 1.5), (1, 1, 1, 1), 0.3)
    with pytest.raises(InvalidEndpointError):
        exact_length_2m(0.6)


def test_missing_scene_file_raises_scene_error(tmp_path):
    with pytest.raises(SceneError, match="not found"):
        world_2m(0.05, scene_file=tmp_path / "nope.yaml")


def test_the_pairwise_visibility_oracle_agrees_with_the_segment_by_segment_clip():
    rng = np.random.default_rng(4)
    for p, q, rect, rho in [c for c in CASES if c[3] > 0][:4]:
        _, outer = _rounded_rect_polygons(rect, rho)
        nodes = np.vstack([p, q, outer, rng.uniform(-2, 3, size=(10, 2))])
        blocked = _blocked_pairs(nodes, outer)
        i, j = rng.integers(0, len(nodes), size=(2, 600))
        i, j = i[i != j], j[i != j]  # a node to itself is no segment (_vg_length leaves it out)
        one_by_one = np.array([_enters_open_polygon(nodes[a], nodes[b], outer) for a, b in zip(i, j)])
        assert (blocked[i, j] == one_by_one).all() and one_by_one.any() and not one_by_one.all()
