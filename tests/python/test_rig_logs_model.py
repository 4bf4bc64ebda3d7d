"""An independent check of a shipped rig log against the documented model.

The logs in data/rig_logs are regression data: tools/make_rig_logs.py made them with the
library's own simulator (activeseat.simulate) plus sensor noise, so the identification tests that
recover their recorded truth compare the library with itself. This test checks one of them by a
route that shares no code with the simulator: the component log's force against the friction and
Bouc–Wen equations of the gear, written out here from their documentation
(cpp/plant/friction.hpp, cpp/plant/bouc_wen.hpp; math.md eqs. 42–43):

    F = f_c·tanh(ẋ/v_ε) + c_h·ẋ + α·z,    ż = A·ẋ − β·|ẋ|·|z|^(n−1)·z − γ·ẋ·|z|^n,

with z integrated here (RK4, the logged rate linearly interpolated) from the logged deformation
rate, and the parameters the log records as its truth.

Tolerance: the log's force channel has 1 N Gaussian noise and its rate channel 0.2 mm/s
(make_rig_logs.SENSORS); through f_c/v_ε = 6400 N·s/m the rate noise adds about 1.3 N near the zero
crossings, a small fraction of the record. So the residual r.m.s. must be within 20 % of the force
noise (measured 1.04 N), and 10 % errors in any parameter must raise it well above (measured
2.0–3.3 N).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from activeseat import io

LOG = Path(__file__).resolve().parents[2] / "data" / "rig_logs" / "component_sweep_1khz.h5"
FORCE_NOISE_N = 1.0  # make_rig_logs.SENSORS["force"]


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
