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

Every figure is measured by this module on the simulated signals; nothing is tuned to the
headline targets, which are checked and reported as met or not met.
"""

from __future__ import annotations

import copy
import json
import os
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path

import numpy as np

from activeseat import __version__, _core, excitation, metrics, stroke_report, synthesis
from activeseat.experiments import (
    DEFAULT_ACCELERATION_M_PER_S2,
    DEFAULT_MAX_DISPLACEMENT_M,
    TransmissibilityCurve,
    ride_metrics,
    stepped_sine_transmissibility,
)
from activeseat.params import PlantParams, load_params, passive_damper_baseline, scaled_plant
from activeseat.sim import SimulationOptions, simulate
from activeseat.stroke_study import StrokeCase, StrokeSettings, run_stroke_study

#: The reduction band of the paper's headline figure [Hz] (math.md §7).
BAND_HZ = (2.5, 3.0)
#: Passive damper of the paper's simulation baseline [N·s/m] (math.md §5).
DAMPER_N_S_PER_M = 600.0
#: Skyhook baseline: damping to the inertial frame [N·s/m], the same strength as the isolation
#: design's target gain (DesignOptions.skyhook_N_s_per_m).
SKYHOOK_N_S_PER_M = 1500.0
#: Half-sine shock of the "beyond the paper" scenario: 1 g peak over 0.1 s (a 5 Hz half-wave,
#: a wheel over a kerb or pothole). [A]
SHOCK_PEAK_M_PER_S2 = 9.81
SHOCK_PULSE_S = 0.1
#: Rest appended after every random record, over which the response must die out (stability).
REST_S = 5.0
#: "Settles": the seat acceleration r.m.s. over the last 2 s of rest is at most this fraction of
#: its r.m.s. under excitation. [A] 10 %: noise-free stable runs here reach 0.01–0.1 %, runs with
#: sensor noise 1.5–5 %.
SETTLE_RATIO = 0.1

ACTIVE = "active (shipped default)"
SCHEDULED = "scheduled K(σ) (issue 13)"
CONSTANT_K = "paper's constant-K adaptive"
FIXED = "fixed weight (ρ ≡ 1)"
FIXED_MIN = "fixed weight (ρ ≡ ρ_min)"
SKYHOOK = f"skyhook {SKYHOOK_N_S_PER_M:g} N·s/m"
DAMPER = f"{DAMPER_N_S_PER_M:g} N·s/m damper"
SEAT = "conventional passive seat"


@dataclass
class Case:
    """One simulated configuration: a plant and a factory of fresh controllers (None: passive)."""

    label: str
    plant: PlantParams
    controller: Callable[[], object] | None = None


@dataclass
class ReproduceSettings:
    """Sizes of the run. ``quick()`` is the short run of the tests (same scenarios, coarser)."""

    frequencies_hz: np.ndarray = field(
        default_factory=lambda: np.unique(np.r_[np.geomspace(0.5, 10.0, 25), 2.5, 2.75, 3.0])
    )
    random_duration_s: float = 60.0
    random_levels_m_per_s2: tuple[float, ...] = (0.5, 0.75, 1.0, 1.25, 1.5, 1.75)
    em_classes: tuple[str, ...] = ("EM3", "EM5")
    em_duration_s: float = 60.0
    delays_s: tuple[float, ...] = (0.0, 0.005, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.08, 0.1, 0.12)
    delay_frequencies_hz: tuple[float, ...] = (2.5, 2.75, 3.0)
    certify_full_box: bool = True
    seed: int = 1
    stroke: StrokeSettings = field(default_factory=StrokeSettings)

    @classmethod
    def quick(cls) -> ReproduceSettings:
        return cls(
            frequencies_hz=np.array([0.5, 1.0, 1.5, 2.0, 2.5, 2.75, 3.0, 4.0, 6.0, 10.0]),
            random_duration_s=20.0,
            random_levels_m_per_s2=(0.75, 1.5),
            em_duration_s=20.0,
            delays_s=(0.0, 0.01, 0.04, 0.06, 0.1),
            delay_frequencies_hz=(2.75,),
            certify_full_box=False,
            stroke=StrokeSettings.quick(),
        )


# ---- controllers ---------------------------------------------------------------------------


def default_controller_file(params="paper_nominal", *, certify_full_box=True, mode="isolation"):
    """Synthesise the shipped default design for ``params`` and return its ``ControllerFile``
    (isolation spec; ``mode`` "isolation", the paper's constant-K law, or "scheduled", the
    deformation-scheduled law K(σ) of issue 13; levels 1–2, level-3 checks over the full box, the
    plant's f_c as friction feed-forward): what ``tools/make_default_controller.py`` writes to
    ``data/controllers/default.toml`` (isolation) and ``scheduled.toml`` (scheduled).

    The default stays the constant-K law: the scheduled law keeps the stroke better but, with
    the one Lyapunov matrix of its certificate, gives up comfort (R(2.5–3 Hz) ≈ 47 % against
    80–82 %; see the stroke-safety section of the report)."""
    plant = params if isinstance(params, PlantParams) else load_params(params)
    options = synthesis.DesignOptions(
        mode=getattr(synthesis.DesignMode, mode), certify_full_box=certify_full_box
    )
    design = synthesis.synthesize(plant, None, options, posterior=True, progress=False)
    if not design.ok:
        raise RuntimeError(f"default design failed: {design.design.message}")
    name = params if isinstance(params, str) else plant.name
    return synthesis.controller_file(design, name, note="synthesised by activeseat reproduce")


def load_controller(path, sample_time_s: float):
    """Load and validate a controller file; its sample time must equal the simulator's.

    Raises ValueError naming the file and key (missing file, malformed TOML, invalid value,
    ``controller.sample_time_s`` different from ``sample_time_s``)."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"controller: file '{path}' does not exist")
    f = _core.load_controller_file(str(path))
    check_sample_time(f, sample_time_s, str(path))
    return f


def check_sample_time(f, sample_time_s: float, origin: str = "controller") -> None:
    ts = f.controller.sample_time_s
    if abs(ts - sample_time_s) > 1e-9 * sample_time_s:
        raise ValueError(
            f"{origin}: controller.sample_time_s = {ts:g} s differs from the simulator's sample "
            f"time {sample_time_s:g} s (re-export the controller for this rate)"
        )


#: The runtime fields a baseline design takes from the controller it is compared with (the
#: synthesis does not set them): friction feed-forward, rate filter, sensor and limits.
RUNTIME_FIELDS = (
    "friction_compensation_V",
    "friction_compensation_velocity_m_per_s",
    "rate_filter_hz",
    "acceleration_source",
    "slew_rate_V_per_s",
    "u_max_V",
)


def _copy_runtime_fields(src, dst) -> None:
    for name in RUNTIME_FIELDS:
        setattr(dst, name, getattr(src, name))


def _baseline_options(o, mode):
    """The design options of a baseline compared with a design made with options ``o``: the same
    γ tolerance, δ, second-pass ε and isolation target, design mode ``mode``, no full-box
    certification."""
    return synthesis.DesignOptions(
        mode=mode,
        gamma_rel_tol=o.gamma_rel_tol,
        delta=o.delta,
        second_pass_epsilon=o.second_pass_epsilon,
        skyhook_N_s_per_m=o.skyhook_N_s_per_m,
        damping_cancellation_N_s_per_m=o.damping_cancellation_N_s_per_m,
        certify_full_box=False,
    )


def constant_k_controller_file(f, params):
    """The paper's constant-K adaptive design for the comparison: ``f`` itself if its law is
    constant-K, otherwise the isolation mode of ``DesignController`` on ``f``'s spec (the same
    target at σ = 1, one gain), with ``f``'s runtime fields (feed-forward, limits)."""
    if f.controller.gain_schedule == _core.GainSchedule.constant:
        return f
    plant = params if isinstance(params, PlantParams) else load_params(params)
    options = _baseline_options(f.design.options, synthesis.DesignMode.isolation)
    design = _core.design_controller(plant, f.design_spec, options)
    if not design.ok:
        raise RuntimeError(f"constant-K design failed: {design.message}")
    paper = _core.make_controller_file(design, f.controller.sample_time_s, None)
    _copy_runtime_fields(f.controller, paper.controller)
    return paper


def scheduled_controller_file(f, params, *, certify_full_box=True):
    """The deformation-scheduled law K(σ) of issue 13 for the comparison: ``f`` itself if it is
    scheduled, otherwise the scheduled mode of the default design for ``params`` (levels 1–2 and
    the level-3 frozen-σ checks) with ``f``'s runtime fields (feed-forward, limits)."""
    if f.controller.gain_schedule != _core.GainSchedule.constant:
        return f
    sched = default_controller_file(params, certify_full_box=certify_full_box, mode="scheduled")
    _copy_runtime_fields(f.controller, sched.controller)
    return sched


def rho_min_config(paper_cfg):
    """The paper's constant-K law with ρ frozen at its minimum a_ρ: the deformation weight held
    in its "stroke" state all the time."""
    cfg = copy.deepcopy(paper_cfg)
    cfg.adaptive_rho = False
    cfg.fixed_rho = cfg.a_rho
    return cfg


def fixed_weight_controller_file(f, params):
    """The fixed-weight baseline (ρ ≡ 1) of the same synthesis as controller file ``f``: the
    design of ``DesignController`` on ``f``'s spec with a_ρ = 1 (and the same design options),
    run with ``adaptive_rho = false``, the same limits and the same friction feed-forward."""
    plant = params if isinstance(params, PlantParams) else load_params(params)
    spec = synthesis.fixed_weight_spec(f.design_spec)
    o = f.design.options
    # The ρ ≡ 1 baseline is a constant-K law: a scheduled design's baseline is its isolation mode
    # (the same target at σ = 1).
    scheduled = o.mode == synthesis.DesignMode.scheduled
    options = _baseline_options(o, synthesis.DesignMode.isolation if scheduled else o.mode)
    design = _core.design_controller(plant, spec, options)
    if not design.ok:
        raise RuntimeError(f"fixed-weight design failed: {design.message}")
    fixed = _core.make_controller_file(design, f.controller.sample_time_s, None)
    cfg = fixed.controller
    cfg.adaptive_rho = False
    cfg.fixed_rho = 1.0
    _copy_runtime_fields(f.controller, cfg)
    return fixed


def skyhook_params(f, plant: PlantParams):
    """The skyhook baseline: u = −(c_sky/k_u(h0))·v̂_s on the seat's absolute velocity estimate,
    with the same saturation and rate filter as controller file ``f``."""
    return _core.DeformationFeedbackParams(
        k_skyhook_V_s_per_m=-SKYHOOK_N_S_PER_M / synthesis.nominal_force_gain(plant),
        rate_filter_hz=f.controller.rate_filter_hz,
        u_max_V=f.controller.u_max_V,
    )


def _adaptive(cfg):
    return lambda: _core.AdaptiveWeightedController(cfg)


def _skyhook(p):
    return lambda: _core.DeformationFeedbackController(p)


def vertex_plants(plant: PlantParams, spec) -> list[PlantParams]:
    """The nonlinear plants at the 8 vertices of the (m_d, k_s, c_s) box of ``spec``
    (``params.scaled_plant``: k_s through the scissor spring, c_s through the Bouc–Wen c_h). k_u
    is not a free parameter of the nonlinear plant (it follows the scissor geometry, eq. 39)."""
    return [
        scaled_plant(
            plant,
            m_d_kg=m_d,
            k_s_N_per_m=k_s,
            c_s_N_s_per_m=c_s,
            name=f"vertex m_d={m_d:g} kg, k_s={k_s:g} N/m, c_s={c_s:g} N·s/m",
        )
        for m_d in (spec.m_d_kg.min, spec.m_d_kg.max)
        for k_s in (spec.k_s_N_per_m.min, spec.k_s_N_per_m.max)
        for c_s in (spec.c_s_N_s_per_m.min, spec.c_s_N_s_per_m.max)
    ]


# ---- measurements ----------------------------------------------------------------------------


def band_reduction(freqs, t_passive, t_active, band=BAND_HZ) -> dict:
    """R(f) of eq. (47) [%] at the measured frequencies inside ``band`` (inclusive)."""
    f = np.asarray(freqs)
    sel = (f >= band[0] - 1e-9) & (f <= band[1] + 1e-9)
    r = np.asarray(metrics.reduction_ratio(np.asarray(t_passive)[sel], np.asarray(t_active)[sel]))
    return {
        "band_hz": list(band),
        "frequency_hz": f[sel].tolist(),
        "reduction_percent": r.tolist(),
        "min_percent": float(r.min()),
        "max_percent": float(r.max()),
    }


def _curve_json(c: TransmissibilityCurve) -> dict:
    pk, fpk = c.peak()
    return {"magnitude": c.magnitude.tolist(), "peak": pk, "peak_frequency_hz": fpk}


@dataclass
class RandomRun:
    """One random-input run and what was measured on it."""

    result: object
    metrics: dict


def random_run(case: Case, exc, t_end_s: float, limits: dict, options=None) -> RandomRun:
    """Simulate ``case`` under ``exc`` followed by rest until ``t_end_s``; measure ride metrics,
    peaks against the limits, end-stop contact and whether the response dies out at rest."""
    opts = options if options is not None else SimulationOptions()
    ctrl = case.controller() if case.controller is not None else None
    res = simulate(case.plant, exc, ctrl, options=opts, t_end_s=t_end_s)
    if not res.ok:
        return RandomRun(res, {"ok": False, "message": f"{res.status.name}: {res.message}"})
    t = res.time
    driven = t <= exc.duration_s
    m = ride_metrics(_Slice(res, driven)).as_dict()
    fs = res.sample_rate_hz
    tail = t >= t_end_s - 2.0
    a_d = res.driver_acceleration
    x = res.deformation
    # Stable: after the input stops the motion dies down: the r.m.s. of the seat acceleration
    # over the last 2 s of rest is below SETTLE_RATIO of its value under excitation. Sensor noise
    # keeps a small noise-driven motion going (a few % for 0.2 mm / 0.2 m/s² of noise); an
    # unstable or limit-cycling loop stays at a large fraction of the driven level.
    a_drive = float(np.sqrt(np.mean(a_d[driven] ** 2)))
    a_tail = float(np.sqrt(np.mean(a_d[tail] ** 2)))
    m.update(
        ok=True,
        end_stop_time_percent=float(100.0 * np.mean(np.abs(res.end_stop_force[driven]) > 0.0)),
        max_abs_end_stop_force_N=float(np.max(np.abs(res.end_stop_force))),
        x_rms_m=float(np.sqrt(np.mean(x[driven] ** 2))),
        force_rms_N=float(np.sqrt(np.mean(res.actuator_force[driven] ** 2))),
        saturation_time_percent=_saturation_percent(res, limits, driven),
        tail_to_drive_rms_ratio=a_tail / a_drive if a_drive > 0 else 0.0,
        settles=bool(a_tail <= SETTLE_RATIO * a_drive),
        within_force_limit=bool(m["max_abs_actuator_force_N"] <= limits["F_max_N"] * (1 + 1e-9)),
        within_stroke_limit=bool(m["max_abs_deformation_m"] <= limits["x_max_m"]),
        sample_rate_hz=fs,
    )
    return RandomRun(res, m)


def _saturation_percent(res, limits, sel) -> float:
    u = np.abs(res.command[sel])
    return float(100.0 * np.mean(u >= limits["u_max_V"] * (1 - 1e-9)))


class _Slice:
    """A view of a SimulationResult restricted to a boolean mask of its samples."""

    def __init__(self, res, mask):
        self._res, self._mask = res, mask
        self.sample_rate_hz = res.sample_rate_hz

    def __getattr__(self, name):
        return getattr(self._res, name)[self._mask]

    @property
    def outputs(self):
        return {k: v[self._mask] for k, v in self._res.outputs.items()}


def run_cases(cases: list[Case], fn: Callable[[Case], object]) -> dict[str, object]:
    """``{case.label: fn(case)}``, run on a thread pool (the C++ simulator releases the GIL)."""
    workers = max(1, min(len(cases), os.cpu_count() or 1))
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return dict(zip([c.label for c in cases], pool.map(fn, cases), strict=True))


def delay_sweep(
    f, plant: PlantParams, settings: ReproduceSettings, curves_seat, limits: dict, tick
) -> dict:
    """For each delay τ: the Theorem-1 certificate of the law's gain (every gain vertex of a
    scheduled law) on the level-1 box with τ̄ = τ,
    the exact-delay rightmost root over every vertex of the full box, and, in the nonlinear
    plant with a constant delay τ, the reduction in the band (stepped sine) and a random run
    (1 m/s² r.m.s.) followed by rest, which tells whether the loop still settles."""
    Kv = synthesis.law_gains(f.controller)  # [K] or, scheduled, [K, K_stroke]
    base = f.design_spec
    rows = []
    cfg = f.controller
    for tau in settings.delays_s:
        spec = copy.deepcopy(base)
        spec.tau_bar_s = tau
        cert = _core.certify_gain(_core.rho_robust_box(spec, plant), list(Kv), True, 1e-2)
        # Exact delay, every gain vertex frozen (the scheduled law at σ = 1 and σ = 0).
        roots = [
            _core.delay_rightmost_root(
                np.asarray(v.system.A), np.asarray(v.system.B).reshape(4, 1) @ K.reshape(1, 4), tau
            ).real
            for v in _core.enumerate_vertices(_core.full_box(spec, plant))
            for K in Kv
        ]
        opts = SimulationOptions()
        opts.delay.tau_s = tau
        freqs = np.asarray(settings.delay_frequencies_hz)
        try:
            t_act = stepped_sine_transmissibility(
                plant, freqs, controller_factory=_adaptive(cfg), options=opts
            ).magnitude
        except RuntimeError:  # the simulation diverged: no steady state to measure
            t_act = np.full(freqs.shape, np.nan)
        t_seat = np.interp(freqs, curves_seat.frequency, curves_seat.magnitude)
        r = 100.0 * (t_seat - t_act) / t_seat
        dur = min(20.0, settings.random_duration_s)
        exc = excitation.band_limited_random(1.0, 0.5, 10.0, duration_s=dur, seed=settings.seed)
        run = random_run(Case(ACTIVE, plant, _adaptive(cfg)), exc, dur + REST_S, limits, opts)
        rows.append(
            {
                "tau_s": tau,
                "certified": bool(cert.certified),
                "certified_gamma": float(cert.gamma) if cert.certified else None,
                "max_real_root_per_s": float(max(roots)),
                "linear_stable_all_vertices": bool(max(roots) < 0.0),
                "frequency_hz": freqs.tolist(),
                "transmissibility": _finite_or_none(t_act),
                "reduction_vs_seat_percent": _finite_or_none(r),
                "random_1_m_per_s2": run.metrics,
            }
        )
        tick()
    return {"design_tau_bar_s": base.tau_bar_s, "rows": rows}


def _finite_or_none(values) -> list[float | None]:
    return [float(v) if np.isfinite(v) else None for v in np.asarray(values, dtype=float)]


# ---- the run ---------------------------------------------------------------------------------


def run_reproduce(
    out_dir: str | Path = "out",
    *,
    controller: str | Path | None = None,
    params: str | Path = "paper_nominal",
    quick: bool = False,
    progress: bool = True,
    settings: ReproduceSettings | None = None,
) -> dict:
    """Run the whole evaluation; write figures, ``report.md`` and ``results.json`` to ``out_dir``
    and return the results (the content of ``results.json``)."""
    from activeseat import reproduce_report

    t_start = time.perf_counter()
    settings = settings or (ReproduceSettings.quick() if quick else ReproduceSettings())
    out = Path(out_dir)
    sample_time = SimulationOptions().sample_time_s
    nominal = load_params(params)
    perturbed = load_params("paper_perturbed")
    seat_plant = load_params("passive_seat")

    n_tasks = 9 + len(settings.random_levels_m_per_s2) + len(settings.delays_s)
    bar = _progress_bar(n_tasks, progress)

    def tick(stage: str = "") -> None:
        if bar is not None:
            bar.set_postfix_str(stage)
            bar.update(1)

    try:
        # Controller (validated before anything runs).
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
        active_cases = [
            Case(ACTIVE, nominal, _adaptive(f.controller)),
            Case(FIXED, nominal, _adaptive(fixed.controller)),
            Case(SKYHOOK, nominal, _skyhook(sky)),
        ]
        passive_cases = [
            Case(DAMPER, passive_damper_baseline(nominal, DAMPER_N_S_PER_M)),
            Case(SEAT, seat_plant),
        ]

        # Scenario 1: stepped sine.
        freqs = settings.frequencies_hz
        curves = {
            c.label: stepped_sine_transmissibility(
                c.plant, freqs, controller_factory=c.controller, label=c.label
            )
            for c in active_cases + passive_cases
        }
        tick("stepped sine")
        t_act, t_seat, t_damp = (curves[k].magnitude for k in (ACTIVE, SEAT, DAMPER))
        scen1 = {
            "acceleration_amplitude_m_per_s2": DEFAULT_ACCELERATION_M_PER_S2,
            "max_displacement_m": DEFAULT_MAX_DISPLACEMENT_M,
            "frequency_hz": freqs.tolist(),
            "curves": {k: _curve_json(c) for k, c in curves.items()},
            "reduction_vs_seat_percent": np.asarray(
                metrics.reduction_ratio(t_seat, t_act)
            ).tolist(),
            "reduction_vs_damper_percent": np.asarray(
                metrics.reduction_ratio(t_damp, t_act)
            ).tolist(),
            "band_vs_seat": band_reduction(freqs, t_seat, t_act),
            "band_vs_damper": band_reduction(freqs, t_damp, t_act),
        }

        # Worst vertex of the (m_d, k_s, c_s) box for the active seat.
        box = _core.full_box(f.design_spec, nominal)
        vertex_curves = []
        for p in vertex_plants(nominal, box):
            c = stepped_sine_transmissibility(
                p, freqs, controller_factory=_adaptive(f.controller), label=p.name
            )
            vertex_curves.append(c)
        tick("vertices")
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
            "band_vs_seat": band_reduction(freqs, t_seat, worst.magnitude),
            "by_peak": worst_peak.label,
            "peak": worst_peak.peak()[0],
            "peak_frequency_hz": worst_peak.peak()[1],
        }

        # Scenario 2: band-limited random (math.md §5: 1.5 m/s² r.m.s., 0.5–10 Hz, flat).
        dur = settings.random_duration_s
        rnd = excitation.band_limited_random(
            DEFAULT_ACCELERATION_M_PER_S2, 0.5, 10.0, duration_s=dur, seed=settings.seed
        )
        scen2_cases = active_cases + passive_cases
        runs = run_cases(
            scen2_cases, partial(random_run, exc=rnd, t_end_s=dur + REST_S, limits=limits)
        )
        tick("random")
        scen2 = {
            "excitation": rnd.name,
            "rms_acceleration_m_per_s2": DEFAULT_ACCELERATION_M_PER_S2,
            "band_hz": [0.5, 10.0],
            "duration_s": dur,
            "rest_s": REST_S,
            "runs": {k: r.metrics for k, r in runs.items()},
        }

        # Robustness: the perturbed plant with the same controller.
        pert_cases = [
            Case(ACTIVE, perturbed, _adaptive(f.controller)),
            Case(DAMPER, passive_damper_baseline(perturbed, DAMPER_N_S_PER_M)),
        ]
        pert_curves = {
            c.label: stepped_sine_transmissibility(
                c.plant, freqs, controller_factory=c.controller, label=c.label
            )
            for c in pert_cases
        }
        pert_runs = run_cases(
            pert_cases, partial(random_run, exc=rnd, t_end_s=dur + REST_S, limits=limits)
        )
        tick("perturbed")
        robustness = {
            "plant": perturbed.name,
            "curves": {k: _curve_json(c) for k, c in pert_curves.items()},
            "band_vs_seat": band_reduction(freqs, t_seat, pert_curves[ACTIVE].magnitude),
            "band_vs_damper": band_reduction(
                freqs, pert_curves[DAMPER].magnitude, pert_curves[ACTIVE].magnitude
            ),
            "random": {k: r.metrics for k, r in pert_runs.items()},
        }

        # Beyond the paper 1: input-level sweep, adaptive against fixed weight.
        level_rows = []
        for level in settings.random_levels_m_per_s2:
            exc = excitation.band_limited_random(
                level, 0.5, 10.0, duration_s=dur, seed=settings.seed
            )
            cases = active_cases[:2] + [passive_cases[1]]
            lv = run_cases(cases, partial(random_run, exc=exc, t_end_s=dur + REST_S, limits=limits))
            level_rows.append(
                {"rms_acceleration_m_per_s2": level} | {k: r.metrics for k, r in lv.items()}
            )
            tick(f"level {level:g}")

        # Beyond the paper 2: ISO 7096 EM classes.
        em = {}
        em_cases = active_cases + passive_cases
        for cls in settings.em_classes:
            exc = excitation.iso7096(cls, duration_s=settings.em_duration_s, seed=settings.seed)
            t_end = exc.duration_s + REST_S
            em_runs = run_cases(
                em_cases, partial(random_run, exc=exc, t_end_s=t_end, limits=limits)
            )
            em[cls] = {
                "excitation": exc.name,
                "runs": {k: r.metrics for k, r in em_runs.items()},
            }
        tick("EM classes")

        # Stroke safety (issue 13): every design on random levels, EM classes and shocks.
        stroke_cases = [
            StrokeCase(SEAT, seat_plant),
            StrokeCase(DAMPER, passive_damper_baseline(nominal, DAMPER_N_S_PER_M)),
            StrokeCase(SKYHOOK, nominal, _skyhook(sky)),
            StrokeCase(FIXED, nominal, _adaptive(fixed.controller)),
            StrokeCase(FIXED_MIN, nominal, _adaptive(rho_min_config(paper.controller))),
            StrokeCase(CONSTANT_K, nominal, _adaptive(paper.controller)),
            StrokeCase(SCHEDULED, nominal, _adaptive(sched.controller)),
        ]
        t_stroke = time.perf_counter()
        study = run_stroke_study(stroke_cases, settings.stroke)
        stroke_curves = {
            label: stepped_sine_transmissibility(
                nominal, freqs, controller_factory=_adaptive(c.controller), label=label
            )
            for label, c in ((CONSTANT_K, paper), (SCHEDULED, sched))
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
            "constant_k_K": list(paper.controller.K),
            "scheduled_K": [list(k) for k in synthesis.law_gains(sched.controller)],
            "scheduled_certificate": sched.certificate.highest_level,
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
        tick("stroke safety")

        # Beyond the paper 3: half-sine shock.
        shock = excitation.half_sine_shock(
            SHOCK_PEAK_M_PER_S2, pulse_duration_s=SHOCK_PULSE_S, duration_s=3.0
        )
        shock_runs = run_cases(em_cases, partial(_shock_run, shock=shock, limits=limits))
        tick("shock")

        # Beyond the paper 4: delay sweep.
        delays = delay_sweep(f, nominal, settings, curves[SEAT], limits, lambda: tick("delay"))

        results = {
            "version": __version__,
            "quick": quick,
            "controller": _controller_json(f, source, fixed),
            "limits": limits,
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
            "timing_s": {"design": t_design},
        }
        results["headline"] = headline(results)
        figures = reproduce_report.plots(
            out, results, curves, vertex_curves, worst, runs, pert_curves, shock_runs
        )
        figures.append(stroke_report.pareto_figure(study, out))
        tick("figures")
    finally:
        if bar is not None:
            bar.close()
    results["figures"] = figures
    results["timing_s"]["total"] = time.perf_counter() - t_start
    (out / "results.json").write_text(json.dumps(results, indent=2, allow_nan=False))
    (out / "report.md").write_text(reproduce_report.report(results))
    return results


def _shock_run(case: Case, shock, limits):
    ctrl = case.controller() if case.controller is not None else None
    res = simulate(case.plant, shock, ctrl, t_end_s=shock.duration_s)
    if not res.ok:
        return res, {"ok": False, "message": f"{res.status.name}: {res.message}"}
    fs = res.sample_rate_hz
    return res, {
        "ok": True,
        "peak_platform_acceleration_m_per_s2": float(np.max(np.abs(res.platform_acceleration))),
        "peak_driver_acceleration_m_per_s2": float(np.max(np.abs(res.driver_acceleration))),
        "vdv_seat_m_per_s175": metrics.vdv(res.driver_acceleration, fs),
        "vdv_platform_m_per_s175": metrics.vdv(res.platform_acceleration, fs),
        "vdv_seat_over_platform": metrics.vdv(res.driver_acceleration, fs)
        / metrics.vdv(res.platform_acceleration, fs),
        "max_abs_deformation_m": float(np.max(np.abs(res.deformation))),
        "max_abs_actuator_force_N": float(np.max(np.abs(res.actuator_force))),
        "max_abs_end_stop_force_N": float(np.max(np.abs(res.end_stop_force))),
        "within_stroke_limit": bool(np.max(np.abs(res.deformation)) <= limits["x_max_m"]),
    }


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


def headline(results: dict) -> list[dict]:
    """The issue's headline figures: target, measured value and whether it is met."""
    s1 = results["scenario1_stepped_sine"]
    s2 = results["scenario2_random"]["runs"]
    rob = results["robustness_perturbed"]
    curves = s1["curves"]
    rows = []

    def add(name, target, value, met):
        rows.append({"name": name, "target": target, "value": value, "met": bool(met)})

    r_seat = s1["band_vs_seat"]["min_percent"]
    add("R(2.5–3 Hz) vs conventional seat", "≥ 75 %", f"{r_seat:.1f} % (min)", r_seat >= 75.0)
    r_damp = s1["band_vs_damper"]["min_percent"]
    add("R(2.5–3 Hz) vs 600 N·s/m damper", "clear reduction", f"{r_damp:.1f} % (min)", r_damp > 0)
    pa, pf = curves[ACTIVE]["peak"], curves[ACTIVE]["peak_frequency_hz"]
    ps, psf = curves[SEAT]["peak"], curves[SEAT]["peak_frequency_hz"]
    add(
        "peak T over 0.5–10 Hz, active ≤ conventional seat",
        "no new amplification",
        f"{pa:.3f} at {pf:.2f} Hz vs {ps:.3f} at {psf:.2f} Hz",
        pa <= ps,
    )
    wv = s1["worst_vertex"]
    add(
        "worst vertex of the box",
        "reported",
        f"peak T {wv['peak']:.3f} at {wv['peak_frequency_hz']:.2f} Hz; "
        f"R(band) vs seat {wv['band_vs_seat']['min_percent']:.1f} % "
        f"({wv['by_band_transmissibility']})",
        True,
    )
    lvl = results["controller"]["highest_certified_level"]
    lv3 = results["controller"]["level3_passed"]
    add(
        "certification level",
        "level 1 (+ level 3)",
        f"highest Theorem-1 level {lvl}; level 3 {'passed' if lv3 else 'not passed'}",
        lvl >= 1 and bool(lv3),
    )
    a = s2[ACTIVE]
    fmax, xmax = results["limits"]["F_max_N"], results["limits"]["x_max_m"]
    add(
        "scenario 2: peak |F_a| ≤ F_max",
        f"≤ {fmax:g} N",
        f"{a['max_abs_actuator_force_N']:.0f} N",
        a["within_force_limit"],
    )
    add(
        "scenario 2: peak |x| ≤ x_max",
        f"≤ {1e3 * xmax:g} mm",
        f"{1e3 * a['max_abs_deformation_m']:.1f} mm (end stop {a['end_stop_time_percent']:.2f} % "
        "of the time)",
        a["within_stroke_limit"],
    )
    pr = rob["band_vs_seat"]["min_percent"]
    st = rob["random"][ACTIVE].get("settles", False)
    add(
        "perturbed plant: stable and a reduction",
        "stable, R > 0",
        f"settles: {st}; R(band) vs seat {pr:.1f} %",
        st and pr > 0,
    )
    top = results["input_level_sweep"]["rows"][-1]
    ad, fx = top[ACTIVE], top[FIXED]
    add(
        "adaptive weight trades comfort for stroke at the largest input",
        "adaptive inside x_max where fixed weight hits the end stop",
        f"at {top['rms_acceleration_m_per_s2']:g} m/s²: peak |x| adaptive "
        f"{1e3 * ad['max_abs_deformation_m']:.1f} mm vs fixed "
        f"{1e3 * fx['max_abs_deformation_m']:.1f} mm; "
        f"peak |F_a| {ad['max_abs_actuator_force_N']:.0f} N vs "
        f"{fx['max_abs_actuator_force_N']:.0f} N; "
        f"SEAT {ad['seat']:.3f} vs {fx['seat']:.3f}",
        ad["within_stroke_limit"] and not fx["within_stroke_limit"],
    )
    rows += results.get("stroke_safety", {}).get("headline", [])
    return rows


def _progress_bar(total: int, enabled: bool):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc="activeseat reproduce", unit="stage", leave=False)
