"""The one collision model against brute force: footprints probed point by point, clearances by dense boundaries."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hybridplan.exceptions import ParameterError
from hybridplan.world.collision import CollisionModel, Footprint, dense_poses, sweep_margin
from hybridplan.world.dilation import point_clearance
from hybridplan.world.grid import GridMap

from oracles import body_samples, brute_force_collides


def random_world(rng):
    """A random map (resolution, origin, border, clutter) and a random disc, rectangle or polygon footprint."""
    h, w = (int(v) for v in rng.integers(5, 30, 2))
    res = float(rng.choice([0.1, 0.25, 1.0]))
    occ = rng.random((h, w)) < rng.uniform(0.0, 0.2)
    grid = GridMap(occ, res, tuple(rng.uniform(-3, 3, 2)), border=str(rng.choice(["free", "wall"])))
    kind = rng.integers(3)
    size = rng.uniform(0.2, 3) * res * 4
    if kind == 0:
        fp = Footprint.disc(size / 2)
    elif kind == 1:
        fp = Footprint.rectangle(size, rng.uniform(0.1, 1) * size, rng.uniform(0, size))
    else:  # a convex polygon: points on an ellipse about an offset centre
        t = np.sort(rng.uniform(0, 2 * math.pi, int(rng.integers(3, 8))))
        if np.diff(np.r_[t, t[0] + 2 * math.pi]).max() > math.pi:
            t = np.linspace(0, 2 * math.pi, 5, endpoint=False)
        c = rng.uniform(-0.3, 0.3, 2) * size
        fp = Footprint.polygon(np.column_stack([c[0] + size * np.cos(t), c[1] + 0.5 * size * np.sin(t)]))
    return grid, fp


def random_poses(rng, grid, n, outside=1.0):
    x0, x1, y0, y1 = grid.extent
    m = outside * grid.resolution
    return np.column_stack([rng.uniform(x0 - m, x1 + m, n), rng.uniform(y0 - m, y1 + m, n), rng.uniform(-4, 4, n)])


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_the_footprint_check_agrees_with_brute_force_sampling(seed):
    """Free by the model: no probe of the body touches an obstacle; colliding by the model: a probe of the body
    grown by a twelfth of a cell does (the model is exact, the probe only samples, a 25th of a cell apart)."""
    rng = np.random.default_rng(seed)
    grid, fp = random_world(rng)
    model = CollisionModel(grid, fp)
    step = grid.resolution / 25
    for pose, free in zip(poses := random_poses(rng, grid, 12), model.free(poses)):
        if free:
            assert not brute_force_collides(grid, fp, pose, step), (pose, fp)
        else:
            assert brute_force_collides(grid, fp.grown(grid.resolution / 12), pose, step), (pose, fp)
    assert model.first_collision(poses) == (int(np.argmin(model.free(poses))) if not model.free(poses).all() else -1)


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_the_clearance_is_the_distance_from_the_body_to_the_nearest_square(seed):
    """Against the exact point clearance of a dense sampling of the body's edge (the nearest point of a convex body
    to anything outside it lies on its edge): within one sample spacing, and never more."""
    rng = np.random.default_rng(seed)
    grid, fp = random_world(rng)
    model = CollisionModel(grid, fp)
    poses = random_poses(rng, grid, 8, outside=0.0)
    d = model.clearance(poses)
    for pose, dd, free in zip(poses, d, model.free(poses)):
        if not free:
            assert dd == 0.0
            continue
        edge = fp.outline(pose, 720)
        seg = np.diff(edge, axis=0)
        k = 100
        pts = np.vstack([edge[i] + np.linspace(0, 1, k, endpoint=False)[:, None] * seg[i] for i in range(len(seg))])
        spacing = float(np.hypot(*seg.T).max()) / k
        brute = float(point_clearance(grid, pts).min())
        if math.isinf(brute):
            assert math.isinf(dd)
        else:
            assert brute - spacing - 1e-9 <= dd <= brute + 1e-9
    if len(poses):
        assert model.min_clearance(poses) == d.min()   # the running search gives the same minimum


def test_a_rectangle_reaching_across_a_wall_collides_only_when_it_really_does():
    occ = np.zeros((10, 20), dtype=bool)
    occ[4:6, 10] = True  # a post, x in [10, 11], y in [4, 6]
    car = Footprint.rectangle(4.0, 1.8, rear_overhang=0.8)
    model = CollisionModel(GridMap(occ, border="wall"), car)
    # nose 0.05 m short of the post, then 0.05 m into it; the same beside it, turned
    assert model.free([[10 - 3.2 - 0.05, 5.0, 0.0]])[0] and not model.free([[10 - 3.2 + 0.05, 5.0, 0.0]])[0]
    assert model.clearance([[10 - 3.2 - 0.05, 5.0, 0.0]])[0] == pytest.approx(0.05)
    assert model.free([[8.0, 2.0, math.pi / 2]])[0] and model.clearance([[8.0, 2.0, math.pi / 2]])[0] == pytest.approx(1.1)
    # the wall border: the body may not leave the map; on a free border only the reference point must stay on it
    edge = [[0.6, 5.0, 0.0]]  # the rear reaches 0.2 m past x = 0
    assert not model.free(edge)[0]
    assert CollisionModel(GridMap(occ), car).free(edge)[0]
    assert not CollisionModel(GridMap(occ), car).free([[-0.1, 5.0, 0.0]])[0]


def test_footprints_their_radii_growth_and_errors():
    r = Footprint.rectangle(4.3, 2.0, rear_overhang=1.0)
    assert (r.inscribed_radius, r.circumscribed_radius) == pytest.approx((1.0, math.hypot(3.3, 1.0)))
    assert Footprint.rectangle(4.0, 2.0).inscribed_radius == pytest.approx(1.0)
    assert Footprint.rectangle(4.0, 2.0, rear_overhang=0.0).inscribed_radius == 0.0   # the axle on the back edge
    g = r.grown(0.5)
    assert (g.length, g.width, g.rear_overhang) == pytest.approx((5.3, 3.0, 1.5))
    # a grown polygon holds every point within the margin of the original
    p = Footprint.polygon([[0, 0], [2, 0], [2.5, 1], [1, 2], [-0.5, 1]])
    grown = p.grown(0.3)
    pts = body_samples(p, 0.05)
    t = np.linspace(0, 2 * math.pi, 16, endpoint=False)
    ring = (pts[:, None, :] + 0.3 * np.stack([np.cos(t), np.sin(t)], axis=1)[None]).reshape(-1, 2)
    v = grown.corners
    e = np.roll(v, -1, axis=0) - v
    inside = np.all(e[:, 0] * (ring[:, None, 1] - v[:, 1]) - e[:, 1] * (ring[:, None, 0] - v[:, 0]) >= -1e-9, axis=1)
    assert inside.all()
    assert Footprint.polygon(v[::-1]).vertices == grown.vertices   # either order, counter-clockwise kept
    with pytest.raises(ParameterError, match="convex"):
        Footprint.polygon([[0, 0], [2, 0], [1, 0.2], [2, 2], [0, 2]])
    with pytest.raises(ParameterError, match="area"):
        Footprint.polygon([[0, 0], [1, 1], [2, 2]])
    with pytest.raises(ParameterError, match="headings"):
        CollisionModel(GridMap(np.zeros((3, 3), bool)), r).free([[1.0, 1.0]])


def test_checking_grown_footprints_at_samples_covers_the_motion_between_them():
    """The sweep margin's claim on arcs: a footprint grown by it and free at poses ``step`` apart means the body is
    free at every pose between them (checked at 50 poses per step)."""
    rng = np.random.default_rng(3)
    occ = rng.random((40, 40)) < 0.01
    grid = GridMap(occ, 0.25)
    car = Footprint.rectangle(2.0, 1.0, 0.4)
    R, step = 1.5, 0.2
    grown = CollisionModel(grid, car, margin=sweep_margin(step, car.circumscribed_radius, 1 / R))
    exact = CollisionModel(grid, car)
    checked = 0
    for _ in range(300):
        x, y, th = rng.uniform(1, 9), rng.uniform(1, 9), rng.uniform(-4, 4)
        s = np.linspace(0, step, 51)
        side = rng.choice([-1.0, 0.0, 1.0])
        if side == 0:
            poses = np.column_stack([x + s * math.cos(th), y + s * math.sin(th), np.full_like(s, th)])
        else:
            h = th + side * s / R
            poses = np.column_stack([x + side * R * (np.sin(h) - math.sin(th)), y - side * R * (np.cos(h) - math.cos(th)), h])
        if grown.free(poses[[0, -1]]).all():
            checked += 1
            assert exact.free(poses).all()
    assert checked > 50


def test_dense_poses_turn_evenly_and_keep_the_ends():
    poses, src = dense_poses([[0, 0], [1, 0], [1, 1]], [0.0, math.pi / 2, math.pi / 2], 0.5)
    assert poses[[0, -1]].tolist() == [[0, 0, 0], [1, 1, math.pi / 2]]
    assert poses[1, 2] == pytest.approx(math.pi / 4) and src.tolist() == [0, 0, 1, 1, 1]


def _random_shape_scene(rng):
    from hybridplan.exceptions import SceneError
    from hybridplan.world.scene import scene_from_dict

    w, h = (int(v) for v in rng.integers(10, 30, 2))
    res = float(rng.choice([0.25, 0.5, 1.0]))
    obstacles = []
    for _ in range(int(rng.integers(1, 6))):
        kind, cx, cy = rng.integers(3), float(rng.uniform(0, w * res)), float(rng.uniform(0, h * res))
        if kind == 0:
            obstacles.append({"rect": [cx, cy, float(rng.uniform(0.3, 3)), float(rng.uniform(0.3, 3))]})
        elif kind == 1:
            obstacles.append({"circle": [cx, cy, float(rng.uniform(0.3, 2))]})
        else:  # star-shaped about its centre, so simple, and often not convex
            ang, rad = np.sort(rng.uniform(0, 2 * math.pi, 5)), rng.uniform(0.5, 2, 5)
            obstacles.append({"polygon": [[cx + r * math.cos(a), cy + r * math.sin(a)] for a, r in zip(ang, rad)]})
    try:
        return scene_from_dict({"size": [w, h], "resolution": res, "obstacles": obstacles, "start": [0.1, 0.1],
                                "goal": [0.2, 0.2], "border": str(rng.choice(["free", "wall"]))})
    except SceneError:  # a degenerate random polygon
        return None


def _brute_against_shapes(scene, fp, pose, step):
    pts = body_samples(fp, step)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    world = np.column_stack([pose[0] + c * pts[:, 0] - s * pts[:, 1], pose[1] + s * pts[:, 0] + c * pts[:, 1]])
    g = scene.grid
    if not g.on_map(np.array([g.world_to_cell((float(pose[0]), float(pose[1])))]))[0]:
        return True
    x0, x1, y0, y1 = g.extent
    if g.border == "wall" and ((world[:, 0] < x0) | (world[:, 0] > x1) | (world[:, 1] < y0) | (world[:, 1] > y1)).any():
        return True
    if fp.kind == "disc":  # a disc touching a shape at its radius is free (the points' 1e-9 m tolerance)
        return bool(scene.clearance(np.asarray(pose[None, :2]))[0] < fp.radius - 1e-9)
    return bool((scene.clearance(world) <= 0).any())


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_a_scene_is_judged_against_its_shapes_exactly_and_its_raster_conservatively(seed):
    """The exact model against probes of the body measured by the scene's exact shape distances; its clearance
    against the shapes' distance from a dense sampling of the body's edge; and the raster's model never calls free
    a pose the exact one calls colliding."""
    from hybridplan.world.collision import CollisionModel as Model

    rng = np.random.default_rng(seed)
    scene = _random_shape_scene(rng)
    if scene is None:
        return
    size = float(rng.uniform(0.5, 4))
    fp = (Footprint.rectangle(size, rng.uniform(0.3, 1) * size, rng.uniform(0, size)) if rng.random() < 0.6
          else Footprint.disc(size / 2))
    model = Model.of_scene(scene, fp)
    poses = random_poses(rng, scene.grid, 12, outside=0.0)
    free, raster_free = model.free(poses), model.conservative().free(poses)
    assert not (raster_free & ~free).any()
    d = model.clearance(poses)
    for pose, f, dd in zip(poses, free, d):
        if f:
            assert not _brute_against_shapes(scene, fp, pose, 0.02)
            edge = fp.outline(pose, 720)
            seg = np.diff(edge, axis=0)
            pts = np.vstack([edge[i] + np.linspace(0, 1, 60, endpoint=False)[:, None] * seg[i] for i in range(len(seg))])
            spacing = float(np.hypot(*seg.T).max()) / 60
            brute = float(scene.clearance(pts).min())
            assert (math.isinf(brute) and math.isinf(dd)) or brute - spacing - 1e-9 <= dd <= brute + 1e-9
        else:
            assert dd == 0.0 and _brute_against_shapes(scene, fp.grown(0.03), pose, 0.02)
    assert model.min_clearance(poses) == d.min()


def test_a_shape_past_a_free_border_still_blocks_the_body():
    """A body that pokes past a free border into the part of a shape beyond the map collides in the exact model,
    and the raster's conservative model (which cannot see past the edge) calls it colliding too."""
    from hybridplan.world.collision import CollisionModel as Model
    from hybridplan.world.scene import scene_from_dict

    scene = scene_from_dict({"size": [10, 10], "resolution": 0.5, "border": "free", "start": [1, 1], "goal": [2, 2],
                             "obstacles": [{"rect": [4.6, 1.0, 3.0, 1.0]}]})  # x from 4.6 to 7.6, the map ends at 5
    car = Footprint.rectangle(2.0, 0.6, 0.0)
    pose = np.array([[4.2, 1.5, 0.0]])  # nose at x = 6.2: past the edge, inside the rectangle
    clear = np.array([[4.2, 3.5, 0.0]])  # the same body 1.5 m above the rectangle
    exact = Model.of_scene(scene, car)
    assert not exact.free(pose)[0] and exact.free(clear)[0]
    assert not exact.conservative().free(pose)[0]
    assert exact.clearance(clear)[0] == pytest.approx(1.2)


