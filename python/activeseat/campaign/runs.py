"""Runs: one study run set up, simulated and measured, and batches of runs.

:func:`run_batch` is the task an executor runs: with ``engine="cpp"`` (default) the whole batch
runs in C++ (``_core.run_batch``, cpp/sim/batch_runner.hpp) with the GIL released and the metrics
streamed while each run simulates (no signal is stored); ``engine="python"`` is the reference path
(``simulate`` and the metrics module on the recorded signals, through ``activeseat.reproduce``),
equal to round-off. Every row is a flat dict: the run's axis values and its metrics.
"""

from __future__ import annotations

import time

import numpy as np

from activeseat import _core
from activeseat.campaign.axes import _base_params, _u_max, make_controller, make_excitation
from activeseat.campaign.study import DEFAULT_SUBSTEPS
from activeseat.params import scaled_plant

#: Rest after the excitation over which the response must die out ("stable").
REST_S = 5.0

#: How a run is simulated and measured: "cpp" streams the metrics in the C++ batch runner
#: (cpp/sim/batch_runner.hpp, the default), "python" records every signal and measures with the
#: metrics module (the reference the C++ path is tested against).
ENGINES = ("cpp", "python")


def _setup(study: dict, run: dict):
    """The plant, excitation, controller factory, options and limits of ``run``."""
    from activeseat.sim import SimulationOptions

    base = _base_params(run.get("plant", study["plant"]))
    plant = scaled_plant(
        base,
        m_d_kg=run.get("m_d_kg"),
        k_s_N_per_m=run.get("k_s_N_per_m"),
        c_s_N_s_per_m=run.get("c_s_N_s_per_m"),
    )
    if "f_c_N" in run:
        plant.friction.f_c_N = run["f_c_N"]
    for axis, fieldname in (
        ("bw_alpha_N_per_m", "alpha_N_per_m"),
        ("bw_beta_per_m", "beta_per_m"),
        ("bw_gamma_per_m", "gamma_per_m"),
    ):
        if axis in run:
            setattr(plant.bouc_wen, fieldname, run[axis])
    seed = int(run.get("seed", study["seed"]))
    exc = make_excitation(run.get("excitation", "EM3"), study["duration_s"], seed)
    ctrl = make_controller(run.get("controller", "passive"), plant)
    opts = SimulationOptions()
    opts.substeps = int(study.get("substeps", DEFAULT_SUBSTEPS))
    if "delay_s" in run:
        opts.delay.tau_s = run["delay_s"]
    opts.sensor_noise = _core.SensorNoise(
        displacement_std_m=run.get("displacement_noise_m", 0.0),
        acceleration_std_m_per_s2=run.get("acceleration_noise_m_per_s2", 0.0),
        seed=seed,
    )
    limits = {
        "F_max_N": plant.actuator.F_max_N,
        "x_max_m": plant.end_stop.x_max_m,
        "u_max_V": _u_max(run.get("controller", "passive")),
    }
    return plant, exc, ctrl, opts, limits


def simulate_run(study: dict, run: dict, engine: str = "cpp") -> dict:
    """One run: build the plant, excitation and controller, simulate the record and rest, and
    measure. Returns a flat dict (the run's axis values and its metrics). ``engine`` is one of
    ENGINES; both give the same numbers to round-off (tests/python/test_campaign_batch.py)."""
    if engine == "cpp":
        return run_batch(study, [run], engine="cpp")[0]
    if engine != "python":
        raise ValueError(f"engine = '{engine}' (must be one of {', '.join(ENGINES)})")
    from activeseat.reproduce.runs import random_run
    from activeseat.reproduce.settings import Case

    plant, exc, ctrl, opts, limits = _setup(study, run)
    case = Case(run.get("controller", "passive"), plant, ctrl)
    t0 = time.perf_counter()
    r = random_run(case, exc, exc.duration_s + REST_S, limits, opts)
    m = r.metrics
    row = {**run, "ok": bool(m.get("ok", False)), "message": m.get("message", "")}
    if row["ok"]:
        res = r.result
        driven = res.time <= exc.duration_s
        contact = np.abs(res.end_stop_force[driven]) > 0
        row.update(
            a_w_platform_m_per_s2=m["a_w_platform_m_per_s2"],
            a_w_seat_m_per_s2=m["a_w_seat_m_per_s2"],
            seat=m["seat"],
            vdv_seat_m_per_s175=m["vdv_seat_m_per_s175"],
            a8_m_per_s2=m["a_w_seat_m_per_s2"],  # A(8) for an 8 h exposure at this a_w
            peak_force_N=m["max_abs_actuator_force_N"],
            rms_force_N=m["force_rms_N"],
            max_abs_x_m=m["max_abs_deformation_m"],
            end_stop_hits=int(np.count_nonzero(np.diff(contact.astype(int)) == 1) + contact[0]),
            end_stop_time_percent=m["end_stop_time_percent"],
            saturation_time_percent=m["saturation_time_percent"],
            stable=bool(m["settles"]),
        )
    row["wall_s"] = time.perf_counter() - t0
    return row


def _batch_run(study: dict, run: dict):
    from activeseat.reproduce.settings import SETTLE_RATIO

    plant, exc, ctrl, opts, limits = _setup(study, run)
    opts.t_end_s = exc.duration_s + REST_S
    return _core.BatchRun(
        plant=plant,
        excitation=exc,
        controller=ctrl() if ctrl is not None else None,
        options=opts,
        record_s=exc.duration_s,
        u_max_V=limits["u_max_V"],
        settle_window_s=2.0,
        settle_ratio=SETTLE_RATIO,
    )


def _row(run: dict, m) -> dict:
    ok = m.status == _core.SimulationStatus.ok
    row = {**run, "ok": ok, "message": "" if ok else f"{m.status.name}: {m.message}"}
    if ok:
        row.update(
            a_w_platform_m_per_s2=m.a_w_platform_m_per_s2,
            a_w_seat_m_per_s2=m.a_w_seat_m_per_s2,
            seat=m.seat,
            vdv_seat_m_per_s175=m.vdv_seat_m_per_s175,
            a8_m_per_s2=m.a_w_seat_m_per_s2,  # A(8) for an 8 h exposure at this a_w
            peak_force_N=m.max_abs_actuator_force_N,
            rms_force_N=m.force_rms_N,
            max_abs_x_m=m.max_abs_deformation_m,
            end_stop_hits=int(m.end_stop_hits),
            end_stop_time_percent=m.end_stop_time_percent,
            saturation_time_percent=m.saturation_time_percent,
            stable=bool(m.settles),
        )
    row["wall_s"] = m.wall_time_s
    return row


def run_batch(study: dict, runs: list[dict], engine: str = "cpp") -> list[dict]:
    """Simulate ``runs`` (one task of an executor). With ``engine="cpp"`` (default) the whole
    batch runs in C++ with the GIL released and the metrics streamed while each run simulates;
    ``"python"`` runs :func:`simulate_run` with the Python reference path one run at a time."""
    if engine == "python":
        return [simulate_run(study, r, engine="python") for r in runs]
    if engine != "cpp":
        raise ValueError(f"engine = '{engine}' (must be one of {', '.join(ENGINES)})")
    batch = [_batch_run(study, r) for r in runs]
    return [_row(r, m) for r, m in zip(runs, _core.run_batch(batch), strict=True)]
