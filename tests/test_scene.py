"""Scenes: loading, conservative rasterisation, exact clearance, endpoint checks.

The geometry oracles (point-in-shape, point-to-shape distance, square-to-shape
distance) are written here from scratch; the rasterisation is checked by
supersampling each cell.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hybridplan.exceptions import InvalidEndpointError, ParameterError, SceneError
from hybridplan.world.dilation import dilate
from hybridplan.world.shapes import Circle, Polygon, Rect
from hybridplan.world.scene import load_scene, scene_from_dict

SETTINGS = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
MARGIN = 1e-9


# ---------------------------------------------------------------------------
# Independent geometry
# ---------------------------------------------------------------------------
def point_segment_distance(p, a, b):
    """Distance from points p (N, 2) to segment ab."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    ab = b - a
    t = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * ab), axis=1)


def inside_polygon(p, verts):
    """Even-odd ray casting (boundary points may go either way)."""
    x, y = p[:, 0], p[:, 1]
    inside = np.zeros(len(p), bool)
    v = np.asarray(verts, float)
    for (x1, y1), (x2, y2) in zip(v, np.roll(v, -1, axis=0)):
        crosses = (y1 > y) != (y2 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xint = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
        inside ^= crosses & (x < xint)
    return inside


def shape_distance(p, kind, params):
    p = np.atleast_2d(np.asarray(p, float))
    if kind == "rect":
        x, y, w, h = params
        dx = np.maximum(np.maximum(x - p[:, 0], p[:, 0] - (x + w)), 0)
        dy = np.maximum(np.maximum(y - p[:, 1], p[:, 1] - (y + h)), 0)
        return np.hypot(dx, dy)
    if kind == "circle":
        cx, cy, r = params
        return np.maximum(np.hypot(p[:, 0] - cx, p[:, 1] - cy) - r, 0)
    v = np.asarray(params, float)
    d = np.min([point_segment_distance(p, a, b) for a, b in zip(v, np.roll(v, -1, axis=0))], axis=0)
    d[inside_polygon(p, v)] = 0.0
    return d


def strictly_inside(p, kind, params):
    """Points in the open interior, at least MARGIN from the boundary."""
    if kind == "rect":
        x, y, w, h = params
        return ((p[:, 0] > x + MARGIN) & (p[:, 0] < x + w - MARGIN)
                & (p[:, 1] > y + MARGIN) & (p[:, 1] < y + h - MARGIN))
    if kind == "circle":
        cx, cy, r = params
        return np.hypot(p[:, 0] - cx, p[:, 1] - cy) < r - MARGIN
    v = np.asarray(params, float)
    edge = np.min([point_segment_distance(p, a, b) for a, b in zip(v, np.roll(v, -1, axis=0))], axis=0)
    return inside_polygon(p, v) & (edge > MARGIN)


def _orient(a, b, c):
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def segments_cross(a, b, c, d):
    """Proper crossing (touching cases show up as a zero endpoint-to-segment distance instead)."""
    return (_orient(a, b, c) * _orient(a, b, d) < 0) and (_orient(c, d, a) * _orient(c, d, b) < 0)


def square_shape_distance(x0, y0, s, kind, params):
    """Distance between the closed square [x0, x0+s] x [y0, y0+s] and a shape."""
    if kind == "rect":
        x, y, w, h = params
        gx = max(x - (x0 + s), x0 - (x + w), 0.0)
        gy = max(y - (y0 + s), y0 - (y + h), 0.0)
        return math.hypot(gx, gy)
    if kind == "circle":
        cx, cy, r = params
        dx = max(x0 - cx, cx - (x0 + s), 0.0)
        dy = max(y0 - cy, cy - (y0 + s), 0.0)
        return max(math.hypot(dx, dy) - r, 0.0)
    v = np.asarray(params, float)
    corners = np.array([[x0, y0], [x0 + s, y0], [x0 + s, y0 + s], [x0, y0 + s]])
    if inside_polygon(corners, v).any():
        return 0.0
    if ((v[:, 0] >= x0) & (v[:, 0] <= x0 + s) & (v[:, 1] >= y0) & (v[:, 1] <= y0 + s)).any():
        return 0.0
    sq_edges = list(zip(corners, np.roll(corners, -1, axis=0)))
    pg_edges = list(zip(v, np.roll(v, -1, axis=0)))
    best = math.inf
    for a, b in pg_edges:
        for c, d in sq_edges:
            if segments_cross(a, b, c, d):
                return 0.0
            best = min(best, point_segment_distance(np.array([a, b]), c, d).min(),
                       point_segment_distance(np.array([c, d]), a, b).min())
    return best


# ---------------------------------------------------------------------------
# Strategies
# ---------------------------------------------------------------------------
@st.composite
def scenes(draw):
    """A scene dict with 1-4 random shapes over a random grid placement."""
    w = draw(st.integers(1, 14) | st.integers(7, 14))
    h = draw(st.integers(1, 14) | st.integers(7, 14))
    res = draw(st.sampled_from([1.0, 0.5, 0.3, 2.0]))
    ox, oy = draw(st.sampled_from([0.0, -1.5, 2.25])), draw(st.sampled_from([0.0, 0.7, -3.0]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    snap = draw(st.booleans())  # shapes on grid lines / cell corners: the boundary cases

    def coord(lo_cells, hi_cells, axis_origin):
        if snap:
            return axis_origin + int(rng.integers(lo_cells, hi_cells + 1)) * res
        return axis_origin + rng.uniform(lo_cells, hi_cells) * res

    shapes = []
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["rect", "circle", "polygon", "polygon"]))
        if kind == "rect":
            x, y = coord(-2, w, ox), coord(-2, h, oy)
            sw = (int(rng.integers(1, 6)) if snap else rng.uniform(0.05, 5)) * res
            sh = (int(rng.integers(1, 6)) if snap else rng.uniform(0.05, 5)) * res
            shapes.append({"rect": [x, y, sw, sh]})
        elif kind == "circle":
            r = (rng.choice([0.5, 1.0, math.sqrt(0.5), 1.5]) if snap else rng.uniform(0.05, 4)) * res
            shapes.append({"circle": [coord(-1, w + 1, ox), coord(-1, h + 1, oy), float(r)]})
        elif snap and rng.random() < 0.5:
            # an axis-aligned or 45-degree polygon with vertices on cell corners
            x, y = coord(-1, w, ox), coord(-1, h, oy)
            a, b = int(rng.integers(1, 5)) * res, int(rng.integers(1, 5)) * res
            verts = [[x, y], [x + a, y], [x + a, y + b], [x, y + b]] if rng.random() < 0.5 else \
                [[x, y], [x + a, y], [x, y + a]]
            shapes.append({"polygon": verts})
        else:
            n = int(rng.integers(3, 9))
            cx, cy = coord(-1, w + 1, ox), coord(-1, h + 1, oy)
            ang = 2 * np.pi * (np.arange(n) + rng.uniform(0.1, 0.9, n)) / n
            rad = rng.uniform(0.3, 4.0, n) * res
            verts = np.column_stack([cx + rad * np.cos(ang), cy + rad * np.sin(ang)])
            if rng.random() < 0.5:
                verts = verts[::-1]
            shapes.append({"polygon": verts.tolist()})
    return {"name": "rand", "size": [w, h], "resolution": res, "origin": [ox, oy],
            "obstacles": shapes, "start": [ox, oy], "goal": [ox, oy]}


def cell_samples(n=20):
    f = (np.arange(n) + 0.5) / n
    fx, fy = np.meshgrid(f, f)
    return np.column_stack([fx.ravel(), fy.ravel()])


SAMPLES = cell_samples(20)


# ---------------------------------------------------------------------------
# Rasterisation and clearance
# ---------------------------------------------------------------------------
@SETTINGS
@given(data=scenes())
def test_rasterisation_is_conservative(data):
    scene = scene_from_dict(data)
    grid = scene.grid
    res, (ox, oy) = grid.resolution, grid.origin
    assert grid.shape == (data["size"][1], data["size"][0])
    h, w = grid.shape
    rows, cols = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    x0 = ox + cols[..., None] * res + SAMPLES[:, 0] * res  # (H, W, 400) sample points per cell
    y0 = oy + rows[..., None] * res + SAMPLES[:, 1] * res
    pts = np.column_stack([x0.ravel(), y0.ravel()])
    must = np.zeros(grid.shape, bool)  # cells overlapping some shape with positive area
    for item in data["obstacles"]:
        (kind, params), = item.items()
        must |= strictly_inside(pts, kind, params).reshape(h, w, -1).any(axis=-1)
    occ = grid.occupancy
    # an occupied cell must at least touch a shape (closed square within rounding of it)
    for r, c in np.argwhere(occ & ~must):
        d = min(square_shape_distance(ox + c * res, oy + r * res, res, *next(iter(o.items())))
                for o in data["obstacles"])
        assert d <= 1e-7 * res, f"cell {(r, c)} is {d} clear of every shape but occupied"
    missed = np.argwhere(must & ~occ)
    assert len(missed) == 0, f"cells {missed.tolist()} overlap a shape but are free"


@SETTINGS
@given(data=scenes(), seed=st.integers(0, 2**32 - 1))
def test_scene_clearance_matches_brute_force(data, seed):
    scene = scene_from_dict(data)
    g = scene.grid
    rng = np.random.default_rng(seed)
    pts = np.column_stack([g.origin[0] + rng.uniform(-3, g.width + 3, 60) * g.resolution,
                           g.origin[1] + rng.uniform(-3, g.height + 3, 60) * g.resolution])
    want = np.min([shape_distance(pts, *next(iter(o.items()))) for o in data["obstacles"]], axis=0)
    got = scene.clearance(pts)
    assert got.shape == (60,)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)
    assert (got[np.isclose(want, 0.0, atol=0)] == 0).all()


