"""The measured-force benchmark of issue 14: a hardening Bouc–Wen seat (m = 3 kg, c = 15 N·s/m,
k = 4e4 N/m, α = 6e4 N/m, β = 600 m⁻¹, γ = −900 m⁻¹, n = 1) driven by a random-phase multisine
force (40 N r.m.s., 4–120 Hz) logged at 600 Hz in steady state with 40 dB output noise.

The data are made by an independent route from the fit's: the library's simulator on a grid 20×
finer than the log (12 kHz, its RK4 step 1/24 000 s, the force evaluated analytically), then both
channels low-pass filtered by a linear-phase FIR (the DAQ's anti-alias filter) and decimated; the
simulator itself is checked against SciPy's solve_ivp (tests/python/test_identify_inputs.py).
The truth is the parameter set the data were made with.

``python tests/python/test_identify_benchmark.py`` prints the figures of BENCHMARKS.md (the fit
and today's ZOH/start-at-rest baseline).
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from scipy import signal

from activeseat import identify, io

TRUTH = {
    "m_kg": 3.0,
    "c_N_s_per_m": 15.0,
    "k_N_per_m": 4e4,
    "alpha_N_per_m": 6e4,
    "beta_per_m": 600.0,
    "gamma_per_m": -900.0,
}
START = {  # 25–50 % off the truth
    "m_kg": 4.0,
    "c_N_s_per_m": 25.0,
    "k_N_per_m": 3e4,
    "alpha_N_per_m": 4.5e4,
    "beta_per_m": 400.0,
    "gamma_per_m": -600.0,
}
FS_HZ = 600.0
FINE = 20
PERIOD_S = 1.0  # multisine period (line spacing 1 Hz)


def multisine(seed: int, rms_n: float = 40.0, band=(4.0, 120.0)):
    """A random-phase multisine force F(t) [N] with equal lines every 1/PERIOD_S in ``band``."""
    rng = np.random.default_rng(seed)
    freqs = np.arange(band[0], band[1] + 1e-9, 1.0 / PERIOD_S)
    phases = rng.uniform(0.0, 2.0 * np.pi, len(freqs))
    amp = rms_n / np.sqrt(len(freqs) / 2.0)

    def force(t):
        t = np.asarray(t, dtype=float)
        return amp * np.sin(2.0 * np.pi * freqs[:, None] * t[None, :] + phases[:, None]).sum(0)

    return force


def anti_alias(x: np.ndarray) -> np.ndarray:
    """Zero-phase linear-phase FIR low-pass at 250 Hz on the 12 kHz grid (flat to 1e-5 below
    150 Hz, −100 dB above 300 Hz)."""
    taps = signal.firwin(1201, 250.0, fs=FS_HZ * FINE, window=("kaiser", 10.0))
    return np.convolve(x, taps, mode="same")


def make_log(seed: int, record_s: float, lead_in_s: float = 3.0, noise_seed: int | None = None):
    """(log at 600 Hz from t = lead_in_s on, noise-free deformation, fine-grid truth frame).

    Starts at rest at t = 0, the log keeps t >= lead_in_s (steady state); both channels pass the
    anti-alias filter before decimation. With ``noise_seed``, 40 dB SNR Gaussian output noise."""
    force = multisine(seed)
    n_fine = int(round((lead_in_s + record_s + 0.5) * FS_HZ * FINE)) + 1
    t_fine = np.arange(n_fine) / (FS_HZ * FINE)
    sim = identify.simulate(
        TRUTH,
        {"time": t_fine, "actuator_force": force(t_fine)},
        interpolation="cubic",
        substeps=2,
        friction=False,
    )
    x_f = anti_alias(sim["deformation"].to_numpy())
    f_f = anti_alias(force(t_fine))
    first = int(round(lead_in_s * FS_HZ))
    n = int(round(record_s * FS_HZ))
    idx = (first + np.arange(n)) * FINE
    t = t_fine[idx]
    x = x_f[idx]
    meas = x.copy()
    if noise_seed is not None:
        sigma = 0.01 * np.sqrt(np.mean((x - x.mean()) ** 2))  # 40 dB SNR
        meas = x + sigma * np.random.default_rng(noise_seed).standard_normal(n)
    log = io.make_log(
        {"time": t - t[0], "actuator_force": f_f[idx], "deformation": meas},
        {"schema": "plant", "name": f"multisine_{seed}"},
    )
    return log, x


def fit(log, **kwargs):
    # 8 RK4 steps per sample: with the true parameters the model then misses the fine-grid
    # truth by 5e-8 m r.m.s. on a fresh multisine (2.3e-7 m with 4 steps, 9.9e-7 m with the
    # default 2: too close to the 1e-6 m target; ZOH: 9.4e-5 m at any number of steps).
    args = dict(friction=False, initial=START, substeps=8, progress=False)
    args.update(kwargs)
    return identify.fit_plant(log, **args)


def fresh_error(result, seed: int = 99, record_s: float = 4.0, lead_in_s: float = 3.0) -> float:
    """RMS error [m] of the fitted model simulated (from rest, like the truth) on a fresh
    noise-free multisine log, over its steady-state part."""
    log, x_true = make_log(seed, lead_in_s + record_s, lead_in_s=0.0)
    sim = identify.simulate(result, log).deformation.to_numpy()
    keep = slice(int(lead_in_s * FS_HZ), None)
    return float(np.sqrt(np.mean((sim[keep] - x_true[keep]) ** 2)))


def rel_errors(result) -> dict[str, float]:
    return {k: result.params[k] / v - 1.0 for k, v in TRUTH.items()}


@pytest.fixture(scope="module")
def benchmark_log():
    return make_log(seed=1, record_s=4.0, noise_seed=7)


def test_noise_free_fit_recovers_all_six_parameters_within_0p2_percent():
    """The systematic error of the input model and the discretisation (no noise): every
    parameter within 0.2 %, the fresh-multisine error within 1e-6 m, the fit within 10 s."""
    log, _ = make_log(seed=1, record_s=4.0)
    result = fit(log)  # its wall time is a benchmark (BENCHMARKS.md), not asserted here
    assert result.ok, result.message
    for name, err in rel_errors(result).items():
        assert abs(err) <= 2e-3, f"{name}: {100 * err:.3f} %"
    assert fresh_error(result) <= 1e-6


def test_measured_force_fit_at_40_db_on_16_s_recovers_all_six_within_0p2_percent():
    """The target itself at 40 dB: on a 16 s record (9600 samples) the standard errors are at most
    0.28 % and every parameter lands within 0.2 % of the truth (measured: at most 0.092 %, k);
    the fresh-multisine error stays below 1e-6 m."""
    log, _ = make_log(seed=1, record_s=16.0, noise_seed=7)
    result = fit(log)
    assert result.ok, result.message
    for name, err in rel_errors(result).items():
        assert abs(err) <= 2e-3, f"{name}: {100 * err:.3f} %"
    assert fresh_error(result) <= 1e-6


def test_measured_force_fit_at_40_db_is_within_its_standard_errors(benchmark_log):
    """With 40 dB output noise on 4 s (2400 samples) the standard errors are themselves
    0.03–0.6 % (c: 0.57 %), so 0.2 % is not attainable for every parameter on this record;
    the fit is within 3 standard errors, σ̂ is the injected noise, the residuals are white and
    the fresh-multisine error stays below 1e-6 m."""
    log, _ = benchmark_log
    result = fit(log)
    assert result.ok, result.message
    assert identify.plant_drive(log) == "actuator_force"
    assert result.stats["interpolation"] == {"drive": "bandlimited"}
    assert not result.fixed["m_kg"]  # a known force makes the mass identifiable
    for name, value in TRUTH.items():
        se = result.std_errors[name]
        assert abs(result.params[name] - value) <= 3.0 * abs(se), name
    x = log.column("deformation")
    assert result.residual_std == pytest.approx(0.01 * x.std(), rel=0.05)
    assert abs(result.stats["residual_lag1"]) < 0.1
    assert not result.stats["residuals_autocorrelated"]
    assert fresh_error(result) <= 1e-6


def test_zoh_start_at_rest_baseline_is_biased_and_flags_its_residuals(benchmark_log):
    """Today's behaviour (a held force, a record assumed to start at rest). From the usual
    start the fit collapses the hysteresis (not identifiable); even started at the truth it is
    biased far outside its standard errors, and the residual diagnostics say so."""
    log, _ = benchmark_log
    collapsed = fit(log, interpolation="zoh", initial_state="rest")
    assert not collapsed.ok
    assert collapsed.stats["residuals_autocorrelated"]
    result = fit(log, interpolation="zoh", initial_state="rest", initial=TRUTH)
    errors = rel_errors(result)
    assert errors["c_N_s_per_m"] > 1.0  # damping more than doubled
    assert errors["beta_per_m"] < -0.2
    assert result.stats["residuals_autocorrelated"]
    assert "autocorrelated" in result.message
    se = result.std_errors["c_N_s_per_m"]
    assert abs(result.params["c_N_s_per_m"] - TRUTH["c_N_s_per_m"]) > 5 * se
    assert result.residual_std > 5 * 0.01 * log.column("deformation").std()
    # The sandwich standard errors widen the intervals where the classic ones are too small.
    sandwich = fit(
        log, interpolation="zoh", initial_state="rest", initial=TRUTH, std_errors="sandwich"
    )
    assert sandwich.stats["std_error_method"] == "sandwich"
    assert sandwich.std_errors["c_N_s_per_m"] > 1.5 * sandwich.classic_std_errors["c_N_s_per_m"]


def test_monte_carlo_coverage_of_the_95_percent_intervals():
    """20 noise seeds on one noise-free record: the truth lies in ±1.96 σ for >= 85 % of the
    120 (seed, parameter) intervals."""
    covered, total = 0, 0
    for seed in range(20):
        log, _ = make_log(seed=3, record_s=2.0, noise_seed=100 + seed)
        result = fit(log)
        assert result.ok, result.message
        for name, value in TRUTH.items():
            total += 1
            covered += abs(result.params[name] - value) <= 1.96 * result.std_errors[name]
    assert covered / total >= 0.85, f"coverage {covered}/{total}"


def _report() -> None:  # pragma: no cover - the BENCHMARKS.md figures
    noisy, _ = make_log(seed=1, record_s=4.0, noise_seed=7)
    clean, _ = make_log(seed=1, record_s=4.0)
    long, _ = make_log(seed=1, record_s=16.0, noise_seed=7)
    cases = {
        "noise-free, bandlimited, free initial state": (clean, {}),
        "40 dB, bandlimited, free initial state": (noisy, {}),
        "40 dB, 16 s record, bandlimited, free initial state": (long, {}),
        "40 dB, bandlimited, periodic": (noisy, {"periodic": True, "initial_state": "rest"}),
        "40 dB, baseline: zoh, start at rest": (
            noisy,
            {"interpolation": "zoh", "initial_state": "rest"},
        ),
        "40 dB, baseline started at the truth": (
            noisy,
            {"interpolation": "zoh", "initial_state": "rest", "initial": TRUTH},
        ),
    }
    for label, (log, kwargs) in cases.items():
        t0 = time.perf_counter()
        res = fit(log, **kwargs)
        wall = time.perf_counter() - t0
        errs = ", ".join(f"{k.split('_')[0]} {100 * e:+.3f}%" for k, e in rel_errors(res).items())
        print(f"{label}: {res.status.name}; {errs}")
        usable = all(np.isfinite(v) for v in res.params.values())
        fresh = f"{fresh_error(res):.3g} m" if usable else "n/a"
        print(
            f"  fresh-multisine RMS error {fresh}, σ̂ {res.residual_std:.3g} m, "
            f"lag-1 {res.stats['residual_lag1']:.3f}, DW {res.stats['durbin_watson']:.3f}, "
            f"fit {res.stats['wall_time_s']:.2f} s (call {wall:.2f} s)"
        )
        print(
            "  rel. std errors: "
            + ", ".join(
                f"{k.split('_')[0]} {100 * abs(res.std_errors[k] / v):.3f}%"
                for k, v in TRUTH.items()
            )
        )


if __name__ == "__main__":  # pragma: no cover
    _report()
