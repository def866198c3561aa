"""Map file readers: MovingAI .map / .map.scen and ROS map_server YAML + PGM.

Files are written in ``tmp_path`` by hand, so every expected cell follows from
the file text and the stated conventions (row 0 at the bottom, file rows top
first, map_server's occupancy probability and thresholds).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridplan.exceptions import MapError
from hybridplan.world.formats import read_map, read_movingai_map, read_movingai_scen, read_ros_map
from hybridplan.planners.grid_search import astar

SMALL_MAP = ["type octile", "height 3", "width 4", "map",
             "@...",   # file row 0: the top of the map, hybridplan row 2
             "..T.",   # hybridplan row 1
             "S.WG"]   # file row 2: the bottom, hybridplan row 0
# Passable: . G S; blocked: @ O T W.  After the row flip (row 0 = bottom):
SMALL_OCC = [[False, False, True, False],
             [False, False, True, False],
             [True, False, False, False]]


def write(path, lines, newline="\n", trailing=True):
    text = newline.join(lines) + (newline if trailing else "")
    path.write_bytes(text.encode("ascii"))
    return path


# ---------------------------------------------------------------------------
# MovingAI .map
# ---------------------------------------------------------------------------
def test_movingai_map_row_flip(tmp_path):
    g = read_movingai_map(write(tmp_path / "small.map", SMALL_MAP))
    assert g.shape == (3, 4)
    assert g.occupancy.tolist() == SMALL_OCC
    # the top-left '@' of the file is the highest row index, column 0
    assert g.occupancy[2, 0] and not g.occupancy[0, 0]
    assert g.resolution == 1.0 and g.origin == (0.0, 0.0) and g.name == "small.map"
    assert read_movingai_map(tmp_path / "small.map", resolution=0.25).resolution == 0.25


@pytest.mark.parametrize("newline", ["\r\n", "\n"])
@pytest.mark.parametrize("trailing", [True, False])
def test_movingai_map_line_endings(tmp_path, newline, trailing):
    g = read_movingai_map(write(tmp_path / "crlf.map", SMALL_MAP, newline, trailing))
    assert g.occupancy.tolist() == SMALL_OCC


def test_movingai_header_is_case_insensitive_and_read_map_dispatches(tmp_path):
    lines = ["type octile", "HEIGHT 3", "Width 4", "MAP"] + SMALL_MAP[4:]
    p = write(tmp_path / "case.map", lines)
    assert read_movingai_map(p).occupancy.tolist() == SMALL_OCC
    assert read_map(p).occupancy.tolist() == SMALL_OCC
    assert read_map(p, resolution=0.5).resolution == 0.5


@pytest.mark.parametrize("lines,match", [
    (["type octile", "height 3 4", "width 4", "map"] + SMALL_MAP[4:], r"bad\.map:2: expected 'height \.\.\.'"),
    (["type octile", "width 4", "map"] + SMALL_MAP[4:], "height"),
    (["type octile", "height three", "width 4", "map"] + SMALL_MAP[4:], "positive whole numbers"),
    (["type octile", "height +3", "width 4", "map"] + SMALL_MAP[4:], "positive whole numbers"),
    (["type weird", "height 3", "width 4", "map"] + SMALL_MAP[4:], "type must be 'octile'"),
    (["type octile", "width 4", "height 3", "map"] + SMALL_MAP[4:], "expected 'height"),
    (["type octile", "height 99999", "width 99999", "map"] + SMALL_MAP[4:], "more than the limit"),
    (["type octile", "height 0", "width 4", "map"], "positive"),
    (["type octile", "height 3", "width 4"], "expected the line 'map'"),
    (SMALL_MAP[:4] + ["@...", "..T", "S.WG"], r"row has 3 characters, header says width 4"),
    (SMALL_MAP[:4] + ["@...", "..T..", "S.WG"], r"row has 5 characters"),
    (SMALL_MAP[:4] + ["@...", "..X.", "S.WG"], r"unknown terrain character.*'X'"),
    (SMALL_MAP[:4] + ["@...", "..T."], r"header says 3 rows, file has 2"),
    (SMALL_MAP[:4] + ["@...", "..T.", "S.WG", "...."], r"header says 3 rows"),
])
def test_movingai_malformed(tmp_path, lines, match):
    p = write(tmp_path / "bad.map", lines)
    with pytest.raises(MapError, match=match):
        read_movingai_map(p)


def test_movingai_short_row_names_its_line(tmp_path):
    p = write(tmp_path / "bad.map", SMALL_MAP[:4] + ["@...", "..T", "S.WG"])
    with pytest.raises(MapError, match=r"bad\.map:6:"):  # header is lines 1-4, the short row line 6
        read_movingai_map(p)


def test_movingai_missing_and_binary_files(tmp_path):
    with pytest.raises(MapError, match="not found"):
        read_movingai_map(tmp_path / "nope.map")
    p = tmp_path / "bin.map"
    p.write_bytes(b"type octile\nheight 1\nwidth 1\nmap\n\xff\n")
    with pytest.raises(MapError, match="not a text file.*0xff"):
        read_movingai_map(p)
    with pytest.raises(MapError, match="unknown map format"):
        read_map(tmp_path / "x.png")


# ---------------------------------------------------------------------------
# MovingAI .map.scen
# ---------------------------------------------------------------------------
def test_movingai_scen(tmp_path):
    mp = write(tmp_path / "small.map", SMALL_MAP)
    # start x=0, y=2 is the 'S' (file row 2 = bottom): cell (0, 0); goal x=3, y=0 is the top-right
    # '.': cell (2, 3).  Blocked cells: (2, 0), (1, 2), (0, 2), so the path must pass (2, 2):
    # (0,0)->(1,1) diagonal ((1,0), (0,1) free: allowed), sqrt 2; (1,1)->(2,2) would pass the T at
    # (1,2): forbidden; so (1,1)->(2,1)->(2,2)->(2,3), 3 straight steps.  Optimum 3 + sqrt 2.
    scen = write(tmp_path / "small.map.scen", [
        "version 1",
        "0\tsmall.map\t4\t3\t0\t2\t3\t0\t4.41421356",
        "1\tsmall.map\t4\t3\t3\t2\t3\t2\t0",
        "",
        "2 small.map 4 3 1 1 1 0 1.0",
    ])
    rows = read_movingai_scen(scen)
    assert len(rows) == 3
    s = rows[0]
    assert (s.bucket, s.map_name, s.width, s.height) == (0, "small.map", 4, 3)
    assert s.start_xy == (0, 2) and s.goal_xy == (3, 0)
    # (x, y-from-top) -> (row = H - 1 - y, col = x)
    assert s.start == (0, 0) and s.goal == (2, 3)
    assert s.optimal == pytest.approx(3 + math.sqrt(2), abs=1e-8)
    # 8 printed decimals: half a unit of the last digit, or 1e-5 relative if larger
    assert s.tolerance() == pytest.approx(max(1e-5 * s.optimal, 0.5e-8))
    assert rows[1].tolerance() == pytest.approx(1e-9) and rows[1].optimal == 0.0
    assert rows[2].tolerance() == pytest.approx(0.05)  # "1.0": one decimal
    assert rows[2].start == (1, 1) and rows[2].goal == (2, 1)
    g = read_movingai_map(mp)
    for row in rows:
        assert g.is_free(row.start) and g.is_free(row.goal)
        res = astar(g, row.start, row.goal)
        assert abs(res.length - row.optimal) <= row.tolerance()


@pytest.mark.parametrize("lines,match", [
    (["0\tsmall.map\t4\t3\t0\t2\t3\t0\t4.4"], "version"),
    (["version 1", "0\tsmall.map\t4\t3\t0\t2\t3\t4.4"], "9 fields.*got 8"),
    (["version 1", "0\tsmall.map\t4\t3\tx\t2\t3\t0\t4.4"], "must be whole numbers"),
    (["version 1", "0\tsmall.map\t4\t3\t-1\t2\t3\t0\t4.4"], "must be whole numbers"),
    (["version 1", "0\tsmall.map\t4\t3\t0\t2\t3\t0\tnan"], "decimal number"),
    (["version 1", "0\tsmall.map\t4\t3\t4\t2\t3\t0\t4.4"], r"bad\.map\.scen:2: start \(4, 2\) is off the 4 x 3 map"),
    (["version 1", "0\tsmall.map\t4\t3\t0\t2\t3\t3\t4.4"], "goal .* is off"),
    (["version 2", "0\tsmall.map\t4\t3\t0\t2\t3\t0\t4.4"], "version 1"),
    (["versionXYZ", "0\tsmall.map\t4\t3\t0\t2\t3\t0\t4.4"], "version 1"),
    (["version 1", "0\tsmall.map\t4\t3\t0\t2\t3\t0\t-1"], ">= 0"),
    (["version 1", "0\tsmall.map\t4\t3\t0\t2\t3\t0\tnan"], ">= 0"),
    ([], "version"),
])
def test_movingai_scen_malformed(tmp_path, lines, match):
    p = write(tmp_path / "bad.map.scen", lines)
    with pytest.raises(MapError, match=match):
        read_movingai_scen(p)
    with pytest.raises(MapError, match="not found"):
        read_movingai_scen(tmp_path / "missing.scen")


def test_shared_movingai_files_are_consistent(shared_dir):
    """Each shared scenario file matches its map: sizes agree and every endpoint is passable."""
    pairs = sorted((shared_dir / "movingai").glob("*.map"))
    if not pairs:
        pytest.skip("no shared MovingAI maps")
    for m in pairs:
        g = read_movingai_map(m)
        scen = m.with_name(m.name + ".scen")
        if not scen.exists():
            continue
        rows = read_movingai_scen(scen)
        assert rows
        for s in rows:
            assert (s.width, s.height) == (g.width, g.height)
            assert g.is_free(s.start) and g.is_free(s.goal), (m.name, s.start_xy, s.goal_xy)


# ---------------------------------------------------------------------------
# ROS map_server
# ---------------------------------------------------------------------------
# A 3 x 4 image, top row first.  Pixel v gives p = (255 - v) / 255 (negate 0).
#   0   -> p = 1.0      occupied
#   254 -> p = 0.0039   free
#   205 -> p = 0.196078 > free_thresh 0.196 and < 0.65: unknown (map_server's grey)
#   90  -> p = 0.647    just below occupied_thresh 0.65: unknown
#   89  -> p = 0.651    just above 0.65: occupied
#   206 -> p = 0.19216  just below 0.196: free
IMAGE = np.array([[0, 254, 254, 205],
                  [254, 90, 89, 254],
                  [206, 254, 254, 0]], dtype=np.uint8)


def write_ros(tmp_path, pixels=IMAGE, name="map", **meta):
    from PIL import Image

    Image.fromarray(np.ascontiguousarray(pixels, dtype=np.uint8)).save(tmp_path / f"{name}.pgm")
    keys = {"image": f"{name}.pgm", "resolution": 0.05, "origin": [-1.0, 2.5, 0.0],
            "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196}
    keys.update(meta)
    import yaml

    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump({k: v for k, v in keys.items() if v is not None}))
    return path


def test_ros_map_thresholds_unknown_and_flip(tmp_path):
    p = write_ros(tmp_path)
    g = read_ros_map(p)
    occupied = np.array([[1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], bool)
    unknown = np.array([[0, 0, 0, 1], [0, 1, 0, 0], [0, 0, 0, 0]], bool)
    # image rows are top first: hybridplan row 0 is the image's last row
    assert g.occupancy.tolist() == (occupied | unknown)[::-1].tolist()
    g2 = read_ros_map(p, unknown_is_obstacle=False)
    assert g2.occupancy.tolist() == occupied[::-1].tolist()
    assert g.resolution == 0.05 and g.origin == (-1.0, 2.5) and g.name == "map"
    # the image's bottom-left pixel is the cell whose lower-left corner is the origin
    assert g.world_to_cell((-1.0 + 0.01, 2.5 + 0.01)) == (0, 0)
    assert g.occupancy[0, 0] == bool(IMAGE[-1, 0] < 100)
    # the image's top-right pixel (205: unknown -> blocked) is the cell (2, 3) at the top right
    assert g.world_to_cell((-1.0 + 3.5 * 0.05, 2.5 + 2.5 * 0.05)) == (2, 3)
    assert g.occupancy[2, 3]
    assert g.extent == pytest.approx((-1.0, -1.0 + 4 * 0.05, 2.5, 2.5 + 3 * 0.05))
    assert read_map(p).occupancy.tolist() == g.occupancy.tolist()


def test_ros_map_negate(tmp_path):
    # negate: p = v / 255, so white (254, 255) is occupied and black free.
    img = np.array([[0, 255], [254, 100]], dtype=np.uint8)
    g = read_ros_map(write_ros(tmp_path, img, negate=1))
    # 0 -> p 0 free; 255 -> 1 occupied; 254 -> 0.996 occupied; 100 -> 0.392 unknown (-> blocked)
    assert g.occupancy.tolist() == [[True, True], [False, True]]
    assert read_ros_map(tmp_path / "map.yaml", unknown_is_obstacle=False).occupancy.tolist() == [
        [True, False], [False, True]]


def test_ros_map_custom_thresholds_and_defaults(tmp_path):
    img = np.array([[0, 100, 200, 255]], dtype=np.uint8)
    # p = 1, 0.608, 0.216, 0: with occupied 0.5 and free 0.3, 100 is occupied and 200 free
    g = read_ros_map(write_ros(tmp_path, img, occupied_thresh=0.5, free_thresh=0.3))
    assert g.occupancy.tolist() == [[True, True, False, False]]
    # map_server requires the thresholds and negate: no defaults
    with pytest.raises(MapError, match=r"lacks \['occupied_thresh', 'free_thresh'\]"):
        read_ros_map(write_ros(tmp_path, img, occupied_thresh=None, free_thresh=None))


def test_ros_map_image_path_relative_to_yaml(tmp_path):
    sub = tmp_path / "maps"
    sub.mkdir()
    p = write_ros(sub, origin=[0.5, -0.5, 0.0])
    g = read_ros_map(p)
    assert g.origin == (0.5, -0.5) and g.shape == IMAGE.shape


@pytest.mark.parametrize("meta,match", [
    (dict(origin=[0.0, 0.0, 0.3]), "rotated"),
    (dict(origin=[0.0]), "origin"),
    (dict(resolution="fine"), "resolution must be a number >= 1e-06"),
    (dict(resolution=1e-9), "resolution must be a number >= 1e-06, got 1e-09"),
    (dict(negate=2), "negate must be 0 or 1"),
    (dict(negate=0.5), "negate must be 0 or 1"),
    (dict(origin="00"), "origin must be"),
    (dict(origin=[0.0, 0.0]), "origin must be"),
    (dict(colour="red"), "unknown map_server key"),
    (dict(free_thresh=float("nan")), "free_thresh must be a number"),
    (dict(negate=None), "lacks"),
    (dict(occupied_thresh=0.1, free_thresh=0.2), "free_thresh <= occupied_thresh"),
    (dict(occupied_thresh=1.5), "occupied_thresh must be a number in"),
    (dict(mode="colour"), "unknown mode"),
    (dict(resolution=None), "lacks"),
    (dict(image="missing.pgm"), "not found"),
])
def test_ros_map_malformed(tmp_path, meta, match):
    with pytest.raises(MapError, match=match):
        read_ros_map(write_ros(tmp_path, **meta))


def test_ros_map_bad_files(tmp_path):
    with pytest.raises(MapError, match="not found"):
        read_ros_map(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("image: [unclosed\n")
    with pytest.raises(MapError, match="YAML"):
        read_ros_map(bad)
    bad.write_text("- just\n- a list\n")
    with pytest.raises(MapError, match="mapping"):
        read_ros_map(bad)
    (tmp_path / "junk.pgm").write_bytes(b"not an image at all")
    bad.write_text("image: junk.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n")
    with pytest.raises(MapError, match="not a readable image"):
        read_ros_map(bad)
    p = write_ros(tmp_path, resolution=0.05)
    with pytest.raises(MapError, match="resolution"):
        read_map(p, resolution=0.1)
