"""GridMap conventions, clearance, dilation, point clearance and inflation cost.

Every expected value here comes from an independent brute force written in this
file (distance from a point to an axis-aligned square, minimised over every
occupied cell) or is derived by hand in a comment.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hybridplan.exceptions import HybridPlanError, InvalidEndpointError, MapError, ParameterError
from hybridplan.world.dilation import INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, clearance_field, dilate, inflation_cost, point_clearance
from hybridplan.world.grid import GridMap

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


# ---------------------------------------------------------------------------
# Independent oracles
# ---------------------------------------------------------------------------
def brute_square_distance(points, occupancy, resolution=1.0, origin=(0.0, 0.0)):
    """Distance from each world point to the nearest closed obstacle square (inf if none)."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    cells = np.argwhere(np.asarray(occupancy, dtype=bool))
    if len(cells) == 0:
        return np.full(len(pts), np.inf)
    ox, oy = origin
    x0 = ox + cells[:, 1] * resolution
    y0 = oy + cells[:, 0] * resolution
    px = pts[:, 0:1]
    py = pts[:, 1:2]
    dx = np.maximum(np.maximum(x0[None, :] - px, px - (x0[None, :] + resolution)), 0.0)
    dy = np.maximum(np.maximum(y0[None, :] - py, py - (y0[None, :] + resolution)), 0.0)
    return np.sqrt(dx * dx + dy * dy).min(axis=1)


def centres(shape, resolution, origin):
    h, w = shape
    rows, cols = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    return np.stack([origin[0] + (cols.ravel() + 0.5) * resolution,
                     origin[1] + (rows.ravel() + 0.5) * resolution], axis=1)


