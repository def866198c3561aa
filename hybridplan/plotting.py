"""Figures: maps, dilation layers, searched nodes and paths, in world coordinates."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap

from .maps import GridMap
from .result import PlanResult
from .scene import Circle, Polygon, Rect, Scene

__all__ = ["plot_grid", "plot_scene", "plot_path", "plot_cells", "save_figure"]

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
    """Save ``fig`` as ``figures_dir/name`` (PNG, without a timestamp) and return the path."""
    out = Path(figures_dir) / name
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi, bbox_inches="tight", metadata={"Software": None})
    return out
