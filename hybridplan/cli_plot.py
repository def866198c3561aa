"""``hybridplan plan --plot FILE``: where the figure may go, and writing it there safely.

The rule: the figure is written in the format its name says (``.png``, ``.pdf``, ``.svg``, ...); it never
replaces a file the run read (the scene file, its ``map:`` file, a map_server image: the next plan would read
the figure as the map), even with ``--overwrite``; an existing file is replaced only with ``--overwrite``,
and a symbolic link is never written through.  A new file is created with ``O_EXCL | O_NOFOLLOW``; a replaced
one through a temporary file in the same folder and a rename, so a reader never sees half a figure.
"""

from __future__ import annotations

import io
import os
from pathlib import Path

from .exceptions import HybridPlanError
from .safefiles import create_file, replace_file
from .text import shown

__all__ = ["plot_target", "refuse_inputs", "write_figure"]


def plot_target(text: str, overwrite: bool = False, *, flag: str = "--plot", suffixes=None) -> Path:
    """The ``--plot`` file (``flag``'s), checked before any work: a known image format (one of ``suffixes``, default
    matplotlib's), not a link, a directory or a FIFO, and not an existing file unless ``overwrite``."""
    p = Path(text)
    if suffixes is None:
        from matplotlib.backend_bases import FigureCanvasBase

        suffixes = tuple("." + f for f in FigureCanvasBase.get_supported_filetypes())
    if p.suffix.lower() not in suffixes:
        raise HybridPlanError(f"{flag}: {shown(text)}: give a file name ending in one of {', '.join(sorted(suffixes))}")
    if p.is_symlink():
        raise HybridPlanError(f"{flag}: {shown(text)}: is a symbolic link; a figure is never written through one")
    if p.exists() and not p.is_file():
        raise HybridPlanError(f"{flag}: {shown(text)}: exists and is not a regular file")
    if p.exists() and not overwrite:
        raise HybridPlanError(f"{flag}: {shown(text)}: exists; give --overwrite to replace it")
    folder = p.absolute().parent
    while not folder.exists():  # the folders to be created: the nearest existing one must take them
        folder = folder.parent
    if not folder.is_dir() or not os.access(folder, os.W_OK | os.X_OK):
        raise HybridPlanError(f"{flag}: cannot write {shown(text)}: {shown(folder)} is not a folder we may write in")
    return p


def refuse_inputs(target: Path, inputs, flag: str = "--plot") -> None:
    """A :class:`HybridPlanError` if ``target`` is one of the files the run read (the same file by any name)."""
    if not target.exists():
        return
    for f in inputs:
        try:
            same = os.path.samefile(target, f)
        except (OSError, ValueError):
            continue
        if same:
            raise HybridPlanError(f"{flag}: {shown(target)}: is {shown(f)}, which this run reads; a figure never "
                                  f"replaces an input (choose another name)")


def write_figure(fig, target: Path, overwrite: bool, dpi: int = 120) -> None:
    """Save ``fig`` to ``target`` in the format of its suffix (see the module docstring for the rule)."""
    fmt = target.suffix.lower().lstrip(".")
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi, bbox_inches="tight", **({"metadata": {"Software": None}}
                                                                  if fmt == "png" else {}))
    data = buf.getvalue()
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        if overwrite:
            replace_file(target, lambda fh: fh.write(data))
        else:
            create_file(target, data)
    except FileExistsError:
        raise HybridPlanError(f"--plot: {shown(target)}: appeared while the plan ran; give --overwrite to replace "
                              f"it") from None
    except OSError as e:
        raise HybridPlanError(f"--plot: cannot write {shown(target)}: {e.strerror or e}") from None
