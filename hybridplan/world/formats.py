"""Reading map files: MovingAI ``.map`` / ``.map.scen`` and ROS ``map_server`` YAML + PGM.

All readers return maps in hybridplan's convention (see :mod:`hybridplan.world.grid`):
row 0 at the bottom.  Both file formats store the top row first, so rows are
flipped on reading; :class:`Scenario` keeps the file's own ``(x, y)`` numbers
and gives the matching ``(row, col)`` cells.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..exceptions import MapError
from ..world.grid import GridMap

__all__ = ["read_movingai_map", "read_movingai_scen", "Scenario", "read_ros_map", "read_map"]

_MOVINGAI_PASSABLE = frozenset(".GS")
_MOVINGAI_KNOWN = frozenset(".GS@OTW")


def read_movingai_map(path, resolution: float = 1.0) -> GridMap:
    """Read a MovingAI benchmark ``.map`` file.

    The header is ``type octile``, ``height H``, ``width W``, ``map``; then H
    rows of W characters, ``.``, ``G`` and ``S`` passable, ``@ O T W`` not
    (N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", 2012).  CRLF line
    endings are accepted.

    Raises
    ------
    MapError
        On a missing or bad header, a row of the wrong length, a wrong number
        of rows, or an unknown terrain character.
    """
    path = Path(path)
    try:
        lines = path.read_text(encoding="ascii", errors="strict").splitlines()
    except FileNotFoundError:
        raise MapError(f"map file not found: {path}") from None
    except UnicodeDecodeError as e:
        raise MapError(f"{path}: not a MovingAI map (non-ASCII byte at offset {e.start})") from None
    header = {}
    i = 0
    while i < len(lines) and lines[i].strip().lower() != "map":
        parts = lines[i].split()
        if len(parts) != 2:
            raise MapError(f"{path}:{i + 1}: expected a 'key value' header line, got {lines[i]!r}")
        header[parts[0].lower()] = parts[1]
        i += 1
    if i == len(lines):
        raise MapError(f"{path}: no 'map' line: not a MovingAI map file")
    try:
        h, w = int(header["height"]), int(header["width"])
    except KeyError as e:
        raise MapError(f"{path}: header lacks {e.args[0]!r}") from None
    except ValueError:
        raise MapError(f"{path}: height and width must be integers") from None
    if h <= 0 or w <= 0:
        raise MapError(f"{path}: height and width must be positive, got {h} x {w}")
    rows = lines[i + 1: i + 1 + h]
    if len(rows) != h or any(line.strip() for line in lines[i + 1 + h:]):
        raise MapError(f"{path}: header says {h} rows, file has {len(lines) - i - 1}")
    occ = np.empty((h, w), dtype=bool)
    for k, row in enumerate(rows):
        if len(row) != w:
            raise MapError(f"{path}:{i + 2 + k}: row has {len(row)} characters, header says width {w}")
        bad = set(row) - _MOVINGAI_KNOWN
        if bad:
            raise MapError(f"{path}:{i + 2 + k}: unknown terrain character(s) {sorted(bad)}")
        occ[k] = [ch not in _MOVINGAI_PASSABLE for ch in row]
    return GridMap(occ[::-1], resolution=resolution, name=path.name)


@dataclass(frozen=True)
class Scenario:
    """One row of a MovingAI ``.scen`` file.

    ``start_xy`` and ``goal_xy`` are the file's numbers: x the column, y the
    row counted from the *top*.  ``start`` and ``goal`` are hybridplan cells
    ``(row, col)`` on the map as read by :func:`read_movingai_map`.
    """

    bucket: int
    map_name: str
    width: int
    height: int
    start_xy: tuple[int, int]
    goal_xy: tuple[int, int]
    optimal: float
    optimal_text: str

    @property
    def start(self) -> tuple[int, int]:
        return (self.height - 1 - self.start_xy[1], self.start_xy[0])

    @property
    def goal(self) -> tuple[int, int]:
        return (self.height - 1 - self.goal_xy[1], self.goal_xy[0])

    def tolerance(self) -> float:
        """Largest allowed |length - optimal| given how the optimum was printed.

        Files print either about six significant digits (relative 1e-5 covers
        them) or a fixed number of decimals (half a unit of the last digit).
        """
        rel = 1e-5 * abs(self.optimal)
        text = self.optimal_text
        if "." in text and "e" not in text.lower():
            decimals = len(text.split(".")[1])
            return max(rel, 0.5 * 10.0 ** (-decimals))
        return max(rel, 1e-9)


def read_movingai_scen(path) -> list[Scenario]:
    """Read a MovingAI ``.map.scen`` file (``version 1``, tab-separated rows)."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except FileNotFoundError:
        raise MapError(f"scenario file not found: {path}") from None
    if not lines or not lines[0].lower().startswith("version"):
        raise MapError(f"{path}: first line must be 'version 1'")
    out = []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        parts = line.split("\t") if "\t" in line else line.split()
        if len(parts) != 9:
            raise MapError(f"{path}:{n}: expected 9 fields, got {len(parts)}")
        try:
            b, w, h, sx, sy, gx, gy = (int(parts[k]) for k in (0, 2, 3, 4, 5, 6, 7))
            opt = float(parts[8])
        except ValueError:
            raise MapError(f"{path}:{n}: non-numeric field in {line!r}") from None
        if not math.isfinite(opt) or opt < 0:
            raise MapError(f"{path}:{n}: optimal length must be >= 0, got {parts[8]!r}")
        out.append(Scenario(b, parts[1], w, h, (sx, sy), (gx, gy), opt, parts[8].strip()))
    return out


def _read_pgm(path: Path) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as im:
            if im.mode not in ("L", "I", "I;16", "1", "P", "RGB", "RGBA", "LA"):
                raise MapError(f"{path}: unsupported image mode {im.mode}")
            arr = np.asarray(im.convert("L"), dtype=np.float64)
    except FileNotFoundError:
        raise MapError(f"map image not found: {path}") from None
    except UnidentifiedImageError:
        raise MapError(f"{path}: not a readable image (PGM/PNG expected)") from None
    return arr


def read_ros_map(path, unknown_is_obstacle: bool = True) -> GridMap:
    """Read a ROS ``map_server`` map: a YAML file naming a PGM (or PNG) image.

    Keys used: ``image``, ``resolution``, ``origin`` ``[x, y, yaw]``,
    ``negate``, ``occupied_thresh``, ``free_thresh`` (and ``mode``, where only
    ``trinary``, the default, and ``scale`` are meaningful for an occupancy
    grid).  As in map_server, a pixel value ``v`` gives occupancy probability
    ``p = (255 - v) / 255`` (``v / 255`` when ``negate`` is set); ``p >
    occupied_thresh`` is an obstacle, ``p < free_thresh`` free, anything between
    unknown.  Unknown cells count as obstacles unless ``unknown_is_obstacle``
    is False.  A non-zero yaw is rejected (grids here are axis-aligned).
    """
    import yaml

    path = Path(path)
    try:
        meta = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise MapError(f"map file not found: {path}") from None
    except yaml.YAMLError as e:
        raise MapError(f"{path}: invalid YAML: {e}") from None
    if not isinstance(meta, dict):
        raise MapError(f"{path}: expected a mapping of map_server keys")
    missing = [k for k in ("image", "resolution", "origin") if k not in meta]
    if missing:
        raise MapError(f"{path}: map_server YAML lacks {missing}")
    mode = str(meta.get("mode", "trinary"))
    if mode not in ("trinary", "scale", "raw"):
        raise MapError(f"{path}: unknown mode {mode!r}")
    try:
        res = float(meta["resolution"])
        origin = [float(v) for v in meta["origin"]]
        occ_t = float(meta.get("occupied_thresh", 0.65))
        free_t = float(meta.get("free_thresh", 0.196))
        negate = int(meta.get("negate", 0))
    except (TypeError, ValueError):
        raise MapError(f"{path}: resolution, origin, thresholds and negate must be numbers") from None
    if len(origin) not in (2, 3):
        raise MapError(f"{path}: origin must be [x, y, yaw]")
    if len(origin) == 3 and abs(origin[2]) > 1e-9:
        raise MapError(f"{path}: rotated maps (origin yaw {origin[2]}) are not supported")
    if not (0 <= free_t <= occ_t <= 1):
        raise MapError(f"{path}: need 0 <= free_thresh <= occupied_thresh <= 1")
    image = Path(meta["image"])
    if not image.is_absolute():
        image = path.parent / image
    pix = _read_pgm(image)
    if mode == "raw":
        # raw: pixel values are occupancy percentages (0..100), other values unknown
        occupied = pix > occ_t * 100
        free = pix < free_t * 100
    else:
        p = pix / 255.0 if negate else (255.0 - pix) / 255.0
        occupied = p > occ_t
        free = p < free_t
    unknown = ~occupied & ~free
    occ = occupied | (unknown & unknown_is_obstacle)
    return GridMap(occ[::-1], resolution=res, origin=(origin[0], origin[1]), name=path.stem)


def read_map(path, resolution: float | None = None) -> GridMap:
    """Read a MovingAI ``.map`` or ROS map_server ``.yaml`` file by its suffix."""
    path = Path(os.fspath(path))
    suffix = path.suffix.lower()
    if suffix == ".map":
        return read_movingai_map(path, 1.0 if resolution is None else resolution)
    if suffix in (".yaml", ".yml"):
        grid = read_ros_map(path)
        if resolution is not None and abs(resolution - grid.resolution) > 1e-12:
            raise MapError(f"{path}: resolution {grid.resolution} in the map file, {resolution} asked for")
        return grid
    raise MapError(f"{path}: unknown map format (expected .map or map_server .yaml)")
