"""Reading input files: scene and map YAML, MovingAI ``.map`` / ``.map.scen``, ROS ``map_server`` YAML + PGM.

Every reader goes through :func:`read_text` (or checks the file the same
way): only a regular file is read (a directory, a FIFO or a device is an
error, so nothing blocks), at most a bounded number of bytes, decoded
strictly.  YAML is read by :func:`~hybridplan.world.yaml12.load_yaml`: safe, YAML 1.2 numbers (``1e5``
is a number, not text), no repeated keys, few aliases.

All map readers return maps in hybridplan's convention (see
:mod:`hybridplan.world.grid`): row 0 at the bottom.  Both map formats store
the top row first, so rows are flipped on reading; :class:`Scenario` keeps the
file's own ``(x, y)`` numbers and gives the matching ``(row, col)`` cells.
Map sizes are checked against :func:`~hybridplan.world.grid.max_cells`
before anything of that size is allocated.
"""

from __future__ import annotations

import math
import os
import re
import stat
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..checks import as_path, is_finite, is_number
from ..exceptions import MapError
from ..text import excerpt
from ..world.grid import MIN_RESOLUTION, GridMap, check_cells, max_cells
from .yaml12 import load_yaml

__all__ = ["read_text", "load_yaml", "read_movingai_map", "read_movingai_scen", "Scenario", "read_ros_map",
           "read_map", "MAX_TEXT_BYTES", "MAX_YAML_BYTES"]

#: The largest scenario file read (a ``.map`` may be as large as the cell limit).
MAX_TEXT_BYTES = 16 << 20
#: The largest scene or map_server YAML file read: parsing YAML costs about 5 s a megabyte here (libyaml and
#: PyYAML's constructors), and 10,000 obstacles take a third of it.
MAX_YAML_BYTES = 1 << 20

_MOVINGAI_PASSABLE = ".GS"
_MOVINGAI_KNOWN = ".GS@OTW"
#: A whole-number field of a MovingAI file: up to 30 digits after any leading zeros (a field of 5000 digits made
#: an int Python cannot write in a message).
_WHOLE = re.compile(r"0*[0-9]{1,30}")
_DECIMAL = re.compile(r"[0-9]+(\.[0-9]*)?([eE][-+]?[0-9]+)?")


def _regular_file(path: Path, what: str, error) -> os.stat_result:
    """The file's ``stat`` if it is a regular file; a directory, FIFO, socket or device is an ``error``."""
    try:
        st = path.stat()
    except FileNotFoundError:
        raise error(f"{what} not found: {path}") from None
    except OSError as e:
        raise error(f"{path}: cannot read it ({e.strerror})") from None
    except ValueError:  # a NUL byte in the name: no file can have it
        raise error(f"{excerpt(str(path))}: not a usable file name (it holds a NUL byte)") from None
    if stat.S_ISDIR(st.st_mode):
        raise error(f"{path}: is a directory; give the {what}")
    if not stat.S_ISREG(st.st_mode):
        raise error(f"{path}: not a regular file (a FIFO, socket or device); give the {what}")
    return st


