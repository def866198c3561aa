"""Occupancy grid maps placed in the world.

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
Each occupied cell is a closed square.  Outside the map is free space unless
the map's ``border`` is ``"wall"``: then everything beyond the map's outer edge
is an obstacle too (a room's walls), for the clearance, the dilation and the
potential fields alike.  :func:`clearance_field` gives the exact
Euclidean distance from every cell centre to the nearest occupied square, and
:func:`dilate` grows the obstacles with it, so that a planner on the dilated
map keeps its cell centres at least ``radius`` away from every real obstacle
square (paper 000, section 2 and eq. 1).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field

import numpy as np

from ..checks import is_finite, number, numbers, whole
from ..exceptions import InvalidEndpointError, MapError, ParameterError
from ..text import excerpt
from .clearance import clearance_field

__all__ = ["GridMap", "BORDERS", "MIN_RESOLUTION", "MAX_EXTENT_CELLS", "cell_floor", "random_free_pairs",
           "DEFAULT_MAX_CELLS", "MAX_CELLS_ENV", "MAX_CELLS_LIMIT", "max_cells", "check_cells"]

#: The finest resolution, in metres per cell (a micrometre).  The shapes are rasterised with tolerances of 1e-9 m;
#: at 1e-9 m per cell and below an obstacle of a few cells vanished and A* went straight through it.
MIN_RESOLUTION = 1e-6
#: How far from (0, 0) a map may lie, in cells of its own: 2**32 (4.3e9 m at 1 m a cell, 2e8 m at 5 cm), where a
#: coordinate still holds a millionth of a cell.  Beyond it floating point cannot keep a cell's points apart: at
#: 1e16 m A*'s path points fell a metre off its cells, the APF could not take a step, and OMPL's RRTConnect looped
#: for ever inside its solve at 1e17 m.
MAX_EXTENT_CELLS = 2**32

#: The largest map, in cells, that is read or built unless the limit is raised (5000 x 5000).  A plan holds a
#: few arrays of the map's size (the dilation's distance transform, float64 costs): measured at this limit, 57
#: bytes a cell for astar, jps and dstar (1.4 GB), 76 for apf-grid and 98 for astar-apf-search (2.5 GB):
#: benchmarks/bench_limits.py and the guide's limits table (docs/guide.md).
DEFAULT_MAX_CELLS = 25_000_000
MAX_CELLS_ENV = "HYBRIDPLAN_MAX_CELLS"
#: The most the map-size limit may be raised to (a trillion cells: far past any machine's memory, but a number).
MAX_CELLS_LIMIT = 10**12

#: What may lie beyond a map's outer edge (:attr:`GridMap.border`).
BORDERS = ("free", "wall")


def max_cells() -> int:
    """The map-size limit in cells: ``$HYBRIDPLAN_MAX_CELLS`` if set (the CLI's ``--max-cells`` sets it), else
    :data:`DEFAULT_MAX_CELLS`.

    Examples
    --------
    >>> from hybridplan.world.grid import max_cells, DEFAULT_MAX_CELLS
    >>> max_cells() == DEFAULT_MAX_CELLS
    True
    """
    text = os.environ.get(MAX_CELLS_ENV)
    if text is None:
        return DEFAULT_MAX_CELLS
    # ASCII digits only: "²" passes str.isdigit but not int(), and 400 digits would pass both
    if not re.fullmatch(r"[0-9]{1,13}", text.strip()) or not 1 <= int(text) <= MAX_CELLS_LIMIT:
        raise ParameterError(f"${MAX_CELLS_ENV} must be a whole number of cells in [1, {MAX_CELLS_LIMIT}], got "
                             f"{excerpt(text)}")
    return int(text)


def check_cells(width, height, where: str = "map") -> tuple[int, int]:
    """``(width, height)`` as ints if the map fits the size limit (:func:`max_cells`), else a :class:`MapError`.

    Called before anything of that size is allocated.

    Examples
    --------
    >>> from hybridplan.world.grid import check_cells
    >>> check_cells(100, 50)
    (100, 50)
    >>> check_cells(100_000, 100_000, "size")
    Traceback (most recent call last):
    ...
    hybridplan.exceptions.MapError: size: 100000 x 100000 = 10000000000 cells is more than the limit of 25000000 cells (raise it with --max-cells N or $HYBRIDPLAN_MAX_CELLS)
    """
    w, h = int(width), int(height)
    limit = max_cells()
    if w * h > limit:
        raise MapError(f"{where}: {w} x {h} = {w * h} cells is more than the limit of {limit} cells "
                       f"(raise it with --max-cells N or ${MAX_CELLS_ENV})")
    return w, h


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
    border : {"free", "wall"}, optional
        What lies beyond the map's outer edge: free space (default) or an
        obstacle (``"wall"``: a room), which the clearance fields, the
        dilation and the potential fields then see.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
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
    border: str = "free"
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        occ = np.asarray(self.occupancy)
        if occ.ndim != 2 or occ.shape[0] < 1 or occ.shape[1] < 1:
            raise MapError(f"occupancy must be a non-empty 2-D array, got shape {occ.shape}")
        check_cells(occ.shape[1], occ.shape[0], "occupancy")
        if occ.dtype != bool:
            # whole or real numbers that are all 0 or 1; a complex, text or object array is no occupancy
            if occ.dtype.kind not in "iuf" or not np.isin(occ, (0, 1)).all():
                raise MapError("occupancy must be boolean (or 0/1): True marks an obstacle")
        occ = np.array(occ, dtype=bool, order="C")
        occ.setflags(write=False)
        object.__setattr__(self, "occupancy", occ)
        # the checks the scene loader makes: a number is a number ("0.5" and True are not)
        res = number(self.resolution, "resolution", low=MIN_RESOLUTION, unit=" of metres per cell")
        object.__setattr__(self, "resolution", res)
        ox, oy = numbers(self.origin, 2, "origin (x, y)", error=MapError)
        if not all(np.isfinite([ox, oy, ox + occ.shape[1] * res, oy + occ.shape[0] * res])):
            raise MapError(f"origin {excerpt(self.origin)} and resolution {excerpt(res)} put the map's extent beyond "
                           f"floating point")
        far = max(abs(ox), abs(oy), abs(ox + occ.shape[1] * res), abs(oy + occ.shape[0] * res))
        if far > res * MAX_EXTENT_CELLS:
            raise MapError(f"origin {excerpt(self.origin)} and resolution {excerpt(res)} put the map {far:.4g} m from "
                           f"(0, 0), more than {MAX_EXTENT_CELLS} of its cells: floating point cannot keep a cell's "
                           f"points apart there (move the origin nearer to (0, 0))")
        object.__setattr__(self, "origin", (ox, oy))
        if not isinstance(self.border, str) or self.border not in BORDERS:
            raise MapError(f"border must be one of {', '.join(BORDERS)}, got {excerpt(self.border)}")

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
        ox, oy = self.origin
        if isinstance(point, tuple) and len(point) == 2:  # one point, the common call: no arrays
            x, y = float(point[0]), float(point[1])
            if math.isfinite(x) and math.isfinite(y):
                return cell_floor(y, oy, self.resolution), cell_floor(x, ox, self.resolution)
        p = np.asarray(point, dtype=float)
        rc = (p[..., 1::-1] - (oy, ox)) / self.resolution  # (y, x): row, col
        np.floor(rc, out=rc)
        # clipped before the cast: a far point (1e308) is off the map, not an int64 overflow; and fmin, not minimum,
        # so a NaN is off the map too instead of a garbage index (with numpy's warning)
        np.fmin(rc, 2.0**62, out=rc)
        np.fmax(rc, -2.0**62, out=rc)
        rc = rc.astype(np.int64)
        return (int(rc[0]), int(rc[1])) if p.ndim == 1 else rc

    def cell_to_world(self, cell):
        """World ``(x, y)`` of a cell centre; one ``(row, col)`` or an ``(N, 2)`` array."""
        ox, oy = self.origin
        res = self.resolution
        c = np.asarray(cell)
        if c.dtype.kind not in "iu":
            c = c.astype(np.float64)
        if c.ndim == 1:
            return (float(ox + (c[1] + 0.5) * res), float(oy + (c[0] + 0.5) * res))
        out = c[..., 1::-1] + 0.5  # (col, row) + 0.5, in float64
        out *= res
        out += (ox, oy)
        return out

    def in_bounds(self, cell) -> bool:
        r, c = cell
        return 0 <= r < self.height and 0 <= c < self.width

    def on_map(self, cells) -> np.ndarray:
        """For each ``(row, col)`` of an ``(N, 2)`` integer array: inside ``[0, H) x [0, W)``.

        Examples
        --------
        >>> import numpy as np
        >>> from hybridplan.world.grid import GridMap
        >>> GridMap(np.zeros((2, 3), dtype=bool)).on_map([[0, 2], [2, 0], [-1, 1]]).tolist()
        [True, False, False]
        """
        rc = np.asarray(cells).reshape(-1, 2)
        return (rc[:, 0] >= 0) & (rc[:, 0] < self.height) & (rc[:, 1] >= 0) & (rc[:, 1] < self.width)

    def blocked_cells(self, cells) -> np.ndarray:
        """For each ``(row, col)`` of an ``(N, 2)`` integer array: off the map, or an obstacle."""
        rc = np.asarray(cells).reshape(-1, 2)
        out = ~self.on_map(rc)
        out[~out] = self.occupancy[rc[~out, 0], rc[~out, 1]]
        return out

    def blocked(self, points) -> np.ndarray:
        """For each world point ``(x, y)`` of an ``(N, 2)`` array: off the map, or in an obstacle cell.

        Examples
        --------
        >>> import numpy as np
        >>> from hybridplan.world.grid import GridMap
        >>> g = GridMap(np.array([[False, True]]))
        >>> g.blocked([[0.5, 0.5], [1.5, 0.5], [-0.1, 0.5]]).tolist()
        [False, True, True]
        """
        return self.blocked_cells(self.world_to_cell(np.asarray(points, dtype=float).reshape(-1, 2)))

    def is_free(self, cell) -> bool:
        """True if ``cell`` is on the map and not an obstacle."""
        return self.in_bounds(cell) and not self.occupancy[cell[0], cell[1]]

    def check_free(self, cell, what: str = "point") -> tuple[int, int]:
        """Return ``cell`` as ints, or raise :class:`InvalidEndpointError` naming the problem.

        A cell is two whole numbers (``(2, 3)`` or ``(2.0, 3.0)``, never ``(0.9, 3)``, ``"23"`` or a NaN: those
        are a :class:`ParameterError`).

        Examples
        --------
        >>> import numpy as np
        >>> from hybridplan.world.grid import GridMap
        >>> GridMap(np.zeros((2, 2), dtype=bool)).check_free((0.9, 1), "start")
        Traceback (most recent call last):
        ...
        hybridplan.exceptions.ParameterError: start cell must be (row, col), two whole numbers, got (0.9, 1)
        """
        if type(cell) is tuple and len(cell) == 2 and type(cell[0]) is int and type(cell[1]) is int:
            r, c = cell  # the common case, checked without the generic tests below (a query's set-up cost)
        elif isinstance(cell, (str, bytes, dict)) or not hasattr(cell, "__len__") or len(cell) != 2 \
                or not all(is_finite(v) and float(v).is_integer() for v in cell):
            raise ParameterError(f"{what} cell must be (row, col), two whole numbers, got {excerpt(cell)}")
        else:
            r, c = (int(v) for v in cell)
        if not self.in_bounds((r, c)):
            raise InvalidEndpointError(
                f"{what} cell (row={r}, col={c}) is off the map (rows 0..{self.height - 1}, cols 0..{self.width - 1})"
            )
        if self.occupancy[r, c]:
            raise InvalidEndpointError(f"{what} cell (row={r}, col={c}) is inside an obstacle")
        return (r, c)

    def replace(self, occupancy=None, name=None, border=None) -> "GridMap":
        """A new map with the same placement and another occupancy, name or border."""
        return GridMap(
            self.occupancy if occupancy is None else occupancy,
            self.resolution,
            self.origin,
            self.name if name is None else name,
            self.border if border is None else border,
        )

    def edge_distance(self, points) -> np.ndarray:
        """Distance (m) from world points ``(N, 2)`` to the map's outer edge; 0 off the map.

        The clearance to the wall of a ``border="wall"`` map.

        Examples
        --------
        >>> import numpy as np
        >>> from hybridplan.world.grid import GridMap
        >>> GridMap(np.zeros((4, 10), dtype=bool)).edge_distance([[1.0, 2.0], [9.5, 2.0], [-1.0, 2.0]]).tolist()
        [1.0, 0.5, 0.0]
        """
        p = np.atleast_2d(np.asarray(points, dtype=float))
        x0, x1, y0, y1 = self.extent
        d = np.minimum(np.minimum(p[:, 0] - x0, x1 - p[:, 0]), np.minimum(p[:, 1] - y0, y1 - p[:, 1]))
        return np.maximum(d, 0.0)

    # -- derived fields (cached; the occupancy is read-only) -------------------
    @property
    def clearance(self) -> np.ndarray:
        """Exact distance (m) from each cell centre to the nearest obstacle square; see :func:`clearance_field`."""
        return self.cached("clearance", lambda: clearance_field(self))

    def cached(self, key, compute):
        """A value derived from this map, computed once by ``compute()`` and kept with the map.

        The occupancy is read-only, so anything computed from it (move masks,
        boundary points, distance fields) stays valid; planners share them
        through this cache instead of recomputing them per query.

        Examples
        --------
        >>> import numpy as np
        >>> from hybridplan.world.grid import GridMap
        >>> g = GridMap(np.zeros((2, 2), dtype=bool))
        >>> g.cached("free cells", lambda: int((~g.occupancy).sum()))
        4
        >>> g.cached("free cells", lambda: 0)          # computed once
        4
        """
        try:
            return self._cache[key]
        except KeyError:
            value = self._cache[key] = compute()
            return value

    def __repr__(self):
        return (
            f"GridMap(name={excerpt(self.name)}, shape={self.shape}, resolution={self.resolution}, "
            f"origin={self.origin}, occupied={int(self.occupancy.sum())}"
            + (f", border={excerpt(self.border)})" if self.border != "free" else ")")
        )


def cell_floor(coord: float, origin: float, resolution: float) -> int:
    """``floor((coord - origin) / resolution)``, the cell index of a finite coordinate, held within +-2**62.

    A coordinate far off the map, or any over a tiny resolution, has a quotient past int64 or infinite; held
    there it stays off the map (what :meth:`GridMap.world_to_cell` gives for arrays) instead of overflowing.

    Examples
    --------
    >>> from hybridplan.world.grid import cell_floor
    >>> cell_floor(2.5, 0.0, 1.0), cell_floor(-0.5, 0.0, 1.0), cell_floor(1e300, 0.0, 1e-300) == 2**62
    (2, -1, True)
    """
    q = (coord - origin) / resolution
    if abs(q) < 2.0**62:
        return int(math.floor(q))
    return 2**62 if q > 0 else -2**62


def random_free_pairs(grid: GridMap, n: int, seed=None, connected: bool = True) -> np.ndarray:
    """``n`` random (start, goal) pairs of distinct free cells, as an ``(n, 2, 2)`` array.

    With ``connected`` (default) both cells of a pair lie in the same
    4-connected free region, which is exactly the set of cells eight-direction
    moves without corner cutting can reach, so every pair has a path.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap, random_free_pairs
    >>> pairs = random_free_pairs(GridMap(np.zeros((4, 4), dtype=bool)), 3, seed=1)
    >>> pairs.shape
    (3, 2, 2)
    """
    n = whole(n, "n", low=0, high=10**7)
    rng = np.random.default_rng(seed)
    free = ~grid.occupancy
    if connected:
        from scipy import ndimage  # imported when used: half a second of every start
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
