"""Synthetic grid maps in the style of MovingAI's benchmark families (random blocking, rooms with doors).

The MovingAI benchmark (N. Sturtevant, "Benchmarks for grid-based
pathfinding", IEEE TCIAIG 2012) groups its maps by kind: mazes, game maps,
street maps, randomly blocked maps and room maps.  The first three ship as
files; the last two are easy to regenerate, and a planner's speed differs
between kinds, so benchmarks and tests draw fresh instances from here
instead of tuning to a few files.
"""

from __future__ import annotations

import numpy as np

from ..checks import number, numbers, whole
from ..exceptions import ParameterError
from .grid import GridMap, check_cells

__all__ = ["random_blocking_map", "room_map", "FAMILIES", "family_map"]


def random_blocking_map(shape=(512, 512), blocked: float = 0.25, *, seed=0, name: str = "") -> GridMap:
    """A map whose cells are obstacles independently with probability ``blocked``.

    MovingAI's ``random512-P-k`` maps are of this kind (``P`` from 10 to 40 %).
    Above about 40 % the free cells stop forming one large 4-connected
    region (site percolation on the square lattice sets in at 40.7 % blocked),
    so pick queries with :func:`~hybridplan.world.grid.random_free_pairs`.

    Examples
    --------
    >>> from hybridplan.world.map_families import random_blocking_map
    >>> g = random_blocking_map((200, 300), 0.2, seed=3)
    >>> g.shape, round(float(g.occupancy.mean()), 2)
    ((200, 300), 0.2)
    """
    h, w = _shape(shape)
    p = number(blocked, "blocked", low=0.0, high=1.0)
    occ = np.random.default_rng(seed).random((h, w)) < p
    return GridMap(occ, name=name or f"random{h}x{w}-{round(100 * p)}")


def room_map(shape=(512, 512), room: int = 32, *, door: int = 3, extra_doors: float = 0.5, seed=0,
             name: str = "") -> GridMap:
    """Square rooms of ``room`` cells inside one-cell walls, joined by doors.

    Like MovingAI's ``roomN`` maps: the walls of a regular grid of rooms, with
    a door of ``door`` cells at a random place in some of the walls between
    neighbouring rooms.  The doors of a random spanning tree of the rooms are
    always cut (so every free cell is reachable); each other wall gets a door
    with probability ``extra_doors``, which makes loops and alternative routes.

    Examples
    --------
    >>> from scipy import ndimage
    >>> from hybridplan.world.map_families import room_map
    >>> g = room_map((100, 100), 16, seed=1)
    >>> ndimage.label(~g.occupancy)[1]          # one free region
    1
    """
    h, w = _shape(shape)
    room = whole(room, "room", low=1, high=max(h, w))
    door = whole(door, "door", low=1, high=room)
    extra = number(extra_doors, "extra_doors", low=0.0, high=1.0)
    rng = np.random.default_rng(seed)
    pitch = room + 1
    occ = np.zeros((h, w), dtype=bool)
    occ[room::pitch, :] = True
    occ[:, room::pitch] = True
    nr, nc = -(-h // pitch), -(-w // pitch)  # rooms per column and per row (the last may be cut short)
    # walls between neighbouring rooms: ((r, c), (r2, c2)); a random spanning tree by randomised Kruskal
    walls = [((r, c), (r + 1, c)) for r in range(nr - 1) for c in range(nc)]
    walls += [((r, c), (r, c + 1)) for r in range(nr) for c in range(nc - 1)]
    parent = list(range(nr * nc))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for k in rng.permutation(len(walls)):
        (r, c), (r2, c2) = walls[k]
        a, b = root(r * nc + c), root(r2 * nc + c2)
        in_tree = a != b
        if in_tree:
            parent[a] = b
        if in_tree or rng.random() < extra:
            _cut_door(occ, r, c, r2 == r + 1, room, pitch, door, rng)
    return GridMap(occ, name=name or f"room{h}x{w}-{room}")


def _cut_door(occ, r, c, vertical_neighbour, room, pitch, door, rng):
    """Open ``door`` cells of the wall between room (r, c) and the room above it or to its right."""
    h, w = occ.shape
    if vertical_neighbour:  # the wall is the row below room (r + 1, c)
        row = r * pitch + room
        lo, hi = c * pitch, min(c * pitch + room, w)
        at = lo + int(rng.integers(0, max(hi - lo - door, 0) + 1))
        occ[row, at:at + door] = False
    else:
        col = c * pitch + room
        lo, hi = r * pitch, min(r * pitch + room, h)
        at = lo + int(rng.integers(0, max(hi - lo - door, 0) + 1))
        occ[at:at + door, col] = False


#: The benchmark families: name -> (builder, options).  ``family_map(name, seed)`` makes one instance.
FAMILIES = {
    "random10": (random_blocking_map, {"blocked": 0.10}),
    "random25": (random_blocking_map, {"blocked": 0.25}),
    "random40": (random_blocking_map, {"blocked": 0.40}),
    "room8": (room_map, {"room": 8, "door": 2}),
    "room32": (room_map, {"room": 32}),
}


def family_map(family: str, seed=0, shape=(512, 512)) -> GridMap:
    """One instance of a benchmark family (:data:`FAMILIES`), 512 x 512 by default.

    Examples
    --------
    >>> from hybridplan.world.map_families import family_map
    >>> family_map("room32", seed=2).name
    'room32-s2'
    """
    if family not in FAMILIES:
        raise ParameterError(f"unknown map family {family!r}; choose from {sorted(FAMILIES)}")
    build, options = FAMILIES[family]
    return build(shape, **options, seed=seed, name=f"{family}-s{seed}")


def _shape(shape) -> tuple[int, int]:
    h, w = (whole(v, "shape (rows, cols)", low=1) for v in numbers(shape, 2, "shape (rows, cols)"))
    w, h = check_cells(w, h, "shape")
    return h, w
