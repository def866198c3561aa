"""``astar_many`` against SciPy's Dijkstra, against ``astar`` query by query, and on bad endpoints."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import dijkstra

from hybridplan import read_movingai_map, read_movingai_scen
from hybridplan.exceptions import InvalidEndpointError, ParameterError
from hybridplan.planners import _search_workspace as buffers
from hybridplan.planners.grid_batch import astar_many
from hybridplan.planners.grid_search import astar, jps
from hybridplan.world.grid import GridMap

from oracles import MOVE_SETS, cell_graph, move_ok

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])

#: (astar_many keywords, the oracle's move set, corner cutting); every one exact.
EXACT = {
    "8": (dict(), "8", False),
    "8-dijkstra": (dict(heuristic="zero"), "8", False),
    "8-heap": (dict(open_list="heap"), "8", False),
    "8-corners": (dict(corner_cutting=True), "8", True),
    "4": (dict(moves=4, heuristic="manhattan"), "4", False),
    "hex": (dict(moves=6, six="hex", heuristic="euclidean"), "hex", False),
    "jps": (dict(method="jps"), "8", False),
    "auto": (dict(method="auto"), "8", False),
}


@st.composite
def batches(draw, max_side=20):
    """(GridMap, starts, goals): a random map and up to 12 queries between free cells (some unreachable)."""
    h, w = draw(st.integers(1, max_side)), draw(st.integers(2, max_side))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    occ = rng.random((h, w)) < draw(st.floats(0.0, 0.45))
    occ[0, 0] = False
    free = np.argwhere(~occ)
    n = draw(st.integers(1, 12))
    pick = rng.integers(0, len(free), (n, 2))
    return GridMap(occ, resolution=draw(st.sampled_from([1.0, 0.25, 3.0]))), free[pick[:, 0]], free[pick[:, 1]]


def oracle_lengths(occ, starts, goals, moves, corner_cutting):
    """Shortest lengths in cells by Dijkstra over a graph built from the rules (``inf`` where unreachable)."""
    w = occ.shape[1]
    dist = dijkstra(cell_graph(occ, MOVE_SETS[moves], corner_cutting), directed=True,
                    indices=starts[:, 0] * w + starts[:, 1])
    return dist[np.arange(len(starts)), goals[:, 0] * w + goals[:, 1]]


def assert_valid_path(path, occ, start, goal, moves, corner_cutting, length, resolution):
    assert tuple(path[0]) == tuple(start) and tuple(path[-1]) == tuple(goal)
    steps = np.diff(path, axis=0)
    for (r, c), (dr, dc) in zip(path[:-1].tolist(), steps.tolist()):
        assert (dr, dc) in MOVE_SETS[moves] and move_ok(occ, r, c, dr, dc, corner_cutting)
    assert np.hypot(steps[:, 0], steps[:, 1]).sum() * resolution == pytest.approx(length, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("case", sorted(EXACT))
@SETTINGS
@given(batch=batches())
def test_lengths_and_paths_match_dijkstra(case, batch):
    grid, starts, goals = batch
    kwargs, moves, corners = EXACT[case]
    out = astar_many(grid, starts, goals, paths=True, **kwargs)
    want = oracle_lengths(grid.occupancy, starts, goals, moves, corners)
    assert out.reached.tolist() == np.isfinite(want).tolist()
    assert np.isnan(out.lengths[~out.reached]).all()
    np.testing.assert_allclose(out.lengths[out.reached], want[out.reached] * grid.resolution, rtol=1e-9, atol=1e-12)
    for path, a, b, ok, length in zip(out.paths, starts, goals, out.reached, out.lengths):
        if ok:
            assert_valid_path(path, grid.occupancy, a, b, moves, corners, length, grid.resolution)
        else:
            assert len(path) == 0


@pytest.mark.parametrize("kwargs", [dict(), dict(method="jps"), dict(weight=1.7), dict(weight=0.5, moves=4),
                                    dict(heuristic="manhattan"), dict(open_list="heap", heuristic="chebyshev")],
                         ids=["astar", "jps", "weighted", "weight-half-4", "manhattan-8", "heap-chebyshev"])
def test_each_query_gets_what_astar_gives_it(kwargs):
    # the same search, so the same length, path and expansions; also for the inexact settings (weight > 1,
    # Manhattan with diagonals), which no oracle checks but astar's own answer
    rng = np.random.default_rng(7)
    occ = rng.random((60, 80)) < 0.3
    free = np.argwhere(~occ)
    starts, goals = free[rng.integers(0, len(free), 40)], free[rng.integers(0, len(free), 40)]
    out = astar_many(occ, starts, goals, paths=True, **kwargs)
    one = jps if kwargs.get("method") == "jps" else astar
    single_kw = {k: v for k, v in kwargs.items() if k != "method"}
    for i, (a, b) in enumerate(zip(starts.tolist(), goals.tolist())):
        res = one(occ, tuple(a), tuple(b), **single_kw)
        assert bool(out.reached[i]) == res.reached
        assert out.expanded[i] == res.expanded
        if res.reached:
            assert out.lengths[i] == res.length
            assert np.array_equal(out.paths[i], res.cells)
    assert out.method == ("jps" if kwargs.get("method") == "jps" else "astar")


def test_full_buffers_grow_and_the_answers_stay_exact(monkeypatch):
    # a fresh workspace with a 16-entry heap and entry pool: on the map's open right half the open list outgrows
    # both; on its serpentine left half the one path (about 1,900 cells) overflows the first path buffer (64
    # rows a query and 1,024).  All three must grow and the search resume, exact.
    monkeypatch.setattr(buffers, "_local", type(buffers._local)())
    occ = np.random.default_rng(5).random((61, 123)) < 0.2
    occ[:, :62] = False
    occ[:, 61] = True  # the wall between the halves
    for k, r in enumerate(range(2, 60, 2)):
        occ[r, 1:61] = True
        if k % 2:
            occ[r, 1:61], occ[r, :60] = False, True
    occ[[0, 60], 62:] = False
    ws = buffers.workspace(occ.size)
    ws.heap_key, ws.heap_state = np.empty(16), np.empty(16, dtype=np.int32)
    ws.e_state, ws.e_g, ws.e_next = np.empty(16, dtype=np.int32), np.empty(16), np.empty(16, dtype=np.int32)
    starts, goals = np.array([[0, 0], [0, 62], [0, 5], [0, 0]]), np.array([[60, 60], [60, 122], [1, 5], [0, 62]])
    want = oracle_lengths(occ, starts, goals, "8", False)
    assert np.isfinite(want[:3]).all() and np.isinf(want[3])
    for kwargs in (dict(), dict(open_list="heap"), dict(method="jps")):
        out = astar_many(occ, starts, goals, paths=True, **kwargs)
        np.testing.assert_allclose(out.lengths[:3], want[:3], rtol=1e-9)
        assert not out.reached[3]
        assert len(out.paths[0]) > 64 * len(starts) + 1024
        for i in range(3):
            assert_valid_path(out.paths[i], occ, starts[i], goals[i], "8", False, out.lengths[i], 1.0)
    assert len(ws.e_state) > 16 and len(ws.heap_key) > 16


def test_movingai_rows_get_the_files_optima(movingai_pair):
    # a few hundred rows of each file, every length bucket: the batch is the same search, not a second oracle run
    map_path, scen_path = movingai_pair
    grid = read_movingai_map(map_path)
    rows = read_movingai_scen(scen_path)
    rows = rows[:: max(1, len(rows) // 300)]
    starts, goals = np.array([r.start for r in rows]), np.array([r.goal for r in rows])
    tol = np.array([r.tolerance() for r in rows])
    optimal = np.array([r.optimal for r in rows])
    for method in ("astar", "jps"):
        out = astar_many(grid, starts, goals, method=method)
        assert out.reached.all()
        bad = np.flatnonzero(np.abs(out.lengths - optimal) > tol)
        assert not len(bad), f"{method}: {len(bad)} of {len(rows)} rows off the optimum, e.g. row {rows[bad[0]].line}"


def test_an_empty_batch_and_the_table():
    occ = np.zeros((3, 4), dtype=bool)
    out = astar_many(occ, np.empty((0, 2), int), [])
    assert len(out) == 0 and out.lengths.shape == (0,) and out.reached.dtype == bool
    table = astar_many(occ, [(0, 0), (2, 3)], [(2, 3), (2, 3)]).to_frame()
    assert list(table.columns) == ["start_row", "start_col", "goal_row", "goal_col", "reached", "length", "expanded"]
    assert table.length.round(6).tolist() == [round(2 * math.sqrt(2) + 1, 6), 0.0]


def test_auto_falls_back_to_astar_where_jps_does_not_apply():
    occ = np.zeros((8, 8), dtype=bool)
    assert astar_many(occ, [(0, 0)], [(7, 7)], method="auto", moves=4).method == "astar"
    with pytest.raises(ParameterError, match="plain search"):
        astar_many(occ, [(0, 0)], [(7, 7)], method="jps", moves=4)
    with pytest.raises(ParameterError, match="heading rule"):
        astar_many(occ, [(0, 0)], [(7, 7)], moves=6, six="steer")


@pytest.mark.parametrize("starts, error, message", [
    ([(0, 0), (1, 9)], InvalidEndpointError, r"starts\[1\] cell \(row=1, col=9\) is off the map"),
    ([(0, 0), (2, 2)], InvalidEndpointError, r"starts\[1\] cell \(row=2, col=2\) is inside an obstacle"),
    (np.array([[0, 0], [2**64 - 1, 0]], dtype=np.uint64), InvalidEndpointError, r"starts\[1\].*18446744073709551615.* off the map"),
    ([(0.0, 0.0), (1e300, 0.0)], InvalidEndpointError, r"starts\[1\].*off the map"),
    ([(0.0, 0.5)], ParameterError, r"starts\[0\] must be \(row, col\), two whole numbers"),
    ([(0.0, math.nan)], ParameterError, r"starts\[0\] must be"),
    ([(0, 0, 0)], ParameterError, r"starts must be an \(N, 2\) array"),
    ([[0, 0], [1]], ParameterError, r"starts must be an \(N, 2\) array"),
    ([("a", "b")], ParameterError, r"starts must be an \(N, 2\) array"),
    ([(True, False)], ParameterError, r"starts must be an \(N, 2\) array"),
])
def test_bad_endpoints_name_their_row(starts, error, message):
    occ = np.zeros((5, 5), dtype=bool)
    occ[2, 2] = True
    goals = [(0, 1)] * len(starts)
    with pytest.raises(error, match=message):
        astar_many(occ, starts, goals)


def test_starts_and_goals_must_pair_up():
    with pytest.raises(ParameterError, match="as many rows, got 1 and 2"):
        astar_many(np.zeros((5, 5), dtype=bool), [(0, 0)], [(0, 1), (0, 2)])