@pytest.mark.parametrize("tip", [1e-7, 1e-3, 0.3])
def test_a_grown_sliver_holds_its_margin_and_no_more_than_8_percent_beyond(tip):
    """Growing a polygon with needle-sharp corners: every point within the margin of it is inside the grown one,
    and no point of the grown one is farther than the octagon's 8 % more (a mitre would reach margin / sin(angle / 2)
    out: kilometres for a 1e-7 m tip), so a thin body on an empty map is free."""
    from matplotlib.path import Path as MplPath

    sliver = Footprint.polygon([[0, 0], [1, 0], [0.5, tip]])
    m = 0.05
    g = sliver.grown(m)
    outline = np.asarray(g.corners)
    rng = np.random.default_rng(3)
    edge = sliver.outline((0.0, 0.0, 0.0), 400)
    near = edge[rng.integers(len(edge), size=2000)] + m * 0.999 * np.column_stack(
        [np.cos(a := rng.uniform(0, 2 * math.pi, 2000)), np.sin(a)]) * rng.uniform(0, 1, 2000)[:, None]
    assert MplPath(outline).contains_points(near, radius=1e-9).all() or MplPath(outline[::-1]).contains_points(near).all()
    seg = np.vstack([edge, edge[:1]])
    far = max(float(np.min(np.hypot(*(seg - v).T))) for v in outline)
    assert m <= far <= m / math.cos(math.pi / 8) + 1e-9
    grid = GridMap(np.zeros((40, 40), dtype=bool), resolution=0.1, border="wall")
    assert CollisionModel(grid, sliver, m).free([[2.0, 2.0, 0.0], [2.0, 2.0, 2.0]]).all()
