"""A posteriori checks of a gain (C++ cpp/synthesis/posterior_check) against independent
references: scipy's Lambert W for the scalar delay equation, the numpy/cvxpy reference module
lmi_reference.py (rightmost_root, hinf_sweep, posterior_check) on the seat problem over the full
32-vertex box, scipy's bounded scalar optimiser for the peak frequency, and Parseval's integral of
the exact-delay frequency response (the reference's closed_loop_response) for the worst-case |u|
and |x|."""

from __future__ import annotations

import math

import lmi_reference as ref
import numpy as np
import pytest
from scipy.integrate import simpson
from scipy.optimize import minimize_scalar
from scipy.special import lambertw

from activeseat import _core

# A gain of the nominal Theorem-2 design (u = K x, physical units: V/m, V s/m, V s²/m, V).
K_NOMINAL = np.array([52.07, -23.94, -0.8065, 0.0047])


@pytest.fixture(scope="module")
def box():
    """The full §3.5 box in both implementations (same defaults, 32 vertices, same order)."""
    return _core.DesignSpec(), ref.full_box_spec()


@pytest.fixture(scope="module")
def checked(box):
    spec, _ = box
    opts = _core.PosteriorCheckOptions(tau_grid_points=5, hinf_on_tau_grid=True)
    return _core.check_posterior(K_NOMINAL, spec, opts)


def _match(v, s: ref.System) -> bool:
    p = s.params
    q = v.point
    return all(
        math.isclose(a, b, rel_tol=1e-12)
        for a, b in (
            (q.rho, p["rho"]),
            (q.m_kg, p["m"]),
            (q.k_s_N_per_m, p["k_s"]),
            (q.c_s_N_s_per_m, p["c_s"]),
            (q.k_u_N_per_V, p["k_u"]),
        )
    )


def test_scalar_delay_roots_match_lambert_w():
    # ẋ = −b x(t − τ): rightmost root W0(−bτ)/τ, stable iff bτ < π/2.
    b = 1.0
    for tau in (0.3, 1.0, 1.5, math.pi / 2, 1.6, 3.0):
        exact = lambertw(-b * tau, 0) / tau
        r = _core.delay_rightmost_root(np.zeros((1, 1)), -b * np.ones((1, 1)), tau)
        assert r.converged and r.newton_refined
        assert r.real == pytest.approx(exact.real, abs=1e-10), tau
        assert r.root.imag == pytest.approx(abs(exact.imag), abs=1e-9), tau
        if not math.isclose(b * tau, math.pi / 2):
            assert (r.real < 0) == (b * tau < math.pi / 2)


def test_hinf_of_first_order_with_delay_and_second_order_peak():
    # ẋ = −a x + w, z = c x(t − τ): |e^{−jωτ}| = 1, so ‖G‖∞ = c/a for every τ.
    a, c = 2.0, 3.0
    s = _core.DelaySystem(A0=[[-a]], A1=[[0.0]], E=[[1.0]], C0=[[0.0]], C1=[[c]])
    sweep = _core.FrequencySweepOptions(omega_min_rad_per_s=1e-6)
    for tau in (0.0, 0.01, 0.3):
        assert _core.delay_hinf_norm(s, tau, sweep).norm == pytest.approx(c / a, rel=1e-10)
    # ẍ + 2ζω0 ẋ + ω0² x = w: peak 1/(2ζ√(1−ζ²)ω0²).
    w0, z = 6.0, 0.1
    s2 = _core.DelaySystem(
        A0=[[0, 1], [-(w0**2), -2 * z * w0]], A1=np.zeros((2, 2)), E=[[0], [1]], C0=[[1, 0]]
    )
    p = _core.delay_hinf_norm(s2, 0.0)
    assert p.norm == pytest.approx(1 / (2 * z * math.sqrt(1 - z * z) * w0**2), rel=1e-10)
    assert p.omega_rad_per_s == pytest.approx(w0 * math.sqrt(1 - 2 * z * z), rel=1e-6)


