"""Identification from the shipped synthetic rig logs (activeseat.identify), by the Ceres NIST rule
on noisy data: every fitted parameter within 3 standard errors of the true value recorded in the
log, from the default start and from a far one. The noise-free 4-digit checks and the Jacobian
checks are in tests/cpp/test_ident.cpp.

The logs are regression data, not independent data: tools/make_rig_logs.py made them with the
library's own simulator (activeseat.simulate) plus sensor noise. A fit that recovers their truth
shows that the identification model agrees with that simulator, not with a rig. The independent
checks are test_rig_logs_model.py (a component log against the documented friction and Bouc–Wen
equations, and a plant log against the 1-DOF seat equation integrated by SciPy, both written out
there) and test_identify_inputs.py (identify.simulate against SciPy)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import activeseat
from activeseat import _core, identify, io
from activeseat import excitation as ex
from activeseat.params import load_params

LOGS = Path(__file__).resolve().parents[2] / "data" / "rig_logs"


@pytest.fixture(scope="module")
def component_logs():
    return io.load_log(LOGS / "component_sweep_1khz.h5"), io.load_log(
        LOGS / "component_sine_500hz.csv"
    )


@pytest.fixture(scope="module")
def plant_logs():
    return [
        io.load_log(LOGS / f"plant_sweep_{a}_1khz.h5") for a in ("small", "large")
    ], io.load_log(LOGS / "plant_random_500hz.csv")


@pytest.fixture(scope="module")
def plant_fit(plant_logs):
    fit, val = plant_logs
    truth = fit[0].metadata["true_values"]
    return identify.fit_plant(fit, validation=val, initial={"m_kg": truth["m_kg"]})


def _within_std_errors(result, truth, k=3.0):
    assert result.ok, result.message
    free = [n for n in result.free_names if n in truth]
    assert free
    for name in free:
        se = result.std_errors[name]
        assert np.isfinite(se) and se > 0, name
        assert abs(result.params[name] - truth[name]) <= k * se, (
            f"{name} = {result.params[name]} ± {se}, true {truth[name]}"
        )


FAR_COMPONENT = {
    "f_c_N": 100.0,
    "v_eps_m_per_s": 0.012,
    "c_h_N_s_per_m": 1200.0,
    "alpha_N_per_m": 1500.0,
    "beta_per_m": 600.0,
    "gamma_per_m": 150.0,
}


@pytest.mark.parametrize("start", ["default", "far"])
def test_component_fit_matches_truth_within_three_std_errors(component_logs, start):
    fit, val = component_logs
    kwargs = (
        {"initial": FAR_COMPONENT, "num_starts": 8, "progress": False} if start == "far" else {}
    )
    result = identify.fit_component(fit, validation=val, **kwargs)
    _within_std_errors(result, fit.metadata["true_values"])
    # σ̂ recovers the load cell's noise (1 N, plus 0.05 N quantisation).
    assert result.residual_std == pytest.approx(1.0, rel=0.1)
    # Validation on the other excitation (a 500 Hz sine log): at its noise floor.
    assert 0.0 < result.validation_nrmse < 0.01
    assert result.validation_r2 > 0.999
    corr = result.correlation
    assert corr.shape == (len(result.free_names),) * 2
    np.testing.assert_allclose(np.diag(corr), 1.0, atol=1e-12)
    assert "converged" in result.report()


def test_plant_fit_over_two_experiments_matches_truth_and_validates(plant_fit, plant_logs):
    fit, val = plant_logs
    _within_std_errors(plant_fit, fit[0].metadata["true_values"])
    assert plant_fit.residual_std == pytest.approx(5e-6, rel=0.1)  # the laser's noise
    assert np.isfinite(plant_fit.validation_nrmse) and plant_fit.validation_nrmse < 1e-3
    assert set(plant_fit.params) >= {"x0_m[0]", "x0_m[1]"}
    # The fitted model reproduces the held-out (platform-only, 500 Hz) record.
    sim = identify.simulate_plant(val, plant_fit)
    resid = sim["deformation"] - val.column("deformation")
    assert np.sqrt(np.mean(resid**2)) < 2 * 5e-6 + 1e-6


def test_plant_fit_from_a_far_start_with_multistart(plant_logs):
    fit, _ = plant_logs
    truth = fit[0].metadata["true_values"]
    far = {
        "m_kg": truth["m_kg"],
        "k_N_per_m": 12000.0,
        "c_N_s_per_m": 900.0,
        "f_c_N": 90.0,
        "alpha_N_per_m": 1500.0,
        "beta_per_m": 600.0,
        "gamma_per_m": 150.0,
        "k_u_N_per_V": 100.0,
    }
    short = [io.make_log(log.data.iloc[:3001], log.metadata) for log in fit]
    result = identify.fit_plant(short, initial=far, num_starts=10, substeps=1, progress=False)
    _within_std_errors(result, truth)


def test_written_back_params_simulate_like_the_rig(plant_fit, plant_logs, tmp_path):
    """The fit → params TOML → activeseat.simulate() reproduces the validation log."""
    _, val = plant_logs
    base = load_params("paper_nominal")
    base.actuator.lowpass_hz = 0.0  # the identified structure: no actuator low-pass
    path = identify.save_fit_params(plant_fit, tmp_path / "identified.toml", base=base)
    params = load_params(path)
    assert params.name == "identified"
    assert params.suspension.k_s_N_per_m == pytest.approx(plant_fit.params["k_N_per_m"])
    assert params.bouc_wen.gamma_per_m == pytest.approx(plant_fit.params["gamma_per_m"])
    assert params.driver_seat.m_d_kg + params.driver_seat.m_s_kg == pytest.approx(83.0)
    assert activeseat.SeatPlant(params).force_gain(0.0) == pytest.approx(
        plant_fit.params["k_u_N_per_V"], rel=1e-12
    )
    activeseat.linear_design_model(params)  # synthesis consumes it
    exc = ex.band_limited_random(1.2, 0.5, 8.0, duration_s=5.0, seed=5, taper_s=0.5)
    res = activeseat.simulate(params, exc, sample_time_s=0.002, t_end_s=5.0, delay_s=0.0)
    assert res.ok
    resid = res.deformation - val.column("deformation")
    assert np.sqrt(np.mean(resid**2)) < 2 * 5e-6 + 1e-6


def test_component_write_back_and_prediction(component_logs):
    fit, val = component_logs
    result = identify.fit_component(fit)
    params = identify.to_plant_params(result, name="gear")
    assert params.bouc_wen.alpha_N_per_m == result.params["alpha_N_per_m"]
    assert params.friction.f_c_N == result.params["f_c_N"]
    pred = identify.predict_component(val, result)
    resid = pred["force"] - val.column("force")
    assert np.std(resid) == pytest.approx(1.0, rel=0.15)
    assert np.max(np.abs(pred["hysteresis_state"])) > 0.0


def test_monotone_motion_reports_not_identifiable():
    t = np.arange(0, 1.0, 1e-3)
    x = 0.01 * t + 0.01 * t**2
    v = 0.01 + 0.02 * t
    z = (1 - np.exp(-150.0 * x)) / 150.0  # ż = ẋ(1 − (β+γ) z), β + γ = 150
    force = 30 * np.tanh(v / 0.005) + 400 * v + 4000 * z
    log = io.make_log(
        {"time": t, "deformation": x, "deformation_rate": v, "force": force},
        {"schema": "component"},
    )
    result = identify.fit_component(log)
    assert result.status == identify.FitStatus.not_identifiable
    assert {"beta_per_m", "gamma_per_m"} <= set(result.unidentifiable)
    assert np.isnan(result.params["beta_per_m"])
    with pytest.raises(ValueError, match="result.status"):
        identify.to_plant_params(result)


def test_bad_input_raises_value_error_naming_the_field(component_logs):
    fit, _ = component_logs
    data = fit.data.copy()
    data.loc[17, "force"] = np.nan
    with pytest.raises(ValueError, match=r"fit\[0\].force_N\[17\]"):
        identify.fit_component(io.make_log(data, fit.metadata))
    data = fit.data.copy()
    data.loc[5, "time"] = data.loc[4, "time"]
    with pytest.raises(ValueError, match="repeated time"):
        identify.fit_component(io.make_log(data, fit.metadata))
    data = fit.data.copy()
    data["force"] = 2.0
    with pytest.raises(ValueError, match="constant input"):
        identify.fit_component(io.make_log(data, fit.metadata))
    with pytest.raises(ValueError, match="too short"):
        identify.fit_component(io.make_log(fit.data.iloc[:5], fit.metadata))
    with pytest.raises(ValueError, match="no parameter named 'bogus'"):
        identify.fit_component(fit, fixed={"bogus": 1.0})
    with pytest.raises(ValueError, match="loss = 'l1'"):
        identify.fit_component(fit, loss="l1")
    with pytest.raises(ValueError, match="options.num_starts"):
        identify.fit_component(fit, num_starts=0)
    with pytest.raises(ValueError, match="schema 'component'"):
        identify.fit_plant(fit)


def test_progress_callback_runs_with_the_gil_released(component_logs):
    fit, _ = component_logs
    calls = []
    options = _core.FitOptions(num_starts=3, seed=5)
    options.progress = lambda done, total, best: calls.append((done, total))
    config = _core.ComponentFitConfig()
    raw = _core.fit_component([identify.component_record(fit)], [], config, options)
    assert calls == [(1, 3), (2, 3), (3, 3)]
    assert raw.num_starts == 3
    # The Python wrapper shows a tqdm bar over the starts.
    result = identify.fit_component(fit, num_starts=2, progress=True)
    assert result.stats["num_starts"] == 2


def test_component_fit_with_the_rate_derived_by_the_smoothing_differentiator(component_logs):
    """Without a rate channel the rate comes from the deformation (local line fit over ±5
    samples). Its noise and smoothing enter the model input (errors in variables), so the 3-σ
    rule does not apply; the well-determined parameters still land within 1 %, β within 3 %."""
    fit, _ = component_logs
    no_rate = io.make_log(fit.data.drop(columns=["deformation_rate"]), fit.metadata)
    result = identify.fit_component(no_rate, rate_half_window=5)
    assert result.ok, result.message
    truth = fit.metadata["true_values"]
    for name, tol in {"f_c_N": 0.01, "c_h_N_s_per_m": 0.01, "alpha_N_per_m": 0.01}.items():
        assert result.params[name] == pytest.approx(truth[name], rel=tol), name
    assert result.params["beta_per_m"] == pytest.approx(truth["beta_per_m"], rel=0.03)
    # The rate the model used is the differentiator's output.
    used = identify.predict_component(no_rate, result)["deformation_rate"]
    direct = identify.smoothed_derivative(fit.column("time"), fit.column("deformation"), 5)
    np.testing.assert_array_equal(used, direct)


def test_two_dof_fit_of_a_simulated_driver_on_a_cushion(tmp_path):
    """activeseat.simulate() with a compliant driver (the 2-DOF plant), logged with laser noise:
    the 2-DOF fit (m_d weighed, so fixed) recovers m_s, k_d, c_d and the rest within 3 standard
    errors, and writes back a non-rigid parameter set."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "make_rig_logs", LOGS.parents[1] / "tools" / "make_rig_logs.py"
    )
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    plant = gen.true_plant()
    plant.driver_seat.rigid_driver = False
    plant.driver_seat.k_d_N_per_m = 40000.0
    plant.driver_seat.c_d_N_s_per_m = 700.0
    truth = dict(gen.true_values(plant)["plant"])
    truth.update(
        m_s_kg=plant.driver_seat.m_s_kg,
        m_d_kg=plant.driver_seat.m_d_kg,
        k_d_N_per_m=40000.0,
        c_d_N_s_per_m=700.0,
    )
    command = gen.MultisineCommand([1.5, 1.0, 0.8], [1.1, 3.1, 5.9], [0.0, 1.0, 2.0])
    logs = [
        gen.plant_log(
            plant,
            {"plant": truth},
            f"two_dof_{amp}",
            ex.log_sweep(
                1.0,
                9.0,
                acceleration_amplitude_m_per_s2=amp,
                duration_s=4.0,
                fade_in_s=0.5,
                fade_out_s=0.5,
            ),
            "log sweep",
            500.0,
            4.0,
            seed,
            command,
        )
        for amp, seed in ((0.6, 31), (1.2, 32))
    ]
    result = identify.fit_plant(logs, model="2dof", initial={"m_d_kg": truth["m_d_kg"]})
    _within_std_errors(result, truth)
    assert result.model == "plant_2dof"
    params = identify.to_plant_params(result)
    assert not params.driver_seat.rigid_driver
    assert params.driver_seat.k_d_N_per_m == pytest.approx(result.params["k_d_N_per_m"])
    sim = identify.simulate_plant(logs[0], result)
    assert np.sqrt(np.mean((sim["deformation"] - logs[0].column("deformation")) ** 2)) < 7e-6
