"""Animations: a tracked run (:func:`hybridplan.driving.tracking.track`) as a GIF.

:func:`write_gif` draws the figure's still part once and then, frame by
frame, only the artists that move, on a copy of it (matplotlib's blitting),
and hands the frames to Pillow as matplotlib's ``PillowWriter`` does; redrawing
the whole figure each frame, scene, dilation layer and force field included,
cost a tenth of a second or more a frame.  The frames hold no timestamp or
other varying data, so the same run gives the same bytes; a few dozen frames
at a low resolution keep the file to a few hundred kilobytes.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from PIL import Image

from ..checks import whole
from ..exceptions import ParameterError
from ..world.collision import Footprint
from .plotting import plot_path, plot_scene
from ..text import excerpt

__all__ = ["animate_tracking", "animate_drive", "footprint_outline", "write_gif"]

_CAR = "#d7301f"


def footprint_outline(pose, footprint: dict) -> np.ndarray:
    """The footprint's outline at ``pose = (x, y, heading)``: a closed polygon in world metres.

    ``footprint`` is a tracked run's ``footprint`` entry
    (:meth:`~hybridplan.world.collision.Footprint.to_dict`: a disc, a rectangle
    about the rear axle or a polygon).

    Examples
    --------
    >>> footprint_outline((1.0, 0.0, 0.0), {"kind": "rectangle", "length": 2, "width": 1, "rear_overhang": 0.5})[:2]
    array([[ 0.5, -0.5],
           [ 2.5, -0.5]])
    """
    return Footprint.from_dict(footprint).outline(pose)


def write_gif(fig, moving, update, frames, out, *, fps: int = 10, dpi: int = 80) -> Path:
    """Write the GIF of ``update(k)`` for each ``k`` in ``frames``, where only the artists ``moving`` change.

    The rest of ``fig`` is drawn once at ``dpi``; each frame restores it and
    draws ``moving`` (which must hold every artist ``update`` changes: a title
    that changes is ``ax.title``) over it.  ``fps`` frames a second, looping.

    Examples
    --------
    >>> import matplotlib.pyplot as plt, tempfile, os
    >>> from PIL import Image
    >>> fig, ax = plt.subplots(figsize=(2, 2))
    >>> dot, = ax.plot([0], [0], "o"); _ = ax.set_xlim(0, 3)
    >>> out = write_gif(fig, [dot], lambda k: dot.set_data([k], [0]), range(3), tempfile.mkdtemp() + "/d.gif",
    ...                 dpi=40)
    >>> Image.open(out).n_frames, Image.open(out).size
    (3, (80, 80))
    >>> plt.close(fig)
    """
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    old_dpi, old_canvas = fig.dpi, fig.canvas
    canvas = old_canvas if isinstance(old_canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    fig.set_dpi(dpi)
    for a in moving:
        a.set_animated(True)  # left out of the still part
    try:
        canvas.draw()
        still = canvas.copy_from_bbox(fig.bbox)
        images = []
        for k in frames:
            update(k)
            canvas.restore_region(still)
            for a in moving:
                fig.draw_artist(a)
            im = Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
            images.append(im.convert("RGB") if im.getextrema()[3][0] == 255 else im.copy())
    finally:
        for a in moving:
            a.set_animated(False)
        fig.set_dpi(old_dpi)
        if canvas is not old_canvas:
            fig.set_canvas(old_canvas)
    images[0].save(out, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
    return out


def _frame_indices(n: int, max_frames: int) -> list[int]:
    """Evenly spread state indices, the first and the last included."""
    if n <= max_frames:
        return list(range(n))
    return sorted(set(np.linspace(0, n - 1, max_frames).round().astype(int).tolist()))


def animate_tracking(scene, path, tracked: dict, filename: str, figures_dir="../figures", *, fps: int = 10,
                     max_frames: int = 40, dpi: int = 80, width_in: float = 6.0, dilation=None) -> Path:
    """Write a GIF of a tracked run over its scene: the path, the car's footprint and its trail.

    Parameters
    ----------
    scene : Scene
        Drawn with :func:`hybridplan.viz.plotting.plot_scene` (real obstacles,
        the dilation layer at ``dilation``, start and goal).
    path : (N, 2) array, PlanResult or SmoothResult
        The path the car followed (drawn dashed).
    tracked : dict
        What :func:`hybridplan.driving.tracking.track` returned.
    filename : str
        Ends in ``.gif``; written to ``figures_dir/filename``.
    fps : int
        Frames a second (1 to 50).
    max_frames : int
        At most this many frames (2 to 500), spread evenly over the run.
    dpi, width_in
        Resolution and figure width (inches): the file size.

    Returns
    -------
    Path
        The GIF written.
    """
    if not isinstance(filename, str) or not filename.lower().endswith(".gif"):
        raise ParameterError(f"filename must be a file name ending in .gif, got {excerpt(filename)}")
    if not isinstance(tracked, dict) or "trajectory" not in tracked:
        raise ParameterError("tracked must be the dict hybridplan.driving.tracking.track returned")
    fps = whole(fps, "fps", low=1, high=50)
    max_frames = whole(max_frames, "max_frames", low=2, high=500)
    dpi = whole(dpi, "dpi", low=20, high=300)
    traj = np.asarray(tracked["trajectory"], dtype=float)
    pts = path.points if hasattr(path, "points") and not isinstance(path, np.ndarray) else \
        path.curve if hasattr(path, "curve") and not isinstance(path, np.ndarray) else np.asarray(path, dtype=float)
    footprint = tracked.get("footprint") or {"kind": "disc", "radius": scene.robot_radius}
    dt = float(tracked.get("dt", 0.05))
    x0, x1, y0, y1 = scene.grid.extent
    fig, ax = plt.subplots(figsize=(width_in, max(2.0, width_in * (y1 - y0) / (x1 - x0) + 0.8)))
    plot_scene(scene, ax, dilation=dilation)
    plot_path(np.asarray(pts)[:, :2], ax, color="#4d4d4d", ls="--", lw=1.2, label="path")
    trail, = ax.plot([], [], color=_CAR, lw=1.6, zorder=7, label="driven")
    body = plt.Polygon(footprint_outline(traj[0], footprint), closed=True, facecolor=_CAR, alpha=0.45,
                       edgecolor=_CAR, zorder=8)
    ax.add_patch(body)
    nose, = ax.plot([], [], color="k", lw=1.2, zorder=9)
    ax.legend(loc="upper left", fontsize=7)
    frames = _frame_indices(len(traj), max_frames)
    name = tracked.get("controller", "")
    arm = max(float(tracked.get("model", {}).get("wheelbase", 1.0)), 0.5)

    def show(k):
        x, y, th = traj[k]
        trail.set_data(traj[: k + 1, 0], traj[: k + 1, 1])
        body.set_xy(footprint_outline(traj[k], footprint))
        nose.set_data([x, x + arm * math.cos(th)], [y, y + arm * math.sin(th)])
        end = f" - {tracked.get('outcome', '')}" if k == len(traj) - 1 else ""
        ax.set_title(f"{name}  t = {k * dt:.1f} s{end}", fontsize=9)

    try:
        return write_gif(fig, [trail, body, nose, ax.title], show, frames, Path(figures_dir) / filename, fps=fps,
                         dpi=dpi)
    finally:
        plt.close(fig)


def animate_drive(scene, run: dict, out, *, fps: int = 10, max_frames: int = 60, dpi: int = 80,
                  width_in: float = 6.0) -> Path:
    """Write a GIF of a closed-loop run (:func:`hybridplan.driving.closed_loop.drive`) to the path ``out``: the
    scene, each appearing obstacle from its time on (grey until the car sees it, red after), the plan the car is
    following, its footprint and its trail.
    """
    out = Path(out)
    if out.suffix.lower() != ".gif":
        raise ParameterError(f"the animation is a .gif file, got {excerpt(str(out))}")
    if not isinstance(run, dict) or "trajectory" not in run:
        raise ParameterError("run must be the dict hybridplan.driving.closed_loop.drive returned")
    fps = whole(fps, "fps", low=1, high=50)
    max_frames = whole(max_frames, "max_frames", low=2, high=500)
    dpi = whole(dpi, "dpi", low=20, high=300)
    traj, times = np.asarray(run["trajectory"], dtype=float), np.asarray(run["time"], dtype=float)
    plan_times = [r["time_s"] for r in run["replans"] if r["length"] is not None]
    fp = scene.vehicle.footprint.to_dict()
    x0, x1, y0, y1 = scene.grid.extent
    fig, ax = plt.subplots(figsize=(width_in, max(2.0, width_in * (y1 - y0) / (x1 - x0) + 0.8)))
    plot_scene(scene, ax)
    boxes = []
    for (at, shape), seen in zip(scene.appearing, run["sensed"]):
        mask = np.zeros(scene.grid.shape, dtype=bool)
        shape.paint(mask, scene.grid)
        im = ax.imshow(np.ma.masked_where(~mask, mask), origin="lower", extent=scene.grid.extent, cmap="Greys",
                       vmin=0, vmax=1.5, alpha=0.0, zorder=3)
        boxes.append((at, seen, im))
    planned, = ax.plot([], [], color="#4d4d4d", ls="--", lw=1.2, label="plan")
    trail, = ax.plot([], [], color=_CAR, lw=1.6, zorder=7, label="driven")
    body = plt.Polygon(footprint_outline(traj[0], fp), closed=True, facecolor=_CAR, alpha=0.45, edgecolor=_CAR,
                       zorder=8)
    ax.add_patch(body)
    ax.legend(loc="upper left", fontsize=7)
    frames = _frame_indices(len(traj), max_frames)

    def show(k):
        t = times[min(k, len(times) - 1)]
        for at, seen, im in boxes:
            im.set_alpha(0.0 if t < at else (0.9 if seen is not None and t >= seen else 0.4))
            im.set_cmap("Reds" if seen is not None and t >= seen else "Greys")
        j = max(i for i, pt in enumerate(plan_times) if pt <= t + 1e-9) if plan_times else None
        if j is not None and j < len(run["plans"]):
            planned.set_data(run["plans"][j][:, 0], run["plans"][j][:, 1])
        trail.set_data(traj[: k + 1, 0], traj[: k + 1, 1])
        body.set_xy(footprint_outline(traj[k], fp))
        end = f" - {run['outcome']}" if k == len(traj) - 1 else ""
        ax.set_title(f"closed loop: plan {0 if j is None else j + 1} of {len(plan_times)}  t = {t:.1f} s{end}",
                     fontsize=9)

    try:
        return write_gif(fig, [planned, trail, body, ax.title] + [im for _, _, im in boxes], show, frames, out,
                         fps=fps, dpi=dpi)
    finally:
        plt.close(fig)
