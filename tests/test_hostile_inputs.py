"""Hostile inputs, round two (issue 29): files and values that must be read as they are written or refused.

YAML read as YAML 1.2 and bounded in what its aliases expand to, library calls that refuse what the loaders
refuse, every string that reaches the terminal escaped, an answer that cannot be written said so, ``--plot``
that never replaces an input, 16-bit maps read at their depth, coordinates and obstacles within stated limits,
and rasterising that costs a shape's own cells.  Sweeps, journals and the explorer's server are in
``test_hostile.py``; the one-line errors of the command line in ``test_hardening.py``'s table.
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from hybridplan import data_path
from hybridplan.cli import main
from hybridplan.exceptions import HybridPlanError

UT = str(data_path("u-trap.yaml"))


# ------------------------------------------------------------------------- YAML 1.2 and library calls


def test_yaml_is_read_as_yaml_12(tmp_path):
    from hybridplan.cli_args import scalar
    from hybridplan.world.formats import load_yaml
    from hybridplan.world.scene import load_scene

    assert [scalar(t, "x") for t in ("010", "020", "0o17", "0x1F", "1e3", "yes", "1:05", "2_0", "2001-12-14")] == \
        [10, 20, 15, 31, 1000.0, "yes", "1:05", "2_0", "2001-12-14"]
    scene = tmp_path / "s.yaml"
    scene.write_text(open(UT).read().replace("start: [10, 25, 0.0]", "start: [020, 25]"))
    assert load_scene(scene).start == (20.0, 25.0)  # YAML 1.1 read 16
    with pytest.raises(HybridPlanError, match="'yes' is not a YAML 1.2 truth value"):
        load_yaml("a: !!bool yes", "x")


def test_a_billion_laughs_within_the_alias_limit_is_refused_in_a_short_message(tmp_path, capsys):
    levels = ["l0: &l0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    levels += [f"l{k}: &l{k} [{', '.join([f'*l{k - 1}'] * 10)}]" for k in range(1, 7)]  # 60 aliases, 10**7 items
    scene = tmp_path / "laughs.yaml"
    scene.write_text("\n".join(levels) + "\nsize: [10, 10]\nstart: *l6\ngoal: [1, 1]\n")
    assert len(scene.read_bytes()) < 600
    assert main(["plan", str(scene)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and len(err[0]) < 400, err[0][:300]
    assert "its aliases expand to" in err[0] and "more than the 100000 allowed" in err[0]


def test_the_cell_limit_variable_is_ascii_digits(monkeypatch, capsys):
    for text in ("²", "1" * 400, "-5", "1e6"):
        monkeypatch.setenv("HYBRIDPLAN_MAX_CELLS", text)
        assert main(["plan", UT]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "$HYBRIDPLAN_MAX_CELLS must be a whole number of cells in [1, 1000000000000]" in err[0]


def test_library_calls_take_what_the_loaders_take_and_refuse_the_rest():
    import numpy as np

    from hybridplan.exceptions import MapError, ParameterError
    from hybridplan.world.grid import GridMap
    from hybridplan.world.scene import load_scene

    assert load_scene(UT.encode()).name == "u-trap"  # a bytes path, as open() takes
    with pytest.raises(ParameterError, match="scene file must be a file name"):
        load_scene(3)
    occ = np.zeros((2, 3), dtype=bool)
    for kw, message in [(dict(origin="12"), "origin"), (dict(resolution="0.5"), "resolution"),
                        (dict(resolution=True), "resolution"), (dict(origin=(1, 2, 3)), "origin"),
                        (dict(occupancy=occ.astype(complex)), "occupancy"),
                        (dict(occupancy=occ.astype(str)), "occupancy")]:
        with pytest.raises((MapError, ParameterError), match=message):
            GridMap(kw.pop("occupancy", occ), **kw)
    g = GridMap(occ, resolution=np.float32(0.5), origin=np.array([1, 2]))
    assert (g.resolution, g.origin) == (0.5, (1.0, 2.0))
    with pytest.raises(ParameterError, match="two whole numbers"):
        g.check_free((np.int64(0), 10**400))  # numpy's isfinite raised TypeError on it


# ----------------------------------------------------------------- what reaches the terminal


def _cli(*argv, cwd=None, **kw):
    """The installed command in a process of its own (its real stdout: an unencodable answer shows there)."""
    argv = [os.fsencode(a) if isinstance(a, (str, Path)) else a for a in argv]
    kw.setdefault("capture_output", True)
    return subprocess.run([os.fsencode(sys.executable), b"-m", b"hybridplan.cli", *argv], timeout=300, cwd=cwd,
                          **kw)


def test_terminal_escapes_and_unencodable_text_are_printed_escaped(tmp_path):
    scene = tmp_path / "s.yaml"
    text = open(UT).read().replace("name: u-trap", 'name: "\\e[2J\\e]0;owned\\a\\u202e room"')
    assert text != open(UT).read()
    scene.write_text(text)
    p = _cli("plan", scene)
    assert p.returncode == 0 and b"\x1b" not in p.stdout and b"\x07" not in p.stdout, p.stderr[-2000:]
    assert p.stdout.startswith(b"\\x1b[2J\\x1b]0;owned\\x07\\u202e room: astar reached")
    missing = os.fsencode(tmp_path) + b"/\x1b[31mred\xff.yaml"  # an escape and a byte that is not UTF-8
    p = _cli("plan", missing)
    assert p.returncode == 2 and b"\x1b" not in p.stderr and p.stderr.count(b"\n") == 1, p.stderr
    assert b"\\x1b[31mred\\udcff.yaml" in p.stderr


@pytest.mark.parametrize("how", ["closed", "full"])
def test_plan_says_when_its_answer_cannot_be_written(how):
    if how == "closed":
        p = _cli("plan", UT, preexec_fn=lambda: os.close(1))
    else:
        with open("/dev/full", "wb") as full:
            p = _cli("plan", UT, "--json", stdout=full, stderr=subprocess.PIPE, capture_output=False)
    assert p.returncode == 2, p.stderr
    line, = p.stderr.decode().strip().splitlines()
    assert line.startswith("hybridplan: error: stdout: ")


# ------------------------------------------------------------------------------------------ --plot


def test_plot_never_replaces_an_input_and_replaces_another_file_only_when_told(tmp_path, capsys):
    from PIL import Image

    Image.new("L", (6, 4), 254).save(tmp_path / "m.png")
    (tmp_path / "m.yaml").write_text("image: m.png\nresolution: 1.0\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    scene = tmp_path / "s.yaml"
    scene.write_text("name: r\nmap: m.yaml\nstart: [0.5, 0.5]\ngoal: [5.5, 3.5]\n")
    image = (tmp_path / "m.png").read_bytes()
    for extra in ([], ["--overwrite"]):
        assert main(["plan", str(scene), "--plot", str(tmp_path / "m.png"), *extra]) == 2
        err = capsys.readouterr().err
        assert ("which this run reads" if extra else "exists; give --overwrite") in err
    (tmp_path / "alias.png").hardlink_to(tmp_path / "m.png")  # the map image by another name
    assert main(["plan", str(scene), "--plot", str(tmp_path / "alias.png"), "--overwrite"]) == 2
    assert "m.png, which this run reads" in capsys.readouterr().err
    assert (tmp_path / "m.png").read_bytes() == image
    out = tmp_path / "figs" / "out.pdf"
    assert main(["plan", str(scene), "--plot", str(out)]) == 0
    assert out.read_bytes().startswith(b"%PDF")  # the format its name says (it was a PNG under any name)
    assert main(["plan", str(scene), "--plot", str(out)]) == 2
    assert "out.pdf: exists; give --overwrite to replace it" in capsys.readouterr().err
    assert main(["plan", str(scene), "--plot", str(out), "--overwrite"]) == 0
    victim = tmp_path / "victim.png"
    victim.write_bytes(b"precious")
    (tmp_path / "link.png").symlink_to(victim)
    assert main(["plan", str(scene), "--plot", str(tmp_path / "link.png"), "--overwrite"]) == 2
    assert victim.read_bytes() == b"precious"


# ------------------------------------------------------------------------------------------- maps


@pytest.mark.parametrize("kind", ["pgm-65535", "pgm-1000", "png-16"])
def test_a_16_bit_map_is_read_at_its_depth(tmp_path, kind):
    """A dark wall (1000 of 65535) across a white 16-bit map: map_server reads it as occupied."""
    import numpy as np
    from PIL import Image

    from hybridplan import plan
    from hybridplan.world.scene import load_scene

    top = 1000 if kind == "pgm-1000" else 65535
    pix = np.full((3, 6), top, dtype=">u2")
    pix[:, 3] = top // 65  # 1000 of 65535, 15 of 1000: dark
    if kind == "png-16":
        Image.fromarray(pix.astype(np.uint16)).save(tmp_path / "m.png")
    else:
        (tmp_path / "m.png").write_bytes(f"P5\n6 3\n{top}\n".encode() + pix.tobytes())  # a PGM, named .png
    (tmp_path / "m.yaml").write_text("image: m.png\nresolution: 1.0\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    (tmp_path / "s.yaml").write_text("name: r\nmap: m.yaml\nstart: [0.5, 1.5]\ngoal: [5.5, 1.5]\n")
    scene = load_scene(tmp_path / "s.yaml")
    assert scene.grid.occupancy[:, 3].all() and scene.grid.occupancy.sum() == 3
    assert plan(scene, "astar").reached is False


@pytest.mark.parametrize("obstacle", [{"polygon": [[0, 0], [1.7e308, 0], [0, 1.7e308]]},
                                      {"polygon": [[-1.7e308, -1.7e308], [1.7e308, 0], [0, 1.7e308]]},
                                      {"rect": [0, 0, 1.7e308, 1e308]}, {"circle": [1, 1, 1.7e308]}])
def test_huge_coordinates_are_one_error_with_no_numpy_warning_before_it(tmp_path, capsys, obstacle):
    import warnings

    data = yaml.safe_load(open(UT))
    data["obstacles"] = [obstacle]
    scene = tmp_path / "huge.yaml"
    scene.write_text(yaml.safe_dump(data))
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # numpy's overflow warnings, which leaked before
        assert main(["plan", str(scene)]) == 2
    err, = capsys.readouterr().err.strip().splitlines()
    assert "must be finite numbers of at most 1e+12 m in size" in err


def test_rrtconnect_from_the_goal_is_a_path_of_length_0():
    from hybridplan import plan
    from hybridplan.planners.problem import Problem
    from hybridplan.world.scene import load_scene

    problem = Problem.from_scene(load_scene(UT)).with_endpoints((10.0, 25.0), (10.0, 25.0))
    for name in ("rrtconnect", "rrt"):
        res = plan(problem, name)
        assert res.reached and res.length == 0.0 and res.metrics.length == 0.0, (name, res.length)


# ------------------------------------------------------------------------------------------ limits


def _scene(obstacles, size=(100, 50)):
    return {"name": "many", "size": list(size), "start": [0.5, 0.5], "goal": [size[0] - 0.5, size[1] - 0.5],
            "obstacles": obstacles}


def test_obstacles_polygon_vertices_and_rasterising_work_are_bounded(monkeypatch):
    import time

    from hybridplan.exceptions import SceneError
    from hybridplan.world.scene import scene_from_dict

    t0 = time.perf_counter()
    with pytest.raises(SceneError, match="obstacles: 10001 is more than the 10000 a scene may have"):
        scene_from_dict(_scene([{"circle": [50, 25, 0.3]}] * 10_001))
    ring = [[50 + 20 * np.cos(a), 25 + 20 * np.sin(a)] for a in np.linspace(0, 2 * np.pi, 1000, endpoint=False)]
    with pytest.raises(SceneError, match="the polygons have 11000 vertices in all, more than the 10000"):
        scene_from_dict(_scene([{"polygon": ring}] * 11))
    assert time.perf_counter() - t0 < 5  # refused before any shape is built or rasterised
    monkeypatch.setenv("HYBRIDPLAN_MAX_CELLS", "10000")  # 40,000 cell tests allowed
    with pytest.raises(SceneError, match="rasterising them would test .* cells, more than the 40000 allowed"):
        scene_from_dict(_scene([{"rect": [0, 0, 100, 100]}] * 5, size=(100, 100)))
    assert scene_from_dict(_scene([{"rect": [0, 0, 100, 100]}] * 3, size=(100, 100))).grid.occupancy.all()


def test_many_small_obstacles_cost_their_own_cells_not_the_maps(monkeypatch):
    import time

    from hybridplan.world.scene import scene_from_dict

    rng = np.random.default_rng(3)
    circles = [{"circle": [float(x), float(y), 0.3]} for x, y in rng.uniform(5, 1995, (10_000, 2))]
    t0 = time.perf_counter()
    scene = scene_from_dict(_scene(circles, size=(2000, 2000)))
    assert time.perf_counter() - t0 < 8  # 10,000 whole-map masks took 31 s here, the shapes' own cells 0.9 s
    assert 10_000 <= scene.grid.occupancy.sum() <= 40_000


def test_a_yaml_file_beyond_a_megabyte_is_refused_before_it_is_parsed(tmp_path, capsys):
    scene = tmp_path / "big.yaml"
    scene.write_text(open(UT).read() + "description: '" + "x" * (1 << 20) + "'\n")
    assert main(["plan", str(scene)]) == 2
    err = capsys.readouterr().err
    assert "big.yaml: 1049" in err and "more than the 1048576 a scene file may have" in err


def _oracle(shape, grid):
    """The cells a shape overlaps, tested cell by cell over the whole map (the old, slow way)."""
    from matplotlib.path import Path as MplPath

    from hybridplan.world.shapes import Circle, Rect

    ox, oy = grid.origin
    res, eps = grid.resolution, 1e-9
    x0, y0 = np.meshgrid(ox + np.arange(grid.width) * res, oy + np.arange(grid.height) * res)
    if isinstance(shape, Rect):
        return ((x0 < shape.x + shape.width - eps) & (x0 + res > shape.x + eps)
                & (y0 < shape.y + shape.height - eps) & (y0 + res > shape.y + eps))
    if isinstance(shape, Circle):
        dx = np.maximum(np.maximum(x0 - shape.cx, shape.cx - (x0 + res)), 0.0)
        dy = np.maximum(np.maximum(y0 - shape.cy, shape.cy - (y0 + res)), 0.0)
        return np.hypot(dx, dy) < shape.radius - eps
    v = np.asarray(shape.vertices)
    out = MplPath(v).contains_points(np.c_[(x0 + res / 2).ravel(), (y0 + res / 2).ravel()]).reshape(x0.shape)
    for p, q in zip(v, np.roll(v, -1, axis=0)):
        lo, hi = np.minimum(p, q), np.maximum(p, q)
        sep = (x0 >= hi[0] - eps) | (x0 + res <= lo[0] + eps) | (y0 >= hi[1] - eps) | (y0 + res <= lo[1] + eps)
        n = np.array([q[1] - p[1], p[0] - q[0]])
        proj = np.stack([n[0] * (x0 + a) + n[1] * (y0 + b) for a in (0, res) for b in (0, res)])
        scale = eps * max(np.abs(n).max(), 1.0)
        sep |= (proj.min(axis=0) >= n @ p - scale) | (proj.max(axis=0) <= n @ p + scale)
        out |= ~sep
    return out


@settings(max_examples=150, deadline=None)
@given(data=st.data())
def test_fuzz_rasterising_marks_exactly_the_cells_a_shape_overlaps(data):
    from hybridplan.world.grid import GridMap
    from hybridplan.world.shapes import Circle, Polygon, Rect

    res = data.draw(st.sampled_from([1.0, 0.5, 0.3, 0.25, 0.1]))
    h, w = data.draw(st.integers(1, 30)), data.draw(st.integers(1, 30))
    grid = GridMap(np.zeros((h, w), dtype=bool), res, (data.draw(st.sampled_from([0.0, -1.5, 0.7])), 0.0))
    x0, x1, y0, y1 = grid.extent
    num = st.floats(-3, 12, allow_nan=False).map(lambda v: round(v, 2))
    kind = data.draw(st.sampled_from(["rect", "circle", "polygon"]))
    try:
        if kind == "rect":
            shape = Rect(data.draw(num), data.draw(num), data.draw(st.floats(0.05, 8)), data.draw(st.floats(0.05, 8)))
        elif kind == "circle":
            shape = Circle(data.draw(num), data.draw(num), data.draw(st.floats(0.05, 6)))
        else:
            shape = Polygon(tuple(data.draw(st.lists(st.tuples(num, num), min_size=3, max_size=8))))
    except HybridPlanError:
        return  # not simple, or no area
    assert np.array_equal(shape.rasterise(grid), _oracle(shape, grid))


def test_the_dilation_takes_a_bounded_memory_per_cell():
    """The planners' peak at the map-size limit was the dilation's (3.5 GB at 25 million cells): measured here on
    4 million cells in a process of its own, above what the process held before."""
    code = ("import resource\nimport numpy as np\nfrom hybridplan.world.grid import GridMap\n"
            "from hybridplan.world.dilation import dilate\n"
            "occ = np.zeros((2000, 2000), dtype=bool); occ[500:1500, 1000] = True\n"
            "grid = GridMap(occ, 0.5)\nbefore = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss\n"
            "dilate(grid, 1.0)\nprint((resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) * 1024)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    per_cell = int(p.stdout.split()[-1]) / 4e6
    assert per_cell < 80, f"{per_cell:.0f} bytes a cell"


def test_an_input_that_needs_more_memory_than_there_is_is_one_line(monkeypatch, capsys):
    """A vehicle footprint of 10 km on a 100 m map made driving.feasibility ask for 2.6 TiB (a MemoryError
    traceback after a minute); whatever the cause, the command says it in one line."""
    from hybridplan import cli

    def greedy(args):
        raise MemoryError("Unable to allocate 2.62 TiB for an array")

    monkeypatch.setitem(cli.COMMANDS, "plan", greedy)
    assert main(["plan", UT]) == 2
    err, = capsys.readouterr().err.strip().splitlines()
    assert err.startswith("hybridplan: error: out of memory: the input needs more memory than this machine has")


def test_library_calls_refuse_in_their_own_errors_round_three(tmp_path):
    """Found by this round's probe of the library: each raised a TypeError, a ValueError or a numpy warning."""
    import warnings

    from hybridplan import smooth, sweep
    from hybridplan.exceptions import ParameterError
    from hybridplan.world.grid import GridMap
    from hybridplan.world.random_scenes import random_scene_dict

    assert len(sweep("astar", [UT], out=os.fsencode(tmp_path / "o"), progress=False)) == 1  # a bytes folder
    with pytest.raises(ParameterError, match="out .* must be a file name"):
        sweep("astar", [UT], out=3, progress=False)
    with pytest.raises(ParameterError, match="seed must be a whole number >= 0 or a list of them, got -1"):
        random_scene_dict(-1)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        g = GridMap(np.zeros((5, 5), dtype=bool))
        assert not g.on_map(g.world_to_cell(np.array([[np.nan, 0.0], [0.5, np.inf]]))).any()
        with pytest.raises(ParameterError, match="coordinates of at most 1e12 m"):
            smooth(np.array([[0, 0], [1e308, 1], [-1e308, 2.0]]), "bspline")