def test_rasterisation_by_hand():
    # rect x 2..5, y 2..3 on a unit grid: exactly cells (2, 2), (2, 3), (2, 4); its neighbours touch
    # it along an edge only and stay free
    s = scene_from_dict({"size": [8, 6], "obstacles": [{"rect": [2, 2, 3, 1]}], "start": [0, 0], "goal": [0, 0]})
    assert np.argwhere(s.grid.occupancy).tolist() == [[2, 2], [2, 3], [2, 4]]
    # the same block as a polygon
    s = scene_from_dict({"size": [8, 6], "obstacles": [{"polygon": [[2, 2], [5, 2], [5, 3], [2, 3]]}],
                         "start": [0, 0], "goal": [0, 0]})
    assert np.argwhere(s.grid.occupancy).tolist() == [[2, 2], [2, 3], [2, 4]]
    # a right triangle (2,2), (4,2), (2,4): covers cells (2,2), (2,3), (3,2) with area; (3,3) only
    # touches the hypotenuse at its corner (3, 3)
    s = scene_from_dict({"size": [8, 6], "obstacles": [{"polygon": [[2, 2], [4, 2], [2, 4]]}],
                         "start": [0, 0], "goal": [0, 0]})
    assert np.argwhere(s.grid.occupancy).tolist() == [[2, 2], [2, 3], [3, 2]]
    # a unit circle at a cell corner (3, 3): the four cells around the corner, nothing else
    s = scene_from_dict({"size": [8, 6], "obstacles": [{"circle": [3, 3, 1]}], "start": [0, 0], "goal": [0, 0]})
    assert np.argwhere(s.grid.occupancy).tolist() == [[2, 2], [2, 3], [3, 2], [3, 3]]
    # radius 0.1 in the middle of cell (1, 4), with resolution 0.5 and an origin
    s = scene_from_dict({"size": [8, 6], "resolution": 0.5, "origin": [1, 1],
                         "obstacles": [{"circle": [3.25, 1.75, 0.1]}], "start": [1, 1], "goal": [1, 1]})
    assert np.argwhere(s.grid.occupancy).tolist() == [[1, 4]]


