"""The measurements of the evaluation: simulated runs and what is measured on them.

The reduction ratio R over the band, a random-input run followed by rest (ride metrics, peaks
against the limits, end-stop contact, saturation, whether the response dies out), a half-sine
shock run, the nonlinear plants at the vertices of the parameter box, the delay sweep (Theorem-1
certificate, exact-delay rightmost root and simulated reduction per delay) and
:func:`run_cases`, which runs a list of cases on a thread pool.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from activeseat import _core, excitation, metrics, synthesis
from activeseat.experiments import (
    TransmissibilityCurve,
    ride_metrics,
    stepped_sine_transmissibility,
)
from activeseat.params import PlantParams, scaled_plant
from activeseat.reproduce.controllers import _adaptive
from activeseat.reproduce.settings import (
    ACTIVE,
    BAND_HZ,
    REST_S,
    SETTLE_RATIO,
    Case,
    ReproduceSettings,
)
from activeseat.sim import SimulationOptions, simulate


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