def read_text(path, what: str = "file", *, error=MapError, encoding: str = "utf-8",
              max_bytes: int = MAX_TEXT_BYTES) -> str:
    """The text of a regular file of at most ``max_bytes`` bytes, strictly decoded; else ``error`` naming it.

    Examples
    --------
    >>> from hybridplan.world.formats import read_text
    >>> read_text("/")
    Traceback (most recent call last):
    ...
    hybridplan.exceptions.MapError: /: is a directory; give the file
    """
    path = Path(as_path(path, what, error=error))
    st = _regular_file(path, what, error)
    if st.st_size > max_bytes:
        raise error(f"{path}: {st.st_size} bytes is more than the {max_bytes} a {what} may have")
    try:
        with open(path, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except OSError as e:
        raise error(f"{path}: cannot read it ({e.strerror})") from None
    if len(data) > max_bytes:  # it grew while we looked
        raise error(f"{path}: more than the {max_bytes} bytes a {what} may have")
    try:
        text = data.decode(encoding)
    except UnicodeDecodeError as e:
        raise error(f"{path}: not a text file ({encoding}): byte {data[e.start]:#04x} at offset {e.start}") from None
    nul = text.find("\0")
    if nul >= 0:  # no text format here has one (/proc/self/environ does: its content is never quoted)
        raise error(f"{path}: not a text file: a NUL byte at offset {nul}")
    return text


def read_movingai_map(path, resolution: float = 1.0) -> GridMap:
    """Read a MovingAI benchmark ``.map`` file.

    The header is exactly ``type octile``, ``height H``, ``width W``, ``map``
    (keywords in any case, in that order, H and W positive whole numbers); then
    H rows of W characters, ``.``, ``G`` and ``S`` passable, ``@ O T W`` not
    (N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", 2012).  CRLF line
    endings are accepted, and empty lines at the end.

    Raises
    ------
    MapError
        On a missing or bad header, a map beyond the size limit, a row of the
        wrong length, a wrong number of rows, or an unknown terrain character.
    """
    path = Path(as_path(path, "map file", error=MapError))
    limit = 2 * max_cells() + 4096  # a character per cell, a line ending per row
    lines = read_text(path, "map file", encoding="ascii", max_bytes=limit).splitlines()
    keys = ("type", "height", "width")
    for i, key in enumerate(keys):
        parts = lines[i].split() if i < len(lines) else []
        if len(parts) != 2 or parts[0].lower() != key:
            raise MapError(f"{path}:{i + 1}: expected '{key} ...' (the header is type octile, height H, width W, "
                           f"map), got {excerpt(lines[i] if i < len(lines) else '', 40)}: not a MovingAI map "
                           f"file")
    if lines[0].split()[1] != "octile":
        raise MapError(f"{path}:1: map type must be 'octile', got {excerpt(lines[0].split()[1], 40)}")
    hw = [lines[k].split()[1] for k in (1, 2)]
    if not all(_WHOLE.fullmatch(v) and int(v) > 0 for v in hw):
        raise MapError(f"{path}: height and width must be positive whole numbers (of at most 30 digits), got "
                       f"{excerpt(hw[0], 40)} x "
                       f"{excerpt(hw[1], 40)}")
    h, w = int(hw[0]), int(hw[1])
    if len(lines) < 4 or lines[3].strip().lower() != "map":
        raise MapError(f"{path}:4: expected the line 'map' after the header, got "
                       f"{excerpt(lines[3] if len(lines) > 3 else '', 40)}")
    check_cells(w, h, str(path))
    rows = lines[4: 4 + h]
    if len(rows) != h or any(line.strip() for line in lines[4 + h:]):
        raise MapError(f"{path}: header says {h} rows, file has {len(lines) - 4}")
    for k, row in enumerate(rows):
        if len(row) != w:
            raise MapError(f"{path}:{5 + k}: row has {len(row)} characters, header says width {w}")
    chars = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8).reshape(h, w)
    known = np.zeros(256, dtype=bool)
    known[list(_MOVINGAI_KNOWN.encode())] = True
    bad = ~known[chars]
    if bad.any():
        k = int(np.argmax(bad.any(axis=1)))
        raise MapError(f"{path}:{5 + k}: unknown terrain character(s) "
                       f"{sorted(set(rows[k]) - set(_MOVINGAI_KNOWN))} (allowed: . G S @ O T W)")
    blocked = np.ones(256, dtype=bool)
    blocked[list(_MOVINGAI_PASSABLE.encode())] = False
    return GridMap(blocked[chars][::-1], resolution=resolution, name=path.name)


@dataclass(frozen=True)
class Scenario:
    """One row of a MovingAI ``.scen`` file.

    ``start_xy`` and ``goal_xy`` are the file's numbers: x the column, y the
    row counted from the *top*.  ``start`` and ``goal`` are hybridplan cells
    ``(row, col)`` on the map as read by :func:`read_movingai_map`.  ``line``
    is the row's line in the file.
    """

    bucket: int
    map_name: str
    width: int
    height: int
    start_xy: tuple[int, int]
    goal_xy: tuple[int, int]
    optimal: float
    optimal_text: str
    line: int = 0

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
    """Read a MovingAI ``.map.scen`` file.

    The first line is ``version 1`` (or ``version 1.0``); each further line
    holds nine fields separated by tabs (or, in old files, spaces): bucket,
    map name, map width, map height, start x, start y, goal x, goal y (whole
    numbers, the points inside the map) and the optimal length (a decimal
    number >= 0).  Empty lines are skipped.

    Raises
    ------
    MapError
        Naming the file and line of the first thing that does not fit.
    """
    path = Path(as_path(path, "scenario file", error=MapError))
    lines = read_text(path, "scenario file").splitlines()
    if not lines or not re.fullmatch(r"\s*version\s+1(\.0)?\s*", lines[0], flags=re.IGNORECASE):
        raise MapError(f"{path}:1: first line must be 'version 1', got {excerpt(lines[0] if lines else '', 40)}")
    out = []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        parts = [p.strip() for p in line.split("\t")] if "\t" in line else line.split()
        if len(parts) != 9:
            raise MapError(f"{path}:{n}: expected 9 fields (bucket, map, width, height, start x, start y, goal x, "
                           f"goal y, optimal length), got {len(parts)}")
        ints = [parts[k] for k in (0, 2, 3, 4, 5, 6, 7)]
        if not all(_WHOLE.fullmatch(v) for v in ints) or not _DECIMAL.fullmatch(parts[8]):
            raise MapError(f"{path}:{n}: fields 1 and 3-8 must be whole numbers >= 0 (of at most 30 digits) and "
                           f"field 9 a decimal number, got {excerpt(line, 80)}")
        b, w, h, sx, sy, gx, gy = (int(v) for v in ints)
        opt = float(parts[8])
        if w < 1 or h < 1:
            raise MapError(f"{path}:{n}: map width and height must be >= 1, got {w} x {h}")
        for what, x, y in (("start", sx, sy), ("goal", gx, gy)):
            if not (x < w and y < h):
                raise MapError(f"{path}:{n}: {what} ({x}, {y}) is off the {w} x {h} map")
        if not math.isfinite(opt):
            raise MapError(f"{path}:{n}: optimal length must be a finite number >= 0, got {excerpt(parts[8])}")
        out.append(Scenario(b, parts[1], w, h, (sx, sy), (gx, gy), opt, parts[8], n))
    return out