def test_shapes_off_the_map_and_covering_it():
    s = scene_from_dict({"size": [4, 3], "obstacles": [{"rect": [10, 10, 2, 2]}, {"circle": [-5, -5, 1]},
                                                        {"polygon": [[-3, 0], [-1, 0], [-1, 2]]}],
                         "start": [0, 0], "goal": [0, 0]})
    assert not s.grid.occupancy.any()
    s = scene_from_dict({"size": [4, 3], "obstacles": [{"polygon": [[-10, -10], [10, -10], [0, 20]]}],
                         "start": [0, 0], "goal": [0, 0]})
    assert s.grid.occupancy.all()


# ---------------------------------------------------------------------------
# Loading
# ---------------------------------------------------------------------------
BASE = {"name": "t", "size": [12, 6], "resolution": 1.0, "robot_radius": 1.0,
        "obstacles": [{"rect": [5, 0, 2, 4]}, {"circle": [9.5, 4.5, 0.5]},
                      {"polygon": [[1, 4], [3, 4], [2, 5.5]]}],
        "start": [1.5, 1.5], "goal": [10.5, 1.5, 1.0]}


def test_scene_from_dict_fields():
    s = scene_from_dict(BASE)
    assert s.name == "t" and s.grid.shape == (6, 12) and s.grid.resolution == 1.0
    assert s.robot_radius == 1.0 and s.dilation == 1.0  # dilation defaults to the robot radius
    assert s.start_xy == (1.5, 1.5) and s.start_heading is None
    assert s.goal_xy == (10.5, 1.5) and s.goal[2] == 1.0
    assert [type(x) for x in s.shapes] == [Rect, Circle, Polygon]
    assert s.grid.occupancy[0:4, 5:7].all() and s.grid.occupancy[4, 9] and s.grid.occupancy[4, 1:3].all()
    pg = s.planning_grid()
    assert pg.occupancy.tolist() == dilate(s.grid, 1.0).occupancy.tolist()
    assert s.planning_grid(0.0) is s.grid
    assert s.endpoint_cells() == ((1, 1), (1, 10))
    d = scene_from_dict({**BASE, "dilation": 2.5, "description": "x", "paper": "000"})
    assert d.dilation == 2.5 and d.extra == {"description": "x", "paper": "000"}