@st.composite
def placed_grids(draw, max_side=14, max_density=0.5):
    """A GridMap of random shape, obstacle density, resolution and origin."""
    h = draw(st.integers(1, max_side) | st.integers(max_side // 2, max_side))
    w = draw(st.integers(1, max_side) | st.integers(max_side // 2, max_side))
    density = draw(st.floats(0.0, max_density))
    seed = draw(st.integers(0, 2**32 - 1))
    occ = np.random.default_rng(seed).random((h, w)) < density
    res = draw(st.sampled_from([1.0, 0.5, 0.05, 2.0]) | st.floats(0.01, 10.0))
    origin = (draw(st.floats(-50, 50)), draw(st.floats(-50, 50)))
    return GridMap(occ, resolution=res, origin=origin)


# ---------------------------------------------------------------------------
# Construction and validation
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("bad", [np.zeros(5, bool), np.zeros((2, 2, 2), bool), np.zeros((0, 3), bool),
                                 np.zeros((3, 0), bool), np.array(True)])
def test_non_2d_or_empty_occupancy_is_map_error(bad):
    with pytest.raises(MapError, match="2-D"):
        GridMap(bad)


def test_non_boolean_occupancy_is_map_error():
    with pytest.raises(MapError, match="boolean"):
        GridMap(np.array([[0, 2], [1, 0]]))
    with pytest.raises(MapError):
        GridMap(np.array([["a", "b"]]))
    # 0/1 integers are accepted as a boolean mask
    g = GridMap(np.array([[0, 1], [1, 0]]))
    assert g.occupancy.dtype == bool and g.occupancy.tolist() == [[False, True], [True, False]]


@pytest.mark.parametrize("res", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_resolution_is_parameter_error(res):
    with pytest.raises(ParameterError, match="resolution"):
        GridMap(np.zeros((2, 2), bool), resolution=res)


def test_bad_origin_is_map_error():
    with pytest.raises(MapError, match="origin"):
        GridMap(np.zeros((2, 2), bool), origin=(1.0,))
    with pytest.raises(MapError, match="origin"):
        GridMap(np.zeros((2, 2), bool), origin=None)


def test_occupancy_is_copied_and_read_only():
    occ = np.zeros((3, 4), bool)
    g = GridMap(occ)
    occ[1, 1] = True
    assert not g.occupancy[1, 1]
    with pytest.raises(ValueError):
        g.occupancy[0, 0] = True
    assert g.shape == (3, 4) and g.height == 3 and g.width == 4


def test_error_family():
    for cls in (MapError, ParameterError, InvalidEndpointError):
        assert issubclass(cls, HybridPlanError) and issubclass(cls, ValueError)


# ---------------------------------------------------------------------------
# World <-> cell conventions
# ---------------------------------------------------------------------------
@settings(max_examples=60, deadline=None)
@given(res=st.sampled_from([0.05, 0.1, 0.37, 0.5, 1.0]), ox=st.floats(-50, 50), oy=st.floats(-50, 50),
       seed=st.integers(0, 2**31 - 1))
def test_array_conversions_agree_with_the_one_point_ones(res, ox, oy, seed):
    g = GridMap(np.zeros((4, 6), dtype=bool), resolution=res, origin=(ox, oy))
    rng = np.random.default_rng(seed)
    pts = np.column_stack([ox + rng.uniform(-5, 10, 40) * res * 10, oy + rng.uniform(-5, 10, 40) * res * 10])
    cells = g.world_to_cell(pts)
    assert cells.dtype == np.int64 and cells.tolist() == [list(g.world_to_cell((float(x), float(y)))) for x, y in pts]
    centres = g.cell_to_world(cells)
    assert centres.dtype == np.float64 and centres.tolist() == [list(g.cell_to_world((r, c))) for r, c in cells.tolist()]
    assert g.world_to_cell(centres).tolist() == cells.tolist()  # a centre lies in its own cell
    for kind in (np.int32, np.float64, np.uint16):  # any whole-number dtype gives the same centres
        assert np.array_equal(g.cell_to_world(np.abs(cells).astype(kind)), g.cell_to_world(np.abs(cells)))


def test_world_cell_conventions_by_hand():
    occ = np.zeros((5, 10), dtype=bool)
    occ[2, 4] = True
    g = GridMap(occ, resolution=0.5, origin=(1.0, 0.0))
    # col = floor((3.2 - 1.0) / 0.5) = floor(4.4) = 4, row = floor(1.1 / 0.5) = floor(2.2) = 2
    assert g.world_to_cell((3.2, 1.1)) == (2, 4)
    # centre of (2, 4): x = 1 + 4.5 * 0.5 = 3.25, y = 0 + 2.5 * 0.5 = 1.25
    assert g.cell_to_world((2, 4)) == pytest.approx((3.25, 1.25))
    assert not g.is_free((2, 4)) and g.is_free((2, 5))
    # row 0 is the bottom: the lowest y just above the origin is row 0, the top strip is row H-1
    assert g.world_to_cell((1.01, 0.01)) == (0, 0)
    assert g.world_to_cell((1.01, 2.49)) == (4, 0)
    assert g.world_to_cell((5.99, 2.49)) == (4, 9)
    # the lower-left corner belongs to cell (0, 0); the upper/right edges to the next cell
    assert g.world_to_cell((1.0, 0.0)) == (0, 0)
    assert g.world_to_cell((1.5, 0.5)) == (1, 1)
    assert g.extent == pytest.approx((1.0, 6.0, 0.0, 2.5))


def test_off_map_points():
    g = GridMap(np.zeros((5, 10), bool), resolution=0.5, origin=(1.0, 0.0))
    # left of the map: col -1; below: row -1; right edge: col W; top edge: row H
    assert g.world_to_cell((0.9, 1.0)) == (2, -1)
    assert g.world_to_cell((2.0, -0.1)) == (-1, 2)
    assert g.world_to_cell((6.0, 1.0)) == (2, 10)
    assert g.world_to_cell((2.0, 2.5)) == (5, 2)
    for cell in [(2, -1), (-1, 2), (2, 10), (5, 2)]:
        assert not g.in_bounds(cell)
        assert not g.is_free(cell)
        with pytest.raises(InvalidEndpointError, match="off the map"):
            g.check_free(cell, "start")
    arr = g.world_to_cell(np.array([[0.9, 1.0], [3.2, 1.1], [2.0, 2.5]]))
    assert arr.shape == (3, 2) and arr.tolist() == [[2, -1], [2, 4], [5, 2]]


def test_check_free_names_the_endpoint():
    occ = np.zeros((3, 3), bool)
    occ[1, 1] = True
    g = GridMap(occ)
    with pytest.raises(InvalidEndpointError, match=r"goal .*inside an obstacle"):
        g.check_free((1, 1), "goal")
    assert g.check_free((np.int64(0), 2.0), "start") == (0, 2)


@SETTINGS
@given(g=placed_grids(max_side=12), data=st.data())
def test_world_cell_round_trip(g, data):
    h, w = g.shape
    r = data.draw(st.integers(0, h - 1))
    c = data.draw(st.integers(0, w - 1))
    x, y = g.cell_to_world((r, c))
    assert g.world_to_cell((x, y)) == (r, c)
    res, (ox, oy) = g.resolution, g.origin
    assert x == pytest.approx(ox + (c + 0.5) * res) and y == pytest.approx(oy + (r + 0.5) * res)
    # any point strictly inside the square (away from its edges) maps to that cell
    fx = data.draw(st.floats(0.01, 0.99))
    fy = data.draw(st.floats(0.01, 0.99))
    p = (ox + (c + fx) * res, oy + (r + fy) * res)
    assert g.world_to_cell(p) == (r, c)
    # vectorised forms agree with the scalar ones
    cells = np.array([[r, c], [0, 0], [h - 1, w - 1]])
    pts = g.cell_to_world(cells)
    assert pts.shape == (3, 2)
    assert g.world_to_cell(pts).tolist() == cells.tolist()
    # a point one cell beyond each edge is off the map on the right side
    assert g.world_to_cell((ox - 0.5 * res, y)) == (r, -1)
    assert g.world_to_cell((x, oy + (h + 0.5) * res)) == (h, c)


# ---------------------------------------------------------------------------
# Clearance field
# ---------------------------------------------------------------------------
def test_clearance_field_by_hand():
    occ = np.zeros((1, 5), dtype=bool)
    occ[0, 0] = True
    # centre k + 0.5 to the square [0, 1]: k - 0.5 (k >= 1), 0 inside
    assert clearance_field(GridMap(occ)).ravel().tolist() == [0.0, 0.5, 1.5, 2.5, 3.5]
    # resolution scales the distances
    assert clearance_field(GridMap(occ, resolution=0.1)).ravel() == pytest.approx([0.0, 0.05, 0.15, 0.25, 0.35])
    # diagonal neighbour of a square: both offsets 0.5 -> sqrt(0.5)
    occ = np.zeros((3, 3), bool)
    occ[1, 1] = True
    assert clearance_field(GridMap(occ))[0, 0] == pytest.approx(math.sqrt(0.5))


def test_clearance_field_without_obstacles_is_inf():
    assert np.isinf(clearance_field(GridMap(np.zeros((4, 3), bool)))).all()


@SETTINGS
@given(g=placed_grids())
def test_clearance_field_matches_brute_force(g):
    got = clearance_field(g)
    assert got.shape == g.shape
    want = brute_square_distance(centres(g.shape, g.resolution, g.origin), g.occupancy,
                                 g.resolution, g.origin).reshape(g.shape)
    if not g.occupancy.any():
        assert np.isinf(got).all()
        return
    assert (got[g.occupancy] == 0).all()
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * g.resolution)
    # the cached property is the same field
    np.testing.assert_array_equal(g.clearance, got)


# ---------------------------------------------------------------------------
# Dilation
# ---------------------------------------------------------------------------
def test_dilate_by_hand():
    occ = np.zeros((7, 7), dtype=bool)
    occ[3, 3] = True
    g = GridMap(occ, name="m")
    # orthogonal neighbour centres are 0.5 away, diagonal ones sqrt(0.5), next ring >= 1.5
    assert dilate(g, 1.0).occupancy.sum() == 9
    assert dilate(g, 1.0).occupancy[2:5, 2:5].all()
    # exactly 1.5: the cells at distance 1.5 are not closer than 1.5, so still the 3 x 3 block
    assert dilate(g, 1.5).occupancy.sum() == 9
    # a hair more: the four cells two steps away orthogonally join (hypot(1.5, 0.5) = 1.58 does not)
    d = dilate(g, 1.5 + 1e-6).occupancy
    assert d.sum() == 13 and d[1, 3] and d[5, 3] and d[3, 1] and d[3, 5] and not d[1, 2]
    # 0.5: orthogonal neighbours are exactly 0.5 away, so nothing grows
    assert dilate(g, 0.5).occupancy.sum() == 1
    assert dilate(g, 0.0).occupancy.tolist() == occ.tolist()
    assert dilate(g, 1.0).name == "m+dilated(1)"


@pytest.mark.parametrize("r", [-0.1, -1, float("nan"), float("inf")])
def test_dilate_bad_radius_is_parameter_error(r):
    with pytest.raises(ParameterError, match="radius"):
        dilate(GridMap(np.zeros((2, 2), bool)), r)


@SETTINGS
@given(g=placed_grids(), frac=st.floats(0.0, 4.0) | st.sampled_from([0.5, 1.0, 1.5, 2.0]))
def test_dilate_matches_brute_force(g, frac):
    radius = frac * g.resolution
    dg = dilate(g, radius)
    assert dg.shape == g.shape and dg.resolution == g.resolution and dg.origin == g.origin
    bf = brute_square_distance(centres(g.shape, g.resolution, g.origin), g.occupancy,
                               g.resolution, g.origin).reshape(g.shape)
    want = g.occupancy | (bf < radius)
    # cells whose distance equals the radius to rounding error may go either way
    ambiguous = np.abs(bf - radius) <= 1e-9 * max(1.0, radius)
    assert ((dg.occupancy == want) | ambiguous).all()
    # the original obstacles are kept and every free cell centre keeps the radius
    assert (dg.occupancy >= g.occupancy).all()
    assert (bf[~dg.occupancy] >= radius - 1e-9 * max(1.0, radius)).all()


# ---------------------------------------------------------------------------
# Point clearance
# ---------------------------------------------------------------------------
def test_point_clearance_by_hand():
    occ = np.zeros((3, 3), dtype=bool)
    occ[1, 1] = True
    g = GridMap(occ)
    # the square is [1, 2] x [1, 2]: (0, 0) is sqrt(2) from its corner, (1.5, 0.5) 0.5 below it
    got = point_clearance(g, [[0.0, 0.0], [1.5, 0.5], [1.5, 1.5], [1.0, 1.5], [5.0, 1.5]])
    assert got == pytest.approx([math.sqrt(2), 0.5, 0.0, 0.0, 3.0])
    assert point_clearance(g, (1.5, 0.5)).shape == (1,)
    assert np.isinf(point_clearance(GridMap(np.zeros((2, 2), bool)), [[0.3, 0.3]])).all()
    with pytest.raises(ParameterError):
        point_clearance(g, [[1.0, 2.0, 3.0]])


def test_point_clearance_off_map_next_to_a_thick_border_wall():
    # Columns 0 and 1 are solid; a point left of the map is 0.5 from column 0's squares.
    occ = np.zeros((3, 3), dtype=bool)
    occ[:, :2] = True
    g = GridMap(occ)
    pts = [[-0.5, 1.5], [-2.0, -2.0], [1.5, -0.5], [2.5, 1.5]]
    np.testing.assert_allclose(point_clearance(g, pts), brute_square_distance(pts, occ), atol=1e-12)
    assert point_clearance(g, pts)[0] == pytest.approx(0.5)


def test_point_clearance_on_a_fully_occupied_map():
    g = GridMap(np.ones((2, 2), dtype=bool))
    # inside an obstacle: 0; one metre left of the map: 1
    assert point_clearance(g, [[0.5, 0.5], [-1.0, 0.5]]) == pytest.approx([0.0, 1.0])


@SETTINGS
@given(g=placed_grids(), data=st.data())
def test_point_clearance_matches_brute_force(g, data):
    h, w = g.shape
    res, (ox, oy) = g.resolution, g.origin
    n = data.draw(st.integers(1, 40))
    seed = data.draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    # points on and around the map (up to three cells beyond each edge), plus cell corners
    pts = np.column_stack([ox + rng.uniform(-3, w + 3, n) * res, oy + rng.uniform(-3, h + 3, n) * res])
    corners = np.column_stack([ox + rng.integers(-1, w + 2, 5) * res, oy + rng.integers(-1, h + 2, 5) * res])
    pts = np.vstack([pts, corners])
    got = point_clearance(g, pts)
    want = brute_square_distance(pts, g.occupancy, res, g.origin)
    assert got.shape == (len(pts),)
    if not g.occupancy.any():
        assert np.isinf(got).all()
        return
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9 * res)


# ---------------------------------------------------------------------------
# Inflation cost (Nav2 inflation layer form)
# ---------------------------------------------------------------------------
def test_inflation_cost_by_hand():
    occ = np.zeros((1, 6), dtype=bool)
    occ[0, 0] = True
    # clearances 0, 0.5, 1.5, 2.5, 3.5, 4.5; inscribed 0.5, inflation 3.0, factor 1:
    #   0 -> 254; 0.5 <= 0.5 -> 253; 1.5 -> floor(252 e^-1) = floor(92.70) = 92;
    #   2.5 -> floor(252 e^-2) = floor(34.10) = 34; 3.5 and 4.5 are beyond 3.0 -> 0
    cost = inflation_cost(GridMap(occ), 0.5, 3.0, 1.0)
    assert cost.dtype == np.uint8 and cost.shape == (1, 6)
    assert cost.ravel().tolist() == [254, 253, 92, 34, 0, 0]
    assert LETHAL_OBSTACLE == 254 and INSCRIBED_INFLATED_OBSTACLE == 253
    # factor 0: no decay, 252 all the way out to the inflation radius (2.5 <= 2.5 included)
    assert inflation_cost(GridMap(occ), 0.5, 2.5, 0.0).ravel().tolist() == [254, 253, 252, 252, 0, 0]
    # resolution 0.1: clearances 0, 0.05, 0.15, 0.25 ...; inscribed 0.1 -> 0.15 is 0.05 past it:
    #   floor(252 e^(-10 * 0.05)) = floor(252 * 0.60653) = floor(152.85) = 152
    c = inflation_cost(GridMap(occ, resolution=0.1), 0.1, 0.2, 10.0).ravel().tolist()
    assert c == [254, 253, 152, 0, 0, 0]


@pytest.mark.parametrize("args", [(-0.1, 1.0, 1.0), (0.5, 0.4, 1.0), (0.5, 1.0, -1.0),
                                  (float("nan"), 1.0, 1.0), (0.5, float("inf"), 1.0)])
def test_inflation_cost_bad_parameters(args):
    with pytest.raises(ParameterError):
        inflation_cost(GridMap(np.eye(3, dtype=bool)), *args)


@SETTINGS
@given(g=placed_grids(max_side=12), a=st.floats(0, 3), b=st.floats(0, 3), k=st.floats(0, 10))
def test_inflation_cost_is_monotone_in_clearance(g, a, b, k):
    ins, infl = min(a, b) * g.resolution, max(a, b) * g.resolution
    cost = inflation_cost(g, ins, infl, k).astype(int)
    d = brute_square_distance(centres(g.shape, g.resolution, g.origin), g.occupancy,
                              g.resolution, g.origin).reshape(g.shape)
    free = ~g.occupancy
    assert (cost[g.occupancy] == 254).all()
    assert (cost[free] <= 253).all()
    tol = 1e-9 * max(1.0, infl)
    assert (cost[free & (d < ins - tol)] == 253).all()
    assert (cost[free & (d > infl + tol)] == 0).all()
    assert (cost[free & (d > ins + tol)] <= 252).all()
    # never cheaper nearer an obstacle: sort by clearance, costs must not increase
    order = np.argsort(d.ravel(), kind="stable")
    dd, cc = np.minimum(d.ravel()[order], 1e300), cost.ravel()[order]
    clear = np.diff(dd) > 1e-9  # ignore pairs tied up to rounding
    assert (np.diff(cc)[clear] <= 0).all()


# ------------------------------------------------------------------ benchmark map families (issue 15)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("room,door", [(8, 2), (16, 3), (32, 3), (7, 1)])
def test_room_maps_are_one_free_region_with_walls_on_the_grid(seed, room, door):
    from scipy import ndimage

    from hybridplan.world.map_families import room_map

    g = room_map((150, 170), room, door=door, seed=seed)
    occ = g.occupancy
    assert ndimage.label(~occ)[1] == 1  # the spanning tree's doors join every room
    pitch = room + 1
    walls = np.zeros_like(occ)
    walls[room::pitch, :] = walls[:, room::pitch] = True
    assert not (occ & ~walls).any()  # obstacles only on the wall lines
    assert (occ[room::pitch, :].mean() < 1) and occ.mean() > 0.5 / pitch  # doors cut, walls still there


def test_random_blocking_maps_have_their_density_and_repeat_by_seed():
    from hybridplan.world.map_families import family_map, random_blocking_map

    for p in (0.1, 0.25, 0.4):
        g = random_blocking_map((300, 300), p, seed=5)
        assert abs(g.occupancy.mean() - p) < 4 * (p * (1 - p) / g.occupancy.size) ** 0.5
    a, b, c = family_map("random25", 3), family_map("random25", 3), family_map("random25", 4)
    assert (a.occupancy == b.occupancy).all() and (a.occupancy != c.occupancy).any()


@pytest.mark.parametrize("call", [
    lambda m: m.random_blocking_map((10, 10), 1.5),
    lambda m: m.random_blocking_map((10, 0), 0.2),
    lambda m: m.random_blocking_map("big", 0.2),
    lambda m: m.room_map((50, 50), 0),
    lambda m: m.room_map((50, 50), 8, door=9),
    lambda m: m.family_map("mazes"),
])
def test_bad_map_family_arguments_are_parameter_errors(call):
    from hybridplan.world import map_families

    with pytest.raises(ParameterError):
        call(map_families)
