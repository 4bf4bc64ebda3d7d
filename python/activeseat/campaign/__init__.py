"""Robustness campaigns: declarative studies over plant, delay, excitation and controller axes.

A study (a TOML file or a dict, see :class:`Study`) names axes. Categorical axes (a list of
values: excitations, controllers, or explicit numbers) are crossed; continuous axes
(``{min, max}``) are sampled on a grid (``points`` per axis), by Latin hypercube or uniformly at
random, with a seed. Every run is one nonlinear simulation of the record and a rest, and runs are
batched (``batch_size`` per task) so that the scheduler sees few, long tasks. A batch runs in C++
(``_core.run_batch``, cpp/sim/batch_runner.hpp) with the GIL released, and the metrics are
streamed while each run simulates (no signal is stored); ``engine="python"`` of
:func:`run_batch` / :func:`simulate_run` is the reference path (``simulate`` and the metrics
module on the recorded signals), equal to round-off. Executors
share one interface: a local process pool (default), threads, Dask distributed or Ray (optional
extras ``activeseat[dask]``, ``activeseat[ray]``).

Results are a tidy pandas DataFrame, one row per run, written batch by batch as Parquet parts in
the output folder with the study and the versions in the file metadata; a study started again
on the same folder skips the runs already there (resume after interruption).

The package is split by concept: ``study`` (Study, validation, expansion into runs), ``axes`` (the
axis vocabulary: excitations, controllers and plants an axis value names), ``runs`` (one run and
a batch of runs), ``executors`` (serial, local pool, Dask, Ray), ``storage`` (Parquet parts,
metadata, resume, :func:`run_study`) and ``report`` (comfort fractions, distributions, summary).
Every public name is re-exported here: ``from activeseat import campaign; campaign.run_study``.
"""

from activeseat.campaign.axes import (
    CATEGORICAL_AXES,
    NUMERIC_AXES,
    make_controller,
    make_excitation,
)
from activeseat.campaign.executors import (
    DaskExecutor,
    Executor,
    LocalExecutor,
    RayExecutor,
    SerialExecutor,
    make_executor,
)
from activeseat.campaign.report import (
    comfort_fraction,
    plot_distributions,
    summarize,
    worst_cases,
    write_summary,
)
from activeseat.campaign.runs import ENGINES, REST_S, run_batch, simulate_run
from activeseat.campaign.storage import CampaignResult, CampaignResults, load_results, run_study
from activeseat.campaign.study import (
    DEFAULT_SUBSTEPS,
    EU_ACTION_VALUE_M_PER_S2,
    MAX_RUNS,
    SAMPLINGS,
    Study,
    StudyError,
    expand,
    load_study,
    validate_study,
)

__all__ = [
    "CATEGORICAL_AXES",
    "DEFAULT_SUBSTEPS",
    "ENGINES",
    "EU_ACTION_VALUE_M_PER_S2",
    "MAX_RUNS",
    "NUMERIC_AXES",
    "REST_S",
    "SAMPLINGS",
    "CampaignResult",
    "DaskExecutor",
    "Executor",
    "LocalExecutor",
    "RayExecutor",
    "SerialExecutor",
    "Study",
    "StudyError",
    "comfort_fraction",
    "expand",
    "load_results",
    "CampaignResults",
    "load_study",
    "make_controller",
    "make_excitation",
    "make_executor",
    "plot_distributions",
    "run_batch",
    "run_study",
    "simulate_run",
    "summarize",
    "validate_study",
    "worst_cases",
    "write_summary",
]
