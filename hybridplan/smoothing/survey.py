"""Comparing smoothers: several variants over one path or many queries, as tables."""

from __future__ import annotations

import pandas as pd

from ..exceptions import ParameterError
from ..paths import polyline_length
from .curves import polyline, waypoints
from .report import SmoothResult, smooth
from ..text import excerpt

__all__ = ["smooth_variants", "smoothing_survey", "report_table", "summarise_survey", "REPORT_COLUMNS"]


def smooth_variants(points, variants: dict, **report_kw) -> dict[str, SmoothResult]:
    """Several smoothers on the same path: name -> :class:`SmoothResult`.

    Each variant is a mapping with ``method``, optionally ``control``
    (``"waypoints"``, the default, or ``"turning"``: only the ends and the
    corners of :func:`polyline` are given to the smoother) and the
    smoother's parameters (the corners trace the same line as the path, so
    the deviation is measured from the same path either way).  ``report_kw``
    go to :func:`smooth` (``collision_grid``, ``clearance_fn``, ``turn_deg``,
    ``samples``).  Paper 000 (Figs. 13-16) compares such variants on one path.
    """
    path = waypoints(points)
    corners = polyline(path)
    out = {}
    for name, spec in variants.items():
        spec = dict(spec)
        method = spec.pop("method")
        control = spec.pop("control", "waypoints")
        if control not in ("waypoints", "turning"):
            raise ParameterError(f"variant {name!r}: control must be 'waypoints' or 'turning', got {excerpt(control)}")
        r = smooth(corners if control == "turning" else path, method, **report_kw, **spec)
        r.params = {"control": control, **spec}
        out[name] = r
    return out


def smoothing_survey(paths, variants: dict, **report_kw) -> pd.DataFrame:
    """:func:`smooth_variants` on many paths: one row per path and variant.

    Parameters
    ----------
    paths : iterable of (N, 2) arrays
        Planned paths (world points), e.g. A* on random start/goal pairs.
    variants : dict
        As for :func:`smooth_variants`.
    **report_kw
        Passed on (``collision_grid``, ``clearance_fn``, ``turn_deg``).

    Returns
    -------
    DataFrame
        ``query``, ``variant``, ``path_length`` (m), ``path_turning_points``
        and every :func:`curve_report` field except ``first_collision``.
    """
    rows = []
    for q, points in enumerate(paths):
        path = waypoints(points)
        corners = len(polyline(path)) - 2
        for name, r in smooth_variants(path, variants, **report_kw).items():
            rep = {k: v for k, v in r.report.items() if k != "first_collision"}
            rows.append({"query": q, "variant": name, "path_length": polyline_length(path),
                         "path_turning_points": corners, **rep})
    return pd.DataFrame(rows)


#: Report fields and the column names :func:`report_table` gives them.
REPORT_COLUMNS = {"length": "length (m)", "max_curvature": "max curvature (1/m)",
                  "mean_curvature": "mean curvature (1/m)", "turning_points": "turning points",
                  "max_deviation": "max deviation (m)", "max_miss": "max miss (m)", "end_error": "end error (m)",
                  "min_clearance": "min clearance (m)", "collides": "collides", "first_collision": "first collision"}


def report_table(results: dict, digits: int = 3, columns=None) -> pd.DataFrame:
    """The reports of named :class:`SmoothResult` as a rounded table, one row per curve.

    ``columns`` picks report fields (default :data:`REPORT_COLUMNS`); the
    first collision is printed as a rounded ``(x, y)``.
    """
    keys = list(REPORT_COLUMNS) if columns is None else list(columns)
    rows = []
    for name, r in results.items():
        row = {"curve": name}
        for k in keys:
            v = r.report[k]
            if k == "first_collision":
                v = "-" if v is None else f"({v[0]:.{min(digits, 2)}f}, {v[1]:.{min(digits, 2)}f})"
            elif isinstance(v, float):
                v = round(v, digits)
            row[REPORT_COLUMNS.get(k, k)] = v
        rows.append(row)
    return pd.DataFrame(rows)


def summarise_survey(table: pd.DataFrame, robot_radius: float) -> pd.DataFrame:
    """Per variant of a :func:`smoothing_survey`: how many curves collide, and how they compare with the path.

    Columns: ``queries``; ``enters dilated map``; ``robot overlaps obstacle``
    (clearance below ``robot_radius``); ``centre inside obstacle``
    (clearance 0); ``shorter than path``; and the medians of the largest
    deviation, the largest and the mean curvature and the turning points.
    """
    t = table.assign(overlap=table["min_clearance"] < robot_radius, inside=table["min_clearance"] <= 0.0,
                     shorter=table["length"] < table["path_length"] - 1e-9)
    g = t.groupby("variant", sort=False)
    return pd.DataFrame({
        "queries": g.size(),
        "enters dilated map": g["collides"].sum(),
        "robot overlaps obstacle": g["overlap"].sum(),
        "centre inside obstacle": g["inside"].sum(),
        "shorter than path": g["shorter"].sum(),
        "median max deviation (m)": g["max_deviation"].median(),
        "median max curvature (1/m)": g["max_curvature"].median(),
        "median mean curvature (1/m)": g["mean_curvature"].median(),
        "median turning points": g["turning_points"].median(),
    }).reset_index()
