"""Input interpolation and the simulation API (activeseat.identify.simulate).

References: the closed-form frequency responses of the hold models (zero-order hold:
sinc(ν)·e^(−iπν); first-order hold: sinc²(ν)), the Fourier transform of the Catmull–Rom kernel
by numerical quadrature, and SciPy's solve_ivp on the analytic input for the simulator."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy import integrate

from activeseat import _core, identify, io

P = 64  # fine points per sample interval


def _fundamental(kind: str, nu: float, n: int = 400) -> complex:
    """Complex gain of the reconstruction of cos(2πνk) (sample step T = 1) at frequency ν,
    from the fine grid over whole cycles in the middle of the record."""
    cycles = round(nu * n)
    nu = cycles / n  # whole cycles in the record (periodic bandlimited is then exact)
    u = np.cos(2 * np.pi * nu * np.arange(n))
    grid = np.asarray(_core.interpolate_input(u, _core.InputInterpolation.__members__[kind], P))
    grid = grid.reshape(-1, P + 1)[:, :P].ravel()  # τ = j/P, j < P, of every interval
    t = np.arange(len(grid)) / P
    # A window of q whole samples, q·ν an integer, in the middle (away from the ends of the
    # non-periodic models): the fundamental and every image above the Nyquist frequency
    # (m ± ν) complete whole cycles in it, so they are orthogonal on the fine grid.
    q = n // math.gcd(cycles, n)
    lo = -(-40 // q) * q
    hi = lo + ((n - 40 - lo - 40) // q) * q
    keep = (t >= lo - 0.5 / P) & (t < hi - 0.5 / P)
    return 2 * np.mean(grid[keep] * np.exp(-2j * np.pi * nu * t[keep]))


def _catmull_rom_gain(nu: float) -> float:
    def kernel(t):
        t = abs(t)
        if t <= 1:
            return 1.5 * t**3 - 2.5 * t**2 + 1
        if t < 2:
            return -0.5 * t**3 + 2.5 * t**2 - 4 * t + 2
        return 0.0

    # H(ν) = ∫ h(t)·cos(2πνt) dt (h is even), split at the kernel's knots.
    return sum(
        integrate.quad(lambda t: kernel(t) * np.cos(2 * np.pi * nu * t), a, a + 1)[0]
        for a in (-2, -1, 0, 1)
    )


@pytest.mark.parametrize("nu", [0.05, 0.1, 0.2, 0.3])
def test_interpolation_gain_and_delay_match_their_closed_forms(nu):
    nu = round(nu * 400) / 400
    # ZOH: the fine grid holds u_k on j = 0..P−1, a discrete hold with delay (P − 1)/(2P).
    h = _fundamental("zoh", nu)
    assert abs(h) == pytest.approx(np.sinc(nu), rel=2e-3)
    assert -np.angle(h) / (2 * np.pi * nu) == pytest.approx(0.5 * (P - 1) / P, rel=1e-3)
    h = _fundamental("linear", nu)
    assert abs(h) == pytest.approx(np.sinc(nu) ** 2, rel=2e-3)
    assert abs(np.angle(h)) < 1e-6
    h = _fundamental("cubic", nu)
    assert abs(h) == pytest.approx(_catmull_rom_gain(nu), rel=2e-3)
    assert abs(np.angle(h)) < 1e-6
    h = _fundamental("bandlimited_periodic", nu)
    assert abs(h - 1.0) < 1e-10
    h = _fundamental("bandlimited", nu)
    assert abs(h - 1.0) < 2e-3


def test_simulate_matches_solve_ivp_on_the_analytic_force():
    """The simulator the benchmark data are made with, against SciPy (RK45, rtol 1e-11)."""
    p = {"m_kg": 3.0, "c_N_s_per_m": 15.0, "k_N_per_m": 4e4, "alpha_N_per_m": 6e4}
    p |= {"beta_per_m": 600.0, "gamma_per_m": -900.0}

    def force(t):
        return 30 * np.sin(2 * np.pi * 13 * t) + 25 * np.sin(2 * np.pi * 47 * t + 1.0)

    def rhs(t, s):
        x, v, z = s
        a = (force(t) - p["k_N_per_m"] * x - p["c_N_s_per_m"] * v - p["alpha_N_per_m"] * z) / 3.0
        dz = v - p["beta_per_m"] * abs(v) * z - p["gamma_per_m"] * v * abs(z)
        return [v, a, dz]

    t = np.arange(0, 0.5, 1 / 12000)
    ref = integrate.solve_ivp(rhs, (0, t[-1]), [0, 0, 0], t_eval=t, rtol=1e-11, atol=1e-14).y[0]
    sim = identify.simulate(
        p, {"time": t, "force": force(t)}, interpolation="cubic", substeps=2, friction=False
    )
    assert list(sim.columns) == ["time", "deformation", "deformation_rate", "hysteresis_state"]
    assert np.max(np.abs(ref)) > 1e-4
    assert np.max(np.abs(sim["deformation"] - ref)) < 1e-9  # [m]


def test_simulate_accepts_parameters_arrays_timepts_and_a_zero_input():
    t = np.arange(0, 1, 1e-3)
    params = {"m_kg": 3.0, "k_N_per_m": 4e4, "c_N_s_per_m": 15.0}
    # All-zero input from rest: stays at rest (refused by the fit, fine for a simulation).
    out = identify.simulate(params, {"command": np.zeros_like(t)}, timepts=t, bouc_wen=False)
    assert isinstance(out, pd.DataFrame) and np.all(out["deformation"] == 0.0)
    # The free response (no input column at all) from x0: the damped oscillator's closed form
    # (10 RK4 steps per sample: ω·h = 0.012, a global error ~ 1e-13 m).
    out = identify.simulate(
        params,
        {"time": t},
        initial_state={"x0_m": 1e-3},
        friction=False,
        bouc_wen=False,
        substeps=10,
    )
    w = np.sqrt(4e4 / 3)
    zeta = 15 / (2 * np.sqrt(4e4 * 3))
    wd = w * np.sqrt(1 - zeta**2)
    x = 1e-3 * np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta * w / wd * np.sin(wd * t))
    np.testing.assert_allclose(out["deformation"], x, atol=1e-10)
    with pytest.raises(ValueError, match="no parameter named 'k'"):
        identify.simulate({"k": 1.0}, {"time": t})
    with pytest.raises(ValueError, match="no time base"):
        identify.simulate(params, {"command": np.zeros(5)})
    with pytest.raises(ValueError, match="unknown column"):
        identify.simulate(params, {"time": t, "comand": np.zeros_like(t)})


def test_simulate_a_fit_reproduces_its_fitted_response():
    """simulate(result, log) from the fitted initial state is the fit's own prediction: the
    measured data minus its residuals (σ̂ level)."""
    t = np.arange(0, 2, 1 / 500)
    truth = {"m_kg": 3.0, "k_N_per_m": 4e4, "c_N_s_per_m": 15.0, "alpha_N_per_m": 6e4}
    truth |= {"beta_per_m": 600.0, "gamma_per_m": -900.0}
    f = 30 * np.sin(2 * np.pi * 9 * t) + 20 * np.sin(2 * np.pi * 31 * t + 0.5)
    x = identify.simulate(truth, {"time": t, "actuator_force": f}, friction=False)["deformation"]
    log = io.make_log({"time": t, "actuator_force": f, "deformation": x}, {"schema": "plant"})
    res = identify.fit_plant(log, friction=False, initial=truth, progress=False)
    assert res.ok, res.message
    for k, v in truth.items():
        assert res.params[k] == pytest.approx(v, rel=1e-6), k
    sim = identify.simulate(res, log, initial_state="fit")
    np.testing.assert_allclose(sim["deformation"], x, atol=1e-12)


def test_interpolation_choice_from_the_call_the_metadata_or_the_channel_default():
    t = np.arange(0, 0.1, 1e-3)
    data = {"time": t, "command": np.sin(t), "platform_acceleration": np.cos(t), "deformation": t}
    log = io.make_log(data, {"schema": "plant"})
    assert identify.input_interpolation(log, "command") == "zoh"
    assert identify.input_interpolation(log, "platform_acceleration") == "bandlimited"
    assert identify.input_interpolation(log, "platform_acceleration", periodic=True) == (
        "bandlimited_periodic"
    )
    meta = io.make_log(data, {"schema": "plant", "interpolation": {"command": "linear"}})
    assert identify.input_interpolation(meta, "command") == "linear"
    assert identify.input_interpolation(meta, "command", "cubic") == "cubic"
    with pytest.raises(ValueError, match="'sinc'.*allowed: zoh, linear, cubic, bandlimited"):
        identify.input_interpolation(log, "command", "sinc")
    with pytest.raises(ValueError, match="unknown channel"):
        identify.input_interpolation(log, "command", {"comand": "zoh"})
