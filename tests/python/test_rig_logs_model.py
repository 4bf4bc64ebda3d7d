"""Independent checks of shipped rig logs against the documented model.

The logs in data/rig_logs are regression data: tools/make_rig_logs.py made them with the
library's own simulator (activeseat.simulate) plus sensor noise, so the identification tests that
recover their recorded truth compare the library with itself. This test checks one of them by a
route that shares no code with the simulator. First, the component log's force against the
friction and Bouc–Wen equations of the gear, written out here from their documentation
(cpp/plant/friction.hpp, cpp/plant/bouc_wen.hpp; math.md eqs. 42–43):

    F = f_c·tanh(ẋ/v_ε) + c_h·ẋ + α·z,    ż = A·ẋ − β·|ẋ|·|z|^(n−1)·z − γ·ẋ·|z|^n,

with z integrated here (RK4, the logged rate linearly interpolated) from the logged deformation
rate, and the parameters the log records as its truth.

Tolerance: the log's force channel has 1 N Gaussian noise and its rate channel 0.2 mm/s
(make_rig_logs.SENSORS); through f_c/v_ε = 6400 N·s/m the rate noise adds about 1.3 N near the zero
crossings, a small fraction of the record. So the residual r.m.s. must be within 20 % of the force
noise (measured 1.04 N), and 10 % errors in any parameter must raise it well above (measured
2.0–3.3 N).

Second, a plant log's deformation against the 1-DOF seat of make_rig_logs.true_plant (rigid
driver, linear spring, constant k_u, no low-pass, zero delay) written out here,

    m·ẍ = −k·x − c·ẋ − α·z − f_c·tanh(ẋ/v_ε) + k_u·u − m·ẍ_b,

integrated by SciPy (RK45, rtol 1e-9) from rest, with the logged command held over each sample
(the simulator's zero-order hold) and the logged platform acceleration interpolated by a cubic
spline. The deformation channel has 5 µm noise: the residual must be within 20 % of it (measured
4.95 µm), and a 5 % error in m, k or k_u raises it to 160–270 µm (measured).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from activeseat import io

LOG = Path(__file__).resolve().parents[2] / "data" / "rig_logs" / "component_sweep_1khz.h5"
PLANT_LOG = LOG.parent / "plant_sweep_small_1khz.h5"
FORCE_NOISE_N = 1.0  # make_rig_logs.SENSORS["force"]
DEFORMATION_NOISE_M = 5e-6  # make_rig_logs.SENSORS["deformation"]


def model_force(t, xdot, p) -> np.ndarray:
    """F(t) of the documented model along the rate record (z(0) = 0)."""
    A, beta, gamma, n = p["A"], p["beta_per_m"], p["gamma_per_m"], p["n"]

    def zdot(v, z):
        return A * v - beta * abs(v) * abs(z) ** (n - 1) * z - gamma * v * abs(z) ** n

    z = np.zeros_like(t)
    for k in range(len(t) - 1):
        h, v0, v1 = t[k + 1] - t[k], xdot[k], xdot[k + 1]
        vm = 0.5 * (v0 + v1)
        k1 = zdot(v0, z[k])
        k2 = zdot(vm, z[k] + 0.5 * h * k1)
        k3 = zdot(vm, z[k] + 0.5 * h * k2)
        k4 = zdot(v1, z[k] + h * k3)
        z[k + 1] = z[k] + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    friction = p["f_c_N"] * np.tanh(xdot / p["v_eps_m_per_s"])
    return friction + p["c_h_N_s_per_m"] * xdot + p["alpha_N_per_m"] * z


@pytest.fixture(scope="module")
def log():
    return io.load_log(LOG)


def residual_rms(log, p) -> float:
    t = log.column("time")
    r = log.column("force") - model_force(t, log.column("deformation_rate"), p)
    return float(np.sqrt(np.mean(r[len(t) // 10 :] ** 2)))  # past the first 10 % (z transient)


def test_the_log_says_it_is_simulated(log):
    prov = log.metadata["provenance"]
    assert prov["generator"] == "tools/make_rig_logs.py"
    assert "simulate()" in prov["simulator"]


def test_component_log_force_follows_the_documented_model(log):
    truth = log.metadata["true_values"]
    assert np.max(np.abs(log.column("force"))) > 50 * FORCE_NOISE_N  # a record that says something
    assert residual_rms(log, truth) < 1.2 * FORCE_NOISE_N


# v_ε is left out: the sweep spends little time below 5 mm/s, so a 10 % error in it moves the
# residual only from 1.04 to 1.09 N (measured); it takes +50 % to reach 1.8 N.
@pytest.mark.parametrize("key", ["f_c_N", "c_h_N_s_per_m", "alpha_N_per_m", "beta_per_m"])
def test_a_ten_percent_parameter_error_is_visible(log, key):
    p = dict(log.metadata["true_values"])
    p[key] *= 1.1
    assert residual_rms(log, p) > 1.5 * FORCE_NOISE_N, key


def model_deformation(log, p) -> np.ndarray:
    """x(t) of the documented 1-DOF seat driven by the log's command and platform motion."""
    t, u = log.column("time"), log.column("command")
    ab = CubicSpline(t, log.column("platform_acceleration"))
    m, k, c, ku = p["m_kg"], p["k_N_per_m"], p["c_N_s_per_m"], p["k_u_N_per_V"]
    A, beta, gamma, n = p["A"], p["beta_per_m"], p["gamma_per_m"], p["n"]

    def rhs(tt, s, uk):
        x, v, z = s
        zdot = A * v - beta * abs(v) * abs(z) ** (n - 1) * z - gamma * v * abs(z) ** n
        f = -k * x - c * v - p["alpha_N_per_m"] * z - p["f_c_N"] * np.tanh(v / p["v_eps_m_per_s"])
        return [v, (f + ku * uk) / m - ab(tt), zdot]

    state, out = [0.0, 0.0, 0.0], [0.0]
    for i in range(len(t) - 1):
        r = solve_ivp(rhs, (t[i], t[i + 1]), state, args=(u[i],), rtol=1e-9, atol=1e-12)
        state = r.y[:, -1]
        out.append(state[0])
    return np.array(out)


@pytest.fixture(scope="module")
def plant_log():
    return io.load_log(PLANT_LOG)


def plant_rms(log, p) -> float:
    return float(np.sqrt(np.mean((log.column("deformation") - model_deformation(log, p)) ** 2)))


def test_plant_log_deformation_follows_the_documented_model(plant_log):
    assert plant_log.metadata["provenance"]["generator"] == "tools/make_rig_logs.py"
    assert np.max(np.abs(plant_log.column("deformation"))) > 1000 * DEFORMATION_NOISE_M
    assert np.max(np.abs(plant_log.column("command"))) > 1.0  # the actuator path is exercised
    assert plant_rms(plant_log, plant_log.metadata["true_values"]) < 1.2 * DEFORMATION_NOISE_M


@pytest.mark.parametrize("key", ["m_kg", "k_N_per_m", "k_u_N_per_V"])
def test_a_five_percent_plant_error_is_visible(plant_log, key):
    p = dict(plant_log.metadata["true_values"])
    p[key] *= 1.05
    assert plant_rms(plant_log, p) > 10 * DEFORMATION_NOISE_M, key
