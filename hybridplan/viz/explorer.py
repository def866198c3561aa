"""``hybridplan.explore(scene)``: an interactive explorer for notebooks (ipywidgets, with ipympl for the map).

Click the map to move the goal, shift-click (or the "start" mode) to move
the start, dragging from it to set its heading; paint or erase obstacle cells;
pick a planner (the drop-down is the planner registry, and each parameter's
control comes from its spec, so a newly registered planner appears with no
code here), a dilation radius, a smoother and the overlays; every change
replans.  A bad choice shows a message in the panel, never a traceback.
"compare" runs several planners on the same query and tabulates them;
"save scene" writes a YAML scene file that ``load_scene`` reads back.

The logic lives in :mod:`hybridplan.viz.session` (controls, replanning,
metrics), :mod:`hybridplan.viz.mapview` (the figure) and
:mod:`hybridplan.viz.editing` (painting, saving); this module only wires
widgets to them.  Its text form (``repr``, and what notebooks store as
``text/plain``) is :func:`~hybridplan.viz.session.summary`, plain and stable.

Examples
--------
>>> from hybridplan import data_path, explore
>>> ex = explore(data_path("u-trap.yaml"), planner="apf")
>>> print(repr(ex).splitlines()[0])
Explorer of u-trap: apf from (10, 25, 0) to (85, 25)
>>> ex.set_goal(51.0, 25.0); ex.metrics["message"]
'goal (51.0, 25.0) is inside an obstacle'
>>> ex.set_goal(85.0, 20.0); ex.choose_planner("iapf-ia*"); ex.metrics["outcome"]
'reached'
"""

from __future__ import annotations

import html
import logging
import math
import sys
from pathlib import Path

import numpy as np

from ..exceptions import HybridPlanError
from ..optional import require
from ..planners.registry import PLANNERS, get_spec, planner_names
from ..world.scene import Scene, load_scene
from .editing import edit_scene, paint, save_scene
from .mapview import OVERLAYS, MapView
from .session import (RECORD_PARAM, SMOOTHER_CHOICES, Query, Throttle, compare_runs, compare_summary, controls_for, metrics_lines,
                      replan, summary)

__all__ = ["Explorer", "explore", "FIGSIZE", "ipympl_backend"]

_DEFAULT_OVERLAYS = ("dilated", "path", "searched", "smoothed")
#: The map's size in inches (at 100 dpi: 760 x 420 pixels).
FIGSIZE = (7.6, 4.2)


def ipympl_backend():
    """ipympl's backend module, imported without changing pyplot's backend.

    Importing ipympl selects its backend for pyplot (``matplotlib.use``); an
    explorer in a ``%matplotlib inline`` notebook must leave the notebook's
    other figures inline, so the backend in force before is restored.
    """
    import matplotlib

    if "ipympl.backend_nbagg" not in sys.modules:
        before = matplotlib.get_backend()
        require("ipympl.backend_nbagg", "notebooks", "the explorer's figure")

        if matplotlib.get_backend() != before:
            matplotlib.use(before)
    return sys.modules["ipympl.backend_nbagg"]


def _make_canvas(figsize):
    """A figure on an ipympl canvas (a widget that takes mouse events)."""
    from matplotlib.figure import Figure

    backend = ipympl_backend()
    Canvas, FigureManager = backend.Canvas, backend.FigureManager

    fig = Figure(figsize=figsize, dpi=100)
    canvas = Canvas(fig)
    # no PNG copy of every frame in the widget state (ipympl's fallback before a front end attaches): notebooks
    # stay small and headless runs fast; an attached front end gets its frames through the comm as usual
    canvas.syncing_data_url = False
    FigureManager(canvas, 0)
    canvas.header_visible = False
    canvas.footer_visible = False
    canvas.toolbar_position = "left"
    return fig, canvas


