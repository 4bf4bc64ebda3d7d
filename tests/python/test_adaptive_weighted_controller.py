"""AdaptiveWeightedController in closed loop, checked against models that do not use it.

* The closed loop of the continuous augmented system (math.md §2.5, built by the independent
  ``lmi_reference.augmented``) with u = K x predicts the transmissibility the simulator measures
  with the C++ controller on a linearised plant (no friction, hysteresis, end stops; constant
  k_u; rigid driver, so the plant is the 1-DOF model of eq. 2).
* The same loop with the sample-and-hold and the documented discrete filters as frequency
  responses predicts it to a much tighter tolerance.
* A plain-Python re-implementation of the discrete law, written from the header's equations,
  matches the C++ commands sample by sample.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from lmi_reference import augmented, nominal_spec, scissor_force_gain

import activeseat as aseat
from activeseat import experiments
from activeseat.excitation import sine
from activeseat.sim import DelayKind, DelayProfile, SimulationOptions

TS = 0.002
# The γ-optimal nominal design of the reference (math.md §5 spec, τ̄ = 10 ms), physical units
# [V/m, V·s/m, V·s²/m, V/m].
K_NOMINAL = np.array([52.07, -23.94, -0.8065, 0.0047])
M, K_S, C_S = 80.0, 4500.0, 426.0
K_U = scissor_force_gain(0.15)  # k_u(h0) = 40.99 N/V
FREQS = (1.0, 2.0, 3.0, 5.0)


def linear_plant(lowpass_hz: float = 0.0):
    """paper_nominal made linear: the 1-DOF model of eq. (2) with m = 80 kg, k_s, c_s = 426."""
    p = aseat.load_params("paper_nominal")
    p.driver_seat.rigid_driver = True
    p.suspension.elastic_model = aseat.params.ElasticModel.linear
    p.suspension.c_viscous_N_s_per_m = C_S
    p.bouc_wen.enabled = False
    p.friction.model = aseat.params.FrictionModel.off
    p.end_stop.k_stop_N_per_m = 0.0
    p.end_stop.c_stop_N_s_per_m = 0.0
    p.actuator.gain_model = aseat.params.ActuatorGainModel.constant
    p.actuator.lowpass_hz = lowpass_hz
    return p


def config(**kw) -> aseat.AdaptiveWeightedConfig:
    cfg = aseat.AdaptiveWeightedConfig(K=list(K_NOMINAL), sample_time_s=TS)
    for k, v in kw.items():
        setattr(cfg, k, v)
    return cfg


def simulated_T(cfg, freqs=FREQS, amplitude=1.5, delay_s=0.0, lowpass_hz=0.0) -> np.ndarray:
    opt = SimulationOptions(
        sample_time_s=TS, delay=DelayProfile(kind=DelayKind.constant, tau_s=delay_s)
    )
    curve = experiments.stepped_sine_transmissibility(
        linear_plant(lowpass_hz),
        freqs,
        controller_factory=lambda: aseat.AdaptiveWeightedController(cfg),
        acceleration_amplitude_m_per_s2=amplitude,
        options=opt,
        workers=1,  # one options object is shared by the dwells
    )
    return curve.response


def continuous_T(f: float, K, rho: float = 1.0, variant: str = "A") -> complex:
    """a/ẍ_b of ẋ = (A(ρ) + B(ρ)K) x + E(ρ)[:, 0] ẍ_b, a = ẍ + ẍ_b (math.md §1.2, §2.5)."""
    sys = augmented(rho, M, K_S, C_S, K_U, nominal_spec(variant=variant))
    K = np.asarray(K, dtype=float).reshape(1, 4)
    A_cl = sys.A + sys.B @ K
    C_a = np.array([[-K_S / M, -C_S / M, 0.0, 0.0]]) + (K_U / M) * K
    s = 2j * math.pi * f
    x = np.linalg.solve(s * np.eye(4) - A_cl, sys.E[:, [0]])
    return complex((C_a @ x)[0, 0])


def sampled_T(
    f: float, K, rho: float = 1.0, variant: str = "A", f_rate: float = 50.0, delay_s=0.0, f_lp=0.0
) -> complex:
    """The same loop with what sampling adds, as frequency responses at z = e^{jωT}.

    Plant (1-DOF, eq. 2): s²X = (−k_s X − c_s sX + F)/m − A_b with F = k_u·H·U, where U is the
    command sequence and H = (1 − e^{−sT})/(sT) (hold) · e^{−sτ} · 1/(1 + s/ω_lp). The controller
    and the logged output see samples, and the simulator reads the sensors at t_k before the
    command of t_k arrives, so the force in the sampled acceleration is
    z^{−max(n, 1)}·U without the low-pass and (1 − φ)z⁻¹/(1 − φz⁻¹)·z^{−n}·U with it
    (τ = nT, φ = e^{−ω_lp T}: the low-pass driven by the held, delayed command, sampled).
    Controller, from the header's equations: the rate is the Tustin differentiator
    2ω_f(1 − z⁻¹)/((2 + ω_f T) − (2 − ω_f T)z⁻¹), and x3, x4 are the step-invariant filters
    (1 − φ_i)·g_i/(1 − φ_i z⁻¹). Images above Nyquist are ignored (the plant attenuates them by
    more than 40 dB).
    """
    spec = nominal_spec(variant=variant)
    w = 2 * math.pi * f
    s, z_inv = 1j * w, np.exp(-1j * w * TS)
    n = round(delay_s / TS)
    assert abs(n * TS - delay_s) < 1e-12, "the model needs τ = n·T"
    lp = 1.0 / (1 + s / (2 * math.pi * f_lp)) if f_lp else 1.0
    h_act = (1 - np.exp(-s * TS)) / (s * TS) * np.exp(-s * delay_s) * lp
    if f_lp:
        phi = math.exp(-2 * math.pi * f_lp * TS)
        f_meas = (1 - phi) * z_inv / (1 - phi * z_inv) * z_inv**n
    else:
        f_meas = z_inv ** max(n, 1)
    wf = 2 * math.pi * f_rate
    rate = 2 * wf * (1 - z_inv) / ((2 + wf * TS) - (2 - wf * TS) * z_inv)
    wc = spec.omega_c
    p3 = spec.k2 * wc * (rho if variant == "A" else 1.0)
    phi3, phi4 = math.exp(-p3 * TS), math.exp(-spec.k4 * wc * TS)
    g3 = (1 - phi3) * (spec.k1 / spec.k2) * (1.0 if variant == "A" else rho) / (1 - phi3 * z_inv)
    g4 = (1 - phi4) * (spec.k3 / spec.k4) / (1 - phi4 * z_inv)
    K1, K2, K3, K4 = K
    px = -(K_S + C_S * s) / M
    # Unknowns X, U per unit A_b:
    #   plant       (s² − px)·X − (k_u/m)·H·U = −1
    #   controller  U = (K1 + K2·rate + K4·g4)·X + K3·g3·a_meas,  a_meas = px·X + (k_u/m)·f_meas·U
    mat = np.array(
        [
            [s * s - px, -(K_U / M) * h_act],
            [-(K1 + K2 * rate + K4 * g4 + K3 * g3 * px), 1 - K3 * g3 * (K_U / M) * f_meas],
        ]
    )
    X, U = np.linalg.solve(mat, np.array([-1.0, 0.0]))
    return complex(px * X + (K_U / M) * f_meas * U)  # the sampled (logged) acceleration


def rel_err(a, b):
    return np.abs(np.asarray(a) - np.asarray(b)) / np.abs(np.asarray(b))


# Tolerances of the comparisons (reasons in the tests below).
CONTINUOUS_MAG_TOL, CONTINUOUS_PHASE_TOL_DEG = 0.05, 6.0
SAMPLED_TOL = 5e-4


def assert_near_continuous(sim, ref):
    mag_err = np.abs(sim) / np.abs(ref) - 1
    phase_err = np.degrees(np.angle(sim / ref))
    print("|T| rel err", mag_err, "phase err [deg]", phase_err)
    assert np.all(np.abs(mag_err) < CONTINUOUS_MAG_TOL), mag_err
    assert np.all(np.abs(phase_err) < CONTINUOUS_PHASE_TOL_DEG), phase_err


@pytest.fixture(scope="module")
def fixed_weight_T():
    return simulated_T(config(adaptive_rho=False))


def test_closed_loop_matches_the_continuous_augmented_law(fixed_weight_T):
    # The continuous loop ignores what the sampled implementation adds. Replacing one element
    # at a time by its sampled form in the model of sampled_T gives, for |T| (phase) at 5 Hz: the
    # 50 Hz rate filter +2.4 % (−3.3°), the command hold +1.0 % (−0.6°), the one-sample-old force
    # in the sampled acceleration +0.8 % (−1.7°), the discrete x3/x4 filters −0.01 % (−0.4°);
    # all of them +3.7 % (−5.1°), +1.2 % at 1 Hz. The tolerances, 5 % and 6° up to 5 Hz, cover
    # this; a wrong sign, a missing state or a wrong filter pole changes |T| by tens of %
    # (the passive seat differs by > 15 %). test_closed_loop_matches_the_sampled_model removes
    # the residual.
    ref = np.array([continuous_T(f, K_NOMINAL) for f in FREQS])
    print("continuous |T|", np.abs(ref), "simulated", np.abs(fixed_weight_T))
    assert_near_continuous(fixed_weight_T, ref)
    passive = np.array([continuous_T(f, np.zeros(4)) for f in FREQS])
    assert np.all(rel_err(passive, ref) > 0.15)  # the controller does act


def test_closed_loop_matches_the_sampled_model(fixed_weight_T):
    # With the hold, the sampled acceleration and the discrete filters accounted for, only the
    # ignored aliasing, the simulator's RK4 error and the lock-in's finite record remain
    # (measured: 3e-5 at 5 Hz).
    ref = np.array([sampled_T(f, K_NOMINAL) for f in FREQS])
    err = rel_err(fixed_weight_T, ref)
    print("sampled-model rel err", err)
    assert np.all(err < SAMPLED_TOL), err


@pytest.mark.parametrize(
    "variant,rho", [("A", 0.3), ("B", 0.3)], ids=["variant-A-rho-0.3", "variant-B-rho-0.3"]
)
def test_fixed_rho_enters_as_in_the_augmented_matrices(variant, rho):
    fv = aseat.FilterVariant.A if variant == "A" else aseat.FilterVariant.B
    sim = simulated_T(config(adaptive_rho=False, fixed_rho=rho, filter_variant=fv), (2.0, 5.0))
    ref = np.array([sampled_T(f, K_NOMINAL, rho=rho, variant=variant) for f in (2.0, 5.0)])
    err = rel_err(sim, ref)
    assert np.all(err < SAMPLED_TOL), err
    cont = np.array([continuous_T(f, K_NOMINAL, rho=rho, variant=variant) for f in (2.0, 5.0)])
    assert_near_continuous(sim, cont)
    # ρ = 0.3 is visibly not the ρ = 1 loop (by 2–20 %), so the check discriminates.
    rho_one = np.array([continuous_T(f, K_NOMINAL, variant=variant) for f in (2.0, 5.0)])
    assert np.all(rel_err(cont, rho_one) > 0.02)


def test_adaptive_weight_at_small_deformation_is_the_rho_one_loop():
    # 0.05 m/s² keeps |x| below 0.5 mm, where ρ(x) > 0.9994: the adaptive loop is the ρ = 1 loop.
    sim = simulated_T(config(), (2.0, 5.0), amplitude=0.05)
    ref = np.array([sampled_T(f, K_NOMINAL) for f in (2.0, 5.0)])
    assert np.all(rel_err(sim, ref) < 2 * SAMPLED_TOL), rel_err(sim, ref)


def test_closed_loop_with_delay_and_actuator_lag():
    # The paper's τ̄ = 10 ms and the 30 Hz actuator low-pass, in the model as e^{−sτ} and
    # 1/(1 + s/ω_lp): the implementation still follows the law.
    freqs = (2.0, 5.0)
    sim = simulated_T(config(adaptive_rho=False), freqs, delay_s=0.010, lowpass_hz=30.0)
    ref = np.array([sampled_T(f, K_NOMINAL, delay_s=0.010, f_lp=30.0) for f in freqs])
    assert np.all(rel_err(sim, ref) < SAMPLED_TOL), rel_err(sim, ref)


# ------------------------------------------------------------------------------------------------
# Sample-by-sample twin of the discrete law
# ------------------------------------------------------------------------------------------------


class PyDiscreteLaw:
    """The discrete law of adaptive_weighted_controller.hpp, written out in plain Python."""

    def __init__(self, cfg):
        self.c = cfg
        self.T = cfg.sample_time_s
        self.wf = 2 * math.pi * cfg.rate_filter_hz
        self.primed = False
        self.x_prev = self.v = self.x3 = self.x4 = self.u_prev = 0.0
        self.alpha = 1.0

    def rho(self, x):
        c = self.c
        if not c.adaptive_rho:
            return c.fixed_rho
        r2 = (x / c.b_rho_m) ** 2
        if c.rho_form == aseat.RhoForm.rational:
            return (1 + c.a_rho * r2) / (1 + r2)
        return c.a_rho + (1 - c.a_rho) * math.exp(-r2)

    def step(self, x, a):
        c, T = self.c, self.T
        rho = self.rho(x)
        variant_a = c.filter_variant == aseat.FilterVariant.A
        target3 = c.k1 / c.k2 * (a if variant_a else rho * a)
        target4 = c.k3 / c.k4 * x
        if not self.primed:
            self.x_prev, self.v = x, 0.0
            self.x3, self.x4 = target3, target4
            self.primed = True
        else:
            self.v = ((2 - self.wf * T) * self.v + 2 * self.wf * (x - self.x_prev)) / (
                2 + self.wf * T
            )
            self.x_prev = x
            p3 = c.k2 * c.omega_c_rad_per_s * (rho if variant_a else 1.0)
            self.x3 += (1 - math.exp(-p3 * T)) * (target3 - self.x3)
            self.x4 += (1 - math.exp(-c.k4 * c.omega_c_rad_per_s * T)) * (target4 - self.x4)
        K = list(c.K)
        if c.gain_schedule != aseat.GainSchedule.constant:
            # K(σ) = σ·K + (1 − σ)·K_stroke, σ = exp(−(|s|/b)^p) of the predicted stopping
            # point s = x + ẋ|ẋ|/(2a_p), or of x.
            s = x
            if c.gain_schedule == aseat.GainSchedule.stopping_point:
                s = x + self.v * abs(self.v) / (2 * c.stopping_deceleration_m_per_s2)
            sigma = math.exp(-((abs(s) / c.schedule_width_m) ** c.schedule_exponent))
            self.sigma = sigma
            K = [sigma * K[i] + (1 - sigma) * c.K_stroke[i] for i in range(4)]
        u = K[0] * x + K[1] * self.v + K[2] * self.x3 + K[3] * self.x4
        u = min(max(u, -c.u_max_V), c.u_max_V) * self.alpha
        if math.isfinite(c.slew_rate_V_per_s):
            du = c.slew_rate_V_per_s * T
            u = self.u_prev + min(max(u - self.u_prev, -du), du)
        self.u_prev = u
        return u, rho


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"filter_variant": "B", "rho_form": "rational", "slew_rate_V_per_s": 300.0},
        {"adaptive_rho": False, "fixed_rho": 0.5, "rate_filter_hz": 30.0, "u_max_V": 2.0},
        {
            "gain_schedule": "stopping_point",
            "K_stroke": [-60.0, -30.0, -0.5, 0.01],
            "schedule_width_m": 0.02,
            "schedule_exponent": 3.0,
            "stopping_deceleration_m_per_s2": 2.0,
        },
        {"gain_schedule": "deformation", "K_stroke": [-100.0, -40.0, 0.0, 0.0]},
    ],
    ids=[
        "default",
        "variant-B-rational-slew",
        "fixed-rho-saturating",
        "scheduled-stopping-point",
        "scheduled-deformation",
    ],
)
def test_cpp_matches_python_twin_sample_by_sample(kw):
    kw = dict(kw)
    if "filter_variant" in kw:
        kw["filter_variant"] = aseat.FilterVariant.__members__[kw["filter_variant"]]
    if "rho_form" in kw:
        kw["rho_form"] = aseat.RhoForm.__members__[kw["rho_form"]]
    if "gain_schedule" in kw:
        kw["gain_schedule"] = aseat.GainSchedule.__members__[kw["gain_schedule"]]
    cfg = config(**kw)
    cpp = aseat.AdaptiveWeightedController(cfg)
    py = PyDiscreteLaw(cfg)
    rng = np.random.default_rng(3)
    n = 4000
    t = np.arange(n) * TS
    x_b = 0.01 * np.sin(2 * math.pi * 1.3 * t)
    x = 0.03 * np.sin(2 * math.pi * 0.7 * t) + 0.002 * rng.standard_normal(n)
    a_d = 2.0 * np.sin(2 * math.pi * 2.9 * t) + 0.3 * rng.standard_normal(n)
    worst, rho_seen, saturated, sigma_seen = 0.0, [], 0, []
    for k in range(n):
        s = aseat.SensorSignals(
            time_s=t[k],
            sample_time_s=TS,
            platform_displacement_m=x_b[k],
            seat_displacement_m=x_b[k] + x[k],
            driver_acceleration_m_per_s2=a_d[k],
            seat_acceleration_m_per_s2=float("nan"),  # not used: the driver accelerometer feeds x3
        )
        out = cpp.step(s)
        u_py, rho_py = py.step(s.seat_displacement_m - s.platform_displacement_m, a_d[k])
        worst = max(worst, abs(out.command_V - u_py))
        assert abs(out.rho - rho_py) < 1e-14
        rho_seen.append(rho_py)
        if cfg.gain_schedule != aseat.GainSchedule.constant:
            assert abs(cpp.signals.sigma - py.sigma) < 1e-12
            sigma_seen.append(py.sigma)
        saturated += out.status == aseat.ControlStatus.saturated
    assert worst < 1e-12, worst
    if cfg.adaptive_rho:
        assert min(rho_seen) < 0.5  # the weight did vary
    if "u_max_V" in kw or "slew_rate_V_per_s" in kw:
        assert saturated > 0  # the limits were exercised
    if sigma_seen:
        assert min(sigma_seen) < 0.1 and max(sigma_seen) > 0.9  # the schedule went both ways


def test_python_api_and_errors():
    cfg = aseat.AdaptiveWeightedConfig(K=[1.0, 2.0, 3.0, 4.0])
    assert list(cfg.K) == [1.0, 2.0, 3.0, 4.0]
    ctrl = aseat.AdaptiveWeightedController(cfg)
    assert ctrl.name() == "adaptive_weighted" and ctrl.enabled
    ctrl.set_enabled(False)
    assert not ctrl.enabled
    out = ctrl.step(aseat.SensorSignals(seat_displacement_m=float("nan")))
    assert out.status == aseat.ControlStatus.invalid_input and out.command_V == 0.0
    assert ctrl.signals.status == aseat.ControlStatus.invalid_input
    with pytest.raises(ValueError, match="a_rho"):
        aseat.AdaptiveWeightedController(aseat.AdaptiveWeightedConfig(a_rho=0.0))
    with pytest.raises(ValueError, match="rate_filter_hz"):
        aseat.AdaptiveWeightedController(aseat.AdaptiveWeightedConfig(rate_filter_hz=300.0))
    with pytest.raises(TypeError):
        aseat.AdaptiveWeightedConfig(no_such_field=1.0)
    fixed = aseat.AdaptiveWeightedController(aseat.AdaptiveWeightedConfig(adaptive_rho=False))
    exc = sine(2.0, displacement_amplitude_m=0.005, duration_s=1.0)
    res = aseat.simulate(aseat.load_params("paper_nominal"), exc, fixed)
    assert res.ok and res.controller == "fixed_weight"
    assert np.all(res.rho[:-1] == 1.0)
