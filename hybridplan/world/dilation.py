"""Obstacle dilation, exact clearance fields and Nav2-style inflation costs.

Each occupied cell is a closed square (see :mod:`hybridplan.world.grid`).
:func:`clearance_field` gives the exact Euclidean distance from every cell centre
to the nearest occupied square, and :func:`dilate` grows the obstacles with it, so
that a planner on the dilated map keeps its cell centres at least ``radius`` away
from every real obstacle square (paper 000, section 2 and eq. 1).
"""

from __future__ import annotations

import numpy as np

from ..checks import number
from ..exceptions import ParameterError
from ._clearance_kernel import Buckets, nearest_square_distance
from .clearance import clearance_field
from .grid import GridMap
from ..text import excerpt

__all__ = ["clearance_field", "dilate", "dilate_square", "point_clearance", "inflation_cost",
           "LETHAL_OBSTACLE", "INSCRIBED_INFLATED_OBSTACLE"]

#: Nav2 costmap values (``nav2_costmap_2d/cost_values.hpp``).
LETHAL_OBSTACLE = 254
INSCRIBED_INFLATED_OBSTACLE = 253


def dilate(grid: GridMap, radius: float) -> GridMap:
    """Grow every obstacle by ``radius`` metres (paper 000, Fig. 1 and eq. 1).

    A free cell becomes an obstacle when its centre is closer than ``radius``
    to an obstacle square (:func:`clearance_field`): the Euclidean dilation of
    the obstacle set, sampled at the cell centres.  On a ``border="wall"`` map
    the layer grows from the map's outer edge as well.  A robot of that radius
    centred on any remaining free cell centre does not overlap an obstacle.
    Pass the robot radius plus a safety margin to get the paper's "a little
    larger than the robot" layer.

    Parameters
    ----------
    grid : GridMap
    radius : float
        Metres, ``>= 0``.  ``0`` returns an equal map.

    Returns
    -------
    GridMap
        Same placement, named ``"<name>+dilated(<radius>)"``.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> from hybridplan.world.dilation import dilate
    >>> occ = np.zeros((5, 5), dtype=bool); occ[2, 2] = True
    >>> int(dilate(GridMap(occ), 1.0).occupancy.sum())   # the 3 x 3 block
    9
    >>> occ = np.zeros((7, 7), dtype=bool); occ[3, 3] = True
    >>> int(dilate(GridMap(occ, border="wall"), 1.0).occupancy.sum())   # 9, and the 24 cells along the wall
    33
    """
    r = float(radius)
    if not np.isfinite(r) or r < 0:
        raise ParameterError(f"dilation radius must be a finite number >= 0 metres, got {excerpt(radius)}")
    occ = grid.occupancy | (grid.clearance < r)
    return grid.replace(occupancy=occ, name=f"{grid.name}+dilated({r:g})")


def boundary_buckets(grid: GridMap) -> Buckets | None:
    """The centres of obstacle cells that touch free space or the map edge, in buckets (cached on the map).

    Off-map space counts as free here: points off the map are measured too, and
    their nearest square may be a border cell with no free neighbour.
    """

    def build():
        occ = grid.occupancy
        pad = np.pad(~occ, 1, constant_values=True)
        touches_free = pad[:-2, 1:-1] | pad[2:, 1:-1] | pad[1:-1, :-2] | pad[1:-1, 2:]
        touches_free |= pad[:-2, :-2] | pad[:-2, 2:] | pad[2:, :-2] | pad[2:, 2:]
        cells = np.argwhere(occ & touches_free)
        if not len(cells):
            return None
        ext = (grid.width * grid.resolution, grid.height * grid.resolution)
        return Buckets(np.asarray(grid.cell_to_world(cells), dtype=float).reshape(-1, 2), grid.origin,
                       4 * grid.resolution, ext)

    return grid.cached("boundary_buckets", build)


