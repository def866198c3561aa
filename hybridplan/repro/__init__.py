"""Reproducing the papers: verdict records, the report, the notebook runner, and paper-specific worlds.

* :mod:`.report`: :func:`~.report.report_target` (a verdict record),
  :func:`~.report.record_numbers`, and ``figures/REPRODUCTION.md``;
* :mod:`.reproduce`: execute every notebook and gather the verdicts;
* :mod:`.paper003`: paper 003's 2 m world and its length studies, with the
  exact continuous optimum from :mod:`.exact_length`;
* :mod:`.scenarios`: the D* Lite obstacle-ahead replanning scenario.
"""

from .report import record_numbers, report_target

__all__ = ["report_target", "record_numbers"]