def test_energy_to_peak_of_first_order_matches_gramian():
    # ẋ = −a x + b w, y = x: sup |y| over ‖w‖₂² ≤ E is sqrt(E b²/(2a)).
    a, b, e = 4.0, 1.5, 0.05
    s = _core.DelaySystem(A0=[[-a]], A1=[[0.0]], E=[[b]], C0=[[1.0]])
    r = _core.delay_energy_to_peak(s, 0.0, e, a)
    exact = math.sqrt(e * b * b / (2 * a))
    assert r.converged
    assert r.peak[0] == pytest.approx(exact, rel=1e-8)
    assert r.simulated_peak[0] == pytest.approx(exact, rel=1e-6)


def test_seat_vertices_and_roots_match_reference(box, checked):
    spec, rspec = box
    rverts = ref.vertices(rspec)
    assert len(checked.vertices) == len(rverts) == 32
    taus = np.linspace(0.0, rspec.tau_bar, 5)
    np.testing.assert_allclose(checked.tau_grid_s, taus, rtol=0, atol=1e-15)
    K = K_NOMINAL.reshape(1, 4)
    worst = 0.0
    for v, s in zip(checked.vertices, rverts, strict=True):
        assert _match(v, s)
        for k, tau in enumerate(taus):
            if k in (2, 3):  # the reference is slow (numpy eig at N = 24, 48); τ̄/2, 3τ̄/4 skipped
                continue
            r_ref = ref.rightmost_root(s.A, s.B @ K, float(tau))
            assert v.roots[k].converged
            worst = max(worst, abs(v.roots[k].real - r_ref))
            assert v.roots[k].real == pytest.approx(r_ref, abs=1e-6)
        assert v.stable == (v.max_real < 0)
    print(f"max |Re λ (C++) − Re λ (reference)| = {worst:.2e} 1/s")


def test_seat_hinf_matches_reference_sweep(box, checked):
    _, rspec = box
    K = K_NOMINAL.reshape(1, 4)
    taus = np.linspace(0.0, rspec.tau_bar, 5)
    rel = []
    for v, s in zip(checked.vertices, ref.vertices(rspec), strict=True):
        if not v.stable:
            assert math.isinf(v.hinf)
            continue
        for k, tau in enumerate(taus):
            h_ref, w_ref = ref.hinf_sweep(K, s, float(tau), rspec.W)
            h = v.hinf_per_tau[k]
            # The reference sweep is a lower bound (grid + linear refinement): C++ ≥ it, close.
            assert h >= h_ref * (1 - 1e-12)
            assert h == pytest.approx(h_ref, rel=1e-4)
            rel.append(h / h_ref - 1)

            # Independent local maximisation of the reference's σ_max(G(jω)) near its peak.
            def neg(lw, s=s, tau=tau):
                g = ref.closed_loop_response(K, s, float(tau), np.array([math.exp(lw)]), rspec.W)
                return -np.linalg.svd(g[0], compute_uv=False)[0]

            opt = minimize_scalar(
                neg,
                bounds=(math.log(w_ref) - 0.05, math.log(w_ref) + 0.05),
                method="bounded",
                options={"xatol": 1e-10},
            )
            assert h == pytest.approx(-opt.fun, rel=1e-8)
        assert v.hinf == pytest.approx(max(v.hinf_per_tau), rel=0)
    print(f"C++ / reference sweep − 1: max {max(rel):.2e}, mean {np.mean(rel):.2e}")


