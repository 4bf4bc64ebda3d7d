"""The controllers of the evaluation: the default design, user files and the baselines.

The shipped default design synthesised for a plant, a user's controller file (validated, its
sample time checked against the simulator's) and the designs it is compared with, each derived
from the evaluated file with its runtime fields: the paper's constant-K law, the deformation-
scheduled law K(σ), the fixed-weight law (ρ ≡ 1, or ρ frozen at its minimum) and the skyhook
baseline; plus the factories of fresh runtime controllers the simulations take.
"""

from __future__ import annotations

import copy
from pathlib import Path

from activeseat import _core, synthesis
from activeseat.params import PlantParams, load_params
from activeseat.reproduce.settings import SKYHOOK_N_S_PER_M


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
