"""The run of the evaluation: :func:`run_reproduce` and its stages, in the order they run.

The controller is designed (or loaded and validated) first, with the baselines derived from it;
then every scenario runs as one stage (stepped sine, box vertices, random input, perturbed plant,
input-level sweep, ISO 7096 classes, stroke safety, shock, delay sweep), each returning its part
of ``results.json``; last the headline figures, the figures, ``report.md`` and ``results.json``
are written to the output folder. A :class:`_Context` carries the plants, designs, limits, cases
and progress tick the stages share.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np

from activeseat import __version__, _core, excitation, metrics, stroke_report, synthesis
from activeseat.experiments import (
    DEFAULT_ACCELERATION_M_PER_S2,
    DEFAULT_MAX_DISPLACEMENT_M,
    stepped_sine_transmissibility,
)
from activeseat.params import PlantParams, load_params, passive_damper_baseline
from activeseat.reproduce.controllers import (
    _adaptive,
    _skyhook,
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
from activeseat.reproduce.reporting import headline, report
from activeseat.reproduce.runs import (
    _curve_json,
    _shock_run,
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
    SHOCK_PEAK_M_PER_S2,
    SHOCK_PULSE_S,
    SKYHOOK,
    Case,
    ReproduceSettings,
)
from activeseat.sim import SimulationOptions
from activeseat.stroke_study import StrokeCase, run_stroke_study


def run_reproduce(
    out_dir: str | Path = "out",
    *,
    controller: str | Path | None = None,
    params: str | Path = "paper_nominal",
    quick: bool = False,
    progress: bool = True,
    settings: ReproduceSettings | None = None,
) -> dict:
    """Run the paper's evaluation and the extra scenarios, and write the report.

    Parameters
    ----------
    out_dir : str or Path, optional
        Where ``report.md``, ``results.json``, the figures and ``controller.toml`` go.
    controller : str or Path, optional
        A controller file to evaluate (default: the shipped design for ``params``).
    params : str or Path, optional
        The nominal plant (a shipped name or a params TOML path).
    quick : bool, optional
        Shorter records and fewer points (``ReproduceSettings.quick()``), about 1 min.
    progress : bool, optional
        Show a progress bar (``tqdm.auto``).
    settings : ReproduceSettings, optional
        Every length, level and grid of the run (overrides ``quick``).

    Returns
    -------
    dict
        The content of ``results.json`` (``headline`` first in the report).
    """
    t_start = time.perf_counter()
    settings = settings or (ReproduceSettings.quick() if quick else ReproduceSettings())
    out = Path(out_dir)
    nominal = load_params(params)
    n_tasks = 9 + len(settings.random_levels_m_per_s2) + len(settings.delays_s)
    bar = _progress_bar(n_tasks, progress)

    def tick(stage: str = "") -> None:
        if bar is not None:
            bar.set_postfix_str(stage)
            bar.update(1)

    try:
        designs = _design(controller, params, nominal, settings, out, tick)
        ctx = _Context(
            settings=settings,
            nominal=nominal,
            perturbed=load_params("paper_perturbed"),
            seat_plant=load_params("passive_seat"),
            designs=designs,
            tick=tick,
        )
        scen1, curves = _stepped_sine(ctx)
        vertex_curves, worst = _vertices(ctx, scen1, curves)
        scen2, runs, rnd = _random_input(ctx)
        robustness, pert_curves = _robustness(ctx, rnd, curves)
        level_rows = _input_levels(ctx)
        em, em_runs = _iso7096(ctx)
        stroke, study = _stroke_safety(ctx, curves)
        shock, shock_runs = _shock(ctx)
        delays = delay_sweep(
            designs.f, nominal, settings, curves[SEAT], designs.limits, lambda: tick("delay")
        )
        results = {
            "version": __version__,
            "quick": quick,
            "controller": _controller_json(designs.f, designs.source, designs.fixed),
            "limits": designs.limits,
            "scenario1_stepped_sine": scen1,
            "scenario2_random": scen2,
            "robustness_perturbed": robustness,
            "input_level_sweep": {"rows": level_rows},
            "iso7096": em,
            "shock": {
                "excitation": shock.name,
                "runs": {k: v[1] for k, v in shock_runs.items()},
            },
            "delay_sweep": delays,
            "stroke_safety": stroke,
            "timing_s": {"design": designs.t_design},
        }
        results["headline"] = headline(results)
        data = FigureData(
            results, curves, vertex_curves, worst, runs, pert_curves, shock_runs, em_runs
        )
        figures = plots(out, data)
        figures.append(stroke_report.pareto_figure(study, out))
        tick("figures")
    finally:
        if bar is not None:
            bar.close()
    results["figures"] = figures
    results["timing_s"]["total"] = time.perf_counter() - t_start
    (out / "results.json").write_text(json.dumps(results, indent=2, allow_nan=False))
    (out / "report.md").write_text(report(results))
    return results


# ---- the controllers and what the stages share -------------------------------------------------


@dataclass
class _Designs:
    """The evaluated controller file, its source and the baselines derived from it."""

    f: object  #: the evaluated ControllerFile
    source: str
    fixed: object  #: fixed-weight baseline (ρ ≡ 1)
    paper: object  #: the paper's constant-K law
    sched: object  #: the deformation-scheduled law K(σ)
    sky: object  #: skyhook DeformationFeedbackParams
    limits: dict
    t_design: float  #: wall time of the design stage [s]


@dataclass
class _Context:
    """What every stage reads: the settings, the three plants, the designs and the progress
    tick; ``active_cases`` and ``passive_cases`` are the cases of the nominal plant."""

    settings: ReproduceSettings
    nominal: PlantParams
    perturbed: PlantParams
    seat_plant: PlantParams
    designs: _Designs
    tick: Callable[..., None]

    def __post_init__(self) -> None:
        d, nominal = self.designs, self.nominal
        self.active_cases = [
            Case(ACTIVE, nominal, _adaptive(d.f.controller)),
            Case(FIXED, nominal, _adaptive(d.fixed.controller)),
            Case(SKYHOOK, nominal, _skyhook(d.sky)),
        ]
        self.passive_cases = [
            Case(DAMPER, passive_damper_baseline(nominal, DAMPER_N_S_PER_M)),
            Case(SEAT, self.seat_plant),
        ]

    @property
    def limits(self) -> dict:
        return self.designs.limits


def _design(controller, params, nominal, settings, out: Path, tick) -> _Designs:
    """The controller (validated before anything runs), copied to ``out/controller.toml``, and
    its baselines."""
    sample_time = SimulationOptions().sample_time_s
    t0 = time.perf_counter()
    if controller is not None:
        f = load_controller(controller, sample_time)
        source = str(controller)
    else:
        f = default_controller_file(nominal, certify_full_box=settings.certify_full_box)
        check_sample_time(f, sample_time)
        source = f"synthesised for {params}"
    out.mkdir(parents=True, exist_ok=True)
    _core.save_controller_file(f, str(out / "controller.toml"))
    fixed = fixed_weight_controller_file(f, nominal)
    paper = constant_k_controller_file(f, nominal)
    sched = scheduled_controller_file(f, nominal, certify_full_box=settings.certify_full_box)
    t_design = time.perf_counter() - t0
    tick("design")
    limits = {
        "F_max_N": f.design_spec.F_max_N,
        "x_max_m": f.design_spec.x_max_m,
        "u_max_V": f.controller.u_max_V,
    }
    sky = skyhook_params(f, nominal)
    return _Designs(f, source, fixed, paper, sched, sky, limits, t_design)


# ---- the scenarios ----------------------------------------------------------------------------


def _stepped_sine(ctx: _Context):
    """Scenario 1: stepped-sine transmissibility of every case, reduction against the baselines."""
    freqs = ctx.settings.frequencies_hz
    curves = {
        c.label: stepped_sine_transmissibility(
            c.plant, freqs, controller_factory=c.controller, label=c.label
        )
        for c in ctx.active_cases + ctx.passive_cases
    }
    ctx.tick("stepped sine")
    t_act, t_seat, t_damp = (curves[k].magnitude for k in (ACTIVE, SEAT, DAMPER))
    scen1 = {
        "acceleration_amplitude_m_per_s2": DEFAULT_ACCELERATION_M_PER_S2,
        "max_displacement_m": DEFAULT_MAX_DISPLACEMENT_M,
        "frequency_hz": freqs.tolist(),
        "curves": {k: _curve_json(c) for k, c in curves.items()},
        "reduction_vs_seat_percent": np.asarray(metrics.reduction_ratio(t_seat, t_act)).tolist(),
        "reduction_vs_damper_percent": np.asarray(metrics.reduction_ratio(t_damp, t_act)).tolist(),
        "band_vs_seat": band_reduction(freqs, t_seat, t_act),
        "band_vs_damper": band_reduction(freqs, t_damp, t_act),
    }
    return scen1, curves


def _vertices(ctx: _Context, scen1: dict, curves: dict):
    """The active seat at every vertex of the (m_d, k_s, c_s) box; adds ``vertices`` and
    ``worst_vertex`` to ``scen1`` and returns the vertex curves and the worst one."""
    f, nominal, freqs = ctx.designs.f, ctx.nominal, ctx.settings.frequencies_hz
    box = _core.full_box(f.design_spec, nominal)
    vertex_curves = []
    for p in vertex_plants(nominal, box):
        c = stepped_sine_transmissibility(
            p, freqs, controller_factory=_adaptive(f.controller), label=p.name
        )
        vertex_curves.append(c)
    ctx.tick("vertices")
    band = (freqs >= BAND_HZ[0] - 1e-9) & (freqs <= BAND_HZ[1] + 1e-9)
    worst = max(vertex_curves, key=lambda c: float(np.max(c.magnitude[band])))
    worst_peak = max(vertex_curves, key=lambda c: c.peak()[0])
    scen1["vertices"] = {
        c.label: {
            **_curve_json(c),
            "band_max": float(np.max(c.magnitude[band])),
            "stable": bool(np.all(np.isfinite(c.magnitude))),
        }
        for c in vertex_curves
    }
    scen1["worst_vertex"] = {
        "by_band_transmissibility": worst.label,
        "band_vs_seat": band_reduction(freqs, curves[SEAT].magnitude, worst.magnitude),
        "by_peak": worst_peak.label,
        "peak": worst_peak.peak()[0],
        "peak_frequency_hz": worst_peak.peak()[1],
    }
    return vertex_curves, worst


def _random_input(ctx: _Context):
    """Scenario 2: band-limited random (math.md §5: 1.5 m/s² r.m.s., 0.5–10 Hz, flat)."""
    dur = ctx.settings.random_duration_s
    rnd = excitation.band_limited_random(
        DEFAULT_ACCELERATION_M_PER_S2, 0.5, 10.0, duration_s=dur, seed=ctx.settings.seed
    )
    runs = run_cases(
        ctx.active_cases + ctx.passive_cases,
        partial(random_run, exc=rnd, t_end_s=dur + REST_S, limits=ctx.limits),
    )
    ctx.tick("random")
    scen2 = {
        "excitation": rnd.name,
        "rms_acceleration_m_per_s2": DEFAULT_ACCELERATION_M_PER_S2,
        "band_hz": [0.5, 10.0],
        "duration_s": dur,
        "rest_s": REST_S,
        "runs": {k: r.metrics for k, r in runs.items()},
    }
    return scen2, runs, rnd


def _robustness(ctx: _Context, rnd, curves: dict):
    """Robustness: the perturbed plant with the same controller (stepped sine and the random
    input ``rnd`` of scenario 2)."""
    freqs, dur, perturbed = (
        ctx.settings.frequencies_hz,
        ctx.settings.random_duration_s,
        ctx.perturbed,
    )
    pert_cases = [
        Case(ACTIVE, perturbed, _adaptive(ctx.designs.f.controller)),
        Case(DAMPER, passive_damper_baseline(perturbed, DAMPER_N_S_PER_M)),
    ]
    pert_curves = {
        c.label: stepped_sine_transmissibility(
            c.plant, freqs, controller_factory=c.controller, label=c.label
        )
        for c in pert_cases
    }
    pert_runs = run_cases(
        pert_cases, partial(random_run, exc=rnd, t_end_s=dur + REST_S, limits=ctx.limits)
    )
    ctx.tick("perturbed")
    robustness = {
        "plant": perturbed.name,
        "curves": {k: _curve_json(c) for k, c in pert_curves.items()},
        "band_vs_seat": band_reduction(
            freqs, curves[SEAT].magnitude, pert_curves[ACTIVE].magnitude
        ),
        "band_vs_damper": band_reduction(
            freqs, pert_curves[DAMPER].magnitude, pert_curves[ACTIVE].magnitude
        ),
        "random": {k: r.metrics for k, r in pert_runs.items()},
    }
    return robustness, pert_curves


def _input_levels(ctx: _Context) -> list[dict]:
    """Beyond the paper 1: input-level sweep, adaptive against fixed weight."""
    settings, dur = ctx.settings, ctx.settings.random_duration_s
    level_rows = []
    for level in settings.random_levels_m_per_s2:
        exc = excitation.band_limited_random(level, 0.5, 10.0, duration_s=dur, seed=settings.seed)
        cases = ctx.active_cases[:2] + [ctx.passive_cases[1]]
        lv = run_cases(cases, partial(random_run, exc=exc, t_end_s=dur + REST_S, limits=ctx.limits))
        level_rows.append(
            {"rms_acceleration_m_per_s2": level} | {k: r.metrics for k, r in lv.items()}
        )
        ctx.tick(f"level {level:g}")
    return level_rows


def _iso7096(ctx: _Context) -> tuple[dict, dict]:
    """Beyond the paper 2: ISO 7096 EM classes. Returns the results and the runs of the first
    class (for the PSD figure)."""
    settings = ctx.settings
    em, first = {}, {}
    for cls in settings.em_classes:
        exc = excitation.iso7096(cls, duration_s=settings.em_duration_s, seed=settings.seed)
        t_end = exc.duration_s + REST_S
        em_runs = run_cases(
            ctx.active_cases + ctx.passive_cases,
            partial(random_run, exc=exc, t_end_s=t_end, limits=ctx.limits),
        )
        em[cls] = {
            "excitation": exc.name,
            "runs": {k: r.metrics for k, r in em_runs.items()},
        }
        if not first:
            first = {"class": cls, "runs": em_runs}
    ctx.tick("EM classes")
    return em, first


def _stroke_safety(ctx: _Context, curves: dict):
    """Stroke safety (issue 13): every design on random levels, EM classes and shocks. Returns
    the ``stroke_safety`` results and the stroke study (for its Pareto figure)."""
    nominal, d, freqs = ctx.nominal, ctx.designs, ctx.settings.frequencies_hz
    stroke_cases = [
        StrokeCase(SEAT, ctx.seat_plant),
        StrokeCase(DAMPER, passive_damper_baseline(nominal, DAMPER_N_S_PER_M)),
        StrokeCase(SKYHOOK, nominal, _skyhook(d.sky)),
        StrokeCase(FIXED, nominal, _adaptive(d.fixed.controller)),
        StrokeCase(FIXED_MIN, nominal, _adaptive(rho_min_config(d.paper.controller))),
        StrokeCase(CONSTANT_K, nominal, _adaptive(d.paper.controller)),
        StrokeCase(SCHEDULED, nominal, _adaptive(d.sched.controller)),
    ]
    t_stroke = time.perf_counter()
    study = run_stroke_study(stroke_cases, ctx.settings.stroke)
    stroke_curves = {
        label: stepped_sine_transmissibility(
            nominal, freqs, controller_factory=_adaptive(c.controller), label=label
        )
        for label, c in ((CONSTANT_K, d.paper), (SCHEDULED, d.sched))
    }
    stroke_rows = stroke_report.stroke_headline(
        study,
        new=SCHEDULED,
        seat=SEAT,
        constant_k=CONSTANT_K,
        fixed=FIXED,
        curves={**curves, **stroke_curves},
    )
    stroke = {
        **study.as_json(),
        "headline": stroke_rows,
        "noise": stroke_report.noise_table(study, study.designs),
        "constant_k_K": list(d.paper.controller.K),
        "scheduled_K": [list(k) for k in synthesis.law_gains(d.sched.controller)],
        "scheduled_certificate": d.sched.certificate.highest_level,
        "transmissibility": {
            k: {
                "fundamental": np.asarray(c.magnitude).tolist(),
                "rms_ratio": np.asarray(c.rms_ratio).tolist(),
            }
            for k, c in {**curves, **stroke_curves}.items()
        },
        "time_s": time.perf_counter() - t_stroke,
    }
    stroke["report_md"] = stroke_report.report_section(study, stroke_rows, stroke["noise"])
    ctx.tick("stroke safety")
    return stroke, study


def _shock(ctx: _Context):
    """Beyond the paper 3: half-sine shock on every case of the nominal plant."""
    shock = excitation.half_sine_shock(
        SHOCK_PEAK_M_PER_S2, pulse_duration_s=SHOCK_PULSE_S, duration_s=3.0
    )
    shock_runs = run_cases(
        ctx.active_cases + ctx.passive_cases, partial(_shock_run, shock=shock, limits=ctx.limits)
    )
    ctx.tick("shock")
    return shock, shock_runs


# ---- results ---------------------------------------------------------------------------------


def _controller_json(f, source: str, fixed) -> dict:
    c = f.certificate
    lv3 = c.level3
    return {
        "source": source,
        "K": list(f.controller.K),
        "fixed_weight_K": list(fixed.controller.K),
        "sample_time_s": f.controller.sample_time_s,
        "friction_compensation_V": f.controller.friction_compensation_V,
        "design_message": f.design.message,
        "gamma_min": f.design.gamma_min,
        "highest_certified_level": c.highest_level,
        "level1": _level_json(c.level1),
        "level2": _level_json(c.level2),
        "level3_passed": None if lv3 is None else lv3.status == "passed",
        "level3_message": None if lv3 is None else lv3.message,
    }


def _level_json(lv) -> dict | None:
    if lv is None:
        return None
    ok = lv.status == "feasible"
    return {"status": lv.status, "certified": ok, "gamma": lv.gamma if ok else None}


def _progress_bar(total: int, enabled: bool):
    if not enabled:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="activeseat reproduce", unit="stage", leave=False)