def test_seat_summary_matches_reference_posterior_check(box, checked):
    _, rspec = box
    taus = np.array([0.0, rspec.tau_bar])  # the ends of the C++ grid
    r = ref.posterior_check(K_NOMINAL, rspec, taus=taus)
    ends = [0, len(checked.tau_grid_s) - 1]
    max_real = max(v.roots[k].real for v in checked.vertices for k in ends)
    assert all(v.stable for v in checked.vertices) == r.stable
    assert max_real == pytest.approx(r.max_real_root, abs=1e-6)
    if r.stable:
        hinf, worst, k_worst = max(
            (v.hinf_per_tau[k], v, k) for v in checked.vertices for k in ends
        )  # fmt: skip
        assert hinf == pytest.approx(r.hinf, rel=1e-4)
        assert checked.tau_grid_s[k_worst] == r.worst["tau"]
        assert worst.point.rho == r.worst["rho"] and worst.point.m_kg == r.worst["m"]
        assert worst.point.k_s_N_per_m == r.worst["k_s"]
        assert worst.point.c_s_N_s_per_m == r.worst["c_s"]
        assert worst.point.k_u_N_per_V == pytest.approx(r.worst["k_u"], rel=1e-12)
    print(checked.message)


def _parseval_peaks(K, s: ref.System, tau: float, W, w_max: float):
    """sqrt(w_max · ∫‖h_i‖²) for u = K x and x1 in the frequency domain with the exact delay:
    ∫‖h_i‖² dt = (1/π) ∫₀^∞ ‖G_i(jω)‖² dω (Parseval), G from the reference's closed-loop response.
    Simpson on ln ω ∈ [ln 1e-4, ln 1e5]; [0, 1e-4] as ‖G(0)‖²·1e-4; above 1e5 the leading term
    ‖C E W‖²/ω² of the strictly proper response (tail ‖C E W‖²/Ω)."""
    K = K.reshape(1, 4)
    C = np.vstack([K, s.Cx])
    sys_out = ref.System(s.params, s.A, s.B, s.E, C, np.zeros((2, 1)), s.Cx)
    lo, hi = 1e-4, 1e5
    nu = np.linspace(math.log(lo), math.log(hi), 40001)
    om = np.exp(nu)
    G = ref.closed_loop_response(K, sys_out, tau, om, W)  # (n_om, 2 outputs, 2 channels)
    f = (np.abs(G) ** 2).sum(axis=2) * om[:, None]
    integral = simpson(f, x=nu, axis=0)
    G0 = ref.closed_loop_response(K, sys_out, tau, np.array([0.0]), W)[0]
    low = (np.abs(G0) ** 2).sum(axis=1) * lo
    tail = ((C @ s.E @ np.diag(W)) ** 2).sum(axis=1) / hi
    energy = (integral + low + tail) / math.pi
    return np.sqrt(w_max * energy)


def test_seat_worst_case_peaks_match_parseval_integral(box, checked):
    spec, rspec = box
    errs = []
    for v, s in zip(checked.vertices, ref.vertices(rspec), strict=True):
        if not v.stable:
            continue
        assert [p.tau_s for p in v.peaks] == [rspec.tau_bar, 0.0]
        for p in v.peaks:
            assert p.converged
            u_ref, x_ref = _parseval_peaks(K_NOMINAL, s, p.tau_s, rspec.W, rspec.w_max)
            assert p.u_peak_V == pytest.approx(u_ref, rel=1e-6)
            assert p.x_peak_m == pytest.approx(x_ref, rel=1e-6)
            # The time-reversed impulse response attains the bound in simulation.
            assert p.u_peak_simulated_V == pytest.approx(p.u_peak_V, rel=1e-5)
            assert p.x_peak_simulated_m == pytest.approx(p.x_peak_m, rel=1e-5)
            errs += [abs(p.u_peak_V / u_ref - 1), abs(p.x_peak_m / x_ref - 1)]
        assert v.u_peak_V == max(p.u_peak_V for p in v.peaks)
        assert v.within_limits == (v.u_peak_V <= _core.u_max(spec) and v.x_peak_m <= spec.x_max_m)
    assert checked.u_max_V == pytest.approx(rspec.u_max, rel=1e-12)
    print(f"worst-case peaks vs Parseval integral: max rel. error {max(errs):.2e}")