def point_clearance(grid: GridMap, points) -> np.ndarray:
    """Exact distance (m) from world points to the nearest obstacle square.

    Points inside an obstacle cell get 0; points off the map are measured
    like any other, unless the map's ``border`` is ``"wall"``: then the
    distance to the map's outer edge counts too and points off the map get 0.
    With no obstacle at all (and no wall) the distance is ``inf``.

    Parameters
    ----------
    grid : GridMap
    points : array_like, shape (N, 2) or (2,)
        World ``(x, y)``.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> from hybridplan.world.dilation import point_clearance
    >>> occ = np.zeros((3, 3), dtype=bool); occ[1, 1] = True
    >>> point_clearance(GridMap(occ), [[0.0, 0.0], [1.5, 0.5], [1.5, 1.5]]).round(4).tolist()
    [1.4142, 0.5, 0.0]
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ParameterError(f"points must have shape (N, 2), got {np.shape(points)}")
    b = boundary_buckets(grid)
    wall = grid.edge_distance(pts) if grid.border == "wall" else None
    if b is None:
        return np.full(len(pts), np.inf) if wall is None else wall
    out = nearest_square_distance(np.ascontiguousarray(pts), b.centres, b.start, b.origin[0], b.origin[1], b.size,
                                  b.nx, b.ny, grid.resolution / 2.0)
    rc = grid.world_to_cell(pts)
    inside = grid.on_map(rc)
    inside[inside] = grid.occupancy[rc[inside, 0], rc[inside, 1]]  # in an obstacle cell: distance 0
    out[inside] = 0.0
    return out if wall is None else np.minimum(out, wall)


def inflation_cost(
    grid: GridMap,
    inscribed_radius: float,
    inflation_radius: float,
    cost_scaling_factor: float = 3.0,
) -> np.ndarray:
    """Graded obstacle cost in the form of Nav2's inflation layer.

    ``254`` (lethal) on obstacle cells; ``253`` (inscribed) where the centre is
    within ``inscribed_radius`` of an obstacle; beyond it, up to
    ``inflation_radius``, ``252 * exp(-cost_scaling_factor * (d - inscribed_radius))``
    rounded down; ``0`` further out.  Distances ``d`` (metres) come from
    :func:`clearance_field`.

    Returns
    -------
    ndarray of uint8, shape (H, W)

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> from hybridplan.world.dilation import inflation_cost
    >>> occ = np.zeros((1, 6), dtype=bool); occ[0, 0] = True
    >>> inflation_cost(GridMap(occ), 0.5, 3.0, 1.0).tolist()
    [[254, 253, 92, 34, 0, 0]]
    """
    for name, v in (("inscribed_radius", inscribed_radius), ("inflation_radius", inflation_radius),
                    ("cost_scaling_factor", cost_scaling_factor)):
        if not np.isfinite(v) or v < 0:
            raise ParameterError(f"{name} must be a finite number >= 0, got {excerpt(v)}")
    if inflation_radius < inscribed_radius:
        raise ParameterError("inflation_radius must be at least inscribed_radius")
    d = grid.clearance
    cost = np.zeros(d.shape, dtype=np.uint8)
    decay = (d > inscribed_radius) & (d <= inflation_radius)
    cost[decay] = np.floor(
        (INSCRIBED_INFLATED_OBSTACLE - 1) * np.exp(-cost_scaling_factor * (d[decay] - inscribed_radius))
    ).astype(np.uint8)
    cost[d <= inscribed_radius] = INSCRIBED_INFLATED_OBSTACLE
    cost[grid.occupancy] = LETHAL_OBSTACLE
    return cost




def dilate_square(grid: GridMap, radius: float) -> GridMap:
    """Grow the obstacles by a square of half-width ``radius`` (the Chebyshev dilation).

    A free cell becomes an obstacle when its centre is closer than ``radius``
    in the Chebyshev (max-coordinate) distance to an obstacle cell's square:
    an axis-aligned obstacle grows by ``radius`` on each side and keeps square
    corners, the literal reading of "dilate the obstacle size by the robot
    radius" (paper 003, section 2.1).  The disc counterpart is
    :func:`hybridplan.world.dilation.dilate`.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> from hybridplan.world.dilation import dilate
    >>> from hybridplan.world.dilation import dilate_square
    >>> occ = np.zeros((7, 7), dtype=bool); occ[3, 3] = True
    >>> int(dilate_square(GridMap(occ), 2.0).occupancy.sum()), int(dilate(GridMap(occ), 2.0).occupancy.sum())
    (25, 21)
    """
    r = number(radius, "dilation radius", low=0, unit=" of metres")
    occ = grid.occupancy
    wall = grid.border == "wall"
    if r == 0 or not (occ.any() or wall):
        return grid
    if occ.any():
        # chessboard distance k between cell centres: the centre is k*res - res/2 from the obstacle square
        from scipy import ndimage
        k = ndimage.distance_transform_cdt(~occ, metric="chessboard")
        near = (k * grid.resolution - grid.resolution / 2.0) < r
    else:
        near = np.zeros(occ.shape, dtype=bool)
    if wall:  # a straight wall grows by r in either metric
        rows, cols = np.indices(occ.shape)
        centres = grid.cell_to_world(np.stack([rows.ravel(), cols.ravel()], axis=1))
        near |= grid.edge_distance(centres).reshape(occ.shape) < r
    return grid.replace(occupancy=occ | near, name=f"{grid.name}+square({r:g})")

