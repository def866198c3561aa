"""Smoothing a planned path: polyline, Bezier, quasi-uniform B-spline and polynomial fitting.

* :mod:`.curves`: the fitted curves (:class:`~.curves.Curve`, a parametric
  ``p(u)`` that knows its derivatives) and the smoothers that make them;
* :mod:`.report`: :func:`~.report.smooth`, a curve with the report of what it
  does to the path (curvature, deviation, clearance, collision);
* :mod:`.survey`: several smoothers over one path or many queries, as tables.
"""

from .curves import (SMOOTHERS, Curve, bezier_curve, bspline_curve, chord_parameter, curvature, fit_curve,
                     least_squares_fit, normal_equations, polyline, polynomial_curve, waypoint_influence)
from .report import SmoothResult, curve_report, smooth
from .survey import REPORT_COLUMNS, report_table, smooth_variants, smoothing_survey, summarise_survey

__all__ = ["smooth", "SmoothResult", "curve_report", "fit_curve", "Curve", "polyline", "bezier_curve",
           "bspline_curve", "polynomial_curve", "normal_equations", "least_squares_fit", "chord_parameter",
           "curvature", "waypoint_influence", "smooth_variants", "smoothing_survey", "report_table",
           "summarise_survey", "SMOOTHERS", "REPORT_COLUMNS"]