#: PIL's formats a map_server image may have (PGM is PIL's "PPM" plug-in).
_IMAGE_FORMATS = ("PPM", "PNG", "BMP")


def _shade(im, mode: str) -> tuple[np.ndarray, np.ndarray | None]:
    """The image's shade in [0, 1] at its own depth (a 16-bit image's 1000 is 1000/65535, not clipped to 8
    bits), the mean of its colour channels as map_server takes it; and its opacity in [0, 1] (None without
    an alpha channel)."""
    if mode.startswith("I"):  # 16-bit grey (PNG I;16, PGM with maxval > 255, which PIL scales to 0..65535)
        return np.asarray(im, dtype=np.float64) / 65535.0, None
    if mode == "P":
        im = im.convert("RGBA" if "transparency" in im.info else "RGB")
    elif mode == "1":
        im = im.convert("L")
    a = np.asarray(im, dtype=np.float64) / 255.0
    if a.ndim == 2:
        return a, None
    colour, alpha = (a[..., :-1], a[..., -1]) if im.mode in ("LA", "RGBA") else (a, None)
    return colour.mean(axis=-1), alpha


def _read_pgm(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    """The map image's shade and opacity (:func:`_shade`), checked against the map-size limit before decoding."""
    import warnings

    from PIL import Image, UnidentifiedImageError

    _regular_file(path, "map image", MapError)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)  # our own cell limit applies
            with Image.open(path, formats=_IMAGE_FORMATS) as im:
                check_cells(im.size[0], im.size[1], str(path))
                if im.mode not in ("L", "I", "I;16", "I;16B", "I;16L", "1", "P", "RGB", "RGBA", "LA"):
                    raise MapError(f"{path}: unsupported image mode {im.mode}")
                return _shade(im, im.mode)
    except MapError:
        raise
    except UnidentifiedImageError:
        raise MapError(f"{path}: not a readable image (PGM, PNG or BMP expected)") from None
    except Image.DecompressionBombError:
        raise MapError(f"{path}: the image header claims more pixels than the map-size limit") from None
    except (OSError, ValueError, SyntaxError, EOFError) as e:  # PIL's errors for bad or truncated files
        raise MapError(f"{path}: a broken or truncated image ({excerpt(str(e), 80)})") from None


#: map_server's keys: the required ones and the optional ``mode``.
_ROS_REQUIRED = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
_ROS_KEYS = _ROS_REQUIRED + ("mode",)


def _ros_number(meta, key, path, low=0.0, high=math.inf, low_open=False):
    v = meta[key]
    if not is_finite(v) or v < low or v > high or (low_open and v == low):
        rng = f"in [{low:g}, {high:g}]" if math.isfinite(high) else f"{'>' if low_open else '>='} {low:g}"
        raise MapError(f"{path}: {key} must be a number {rng}, got {excerpt(v)}")
    return float(v)


