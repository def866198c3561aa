"""Occupancy grid maps, obstacle dilation and clearance fields.

Convention (used everywhere in hybridplan)
-----------------------------------------
A :class:`GridMap` holds a boolean array ``occupancy`` of shape ``(H, W)``
indexed ``[row, col]``; ``True`` marks an obstacle cell.  Rows grow with the
world ``y`` axis and columns with ``x`` (row 0 is the *bottom* of the map, as
in ROS ``map_server``; draw it with ``imshow(..., origin="lower")``).  Cell
``(row, col)`` is the square

    x in [ox + col * res, ox + (col + 1) * res),
    y in [oy + row * res, oy + (row + 1) * res),

where ``res`` is the resolution in metres per cell and ``(ox, oy)`` is the
``origin``: the world position of the lower-left corner of cell ``(0, 0)``.
Planners move between cell *centres* ``(ox + (col + 0.5) res, oy + (row + 0.5) res)``.
Cells are always given as ``(row, col)``; world points as ``(x, y)`` in metres.

Obstacle model
--------------
Each occupied cell is a closed square.  :func:`clearance_field` gives the exact
Euclidean distance from every cell centre to the nearest occupied square, and
:func:`dilate` grows the obstacles with it, so that a planner on the dilated
map keeps its cell centres at least ``radius`` away from every real obstacle
square (paper 000, section 2 and eq. 1).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from .exceptions import InvalidEndpointError, MapError, ParameterError

__all__ = [
    "GridMap",
    "clearance_field",
    "dilate",
    "point_clearance",
    "inflation_cost",
    "random_free_pairs",
    "LETHAL_OBSTACLE",
    "INSCRIBED_INFLATED_OBSTACLE",
]

#: Nav2 costmap values (``nav2_costmap_2d/cost_values.hpp``).
LETHAL_OBSTACLE = 254
INSCRIBED_INFLATED_OBSTACLE = 253


@dataclass(frozen=True, eq=False)
class GridMap:
    """A 2-D occupancy grid placed in the world.

    Parameters
    ----------
    occupancy : array_like of bool, shape (H, W)
        ``True`` where a cell is an obstacle, indexed ``[row, col]`` with row 0
        at the bottom (lowest ``y``).  The array is copied and made read-only.
    resolution : float, optional
        Metres per cell (default 1.0).
    origin : (float, float), optional
        World ``(x, y)`` of the lower-left corner of cell ``(0, 0)``.
    name : str, optional
        A label used in reports and plots.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.maps import GridMap
    >>> occ = np.zeros((5, 10), dtype=bool); occ[2, 4] = True
    >>> grid = GridMap(occ, resolution=0.5, origin=(1.0, 0.0))
    >>> grid.world_to_cell((3.2, 1.1))
    (2, 4)
    >>> grid.cell_to_world((2, 4))
    (3.25, 1.25)
    >>> grid.is_free((2, 4))
    False
    """

    occupancy: np.ndarray
    resolution: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)
    name: str = ""
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        occ = np.asarray(self.occupancy)
        if occ.ndim != 2 or occ.shape[0] < 1 or occ.shape[1] < 1:
            raise MapError(f"occupancy must be a non-empty 2-D array, got shape {occ.shape}")
        if occ.dtype != bool:
            if not np.issubdtype(occ.dtype, np.number) or not np.isin(occ, (0, 1)).all():
                raise MapError("occupancy must be boolean (or 0/1): True marks an obstacle")
        occ = np.array(occ, dtype=bool, order="C")
        occ.setflags(write=False)
        object.__setattr__(self, "occupancy", occ)
        res = float(self.resolution)
        if not np.isfinite(res) or res <= 0:
            raise ParameterError(f"resolution must be a positive number of metres per cell, got {self.resolution!r}")
        object.__setattr__(self, "resolution", res)
        try:
            ox, oy = (float(v) for v in self.origin)
        except (TypeError, ValueError):
            raise MapError(f"origin must be two numbers (x, y), got {self.origin!r}") from None
        object.__setattr__(self, "origin", (ox, oy))

    # -- shape ---------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)``: rows, columns."""
        return self.occupancy.shape

    @property
    def height(self) -> int:
        return self.occupancy.shape[0]

    @property
    def width(self) -> int:
        return self.occupancy.shape[1]

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(xmin, xmax, ymin, ymax)`` in metres, for ``imshow(extent=...)``."""
        ox, oy = self.origin
        return (ox, ox + self.width * self.resolution, oy, oy + self.height * self.resolution)

    # -- conversions -----------------------------------------------------------
    def world_to_cell(self, point):
        """Cell ``(row, col)`` containing world point ``(x, y)``.

        Accepts one point (returns a tuple of ints) or an ``(N, 2)`` array
        (returns an ``(N, 2)`` int array of ``[row, col]``).  Points off the map
        give indices outside ``[0, H) x [0, W)``; use :meth:`in_bounds`.
        """
        p = np.asarray(point, dtype=float)
        ox, oy = self.origin
        col = np.floor((p[..., 0] - ox) / self.resolution).astype(np.int64)
        row = np.floor((p[..., 1] - oy) / self.resolution).astype(np.int64)
        if p.ndim == 1:
            return (int(row), int(col))
        return np.stack([row, col], axis=-1)

    def cell_to_world(self, cell):
        """World ``(x, y)`` of a cell centre; one ``(row, col)`` or an ``(N, 2)`` array."""
        ox, oy = self.origin
        res = self.resolution
        c = np.asarray(cell, dtype=float)
        if c.ndim == 1:
            return (float(ox + (c[1] + 0.5) * res), float(oy + (c[0] + 0.5) * res))
        out = np.empty(c.shape)
        out[..., 0] = ox + (c[..., 1] + 0.5) * res
        out[..., 1] = oy + (c[..., 0] + 0.5) * res
        return out

    def in_bounds(self, cell) -> bool:
        r, c = cell
        return 0 <= r < self.height and 0 <= c < self.width

    def blocked(self, points) -> np.ndarray:
        """For each world point ``(x, y)`` of an ``(N, 2)`` array: off the map, or in an obstacle cell.

        Examples
        --------
        >>> import numpy as np
        >>> from hybridplan.maps import GridMap
        >>> g = GridMap(np.array([[False, True]]))
        >>> g.blocked([[0.5, 0.5], [1.5, 0.5], [-0.1, 0.5]]).tolist()
        [False, True, True]
        """
        rc = self.world_to_cell(np.asarray(points, dtype=float).reshape(-1, 2))
        out = (rc[:, 0] < 0) | (rc[:, 0] >= self.height) | (rc[:, 1] < 0) | (rc[:, 1] >= self.width)
        out[~out] = self.occupancy[rc[~out, 0], rc[~out, 1]]
        return out

    def is_free(self, cell) -> bool:
        """True if ``cell`` is on the map and not an obstacle."""
        return self.in_bounds(cell) and not self.occupancy[cell[0], cell[1]]

    def check_free(self, cell, what: str = "point") -> tuple[int, int]:
        """Return ``cell`` as ints, or raise :class:`InvalidEndpointError` naming the problem."""
        r, c = (int(v) for v in cell)
        if not self.in_bounds((r, c)):
            raise InvalidEndpointError(
                f"{what} cell (row={r}, col={c}) is off the map (rows 0..{self.height - 1}, cols 0..{self.width - 1})"
            )
        if self.occupancy[r, c]:
            raise InvalidEndpointError(f"{what} cell (row={r}, col={c}) is inside an obstacle")
        return (r, c)

    def replace(self, occupancy=None, name=None) -> "GridMap":
        """A new map with the same placement and another occupancy or name."""
        return GridMap(
            self.occupancy if occupancy is None else occupancy,
            self.resolution,
            self.origin,
            self.name if name is None else name,
        )

    # -- derived fields (cached; the occupancy is read-only) -------------------
    @cached_property
    def clearance(self) -> np.ndarray:
        """Exact distance (m) from each cell centre to the nearest obstacle square; see :func:`clearance_field`."""
        return clearance_field(self)

    def __repr__(self):
        return (
            f"GridMap(name={self.name!r}, shape={self.shape}, resolution={self.resolution}, "
            f"origin={self.origin}, occupied={int(self.occupancy.sum())})"
        )


def _fine_obstacles(occupancy: np.ndarray) -> np.ndarray:
    """Obstacle squares sampled on the half-cell lattice (centres, edge midpoints, corners).

    Point ``(2r + 1, 2c + 1)`` of the ``(2H + 1, 2W + 1)`` lattice is the centre
    of cell ``(r, c)``; even indices are cell corners and edge midpoints.  An
    obstacle square owns the 3 x 3 lattice points around its centre.
    """
    h, w = occupancy.shape
    fine = np.zeros((2 * h + 1, 2 * w + 1), dtype=bool)
    fine[1::2, 1::2] = occupancy
    return ndimage.binary_dilation(fine, structure=np.ones((3, 3), dtype=bool))


def clearance_field(grid: GridMap) -> np.ndarray:
    """Distance in metres from every cell centre to the nearest obstacle square.

    The nearest point of an obstacle square seen from a cell centre is always
    one of the square's corners or the midpoint of one of its edges, so one
    Euclidean distance transform (``scipy.ndimage.distance_transform_edt``) on
    the half-cell lattice gives the distance exactly, with no loop over
    obstacle cells.  Occupied cells get 0; a map with no obstacle gives ``inf``.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.maps import GridMap, clearance_field
    >>> occ = np.zeros((1, 5), dtype=bool); occ[0, 0] = True
    >>> clearance_field(GridMap(occ)).tolist()
    [[0.0, 0.5, 1.5, 2.5, 3.5]]
    """
    occ = grid.occupancy
    if not occ.any():
        return np.full(occ.shape, np.inf)
    fine = _fine_obstacles(occ)
    dist = ndimage.distance_transform_edt(~fine, sampling=grid.resolution / 2.0)
    out = dist[1::2, 1::2].copy()
    out[occ] = 0.0
    return out


def dilate(grid: GridMap, radius: float) -> GridMap:
    """Grow every obstacle by ``radius`` metres (paper 000, Fig. 1 and eq. 1).

    A free cell becomes an obstacle when its centre is closer than ``radius``
    to an obstacle square (:func:`clearance_field`): the Euclidean dilation of
    the obstacle set, sampled at the cell centres.  A robot of that radius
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
    >>> from hybridplan.maps import GridMap, dilate
    >>> occ = np.zeros((5, 5), dtype=bool); occ[2, 2] = True
    >>> int(dilate(GridMap(occ), 1.0).occupancy.sum())   # the 3 x 3 block
    9
    """
    r = float(radius)
    if not np.isfinite(r) or r < 0:
        raise ParameterError(f"dilation radius must be a finite number >= 0 metres, got {radius!r}")
    occ = grid.occupancy | (grid.clearance < r)
    return grid.replace(occupancy=occ, name=f"{grid.name}+dilated({r:g})")


def _boundary_tree(grid: GridMap):
    """KD-tree over the centres of obstacle cells that touch free space or the map edge (cached on the map).

    Off-map space counts as free here: points off the map are measured too, and
    their nearest square may be a border cell with no free neighbour.
    """
    if "boundary_tree" not in grid._cache:
        occ = grid.occupancy
        free = ~occ
        pad = np.pad(free, 1, constant_values=True)
        touches_free = pad[:-2, 1:-1] | pad[2:, 1:-1] | pad[1:-1, :-2] | pad[1:-1, 2:]
        touches_free |= pad[:-2, :-2] | pad[:-2, 2:] | pad[2:, :-2] | pad[2:, 2:]
        cells = np.argwhere(occ & touches_free)
        tree = cKDTree(grid.cell_to_world(cells)) if len(cells) else None
        grid._cache["boundary_tree"] = (tree, cells)
    return grid._cache["boundary_tree"]


def point_clearance(grid: GridMap, points) -> np.ndarray:
    """Exact distance (m) from world points to the nearest obstacle square.

    Points inside an obstacle cell get 0; points off the map are measured
    like any other (the map border is not an obstacle).  With no obstacle at
    all the distance is ``inf``.

    Parameters
    ----------
    grid : GridMap
    points : array_like, shape (N, 2) or (2,)
        World ``(x, y)``.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.maps import GridMap, point_clearance
    >>> occ = np.zeros((3, 3), dtype=bool); occ[1, 1] = True
    >>> point_clearance(GridMap(occ), [[0.0, 0.0], [1.5, 0.5], [1.5, 1.5]]).round(4).tolist()
    [1.4142, 0.5, 0.0]
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ParameterError(f"points must have shape (N, 2), got {np.shape(points)}")
    tree, cells = _boundary_tree(grid)
    if tree is None:
        return np.full(len(pts), np.inf)
    res = grid.resolution
    half = res / 2.0
    d_centre, _ = tree.query(pts)
    # The nearest square's centre lies within half a cell diagonal of that bound.
    cand = tree.query_ball_point(pts, d_centre + half * np.sqrt(2.0) + 1e-9)
    centres = tree.data
    out = np.empty(len(pts))
    for i, idx in enumerate(cand):
        d = np.abs(centres[idx] - pts[i]) - half
        out[i] = np.sqrt((np.maximum(d, 0.0) ** 2).sum(axis=1)).min()
    rc = grid.world_to_cell(pts)
    inside = (rc[:, 0] >= 0) & (rc[:, 0] < grid.height) & (rc[:, 1] >= 0) & (rc[:, 1] < grid.width)
    inside[inside] = grid.occupancy[rc[inside, 0], rc[inside, 1]]  # in an obstacle cell: distance 0
    out[inside] = 0.0
    return out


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
    >>> from hybridplan.maps import GridMap, inflation_cost
    >>> occ = np.zeros((1, 6), dtype=bool); occ[0, 0] = True
    >>> inflation_cost(GridMap(occ), 0.5, 3.0, 1.0).tolist()
    [[254, 253, 92, 34, 0, 0]]
    """
    for name, v in (("inscribed_radius", inscribed_radius), ("inflation_radius", inflation_radius),
                    ("cost_scaling_factor", cost_scaling_factor)):
        if not np.isfinite(v) or v < 0:
            raise ParameterError(f"{name} must be a finite number >= 0, got {v!r}")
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


def random_free_pairs(grid: GridMap, n: int, seed=None, connected: bool = True) -> np.ndarray:
    """``n`` random (start, goal) pairs of distinct free cells, as an ``(n, 2, 2)`` array.

    With ``connected`` (default) both cells of a pair lie in the same
    4-connected free region, which is exactly the set of cells eight-direction
    moves without corner cutting can reach, so every pair has a path.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.maps import GridMap, random_free_pairs
    >>> pairs = random_free_pairs(GridMap(np.zeros((4, 4), dtype=bool)), 3, seed=1)
    >>> pairs.shape
    (3, 2, 2)
    """
    if int(n) != n or n < 0:
        raise ParameterError(f"n must be a whole number >= 0, got {n!r}")
    rng = np.random.default_rng(seed)
    free = ~grid.occupancy
    if connected:
        labels, count = ndimage.label(free)
    else:
        labels, count = free.astype(np.int32), 1
    sizes = np.bincount(labels.ravel(), minlength=count + 1)
    sizes[0] = 0
    usable = sizes >= 2
    if not usable.any():
        raise MapError("the map has no two free cells that a path could join")
    # Draw regions in proportion to their number of cell pairs, then two cells in the region.
    weight = np.where(usable, sizes.astype(float) * (sizes - 1), 0.0)
    cells_by_label = {}
    out = np.empty((int(n), 2, 2), dtype=np.int64)
    for i, lab in enumerate(rng.choice(len(weight), size=int(n), p=weight / weight.sum())):
        if lab not in cells_by_label:
            cells_by_label[lab] = np.argwhere(labels == lab)
        cells = cells_by_label[lab]
        a, b = rng.choice(len(cells), size=2, replace=False)
        out[i, 0], out[i, 1] = cells[a], cells[b]
    return out
