"""The scenes and maps shipped with hybridplan, found from a checkout and from an installed wheel.

A checkout keeps them in ``data/`` beside the package; the wheel carries the
same files inside the package (``hybridplan/data``, mapped from ``data/`` by
``pyproject.toml``).  A packaged scene can be named without a path:
``resolve_scene("patrol-100x50")`` is ``data_path("patrol-100x50.yaml")``.

Examples
--------
>>> from hybridplan.world.catalog import data_path, resolve_scene, scene_names
>>> "patrol-100x50" in scene_names()
True
>>> resolve_scene("patrol-100x50") == data_path("patrol-100x50.yaml")
True
"""

from __future__ import annotations

from pathlib import Path

import yaml

from ..exceptions import SceneError

__all__ = ["data_dir", "data_path", "scene_names", "resolve_scene", "scene_table"]

_PACKAGE = Path(__file__).resolve().parent.parent


def data_dir() -> Path:
    """The folder of the shipped scenes: ``hybridplan/data`` in a wheel, else ``data/`` of the checkout."""
    inside = _PACKAGE / "data"
    return inside if inside.is_dir() else _PACKAGE.parent / "data"


def data_path(name: str = "") -> Path:
    """Path of a shipped file (``"patrol-100x50.yaml"``, ``"maps/warehouse.yaml"``)."""
    return data_dir() / name


def scene_names() -> list[str]:
    """The shipped scenes, by the name ``resolve_scene`` takes (file name without ``.yaml``)."""
    return sorted(p.stem for p in data_dir().glob("*.yaml"))


def resolve_scene(name_or_path) -> Path:
    """A scene file: the path itself when it exists or has a suffix, else the shipped scene of that name.

    Raises
    ------
    SceneError
        A bare name that is neither a file nor a shipped scene (the message lists the shipped ones).
    """
    path = Path(name_or_path)
    if path.exists() or path.suffix or len(path.parts) > 1:
        return path
    packaged = data_path(f"{path.name}.yaml")
    if packaged.is_file():
        return packaged
    raise SceneError(f"{name_or_path}: no such file, and no shipped scene of that name "
                     f"(shipped: {', '.join(scene_names())}; see hybridplan scenes)")


def scene_table() -> list[dict]:
    """One row per shipped scene: name, size in metres, resolution, robot, and its description line."""
    from .scene import load_scene

    rows = []
    for name in scene_names():
        path = data_path(f"{name}.yaml")
        scene = load_scene(path)
        text = path.read_text(encoding="utf-8")
        raw = yaml.safe_load(text) or {}
        # the description key, else the file's first comment line up to its first sentence's end
        comments = [line.lstrip("# ") for line in text.splitlines() if line.startswith("#")]
        about = str(raw.get("description") or (comments[0].split(".  ")[0] if comments else ""))
        x0, x1, y0, y1 = scene.grid.extent
        rows.append({"name": name, "size (m)": f"{x1 - x0:g} x {y1 - y0:g}",
                     "resolution (m)": scene.grid.resolution, "robot radius (m)": scene.robot_radius,
                     "description": " ".join(about.split())})
    return rows
