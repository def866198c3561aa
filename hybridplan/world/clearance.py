"""The exact clearance field of a grid: the distance from every cell centre to the nearest obstacle square.

It sits below :mod:`hybridplan.world.grid` (whose cached ``GridMap.clearance`` it computes) and below
:mod:`hybridplan.world.dilation` (which grows obstacles by it), and reads a map only through its attributes, so
neither module needs the other.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # for the annotations only: this module is what grid builds on
    from .grid import GridMap

__all__ = ["clearance_field"]


def _fine_obstacles(occupancy: np.ndarray) -> np.ndarray:
    """Obstacle squares sampled on the half-cell lattice (centres, edge midpoints, corners).

    Point ``(2r + 1, 2c + 1)`` of the ``(2H + 1, 2W + 1)`` lattice is the centre
    of cell ``(r, c)``; even indices are cell corners and edge midpoints.  An
    obstacle square owns the 3 x 3 lattice points around its centre.
    """
    h, w = occupancy.shape
    fine = np.zeros((2 * h + 1, 2 * w + 1), dtype=bool)
    fine[1::2, 1::2] = occupancy
    from scipy import ndimage  # imported when used: half a second of every start
    return ndimage.binary_dilation(fine, structure=np.ones((3, 3), dtype=bool))


def clearance_field(grid: "GridMap") -> np.ndarray:
    """Distance in metres from every cell centre to the nearest obstacle square.

    The nearest point of an obstacle square seen from a cell centre is always
    one of the square's corners or the midpoint of one of its edges, so one
    Euclidean distance transform (``scipy.ndimage.distance_transform_edt``) on
    the half-cell lattice gives the distance exactly, with no loop over
    obstacle cells.  Occupied cells get 0; a map with no obstacle gives ``inf``.
    On a map whose ``border`` is ``"wall"`` the distance to the map's outer
    edge counts as well (:meth:`GridMap.edge_distance`).

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> from hybridplan.world.clearance import clearance_field
    >>> occ = np.zeros((1, 5), dtype=bool); occ[0, 0] = True
    >>> clearance_field(GridMap(occ)).tolist()
    [[0.0, 0.5, 1.5, 2.5, 3.5]]
    >>> clearance_field(GridMap(occ, border="wall")).tolist()    # the edge is a wall
    [[0.0, 0.5, 0.5, 0.5, 0.5]]
    """
    occ = grid.occupancy
    if not occ.any():
        out = np.full(occ.shape, np.inf)
    else:
        fine = _fine_obstacles(occ)
        from scipy import ndimage
        half = grid.resolution / 2.0
        # only the nearest obstacle point of every lattice point (scipy's feature transform), and the distance at
        # the cell centres alone, by scipy's own formula: the same numbers as its distance transform of the whole
        # lattice, without its five float64 lattice-sized temporaries (3.5 GB at 25 million cells, now 1.3)
        nearest = ndimage.distance_transform_edt(~fine, sampling=half, return_distances=False, return_indices=True)
        del fine
        dy = (nearest[0, 1::2, 1::2] - np.arange(1, nearest.shape[1], 2, dtype=np.int32)[:, None]).astype(np.float64)
        dx = (nearest[1, 1::2, 1::2] - np.arange(1, nearest.shape[2], 2, dtype=np.int32)[None, :]).astype(np.float64)
        del nearest
        dy *= half
        dx *= half
        np.multiply(dy, dy, dy)
        np.multiply(dx, dx, dx)
        dy += dx
        del dx
        out = np.sqrt(dy, out=dy)
        out[occ] = 0.0
    if grid.border == "wall":
        rows, cols = np.indices(occ.shape)
        centres = grid.cell_to_world(np.stack([rows.ravel(), cols.ravel()], axis=1))
        out = np.minimum(out, grid.edge_distance(centres).reshape(occ.shape))
    return out