def _control_widget(c, w, layouts):
    """The ipywidgets control of a :class:`~hybridplan.viz.session.Control` (``w`` is the ipywidgets module).

    ``layouts`` holds the Layout models the controls share (one model each, not one per control).
    """
    value = c.value
    kw = {"description": c.name, "tooltip": c.doc, "style": {"description_width": "110px"},
          "layout": layouts["narrow" if c.nullable else "wide"]}
    if c.widget == "float-slider":
        # step=None: a slider with a step snaps its value to the step's lattice when the browser draws it,
        # which would change the parameter (30 degrees in radians is on no lattice) without the user's doing
        inner = w.FloatSlider(value=c.low if value is None else value, min=c.low, max=c.high, step=None,
                              continuous_update=True, readout_format=".3g", **kw)
    elif c.widget == "int-slider":
        inner = w.IntSlider(value=c.low if value is None else value, min=c.low, max=c.high, step=1,
                            continuous_update=True, **kw)
    elif c.widget == "float":
        inner = w.FloatText(value=0.0 if value is None else value, **kw)
    elif c.widget == "int":
        inner = w.IntText(value=0 if value is None else value, **kw)
    elif c.widget == "bool":
        inner = w.Checkbox(value=bool(value), indent=True, **kw)
    elif c.widget == "choice":
        inner = w.Dropdown(options=[(str(o), o) for o in c.options], value=value, **kw)
    else:
        inner = w.Text(value="" if value is None else str(value), **kw)
    auto = None
    if c.nullable:
        auto = w.Checkbox(value=value is None, description="auto", indent=False, layout=layouts["auto"])
        inner.disabled = auto.value
    return inner, auto


