"""The explorer without a browser: controls from specs, replanning and its messages, editing and saving scenes,
overlays, the mouse wiring, the throttle, and ``hybridplan explore``'s refusals (tests/test_browser.py starts it)."""

from __future__ import annotations

import asyncio
import math
import time
from pathlib import Path

import numpy as np
import pytest
from matplotlib.backend_bases import MouseEvent

from hybridplan import PLANNERS, Param, PlannerSpec, PlanResult, data_path, explore, load_scene, register
from hybridplan.planners.registry import unregister
from hybridplan.viz.editing import cell_rects, edit_scene, paint, save_scene
from hybridplan.viz.session import Query, Throttle, compare_runs, controls_for, replan

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def utrap():
    return load_scene(data_path("u-trap.yaml"))


def test_every_planner_gets_a_control_per_parameter_that_holds_its_default():
    for spec in PLANNERS.values():
        controls = controls_for(spec)
        assert [c.name for c in controls] == spec.param_names
        for c, p in zip(controls, spec.params):
            assert c.value == p.default
            if c.widget.endswith("slider"):
                assert c.low <= c.value <= c.high and c.low < c.high
                p.check(c.low), p.check(c.high)          # the slider's ends are valid values
            if c.widget == "choice":
                assert c.value in c.options


def test_a_newly_registered_planner_appears_with_its_controls(utrap):
    def straight(problem, step=0.5, hops=3, record_searched=False):
        pts = np.array([problem.start.xy, problem.goal.xy])
        res = PlanResult("toy-straight", True, "reached", points=pts,
                         length=float(np.hypot(*np.diff(pts, axis=0)[0])), expanded=hops)
        if record_searched:
            res.arrays["searched"] = np.array([problem.start_cell, problem.goal_cell])
        return res

    register(PlannerSpec("toy-straight", "toy", straight, effort="hops",
                         params=(Param("step", 0.5, "float", low=0, low_open=True, typical=(0.1, 2.0)),
                                 Param("hops", 3, "int", low=1), Param("record_searched", False, "bool"))))
    try:
        ex = explore(utrap)
        assert "toy-straight" in ex.planner.options
        ex.choose_planner("toy-straight")
        assert set(ex.param_widgets) == {"step", "hops"}      # record_searched is the overlay's
        assert type(ex.param_widgets["step"][0]).__name__ == "FloatSlider"
        assert type(ex.param_widgets["hops"][0]).__name__ == "IntText"      # no finite range to slide over
        ex.set_param("hops", 7)
        assert ex.metrics["effort"] == "7 hops"
        # a planner that can record its searched cells does so while the overlay is on
        assert "record_searched" not in ex.param_widgets and len(ex.view.searched.get_offsets()) == 2
        ex.set_view(searched=False)
        assert "searched" not in ex.run.result.arrays and len(ex.view.searched.get_offsets()) == 0
    finally:
        unregister("toy-straight")


@pytest.mark.parametrize("query, words", [
    (Query("astar", goal=(51.0, 25.0)), "inside an obstacle"),
    (Query("astar", goal=(150.0, 25.0)), "off the map"),
    (Query("astar", goal=(49.5, 25.0)), "within the dilation radius"),
    (Query("apf", params={"goal_tolerance": -1.0}), "goal_tolerance"),
    (Query("apf", params={"bogus": 1}), "has no parameter 'bogus'"),
    (Query("no-such-planner"), "unknown planner"),
    (Query("astar", dilation=-1.0), "dilation"),
])
def test_a_bad_choice_is_a_message_not_an_exception(utrap, query, words):
    run = replan(utrap, query)
    assert run.result is None and words in run.error and "\n" not in run.error


def test_the_panel_says_what_went_wrong_and_recovers(utrap):
    ex = explore(utrap, planner="astar")
    ex.set_goal(51.0, 25.0)
    assert list(ex.metrics) == ["message"] and "inside an obstacle" in ex.panel.value
    assert "Traceback" not in ex.panel.value and "internal error" not in ex.panel.value
    ex.set_goal(85.0, 20.0)
    assert ex.metrics["outcome"] == "reached"
    ex.choose_planner("apf")
    inner, auto = ex.param_widgets["goal_tolerance"]
    auto.value = False
    inner.value = -2.0                      # a number box can hold what the spec refuses
    ex.replan()
    assert "goal_tolerance" in ex.metrics["message"]


