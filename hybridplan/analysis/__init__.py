"""Running many plans and tabulating them: the experiment runner and its front ends.

:func:`~.runner.run_experiment` is the one engine (planners x parameters x
scenes x queries x seeds, serial or on Dask, in memory or in a resumable
journal); :func:`~.compare.compare` and :func:`~.sweep.sweep` are its front
ends, :func:`~.sweep.notebook_sweep` runs notebooks on the same back ends;
:func:`~.statistics.success_rate` gives a share of runs with its interval, :func:`~.statistics.grid_count`
a designed grid's count, and :func:`~.statistics.mcnemar`, :func:`~.statistics.cochran_q` and
:func:`~.statistics.sign_test` compare variants run on the same instances.
"""

from .comparison import compare, summarise
from .runner import ROW_COLUMNS, parameter_grid, run_experiment
from .statistics import GridCount, PairedTest, SuccessRate, cochran_q, grid_count, mcnemar, sign_test, success_rate
from .sweeps import notebook_sweep, sweep

__all__ = ["run_experiment", "compare", "summarise", "sweep", "notebook_sweep", "parameter_grid", "ROW_COLUMNS",
           "success_rate", "SuccessRate", "grid_count", "GridCount", "mcnemar", "cochran_q", "sign_test", "PairedTest"]
