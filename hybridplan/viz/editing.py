"""Editing a scene's obstacles cell by cell, and writing a scene back to YAML.

The explorer paints and erases obstacle cells; these functions turn the edited
occupancy into a :class:`~hybridplan.world.scene.Scene` again and write it as a
scene file that :func:`~hybridplan.world.scene.load_scene` reads back to the
same map.  Shapes untouched by erasing stay shapes (their exact clearance is
kept); a shape with a cell erased, and every painted cell, become cell-sized
rectangles (merged into runs); a base map (``map:``) is written beside the
YAML as a MovingAI ``.map`` file.

Examples
--------
>>> import numpy as np
>>> from hybridplan import data_path, load_scene
>>> from hybridplan.viz.editing import edit_scene, paint
>>> scene = load_scene(data_path("u-trap.yaml"))
>>> occ = paint(scene.grid.occupancy, scene.grid, (70.0, 25.0), radius=1.0)
>>> edited = edit_scene(scene, occ)
>>> int(edited.grid.occupancy.sum() - scene.grid.occupancy.sum())
4
>>> bool(edited.clearance([[70.0, 25.0]])[0] == 0)
True
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..exceptions import SceneError
from ..world.grid import GridMap
from ..world.scene import Scene
from ..world.shapes import Rect
from ..text import excerpt

__all__ = ["paint", "edit_scene", "scene_to_dict", "save_scene", "cell_rects"]


def paint(occupancy, grid: GridMap, point, *, radius: float = 0.0, value: bool = True) -> np.ndarray:
    """A copy of ``occupancy`` with the cells within ``radius`` metres of world ``point`` set to ``value``.

    The cell holding ``point`` is always set (a radius of 0 paints one cell);
    a point off the map changes nothing.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> g = GridMap(np.zeros((4, 4), dtype=bool))
    >>> paint(g.occupancy, g, (1.5, 1.5)).sum(), paint(g.occupancy, g, (1.5, 1.5), radius=1).sum()
    (np.int64(1), np.int64(5))
    """
    occ = np.array(occupancy, dtype=bool, copy=True)
    x, y = float(point[0]), float(point[1])
    r = max(float(radius), 0.0)
    centres = grid.cell_to_world(np.argwhere(np.ones(grid.shape, dtype=bool))).reshape(grid.height, grid.width, 2)
    near = np.hypot(centres[..., 0] - x, centres[..., 1] - y) <= r + 1e-9
    cell = grid.world_to_cell((x, y))
    if grid.in_bounds(cell):
        near[cell] = True
        occ[near] = value
    return occ


def cell_rects(mask, grid: GridMap) -> list[Rect]:
    """Rectangles covering exactly the True cells of ``mask``: runs along each row, merged up when equal."""
    mask = np.asarray(mask, dtype=bool)
    res = grid.resolution
    ox, oy = grid.origin
    open_runs: dict = {}   # (c0, c1) -> [row0, rows]: runs still growing upwards
    done = []
    for r in range(mask.shape[0]):
        row = np.r_[False, mask[r], False]
        edges = np.flatnonzero(row[1:] != row[:-1])
        runs = set(zip(edges[::2].tolist(), edges[1::2].tolist()))
        for key in list(open_runs):
            if key not in runs:
                done.append((key, *open_runs.pop(key)))
        for key in runs:
            if key in open_runs:
                open_runs[key][1] += 1
            else:
                open_runs[key] = [r, 1]
    done.extend((key, *v) for key, v in open_runs.items())
    done.sort(key=lambda d: (d[1], d[0]))
    return [Rect(ox + c0 * res, oy + r0 * res, (c1 - c0) * res, n * res) for (c0, c1), r0, n in done]


def edit_scene(scene: Scene, occupancy, *, start=None, goal=None, dilation: float | None = None) -> Scene:
    """``scene`` with its real obstacles replaced by ``occupancy`` (and, optionally, new endpoints or dilation).

    Returns a new :class:`Scene` whose ``grid`` is exactly ``occupancy`` and
    whose exact clearance measures the kept shapes, the new cells and the
    (edited) base map.
    """
    occ = np.asarray(occupancy, dtype=bool)
    g = scene.grid
    if occ.shape != g.shape:
        raise SceneError(f"the edited occupancy has shape {occ.shape}, the scene's map {g.shape}")
    removed = g.occupancy & ~occ
    kept = [s for s in scene.shapes if not (s.rasterise(g) & removed).any()]
    base = None
    covered = np.zeros(g.shape, dtype=bool)
    if scene.base is not None:
        base = scene.base.replace(occupancy=scene.base.occupancy & occ)
        covered |= base.occupancy
    for s in kept:
        covered |= s.rasterise(g)
    rects = cell_rects(occ & ~covered, g)
    out = Scene(name=scene.name, grid=g.replace(occupancy=occ), robot_radius=scene.robot_radius,
                dilation=scene.dilation if dilation is None else float(dilation),
                start=tuple(scene.start if start is None else start), goal=tuple(scene.goal if goal is None else goal),
                shapes=kept + rects, base=base, source=scene.source, extra=dict(scene.extra),
                moving=list(scene.moving), vehicle=scene.vehicle)
    return out


def _num(v):
    v = float(v)
    return int(v) if v.is_integer() and abs(v) < 2 ** 53 else v


def scene_to_dict(scene: Scene, *, map_file: str | None = None) -> dict:
    """The scene file's mapping for ``scene`` (``yaml.safe_dump`` it); ``map_file`` names its base map's file."""
    if scene.base is not None and map_file is None:
        raise SceneError("a scene on a base map needs the file name its map is written to (map_file)")
    g = scene.grid
    out = {"name": scene.name}
    for key in ("description", "paper"):
        if key in scene.extra:
            out[key] = scene.extra[key]
    if scene.base is not None:
        out["map"] = map_file
    out.update(size=[g.width, g.height], resolution=_num(g.resolution), origin=[_num(v) for v in g.origin],
               robot_radius=_num(scene.robot_radius), dilation=_num(scene.dilation))
    if scene.border != "free":
        out["border"] = scene.border
    out["obstacles"] = [{k: [_num(x) if not isinstance(x, list) else [_num(y) for y in x] for x in v]
                         for k, v in s.to_dict().items()} for s in scene.shapes]
    out["start"] = [_num(v) for v in scene.start]
    out["goal"] = [_num(v) for v in scene.goal]
    if scene.moving:
        out["moving_obstacles"] = [m.to_dict() for m in scene.moving]
    vehicle = scene.vehicle.to_scene_dict()
    if vehicle:
        out["vehicle"] = vehicle
    if "planner" in scene.extra:
        out["planner"] = scene.extra["planner"]
    return out


def _movingai_text(grid: GridMap) -> str:
    rows = ["".join("@" if v else "." for v in row) for row in grid.occupancy[::-1]]   # the file's top row first
    return f"type octile\nheight {grid.height}\nwidth {grid.width}\nmap\n" + "\n".join(rows) + "\n"


def save_scene(scene: Scene, path) -> Path:
    """Write ``scene`` as a YAML scene file (and its base map as ``<stem>.map`` beside it); return the path.

    Examples
    --------
    >>> import tempfile, numpy as np
    >>> from pathlib import Path
    >>> from hybridplan import data_path, load_scene
    >>> scene = load_scene(data_path("u-trap.yaml"))
    >>> out = save_scene(scene, Path(tempfile.mkdtemp()) / "copy.yaml")
    >>> bool(np.array_equal(load_scene(out).grid.occupancy, scene.grid.occupancy))
    True
    """
    import yaml

    path = Path(path)
    if path.suffix not in (".yaml", ".yml"):
        raise SceneError(f"a scene file ends in .yaml or .yml, got {excerpt(path.name)}")
    path.parent.mkdir(parents=True, exist_ok=True)
    map_file = None
    if scene.base is not None:
        map_file = path.with_suffix(".map").name
        (path.parent / map_file).write_text(_movingai_text(scene.base))
    data = scene_to_dict(scene, map_file=map_file)
    text = f"# written by hybridplan's explorer from {scene.name}\n" + yaml.safe_dump(data, sort_keys=False)
    path.write_text(text)
    return path