def test_sliders_replan_and_the_start_keeps_its_heading(utrap):
    ex = explore(utrap, planner="apf")
    assert ex.metrics["outcome"].startswith("stalled")    # the U-trap
    ex.set_goal(45.0, 45.0)
    low = float(ex.metrics["clearance"].split()[0])
    ex.param_widgets["k_rep"][0].value = 250.0            # what a slider drag does
    assert float(ex.metrics["clearance"].split()[0]) > low
    ex.set_start(12.0, 20.0)
    assert ex.query.start == (12.0, 20.0, 0.0)
    ex.set_start(12.0, 20.0, math.pi / 2)
    assert ex.run.result.points[0].tolist() == [12.0, 20.0]


def test_painting_blocks_the_path_and_reset_undoes_it(utrap):
    ex = explore(utrap, planner="astar")
    before = ex.run.result
    x, y = before.points[len(before.points) // 3]
    ex.brush.value = 2.0
    ex.paint_at(x, y)
    occ = ex.scene.grid.occupancy
    assert occ.sum() > utrap.grid.occupancy.sum()
    res = ex.run.result
    assert res.reached and not ex.scene.planning_grid(utrap.dilation).blocked(res.points).any()
    assert res.length > before.length
    assert "painted" in ex.panel.value
    ex.paint_at(x, y, erase=True)
    assert ex.scene.grid.occupancy.sum() < occ.sum()
    ex.set_goal(85.0, 20.0)
    ex.reset()
    assert np.array_equal(ex.scene.grid.occupancy, utrap.grid.occupancy) and ex.query.goal is None
    assert ex.run.result.length == pytest.approx(before.length)


def test_a_saved_scene_reads_back_to_the_same_map(tmp_path, utrap):
    ex = explore(utrap, planner="astar")
    ex.paint_at(70.0, 30.0)
    ex.paint_at(51.0, 25.0, erase=True)           # a cell of the back wall: that rectangle becomes cells
    ex.set_goal(88.0, 40.0)
    out = ex.save(tmp_path / "edited.yaml")
    assert out is not None and "saved" in ex.status.value
    back = load_scene(out)
    assert np.array_equal(back.grid.occupancy, ex.scene.grid.occupancy)
    assert back.goal == (88.0, 40.0) and back.start == utrap.start and back.dilation == utrap.dilation
    pts = np.random.default_rng(1).uniform((0, 0), (100, 50), (300, 2))
    assert np.allclose(back.clearance(pts), ex.scene.clearance(pts))
    assert ex.save(tmp_path / "edited.txt") is None and "could not save" in ex.status.value


def test_a_base_map_edit_is_saved_beside_the_yaml(tmp_path):
    scene = load_scene(data_path("warehouse.yaml"))
    occ = scene.grid.occupancy.copy()
    base_cell = tuple(np.argwhere(scene.base.occupancy)[0])
    occ[base_cell] = False
    edited = edit_scene(scene, occ)
    assert not edited.base.occupancy[base_cell]
    out = save_scene(edited, tmp_path / "w.yaml")
    assert (tmp_path / "w.map").exists()
    assert np.array_equal(load_scene(out).grid.occupancy, occ)


def test_cell_rects_cover_exactly_the_cells(utrap):
    rng = np.random.default_rng(3)
    mask = rng.random(utrap.grid.shape) < 0.2
    got = np.zeros_like(mask)
    for r in cell_rects(mask, utrap.grid):
        got |= r.rasterise(utrap.grid)
    assert np.array_equal(got, mask)
    assert paint(mask, utrap.grid, (-5.0, -5.0), radius=3).sum() == mask.sum()      # off the map: nothing


def test_overlays_draw_what_the_run_holds(utrap):
    ex = explore(utrap, planner="apf")
    ex.set_view(field=True, tracked=True, smoother="bspline")
    assert ex.view.quiver is not None and len(ex.run.arrows[0]) > 50
    assert len(ex.view.tracked.get_xdata()) > 10 and len(ex.view.smoothed.get_xdata()) == 400
    assert "tracked" in ex.metrics and ex.metrics["smoothed"].startswith("bspline")
    ex.choose_planner("apf-grid")                  # its potential is an array: contours
    assert ex.view.contour is not None and ex.view.quiver is None
    ex.set_view(field=False)
    assert ex.view.contour is None
    # the cells searched, from any result that records them
    run = replan(utrap, Query("astar"))
    run.result.arrays["searched"] = np.array([[25, 20], [25, 21], [26, 21]])
    ex.view.show(utrap, run, {"searched"})
    assert len(ex.view.searched.get_offsets()) == 3
    ex.choose_planner("iapf-ia*")
    assert len(ex.view.marks.get_xdata()) >= 1      # its switch point


def test_compare_draws_and_tabulates_each_planner(utrap):
    runs, table = compare_runs(utrap, Query(goal=(85.0, 20.0)), ["astar", "apf", "iapf-ia*"])
    assert list(table.index) == ["astar", "apf", "iapf-ia*"]
    assert table.loc["astar", "outcome"] == "reached" and table.loc["astar", "unit"] == "nodes"
    ex = explore(utrap, planner="astar")
    ex.compare(["astar", "apf", "iapf-ia*"])
    assert len(ex.view.compare_lines) == 3 and "<table" in ex.table.value
    assert "compared: astar reached" in repr(ex)
    ex.compare(on=False)
    assert ex.view.compare_lines == [] and ex.table.value == ""


def test_the_mouse_moves_the_goal_the_start_and_paints(utrap):
    ex = explore(utrap, planner="astar")
    canvas = ex.canvas
    ex.fig.canvas.draw()

    def press_release(xy, to=None, key=None):
        px, py = ex.view.ax.transData.transform(xy)
        qx, qy = ex.view.ax.transData.transform(to if to is not None else xy)
        canvas.callbacks.process("button_press_event", MouseEvent("button_press_event", canvas, px, py, 1, key=key))
        canvas.callbacks.process("button_release_event",
                                 MouseEvent("button_release_event", canvas, qx, qy, 1, key=key))

    press_release((80.0, 40.0))
    assert ex.query.goal == pytest.approx((80.0, 40.0), abs=0.2)
    press_release((15.0, 30.0), key="shift")
    assert ex.query.start[:2] == pytest.approx((15.0, 30.0), abs=0.2)
    press_release((15.0, 20.0), to=(15.0, 28.0), key="shift")        # a drag sets the heading
    assert ex.query.start[2] == pytest.approx(math.pi / 2, abs=0.01)
    ex.mode.value = "paint"
    cells = ex.scene.grid.occupancy.sum()
    press_release((70.0, 10.0))
    assert ex.scene.grid.occupancy.sum() > cells


def test_the_text_form_is_plain_and_stable(utrap):
    a, b = repr(explore(utrap, planner="apf")), repr(explore(utrap, planner="apf"))
    assert a == b and "0x" not in a and " ms" not in a
    assert a.startswith("Explorer of u-trap: apf from (10, 25, 0) to (85, 25)")
    bundle = explore(utrap)._repr_mimebundle_()
    assert bundle["text/plain"].startswith("Explorer of u-trap")
    assert "application/vnd.jupyter.widget-view+json" in bundle


def test_the_explorer_leaves_pyplots_backend_alone(monkeypatch):
    import sys

    import matplotlib
    import matplotlib.pyplot as plt

    from hybridplan.viz.explorer import ipympl_backend

    # as in a fresh kernel: ipympl not imported yet (importing it selects its backend for pyplot)
    for name in [m for m in sys.modules if m == "ipympl" or m.startswith("ipympl.")]:
        monkeypatch.delitem(sys.modules, name)
    before = matplotlib.get_backend()
    assert "ipympl" not in before
    assert ipympl_backend().__name__ == "ipympl.backend_nbagg"
    assert matplotlib.get_backend() == before
    fig = plt.figure()
    try:
        assert "ipympl" not in type(fig.canvas).__module__
    finally:
        plt.close(fig)


def test_the_throttle_collapses_a_drag_into_one_trailing_call():
    calls = []

    async def drag():
        t = Throttle(lambda: calls.append(time.monotonic()), interval=0.05)
        for _ in range(10):           # ten slider events in a few milliseconds
            t()
            await asyncio.sleep(0.001)
        await asyncio.sleep(0.12)
        return t

    asyncio.run(drag())
    assert len(calls) == 2                            # the first at once, the rest as one, after the interval
    assert calls[1] - calls[0] >= 0.045


def test_hybridplan_explore_refuses_bad_input(tmp_path):
    from hybridplan.cli import main

    assert main(["explore", str(tmp_path / "missing.yaml")]) == 2
    assert main(["explore", str(data_path("u-trap.yaml")), "--dir", str(tmp_path / "nope")]) == 2
    assert not list(tmp_path.iterdir())
