"""Reproducing the papers: verdict records, the report, the notebook runner, and paper-specific worlds.

* :mod:`.report`: :func:`~.report.report_target` (a verdict record, with its
  sensitivity over :class:`~.sensitivity.Setting` alternatives),
  :func:`~.report.record_numbers`, and ``figures/REPRODUCTION.md``;
* :mod:`.seeds`: :func:`~.seeds.derive_seeds`, a notebook's random streams from its one ``seed``;
* :mod:`.freeze` and :mod:`.confirm`: the criteria's frozen hashes, and the confirmatory pass;
* :mod:`.reproduce`: execute every notebook and gather the verdicts;
* :mod:`.paper003`: paper 003's 2 m world and its length studies, with the
  exact continuous optimum from :mod:`.exact_length`;
* :mod:`.scenarios`: the D* Lite obstacle-ahead replanning scenario.
"""

from .report import record_numbers, report_target
from .seeds import derive_seeds
from .sensitivity import Setting

__all__ = ["report_target", "record_numbers", "Setting", "derive_seeds"]