class Explorer:
    """The explorer of one scene; display it in a notebook (``explore(scene)`` as a cell's last line).

    The methods (:meth:`set_goal`, :meth:`set_start`, :meth:`choose_planner`,
    :meth:`set_param`, :meth:`paint_at`, :meth:`reset`, :meth:`save`) do what
    the mouse and the controls do, for scripts and tests; :attr:`metrics` is
    the panel's content as a dict, :attr:`run` the last
    :class:`~hybridplan.viz.session.Run`.
    """

    def __init__(self, scene: Scene, planner: str | None = None, *, interval: float = 0.1, figsize=FIGSIZE,
                 save_as: str | None = None):
        w = require("ipywidgets", "notebooks", "the explorer")

        self._w = w
        self.original = scene
        self.scene = scene
        self.query = Query(planner or next(iter(PLANNERS)), overlays=frozenset(_DEFAULT_OVERLAYS))
        get_spec(self.query.planner)
        self.run = None
        self.compared = None
        self._drag = None
        self._painting = None
        self._quiet = False
        self.request = Throttle(self.replan, interval)

        self.fig, self.canvas = _make_canvas(figsize)
        self.view = MapView(self.fig)
        self.canvas.mpl_connect("button_press_event", self._on_press)
        self.canvas.mpl_connect("button_release_event", self._on_release)
        self.canvas.mpl_connect("motion_notify_event", self._on_motion)

        self._layouts = {"wide": w.Layout(width="320px"), "narrow": w.Layout(width="270px"),
                         "auto": w.Layout(width="60px")}
        wide = {"style": {"description_width": "110px"}, "layout": self._layouts["wide"]}
        self.planner = w.Dropdown(options=planner_names(), value=self.query.planner, description="planner", **wide)
        self.planner.observe(lambda ch: None if self._quiet else self.choose_planner(ch["new"]), "value")
        self._summary = ""
        self.params_box = w.VBox()
        self.param_widgets = {}
        r0 = scene.dilation
        self.dilation = w.FloatSlider(value=r0, min=0.0, max=max(4 * r0, 4 * scene.grid.resolution),
                                      step=None, description="dilation (m)",
                                      readout_format=".3g", **wide)
        self.smoother = w.Dropdown(options=SMOOTHER_CHOICES, value="none", description="smoother", **wide)
        self.degree = w.IntSlider(value=4, min=2, max=9, description="degree / order", **wide)
        for ctl in (self.dilation, self.smoother, self.degree):
            ctl.observe(lambda ch: self._changed(), "value")
        self.overlay_boxes = {k: w.Checkbox(value=k in _DEFAULT_OVERLAYS, description=label, indent=False,
                                            layout=w.Layout(width="150px")) for k, label in OVERLAYS.items()}
        for box in self.overlay_boxes.values():
            box.observe(lambda ch: self._changed(), "value")
        self.mode = w.ToggleButtons(options=["goal", "start", "paint", "erase"], value="goal",
                                    tooltips=["click: goal", "click: start; drag: its heading",
                                              "drag: add obstacle cells", "drag: remove obstacle cells"],
                                    style={"button_width": "62px"}, description="click sets")
        self.brush = w.FloatSlider(value=scene.grid.resolution, min=0.0, max=10 * scene.grid.resolution,
                                   step=None, description="brush (m)", readout_format=".3g", **wide)
        self.reset_button = w.Button(description="reset", tooltip="the scene, endpoints and parameters as loaded")
        self.reset_button.on_click(lambda _: self.reset())
        self.save_path = w.Text(value=save_as or f"{scene.name}-edited.yaml", description="save as", **wide)
        self.save_button = w.Button(description="save scene")
        self.save_button.on_click(lambda _: self.save(self.save_path.value))
        self.compare_on = w.Checkbox(value=False, description="compare", indent=False)
        self.compare_with = w.SelectMultiple(options=planner_names(), value=tuple(
            n for n in ("astar", "apf", "iapf", "iapf-ia*") if n in PLANNERS), rows=6, description="planners",
            layout=w.Layout(width="320px"))
        for ctl in (self.compare_on, self.compare_with):
            ctl.observe(lambda ch: self._changed(), "value")
        self.panel = w.HTML()
        self.panel.add_class("hp-metrics")
        self.table = w.HTML()
        self.table.add_class("hp-compare")
        self.status = w.HTML()
        self.status.add_class("hp-status")

        self._build_params()
        controls = w.VBox([self.planner, self.params_box, self.dilation, self.smoother, self.degree])
        tabs = w.Tab(children=[controls, w.VBox([w.GridBox(list(self.overlay_boxes.values()),
                                                           layout=w.Layout(grid_template_columns="repeat(2, 160px)")),
                                                 self.brush]),
                               w.VBox([self.compare_on, self.compare_with]),
                               w.VBox([self.save_path, w.HBox([self.save_button, self.reset_button])])])
        for i, t in enumerate(("planner", "view", "compare", "scene")):
            tabs.set_title(i, t)
        tabs.layout = w.Layout(width="370px", min_width="370px")
        # the map on top, controls and panel side by side below: fits a notebook's column
        self.widget = w.VBox([w.HBox([self.mode]), self.canvas,
                              w.HBox([tabs, w.VBox([self.panel, self.table, self.status],
                                                   layout=w.Layout(padding="0 0 0 12px"))])])
        self.widget.add_class("hp-explorer")
        self.replan()

    # -- text form -----------------------------------------------------------
    def __repr__(self):
        text = summary(self.scene, self.run)
        if self.compared:
            text += "\n  compared: " + compare_summary(self.compared)
        return text

    def _repr_mimebundle_(self, **kwargs):
        data = self.widget._repr_mimebundle_(**kwargs)
        data["text/plain"] = repr(self)
        return data

    # -- controls ----------------------------------------------------------------
    def _build_params(self):
        w = self._w
        spec = get_spec(self.query.planner)
        for row in self.params_box.children:   # the old planner's controls go (a closed widget leaves the page)
            if isinstance(row, w.HBox):
                for child in row.children:
                    child.close()
            row.close()
        self.param_widgets = {}
        rows = []
        for c in controls_for(spec, self.scene):
            if c.name == RECORD_PARAM:     # the "cells searched" overlay drives it
                continue
            inner, auto = _control_widget(c, w, self._layouts)
            inner.observe(lambda ch: self._changed(), "value")
            if auto is not None:
                def toggled(ch, inner=inner):
                    inner.disabled = ch["new"]
                    self._changed()
                auto.observe(toggled, "value")
            self.param_widgets[c.name] = (inner, auto)
            rows.append(w.HBox([inner, auto]) if auto is not None else inner)
        self.params_box.children = rows
        self._summary = html.escape(spec.summary)

    def _param_values(self) -> dict:
        out = {}
        for name, (inner, auto) in self.param_widgets.items():
            out[name] = None if auto is not None and auto.value else inner.value
        return out

    def _read_controls(self):
        overlays = {k for k, b in self.overlay_boxes.items() if b.value}
        self.query = self.query.with_(params=self._param_values(), dilation=float(self.dilation.value),
                                      smoother=self.smoother.value, degree=int(self.degree.value),
                                      overlays=frozenset(overlays))

    def _changed(self):
        if not self._quiet:
            self.request()

    # -- what the mouse and the buttons do ----------------------------------------
    def choose_planner(self, name: str):
        """Switch planner (its controls rebuilt from its spec) and replan."""
        get_spec(name)
        self.query = self.query.with_(planner=name, params={})
        self._quiet = True
        try:
            if self.planner.value != name:
                self.planner.value = name
            self._build_params()
        finally:
            self._quiet = False
        self.replan()

    def set_param(self, name: str, value):
        """Set a parameter's control (``None`` ticks its "auto" box) and replan."""
        inner, auto = self.param_widgets[name]
        if auto is not None:
            auto.value = value is None
        if value is not None:
            inner.value = value
        self.replan()

    def set_view(self, *, smoother: str | None = None, degree: int | None = None, dilation: float | None = None,
                 **overlays):
        """Set the smoother, its degree, the dilation and overlays (``tracked=True``, ``field=True``, ...); replan."""
        unknown = set(overlays) - set(self.overlay_boxes)
        if unknown:
            raise HybridPlanError(f"no overlay {sorted(unknown)}; the overlays: {', '.join(self.overlay_boxes)}")
        self._quiet = True
        try:
            for ctl, v in ((self.smoother, smoother), (self.degree, degree), (self.dilation, dilation)):
                if v is not None:
                    ctl.value = v
            for k, v in overlays.items():
                self.overlay_boxes[k].value = bool(v)
        finally:
            self._quiet = False
        self.replan()

    def compare(self, planners=None, on: bool = True):
        """Compare mode: ``planners`` (default the ones ticked) on the same query, drawn together and tabulated."""
        self._quiet = True
        try:
            if planners is not None:
                for name in planners:
                    get_spec(name)
                self.compare_with.value = tuple(planners)
            self.compare_on.value = on
        finally:
            self._quiet = False
        self.replan()

    def set_goal(self, x: float, y: float, heading: float | None = None):
        self.query = self.query.with_(goal=(float(x), float(y)) if heading is None else (float(x), float(y), heading))
        self.replan()

    def set_start(self, x: float, y: float, heading: float | None = None):
        """Move the start; without ``heading`` it keeps the heading it had."""
        old = self.query.start if self.query.start is not None else self.scene.start
        if heading is None and len(old) > 2:
            heading = old[2]
        self.query = self.query.with_(start=(float(x), float(y)) if heading is None else (float(x), float(y),
                                                                                          float(heading)))
        self.replan()

    def paint_at(self, x: float, y: float, erase: bool = False, replan: bool = True):
        """Add (or with ``erase`` remove) the obstacle cells within the brush radius of ``(x, y)``."""
        occ = paint(self.scene.grid.occupancy, self.scene.grid, (x, y), radius=float(self.brush.value),
                    value=not erase)
        if np.array_equal(occ, self.scene.grid.occupancy):
            return                              # a drag within painted cells changes nothing
        self.scene = edit_scene(self.scene, occ)
        if replan:
            self.request()

    def reset(self):
        """The scene as loaded, its endpoints and dilation, and the planner's initial parameters."""
        self.scene = self.original
        self._quiet = True
        try:
            self.dilation.value = self.scene.dilation
            self.smoother.value = "none"
            self.compare_on.value = False
            self.query = self.query.with_(start=None, goal=None, params={})
            self._build_params()
        finally:
            self._quiet = False
        self.status.value = ""
        self.replan()

    def save(self, path) -> Path | None:
        """Write the scene as it is now (obstacles, endpoints, dilation) to ``path``; the message says where."""
        q = self.query
        try:
            scene = edit_scene(self.scene, self.scene.grid.occupancy, start=q.start, goal=q.goal,
                               dilation=q.dilation)
            out = save_scene(scene, path)
        except (HybridPlanError, OSError) as e:
            self.status.value = f"<b>could not save:</b> {html.escape(str(e))}"
            return None
        self.status.value = f"saved {html.escape(str(out))}"
        return out

    # -- replanning ---------------------------------------------------------------
    def replan(self):
        """Replan now with the controls' values, redraw and refresh the panel."""
        self._read_controls()
        try:
            self.run = replan(self.scene, self.query)
            self.compared = None
            if self.compare_on.value:
                names = list(self.compare_with.value)
                self.compared, table = compare_runs(self.scene, self.query, names,
                                                    params={self.query.planner: self.query.params})
                self.table.value = table.to_html(float_format=lambda v: f"{v:.4g}", na_rep="—")
            else:
                self.table.value = ""
            self.view.show(self.scene, self.run, self.query.overlays, self.compared)
        except Exception as e:  # a bug must not leave a traceback in the user's panel either: say it, log it
            logging.getLogger(__name__).exception("explorer replan failed")
            self.panel.value = f"<b>internal error</b> ({type(e).__name__}): {html.escape(str(e))}"
            return
        self._show_metrics()
        self.view.render()

    @property
    def metrics(self) -> dict:
        """The metrics panel as label -> text."""
        return dict(metrics_lines(self.run)) if self.run is not None else {}

    def where_lines(self) -> list[tuple[str, str]]:
        """The panel's first rows: start, goal and the map's obstacle cells (and how many were painted or erased)."""
        q = self.query
        start = q.start if q.start is not None else self.scene.start
        goal = q.goal if q.goal is not None else self.scene.goal
        now, was = self.scene.grid.occupancy, self.original.grid.occupancy
        added, removed = int((now & ~was).sum()), int((was & ~now).sum())
        return [("start", _point_text(start)), ("goal", _point_text(goal)),
                ("map", f"{int(now.sum())} obstacle cells ({added} painted, {removed} erased)")]

    def _show_metrics(self):
        lines = metrics_lines(self.run)
        where = "".join(f"<tr><td style='padding-right:1em'>{k}</td><td>{html.escape(v)}</td></tr>"
                        for k, v in self.where_lines())
        if lines[0][0] == "message":
            body = f"<table>{where}</table>" \
                   f'<div class="hp-message" style="color:#b2182b"><b>{html.escape(self.run.query.planner)}:</b> ' \
                   f"{html.escape(lines[0][1])}</div>"
        else:
            cells = "".join(f"<tr><td style='padding-right:1em'>{html.escape(k)}</td><td>{html.escape(v)}</td></tr>"
                            for k, v in lines)
            body = f"<table>{where}{cells}</table>"
        self.panel.value = f"<div><b>{html.escape(self.run.query.planner)}</b> — {self._summary}</div>{body}"

    # -- mouse ------------------------------------------------------------------
    def _toolbar_busy(self) -> bool:
        tb = getattr(self.canvas, "toolbar", None)
        return bool(getattr(tb, "mode", "") and str(tb.mode))

    def _on_press(self, event):
        if event.inaxes is not self.view.ax or event.xdata is None or self._toolbar_busy():
            return
        x, y = float(event.xdata), float(event.ydata)
        mode = "start" if "shift" in str(event.key or "") else self.mode.value
        if mode in ("paint", "erase"):
            self._painting = mode
            self.paint_at(x, y, erase=mode == "erase")
        else:
            self._drag = (mode, x, y)

    def _on_motion(self, event):
        if self._painting and event.inaxes is self.view.ax and event.xdata is not None:
            self.paint_at(float(event.xdata), float(event.ydata), erase=self._painting == "erase")

    def _on_release(self, event):
        self._painting = None
        if self._drag is None:
            return
        mode, x, y = self._drag
        self._drag = None
        heading = None
        if event.xdata is not None and math.hypot(event.xdata - x, event.ydata - y) > self.scene.grid.resolution:
            heading = math.atan2(event.ydata - y, event.xdata - x)
        if mode == "start":
            self.set_start(x, y, heading)
        else:
            self.set_goal(x, y, heading)


def _point_text(p) -> str:
    xy = f"({float(p[0]):.1f}, {float(p[1]):.1f})"
    return xy + (f", heading {math.degrees(float(p[2])):.0f}°" if len(p) > 2 and p[2] is not None else "")


def explore(scene, planner: str | None = None, **kwargs) -> Explorer:
    """An :class:`Explorer` of ``scene`` (a :class:`Scene` or a scene file); show it as a cell's last line.

    Any notebook will do, whatever its ``%matplotlib`` backend: the map is an
    ipympl canvas of its own, and pyplot's figures stay as they were; ``planner``
    is the first planner shown (default the first registered), ``kwargs``
    go to :class:`Explorer` (``interval``: the fewest seconds between two
    replans while a slider moves; ``figsize``; ``save_as``).
    """
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    return Explorer(scene, planner, **kwargs)