def read_ros_map(path, unknown_is_obstacle: bool = True) -> GridMap:
    """Read a ROS ``map_server`` map: a YAML file naming a PGM (or PNG, BMP) image.

    The keys are map_server's: ``image`` (a file name, relative to the YAML
    file), ``resolution`` (metres per pixel, at least :data:`~.grid.MIN_RESOLUTION`), ``origin`` ``[x, y, yaw]``,
    ``negate`` (0 or 1), ``occupied_thresh`` and ``free_thresh`` (in
    ``[0, 1]``), all required, and the optional ``mode`` (``trinary``, the
    default, ``scale`` or ``raw``); any other key is an error.  As in
    map_server, a pixel's shade ``s`` in [0, 1] (its value over the largest
    its depth holds: 255, or 65535 for a 16-bit PGM or PNG, so a dark 1000 of
    65535 is dark; the mean of the colour channels, and in trinary mode the
    opacity too) gives occupancy probability ``p = 1 - s`` (``s`` when
    ``negate`` is 1); ``p > occupied_thresh`` is an obstacle, ``p <
    free_thresh`` free, anything between unknown (and in scale mode a pixel
    that is not opaque).
    Unknown cells count as obstacles unless ``unknown_is_obstacle`` is False.
    A non-zero yaw is rejected (grids here are axis-aligned).
    """
    path = Path(as_path(path, "map file", error=MapError))
    meta = load_yaml(read_text(path, "map file", max_bytes=MAX_YAML_BYTES), str(path))
    if not isinstance(meta, dict):
        raise MapError(f"{path}: expected a mapping of map_server keys ({', '.join(_ROS_KEYS)})")
    unknown = [k for k in meta if k not in _ROS_KEYS]
    if unknown:
        raise MapError(f"{path}: unknown map_server key(s) {unknown}; the keys are {', '.join(_ROS_KEYS)}")
    missing = [k for k in _ROS_REQUIRED if k not in meta]
    if missing:
        raise MapError(f"{path}: map_server YAML lacks {missing} (required: {', '.join(_ROS_REQUIRED)})")
    mode = meta.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        raise MapError(f"{path}: unknown mode {excerpt(mode)} (trinary, scale or raw)")
    if not isinstance(meta["image"], str) or not meta["image"].strip():
        raise MapError(f"{path}: image must be a file name, got {excerpt(meta['image'])}")
    res = _ros_number(meta, "resolution", path, low=MIN_RESOLUTION)
    origin = meta["origin"]
    if not isinstance(origin, list) or len(origin) != 3 or not all(is_finite(v)
                                                                    for v in origin):
        raise MapError(f"{path}: origin must be [x, y, yaw], three finite numbers, got {excerpt(origin)}")
    if abs(origin[2]) > 1e-9:
        raise MapError(f"{path}: rotated maps (origin yaw {origin[2]}) are not supported")
    occ_t = _ros_number(meta, "occupied_thresh", path, high=1.0)
    free_t = _ros_number(meta, "free_thresh", path, high=1.0)
    negate = meta["negate"]
    if type(negate) is not int or negate not in (0, 1):  # true is not 1, 1.0 is not 1
        raise MapError(f"{path}: negate must be 0 or 1, got {excerpt(negate)}")
    if not free_t <= occ_t:
        raise MapError(f"{path}: need 0 <= free_thresh <= occupied_thresh <= 1")
    image = Path(meta["image"])
    if not image.is_absolute():
        image = path.parent / image
    shade, opacity = _read_pgm(image)
    if mode == "raw":
        # raw: pixel values are occupancy percentages (0..100, on the 8-bit scale), other values unknown
        pix = np.round(shade * 255.0)
        occupied = pix > occ_t * 100
        free = pix < free_t * 100
    else:
        if opacity is not None and mode == "trinary":  # map_server averages the opacity in with the colour
            shade = (shade * 3 + opacity) / 4
        p = shade if negate else 1.0 - shade
        occupied = p > occ_t
        free = p < free_t
        if opacity is not None and mode == "scale":  # and takes a pixel that is not opaque as unknown
            occupied &= opacity >= 1.0
            free &= opacity >= 1.0
    unknown = ~occupied & ~free
    occ = occupied | (unknown & unknown_is_obstacle)
    return GridMap(occ[::-1], resolution=res, origin=(float(origin[0]), float(origin[1])), name=path.stem)


def read_map(path, resolution: float | None = None) -> GridMap:
    """Read a MovingAI ``.map`` or ROS map_server ``.yaml`` file by its suffix."""
    path = Path(as_path(path, "map file", error=MapError))
    suffix = path.suffix.lower()
    if suffix == ".map":
        return read_movingai_map(path, 1.0 if resolution is None else resolution)
    if suffix in (".yaml", ".yml"):
        grid = read_ros_map(path)
        if resolution is not None and abs(resolution - grid.resolution) > 1e-12:
            raise MapError(f"{path}: resolution {grid.resolution} in the map file, {resolution} asked for")
        return grid
    raise MapError(f"{path}: unknown map format (expected .map or map_server .yaml)")
