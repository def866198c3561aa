"""Figures: maps, dilation layers, searched nodes and paths, in world coordinates."""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap

from ..optional import require
from ..world.grid import GridMap
from ..planners.result import PlanResult
from ..world.shapes import Circle, Polygon, Rect
from ..world.scene import Scene

__all__ = ["plot_grid", "plot_scene", "plot_path", "plot_cells", "plot_force_field", "save_figure"]

OBSTACLE = "#3b3b3b"
DILATED = "#8fb8ff"


def plot_grid(grid: GridMap, ax=None, color=OBSTACLE, alpha=1.0, zorder=1):
    """Draw the occupied cells of ``grid`` in one colour."""
    ax = ax or plt.gca()
    img = np.ma.masked_where(~grid.occupancy, np.ones(grid.shape))
    ax.imshow(img, origin="lower", extent=grid.extent, cmap=ListedColormap([color]), alpha=alpha,
              interpolation="nearest", zorder=zorder)
    ax.set_xlim(grid.extent[0], grid.extent[1])
    ax.set_ylim(grid.extent[2], grid.extent[3])
    ax.set_aspect("equal")
    return ax


def plot_scene(scene: Scene, ax=None, dilation=None, show_dilated=True, show_shapes=True, endpoints=True):
    """The real obstacle cells, the dilation layer (blue), shape outlines, start and goal."""
    ax = ax or plt.gca()
    if show_dilated:
        plot_grid(scene.planning_grid(dilation), ax, color=DILATED, zorder=1)
    plot_grid(scene.grid, ax, color=OBSTACLE, zorder=2)
    if show_shapes:
        for s in scene.shapes:
            if isinstance(s, Rect):
                patch = plt.Rectangle((s.x, s.y), s.width, s.height)
            elif isinstance(s, Circle):
                patch = plt.Circle((s.cx, s.cy), s.radius)
            elif isinstance(s, Polygon):
                patch = plt.Polygon(s.vertices, closed=True)
            else:  # pragma: no cover - new shape kinds draw nothing until added here
                continue
            patch.set(fill=False, edgecolor="white", linewidth=0.8, zorder=3)
            ax.add_patch(patch)
    if endpoints:
        ax.plot(*scene.start_xy, "o", color="#1a9850", ms=7, zorder=6, label="start")
        ax.plot(*scene.goal_xy, "*", color="#d73027", ms=11, zorder=6, label="goal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return ax


def plot_path(path, ax=None, label=None, **kw):
    """Draw a :class:`PlanResult`'s path or an ``(N, 2)`` array of world points."""
    ax = ax or plt.gca()
    pts = path.points if isinstance(path, PlanResult) else np.asarray(path, dtype=float)
    if len(pts):
        kw.setdefault("lw", 1.8)
        kw.setdefault("zorder", 5)
        ax.plot(pts[:, 0], pts[:, 1], label=label, **kw)
    return ax


def plot_cells(cells, grid: GridMap, ax=None, **kw):
    """Mark cells ``(row, col)`` (searched nodes, say) by their centres."""
    ax = ax or plt.gca()
    c = np.asarray(cells).reshape(-1, 2)
    if len(c):
        xy = grid.cell_to_world(c)
        kw.setdefault("s", 2)
        kw.setdefault("zorder", 4)
        kw.setdefault("linewidths", 0)
        ax.scatter(xy[:, 0], xy[:, 1], **kw)
    return ax


def save_figure(fig, name: str, figures_dir="../figures", dpi=120) -> Path:
    """Save ``fig`` as ``figures_dir/name`` (PNG, without a timestamp) and return the path.

    Under Jupyter's inline backend the saved image is also shown, at the size the inline backend would give
    the figure, and the figure is closed, so a ``plt.show()`` after it draws nothing: a notebook's figure is
    drawn once, not once for the file and again for the page, and the page shows what the file holds.
    """
    out = Path(figures_dir) / name
    out.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight", metadata={"Software": None})
    png = buf.getvalue()
    out.write_bytes(png)
    if "inline" in matplotlib.get_backend():  # "inline", or "module://matplotlib_inline.backend_inline"
        display = require("IPython.display", "notebooks", "showing a figure inline").display
        # the PNG header's width and height, scaled from the file's dpi to the figure's (the inline one)
        width, height = (round(int.from_bytes(png[k:k + 4], "big") * fig.dpi / dpi) for k in (16, 20))
        display({"image/png": png, "text/plain": repr(fig)}, raw=True,
                metadata={"image/png": {"width": width, "height": height}})
        plt.close(fig)
    return out


def plot_force_field(grid: GridMap, goal, ax=None, spacing=None, color="#7f7f7f", **params):
    """Unit arrows of the APF resultant force (:func:`hybridplan.planners.potential.force_field`) on a lattice.

    ``spacing`` is in metres (default: a 25-arrow-wide lattice); ``params``
    go to ``force_field`` (``k_att``, ``k_rep``, ``rho0``, ``repulsion``, ``m_d``).
    Arrows over obstacle cells are left out.
    """
    from ..planners.potential import force_field

    ax = ax or plt.gca()
    x0, x1, y0, y1 = grid.extent
    sp = spacing or (x1 - x0) / 25
    xs, ys = np.meshgrid(np.arange(x0 + sp / 2, x1, sp), np.arange(y0 + sp / 2, y1, sp))
    pts = np.stack([xs.ravel(), ys.ravel()], axis=1)
    rc = grid.world_to_cell(pts)
    pts = pts[~grid.occupancy[rc[:, 0], rc[:, 1]]]
    f = force_field(grid, goal, pts, **params)
    n = np.hypot(f[:, 0], f[:, 1])
    n[n == 0] = 1.0
    ax.quiver(pts[:, 0], pts[:, 1], f[:, 0] / n, f[:, 1] / n, color=color, angles="xy", scale_units="xy",
              scale=1.4 / sp, width=0.002, zorder=3)
    return ax