def test_load_scene_file(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(BASE))
    s = load_scene(p)
    assert s.source == p and s.grid.occupancy.tolist() == scene_from_dict(BASE).grid.occupancy.tolist()
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({**BASE, "colour": "red"}))
    with pytest.raises(SceneError, match=r"bad\.yaml.*unknown scene key.*colour"):
        load_scene(bad)
    bad.write_text("size: [3, 3\n")
    with pytest.raises(SceneError, match="invalid YAML"):
        load_scene(bad)
    with pytest.raises(SceneError, match="not found"):
        load_scene(tmp_path / "missing.yaml")


def test_scene_with_base_map(tmp_path):
    (tmp_path / "base.map").write_text("type octile\nheight 3\nwidth 4\nmap\n@...\n....\n...T\n")
    data = {"map": "base.map", "resolution": 0.5, "origin": [1, 1],
            "obstacles": [{"rect": [2.0, 1.5, 0.5, 0.5]}], "start": [1.75, 1.25], "goal": [2.75, 2.25]}
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(data))
    s = load_scene(p)
    # base: '@' top-left -> (2, 0); 'T' bottom-right -> (0, 3); rect x 2..2.5, y 1.5..2 -> cell (1, 2)
    assert np.argwhere(s.grid.occupancy).tolist() == [[0, 3], [1, 2], [2, 0]]
    assert s.grid.resolution == 0.5 and s.grid.origin == (1.0, 1.0)
    assert s.base is not None and np.argwhere(s.base.occupancy).tolist() == [[0, 3], [2, 0]]
    # clearance is to the base cells' squares and to the shape, whichever is nearer
    pts = np.array([[1.25, 1.25], [3.5, 2.5], [1.0, 3.0]])
    base_sq = [(2.5, 1.0, 0.5, 0.5), (1.0, 2.0, 0.5, 0.5)]  # x, y, w, h of (0, 3) and (2, 0)
    want = np.min([shape_distance(pts, "rect", b) for b in base_sq]
                  + [shape_distance(pts, "rect", (2.0, 1.5, 0.5, 0.5))], axis=0)
    np.testing.assert_allclose(s.clearance(pts), want, atol=1e-12)
    with pytest.raises(SceneError, match="disagrees"):
        scene_from_dict({**data, "size": [5, 3]}, base_dir=tmp_path)


