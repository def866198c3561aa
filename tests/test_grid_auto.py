"""astar(method="auto"): the work model's fit, its calibration on this machine, and the choice it makes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridplan.exceptions import ParameterError
from hybridplan.planners import grid_auto
from hybridplan.planners.grid_search import astar
from hybridplan.world.map_families import random_blocking_map, room_map


def test_the_fit_recovers_the_weights_of_a_known_cost_model():
    rng = np.random.default_rng(4)
    for per_expansion, per_jump, per_cell in ((60e-9, 300e-9, 6e-9), (80e-9, 350e-9, 17e-9)):
        n = rng.integers(50, 50_000, 30).astype(float)
        jumps, cells = rng.integers(1, 8_000, 30).astype(float), rng.integers(100, 200_000, 30).astype(float)
        noise = lambda k: 1 + 0.01 * rng.standard_normal(k)  # noqa: E731  (1 % timing noise)
        a_rows = np.column_stack([n, (25e-6 + per_expansion * n) * noise(30)])
        j_rows = np.column_stack([jumps, cells, (25e-6 + per_jump * jumps + per_cell * cells) * noise(30)])
        jw, cw = grid_auto.fit_costs(a_rows, j_rows)
        assert jw == pytest.approx(per_jump / per_expansion, rel=0.05)
        assert cw == pytest.approx(per_cell / per_expansion, rel=0.05)


def test_the_environment_fixes_the_weights_and_bad_ones_are_refused(monkeypatch):
    monkeypatch.setenv(grid_auto.COSTS_ENV, "2.5, 0.3")
    assert grid_auto.jps_costs() == (2.5, 0.3)
    for bad in ("", "4.8", "4.8,0.2,1", "x,1", "-1,0.2", "0,0.2", "nan,0.2", "inf,0.2"):
        monkeypatch.setenv(grid_auto.COSTS_ENV, bad)
        with pytest.raises(ParameterError, match=grid_auto.COSTS_ENV):
            grid_auto.jps_costs()


def test_the_choice_follows_the_weights_and_the_result_says_which(monkeypatch):
    rooms = room_map((128, 128), 16, seed=2)
    a, b = (1, 1), (126, 126)
    for costs, method in (("1e-6,1e-6", "jps"), ("1e6,1e6", "astar")):
        monkeypatch.setenv(grid_auto.COSTS_ENV, costs)
        fresh = room_map((128, 128), 16, seed=2)  # the choice is kept per map: a new one decides again
        res = astar(fresh, a, b, method="auto")
        assert res.info["method"] == method and res.info["auto_costs"] == tuple(map(float, costs.split(",")))
        assert res.length == pytest.approx(astar(rooms, a, b).length, rel=1e-9)
    # a search auto does not apply to says nothing of its weights
    assert "auto_costs" not in astar(rooms, a, b, method="auto", moves=4).info


def test_the_calibration_measures_once_and_chooses_right_on_clear_cut_maps(monkeypatch):
    monkeypatch.delenv(grid_auto.COSTS_ENV, raising=False)
    monkeypatch.setattr(grid_auto, "FALLBACK_COSTS", (math.nan, math.nan))  # so a fallback cannot pass below
    per_jump, per_cell = grid_auto.calibrate()
    assert math.isfinite(per_jump) and math.isfinite(per_cell) and per_jump > 1 > per_cell > 0
    calls = []
    monkeypatch.setattr(grid_auto, "calibrate", lambda: calls.append(1) or (per_jump, per_cell))
    grid_auto._calibration.cache_clear()
    try:
        assert grid_auto.jps_costs() == grid_auto.jps_costs() == (per_jump, per_cell) and len(calls) == 1
    finally:
        grid_auto._calibration.cache_clear()  # the next test measures for itself
    # the measured weights take JPS on big rooms and A* on random blocking, where one is several times faster
    assert grid_auto.auto_method(room_map((256, 256), 32, seed=5)) == "jps"
    assert grid_auto.auto_method(random_blocking_map((256, 256), 0.3, seed=5)) == "astar"


def test_a_calibration_that_fits_nonsense_falls_back(monkeypatch):
    monkeypatch.setattr(grid_auto, "fit_costs", lambda a, j: (float("nan"), 0.1))
    assert grid_auto.calibrate(size=64, runs=1) == grid_auto.FALLBACK_COSTS == (4.8, 0.21)
    monkeypatch.setattr(grid_auto, "fit_costs", lambda a, j: (5.0, -0.01))
    assert grid_auto.calibrate(size=64, runs=1) == grid_auto.FALLBACK_COSTS


@pytest.mark.parametrize("row", ["F", "FT", "FTTTF", "FTFTF"])
def test_a_map_without_two_joined_free_cells_gets_astar(row):
    # nothing to sample: the choice is A*, and the one query such a map has (a cell to itself) is answered
    occ = np.array([[c == "T" for c in row]])
    res = astar(occ, (0, 0), (0, 0), method="auto")
    assert res.reached and res.length == 0.0 and res.info["method"] == "astar"