@pytest.mark.parametrize("K", [[0.0, 50.0, 0.0, 0.0], [500.0, 0.0, 0.0, 0.0]])
def test_destabilising_gain_fails(box, K):
    spec, rspec = box
    opts = _core.PosteriorCheckOptions(tau_grid_points=3, gamma=10.0)
    r = _core.check_posterior(np.array(K), spec, opts)
    assert r.status == _core.PosteriorStatus.failed
    assert not r.all_stable and not r.hinf_within_gamma and not r.within_limits
    assert not r.passed()
    # The reference at the first vertex (its root finder is slow): same verdict, same root.
    s = ref.vertices(rspec)[0]
    Kr = np.array(K).reshape(1, 4)
    for k, tau in enumerate(r.tau_grid_s):
        r_ref = ref.rightmost_root(s.A, s.B @ Kr, tau)
        assert r_ref > 0
        assert r.vertices[0].roots[k].real == pytest.approx(r_ref, abs=1e-6 * max(1, r_ref))


def test_gamma_comparison_and_coverage(box, checked):
    spec, _ = box
    stable_max = checked.max_hinf
    opts = _core.PosteriorCheckOptions(
        tau_grid_points=5, hinf_on_tau_grid=True, gamma=stable_max * (1 + 1e-9)
    )
    assert _core.check_posterior(K_NOMINAL, spec, opts).hinf_within_gamma
    opts.gamma = stable_max * (1 - 1e-6)
    r = _core.check_posterior(K_NOMINAL, spec, opts)
    assert not r.hinf_within_gamma and r.status == _core.PosteriorStatus.failed
    # A certificate over the ρ = 1 half of the box covers exactly those 16 vertices.
    cert = _core.DesignSpec(a_rho=1.0)
    opts.certified_spec = cert
    r = _core.check_posterior(K_NOMINAL, spec, opts)
    assert r.covered_count == 16
    assert [v.covered for v in r.vertices] == [v.point.rho == 1.0 for v in r.vertices]
    assert r.max_hinf_covered == max(v.hinf for v in r.vertices if v.point.rho == 1.0)


def test_invalid_input_raises_value_error_naming_the_field(box):
    spec, _ = box
    with pytest.raises(ValueError, match="options.tau_grid_points"):
        _core.check_posterior(K_NOMINAL, spec, _core.PosteriorCheckOptions(tau_grid_points=1))
    with pytest.raises(ValueError, match="options.covered"):
        _core.check_posterior(K_NOMINAL, spec, _core.PosteriorCheckOptions(covered=[True]))
    with pytest.raises(ValueError, match=r"K\[2\]"):
        _core.check_posterior(np.array([1.0, 0.0, math.nan, 0.0]), spec)
    with pytest.raises(ValueError, match="tau_bar_s"):
        _core.check_posterior(K_NOMINAL, _core.DesignSpec(tau_bar_s=-0.01))
    with pytest.raises(ValueError, match="A1"):
        _core.delay_rightmost_root(np.zeros((2, 2)), np.zeros((1, 1)), 0.1)


def test_result_is_a_value_with_snake_case_attributes(checked):
    assert _core.PosteriorCheckResult is type(checked)
    assert checked.status in (
        _core.PosteriorStatus.passed,
        _core.PosteriorStatus.failed,
        _core.PosteriorStatus.not_converged,
    )
    assert checked.elapsed_s > 0 and checked.stability_time_s > 0
    v = checked.vertices[0]
    for name in ("point", "m_d_kg", "covered", "roots", "stable", "hinf", "hinf_omega_rad_per_s",
                 "hinf_tau_s", "peaks", "u_peak_V", "x_peak_m", "within_limits"):  # fmt: skip
        assert hasattr(v, name), name
    np.testing.assert_array_equal(checked.K, K_NOMINAL)