@pytest.mark.parametrize("change,match", [
    ({"colour": "red"}, "unknown scene key"),
    ({"size": [12]}, "size"),
    ({"size": [12, -6]}, "size"),
    ({"size": [12.5, 6]}, "whole numbers"),
    ({"size": "big"}, "size"),
    ({"size": None}, "size"),
    ({"origin": [0, 0, 0]}, "origin"),
    ({"obstacles": {"rect": [0, 0, 1, 1]}}, "list"),
    ({"obstacles": [{"rect": [0, 0, 0, 1]}]}, "positive"),
    ({"obstacles": [{"rect": [0, 0, 1]}]}, "rect"),
    ({"obstacles": [{"rect": [0, 0, float("nan"), 1]}]}, "finite"),
    ({"obstacles": [{"circle": [1, 1, 0]}]}, "radius"),
    ({"obstacles": [{"polygon": [[0, 0], [1, 1]]}]}, "three"),
    ({"obstacles": [{"polygon": [[0, 0], [1, 1], [2, 2]]}]}, "folds back"),
    ({"obstacles": [{"polygon": "square"}]}, "polygon"),
    ({"obstacles": [{"triangle": [0, 0, 1]}]}, "unknown obstacle kind"),
    ({"obstacles": [{"rect": [0, 0, 1, 1], "circle": [1, 1, 1]}]}, "one of"),
    ({"start": [1]}, "start"),
    ({"start": [1, 2, 3, 4]}, "start"),
    ({"goal": ["a", 2]}, "goal"),
    ({"robot_radius": "wide"}, "robot_radius"),
])
def test_bad_scene_values_are_scene_errors(change, match):
    data = {**BASE, **change}
    if change.get("size", 0) is None:
        del data["size"]
    with pytest.raises(SceneError, match=match):
        scene_from_dict(data)


@pytest.mark.parametrize("key", ["start", "goal"])
def test_missing_endpoint_is_scene_error(key):
    data = dict(BASE)
    del data[key]
    with pytest.raises(SceneError, match=f"lacks '{key}'"):
        scene_from_dict(data)
    with pytest.raises(SceneError, match="mapping"):
        scene_from_dict([1, 2])


def test_out_of_range_numbers_are_parameter_errors():
    # resolution and radii out of range are ParameterError (not SceneError), by design of scene.py
    with pytest.raises(ParameterError, match="resolution"):
        scene_from_dict({**BASE, "resolution": 0})
    with pytest.raises(ParameterError, match="robot_radius"):
        scene_from_dict({**BASE, "robot_radius": -1})
    with pytest.raises(ParameterError, match="dilation"):
        scene_from_dict({**BASE, "dilation": -0.5})


# ---------------------------------------------------------------------------
# Endpoints
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("which", ["start", "goal"])
def test_endpoint_inside_obstacle(which):
    s = scene_from_dict({**BASE, which: [6.0, 2.0]})  # inside the rect x 5..7, y 0..4
    with pytest.raises(InvalidEndpointError, match=f"{which} .*inside an obstacle"):
        s.endpoint_cells()


@pytest.mark.parametrize("which", ["start", "goal"])
def test_endpoint_within_dilation(which):
    # (4.5, 1.5) is the centre of cell (1, 4), 0.5 from the rect's cells: inside the 1.0 dilation
    s = scene_from_dict({**BASE, which: [4.5, 1.5]})
    with pytest.raises(InvalidEndpointError, match=f"{which} .*within the dilation radius"):
        s.endpoint_cells()
    # on the undilated grid the same point is fine
    cells = s.endpoint_cells(s.grid)
    assert (cells[0] if which == "start" else cells[1]) == (1, 4)


@pytest.mark.parametrize("which,point", [("start", [-0.5, 1.0]), ("goal", [12.0, 1.0]),
                                         ("start", [3.0, 6.0]), ("goal", [3.0, -1e-9])])
def test_endpoint_off_the_map(which, point):
    s = scene_from_dict({**BASE, which: point})
    with pytest.raises(InvalidEndpointError, match=f"{which} .*off the map"):
        s.endpoint_cells()
