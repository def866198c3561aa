"""The explorer's figure: one axes whose artists are updated in place on every replan.

:class:`MapView` draws a scene's real obstacles and dilated layer, the start
pose and the goal, and for a :class:`~hybridplan.viz.session.Run` the path,
the cells searched, the potential field, the smoothed curve, the tracked
trajectory, virtual targets and switch points, and the paths of a comparison.
The artists are made once and their data replaced, so a redraw costs one
render of a 100 x 50 map, not a new figure.  It works on any matplotlib
figure (an ipympl canvas in the explorer, Agg in tests and benchmarks).

Examples
--------
>>> from matplotlib.figure import Figure
>>> from hybridplan import data_path, load_scene
>>> from hybridplan.viz.mapview import MapView
>>> from hybridplan.viz.session import Query, replan
>>> scene = load_scene(data_path("u-trap.yaml"))
>>> view = MapView(Figure())
>>> run = replan(scene, Query("astar"))
>>> view.show(scene, run, {"path", "dilated"})
>>> len(view.path.get_xdata()) == len(run.result.points)
True
>>> from matplotlib.backends.backend_agg import FigureCanvasAgg
>>> canvas = FigureCanvasAgg(view.fig); view.render()      # a full draw keeps the background
>>> view.show(scene, replan(scene, Query("apf")), {"path"}); view.render()   # then only the paths are redrawn
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.colors import to_rgba

from .plotting import DILATED, OBSTACLE

__all__ = ["MapView", "OVERLAYS", "map_image"]

#: Overlays the user can toggle: key -> label.
OVERLAYS = {"dilated": "dilated layer", "path": "path", "searched": "cells searched", "field": "potential field",
            "smoothed": "smoothed curve", "tracked": "tracked run"}
_COMPARE_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22")


def map_image(real, dilated=None) -> np.ndarray:
    """RGBA image (rows bottom-up) of the real obstacles over the dilated layer, free cells transparent."""
    real = np.asarray(real, dtype=bool)
    img = np.zeros(real.shape + (4,))
    if dilated is not None:
        img[np.asarray(dilated, dtype=bool)] = to_rgba(DILATED)
    img[real] = to_rgba(OBSTACLE)
    return img


class MapView:
    """The artists of the explorer's map on ``fig`` (one axes), redrawn by blitting.

    The axes, its ticks and the map image are the background, rendered again
    only when the map or the dilated layer changes; the paths, markers, cells
    searched and the field are animated artists drawn over a saved copy of it
    (:meth:`render`), so a parameter change costs a few lines and no text.
    """

    def __init__(self, fig):
        self.fig = fig
        ax = self.ax = fig.add_axes((0.08, 0.11, 0.9, 0.84)) if not fig.axes else fig.axes[0]
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        self.image = None
        self.quiver = None
        self.contour = None
        self.compare_lines = []
        self.searched = ax.scatter([], [], s=4, marker="s", color="#fdae61", alpha=0.6, linewidths=0, zorder=2)
        self.path, = ax.plot([], [], "-", color="#d62728", lw=1.8, zorder=6, label="path")
        self.smoothed, = ax.plot([], [], "-", color="#2ca02c", lw=1.6, zorder=7, label="smoothed")
        self.tracked, = ax.plot([], [], "--", color="#9467bd", lw=1.2, zorder=7, label="tracked")
        self.marks, = ax.plot([], [], "D", color="#ff7f0e", ms=5, zorder=8, ls="none", label="virtual / switch")
        self.start, = ax.plot([], [], "o", color="#1a9850", ms=8, zorder=9, label="start")
        self.heading, = ax.plot([], [], "-", color="#1a9850", lw=2.2, zorder=9)
        self.goal, = ax.plot([], [], "*", color="#d73027", ms=13, zorder=9, label="goal")
        for a in self._fixed():
            a.set_animated(True)
        self._extent = None
        self._map_key = None
        self._background = None
        self._cell = None
        fig.canvas.mpl_connect("draw_event", self._on_draw)

    def _fixed(self):
        return [self.searched, self.path, self.smoothed, self.tracked, self.marks, self.start, self.heading, self.goal]

    def animated(self) -> list:
        """The artists drawn over the background, in drawing order."""
        extra = [a for a in (self.quiver, self.contour) if a is not None]
        return sorted(self._fixed() + extra + self.compare_lines, key=lambda a: a.get_zorder())

    # -- drawing ---------------------------------------------------------------
    def _on_draw(self, event):
        # after every full draw (ours, or one the front end asks for): keep the background, add the rest
        canvas = self.fig.canvas
        self._background = canvas.copy_from_bbox(self.fig.bbox)
        self._size_cells()
        for a in self.animated():
            self.ax.draw_artist(a)

    def _size_cells(self):
        if self._extent is None:
            return
        px = self.ax.get_window_extent().width / max(self._cells_wide, 1)
        self.searched.set_sizes([(px * 72 / self.fig.dpi) ** 2])

    def render(self):
        """Show the current state: a full draw when the background changed, else a blit of the animated artists."""
        canvas = self.fig.canvas
        if self._background is None or self._stale:
            self._stale = False
            canvas.draw()
            return
        canvas.restore_region(self._background)
        for a in self.animated():
            self.ax.draw_artist(a)
        canvas.blit(self.fig.bbox)

    # -- state ------------------------------------------------------------------
    _stale = True
    _cells_wide = 1

    def _set_map(self, scene, run, show_dilated: bool):
        g = scene.grid
        dil = None
        r = run.query.dilation if run is not None and run.query.dilation is not None else scene.dilation
        if show_dilated:
            dil = scene.planning_grid(r).occupancy
        key = (id(g.occupancy), r if show_dilated else None)
        if key == self._map_key and self.image is not None:
            return
        self._map_key = key
        self._stale = True
        img = map_image(g.occupancy, dil)
        self._cells_wide = g.width
        if self.image is None or self._extent != g.extent:
            if self.image is not None:
                self.image.remove()
            self.image = self.ax.imshow(img, origin="lower", extent=g.extent, interpolation="nearest", zorder=1)
            self.ax.set_xlim(g.extent[0], g.extent[1])
            self.ax.set_ylim(g.extent[2], g.extent[3])
            self.ax.set_aspect("equal")
            self._extent = g.extent
        else:
            self.image.set_data(img)

    def _set_searched(self, grid, cells):
        if cells is not None and len(cells):
            self.searched.set_offsets(grid.cell_to_world(np.asarray(cells).reshape(-1, 2)))
        else:
            self.searched.set_offsets(np.empty((0, 2)))

    def _clear_field(self):
        for a in (self.quiver, self.contour):
            if a is not None:
                a.remove()
        self.quiver = self.contour = None

    def _set_field(self, scene, run):
        self._clear_field()
        if run.arrows is not None:
            pts, u = run.arrows
            sp = (scene.grid.extent[1] - scene.grid.extent[0]) / 25
            self.quiver = self.ax.quiver(pts[:, 0], pts[:, 1], u[:, 0], u[:, 1], color="#7f7f7f", angles="xy",
                                         scale_units="xy", scale=1.4 / sp, width=0.002, zorder=3, animated=True)
        elif run.result is not None and "potential" in run.result.arrays:
            u = np.asarray(run.result.arrays["potential"], dtype=float)
            g = scene.grid
            xs = g.origin[0] + (np.arange(g.width) + 0.5) * g.resolution
            ys = g.origin[1] + (np.arange(g.height) + 0.5) * g.resolution
            finite = np.isfinite(u)
            if finite.sum() > 4:
                lo, hi = np.percentile(u[finite], [1, 95])
                if hi > lo:
                    self.contour = self.ax.contour(xs, ys, np.where(finite, u, np.nan), levels=np.linspace(lo, hi, 12),
                                                   linewidths=0.6, cmap="viridis", zorder=3)
                    self.contour.set_animated(True)

    def _set_compare(self, runs):
        for ln in self.compare_lines:
            ln.remove()
        self.compare_lines = []
        for i, (name, run) in enumerate((runs or {}).items()):
            if run.result is None or not len(run.result.points):
                continue
            p = run.result.points
            ln, = self.ax.plot(p[:, 0], p[:, 1], "-", lw=1.3, color=_COMPARE_COLOURS[i % len(_COMPARE_COLOURS)],
                               zorder=5, label=name, animated=True)
            self.compare_lines.append(ln)

    def show(self, scene, run, overlays, compare=None, start=None, goal=None):
        """Set the artists for ``scene`` and ``run`` with the ``overlays`` named (keys of :data:`OVERLAYS`).

        ``compare`` maps planner names to their runs; call :meth:`render` to draw.
        """
        overlays = set(overlays)
        if self.ax.get_title() != scene.name:
            self.ax.set_title(scene.name, fontsize=10)
            self._stale = True
        self._set_map(scene, run, "dilated" in overlays)
        q = run.query if run is not None else None
        start = start if start is not None else (q.start if q is not None and q.start is not None else scene.start)
        goal = goal if goal is not None else (q.goal if q is not None and q.goal is not None else scene.goal)
        self.start.set_data([start[0]], [start[1]])
        if len(start) > 2 and start[2] is not None and math.isfinite(start[2]):
            L = 0.06 * (scene.grid.extent[1] - scene.grid.extent[0])
            self.heading.set_data([start[0], start[0] + L * math.cos(start[2])],
                                  [start[1], start[1] + L * math.sin(start[2])])
        else:
            self.heading.set_data([], [])
        self.goal.set_data([goal[0]], [goal[1]])
        res = run.result if run is not None else None
        has = res is not None and len(res.points) > 0
        show_path = has and "path" in overlays
        self.path.set_data(res.points[:, 0] if show_path else [], res.points[:, 1] if show_path else [])
        self._set_searched(scene.grid, res.arrays.get("searched") if res is not None and "searched" in overlays
                           else None)
        if run is not None and "field" in overlays:
            self._set_field(scene, run)
        else:
            self._clear_field()
        sm = run.smoothed if run is not None and "smoothed" in overlays else None
        self.smoothed.set_data(sm.curve[:, 0] if sm is not None else [], sm.curve[:, 1] if sm is not None else [])
        tr = run.tracked if run is not None and "tracked" in overlays else None
        traj = tr["trajectory"] if tr is not None else np.empty((0, 3))
        self.tracked.set_data(traj[:, 0], traj[:, 1])
        marks = []
        if res is not None:
            marks.extend(res.info.get("virtual_targets") or [])
            if res.info.get("switch_point") is not None:
                marks.append(res.info["switch_point"])
        marks = np.asarray(marks, dtype=float).reshape(-1, 2)
        self.marks.set_data(marks[:, 0], marks[:, 1])
        self._set_compare(compare)
