"""`activeseat reproduce`: the paper's evaluation of one controller file, with figures and a report.

The controller is the default design synthesised for ``paper_nominal`` (``synthesis.synthesize``
with the isolation spec, written as a controller file), or a controller file given by the user.
It runs in the nonlinear 2-DOF plant (friction, Bouc–Wen, scissor, end stops, 30 Hz actuator
lag, 10 ms delay) through the same C++ ``AdaptiveWeightedController`` the rig daemon runs.

Scenarios (math.md §5 and §7, issue 4):

1. stepped-sine transmissibility 0.5–10 Hz against the 600 N·s/m damper and the conventional
   passive seat, with the reduction ratio R of eq. (47), and at every vertex of the (m_d, k_s,
   c_s) box of the design spec;
2. band-limited random input: time histories, deformation against ±x_max, force against ±F_max;
3. the perturbed plant (m_d = 52 kg, k_s = 5400 N/m, c_s = 554 N·s/m) with the same controller;
4. beyond the paper: an input-level sweep (adaptive against fixed weight ρ ≡ 1), ISO 7096 EM3
   and EM5 (Wk r.m.s., VDV, SEAT), a half-sine shock, and a delay sweep up to 12·τ̄ with the
   Theorem-1 certificate, the exact-delay spectral abscissa and the simulated reduction.

Every figure is measured by this package on the simulated signals; nothing is tuned to the
headline targets, which are checked and reported as met or not met.

The package is split by concept: ``settings`` (scenario constants, case labels, Case,
ReproduceSettings), ``controllers`` (the default design, user files, the baselines),
``runs`` (random, shock and delay-sweep runs and what is measured on them), ``pipeline``
(:func:`run_reproduce` and its stages), ``reporting`` (headline figures, report.md, the terminal
summary) and ``figures`` (the PNG figures from one :class:`FigureData`). Every public name is
re-exported here: ``from activeseat import reproduce; reproduce.run_reproduce``.
"""

from activeseat.reproduce.controllers import (
    RUNTIME_FIELDS,
    check_sample_time,
    constant_k_controller_file,
    default_controller_file,
    fixed_weight_controller_file,
    load_controller,
    rho_min_config,
    scheduled_controller_file,
    skyhook_params,
)
from activeseat.reproduce.figures import FigureData, plots
from activeseat.reproduce.pipeline import run_reproduce
from activeseat.reproduce.reporting import RUN_HEADER, headline, report, summary
from activeseat.reproduce.runs import (
    RandomRun,
    band_reduction,
    delay_sweep,
    random_run,
    run_cases,
    vertex_plants,
)
from activeseat.reproduce.settings import (
    ACTIVE,
    BAND_HZ,
    CONSTANT_K,
    DAMPER,
    DAMPER_N_S_PER_M,
    FIXED,
    FIXED_MIN,
    REST_S,
    SCHEDULED,
    SEAT,
    SETTLE_RATIO,
    SHOCK_PEAK_M_PER_S2,
    SHOCK_PULSE_S,
    SKYHOOK,
    SKYHOOK_N_S_PER_M,
    Case,
    ReproduceSettings,
)

__all__ = [
    "ACTIVE",
    "BAND_HZ",
    "CONSTANT_K",
    "DAMPER",
    "DAMPER_N_S_PER_M",
    "FIXED",
    "FIXED_MIN",
    "REST_S",
    "RUNTIME_FIELDS",
    "RUN_HEADER",
    "SCHEDULED",
    "SEAT",
    "SETTLE_RATIO",
    "SHOCK_PEAK_M_PER_S2",
    "SHOCK_PULSE_S",
    "SKYHOOK",
    "SKYHOOK_N_S_PER_M",
    "Case",
    "FigureData",
    "RandomRun",
    "ReproduceSettings",
    "band_reduction",
    "check_sample_time",
    "constant_k_controller_file",
    "default_controller_file",
    "delay_sweep",
    "fixed_weight_controller_file",
    "headline",
    "load_controller",
    "plots",
    "random_run",
    "report",
    "rho_min_config",
    "run_cases",
    "run_reproduce",
    "scheduled_controller_file",
    "skyhook_params",
    "summary",
    "vertex_plants",
]
