"""Soundness of the independent Theorem 1/2 reference in lmi_reference.py (math.md §2–3).

The reference is the yardstick for the C++ synthesis, so it is itself checked here: its matrices
against the math.md §2.6 test vector, its delay tools against closed forms (Lambert W) and an
independent Padé/python-control evaluation, and its LMIs by consequences that must hold for any
correct implementation: a feasible nominal design whose gain passes the analysis LMI and the
exact-delay checks, infeasibility at ρ_min = 0 and at an absurd delay, and a destabilising gain
rejected. Numbers quoted as references were produced by this module (CLARABEL 0.11, cvxpy 1.9).
"""

from __future__ import annotations

import math

import control
import lmi_reference as ref
import numpy as np
import pytest
from scipy.special import lambertw

# A small ε grid around the optimum keeps the run short; the full logspace(−2, 2, 9) grid gives the
# same γ_min for the nominal problem (the minimum is at ε = 1).
EPS_GRID = (0.316227766016838, 1.0, 3.16227766016838)


@pytest.fixture(scope="module")
def spec():
    return ref.nominal_spec()


@pytest.fixture(scope="module")
def design(spec):
    """γ_min of the nominal (ρ-only) problem and the gain at γ_des = 1.2·γ_min (math.md §3.7)."""
    g = ref.gamma_min(spec, eps_grid=EPS_GRID)
    gamma_des = 1.2 * g.gamma_min
    r = ref.theorem2_feasible(gamma_des, eps=g.eps, spec=spec)
    assert r.feasible, r.status
    return g, gamma_des, r


def test_augmented_matrices_match_math_md_test_vector(spec):
    # math.md §2.6 test vector [V]: m = 80, k_s = 4500, c_s = 426, k_u = k_u(h0) = 40.99,
    # ω_c = 50.27, k1..k4 = 1, ρ = 1.
    s = ref.augmented(1.0, 80.0, 4500.0, 426.0, ref.scissor_force_gain(0.15), spec)
    A = [
        [0, 1, 0, 0],
        [-56.25, -5.325, 0, 0],
        [-2827.4, -267.66, -50.27, 0],
        [50.27, 0, 0, -50.27],
    ]
    np.testing.assert_allclose(s.A, A, rtol=2e-4, atol=1e-12)
    np.testing.assert_allclose(s.B.ravel(), [0, 0.5124, 25.756, 0], rtol=1e-4)
    np.testing.assert_allclose(s.E, [[0, 0], [-1, 0.0125], [0, 0.6283], [0, 0]], rtol=1e-4)
    np.testing.assert_array_equal(s.C, [[0, 0, 1, 0], [0, 0, 0, 1]])
    # math.md §5 [V]: k_u(h0 ∓ x_max) = 39.52 / 43.18 N/V, u_max = 9.26 V; ρ(x_max) = 0.116.
    assert spec.k_u_bar == pytest.approx(43.18, abs=5e-3)
    assert ref.scissor_force_gain(0.11) == pytest.approx(39.52, abs=5e-3)
    assert spec.u_max == pytest.approx(9.26, abs=5e-3)
    assert ref.rho_of(0.04, spec) == pytest.approx(0.116, abs=5e-4)
    assert ref.rho_of(0.0, spec) == 1.0


def test_vertex_sets():
    assert len(ref.vertices(ref.full_box_spec())) == 32
    nom = ref.vertices(ref.nominal_spec())
    assert [v.params["rho"] for v in nom] == [0.1, 1.0]
    assert len(ref.vertices(ref.nominal_spec(a_rho=1.0))) == 1
    within = ref.nominal_spec(rho_interval="stroke")
    assert ref.rho_bounds(within)[0] == pytest.approx(0.1 + 0.9 * math.exp(-4.0))
    # Scaling leaves the transfer function invariant (apart from W on the input side).
    s = nom[1]
    ss = ref.scale(s, ref.nominal_spec())
    K = np.array([[80.0, -10.0, -0.3, 0.004]])
    om = np.logspace(-1, 3, 50)
    G = ref.closed_loop_response(K, s, 0.01, om, W=(1.0, 10.0))
    Gs = ref.closed_loop_response(K @ np.diag((0.04, 0.4, 1, 1)), ss, 0.01, om)
    np.testing.assert_allclose(G, Gs, rtol=1e-10, atol=1e-14)


def test_spectral_roots_match_lambert_w():
    # ẋ = −a x(t − τ): roots λ = W_k(−aτ)/τ; the rightmost is the principal branch. Stable iff
    # aτ < π/2.
    a = 1.0
    for tau in (0.3, 1.0, 1.5, 1.6, 3.0):
        exact = (lambertw(-a * tau, 0) / tau).real
        got = ref.rightmost_root(np.zeros((1, 1)), -a * np.ones((1, 1)), tau)
        assert got == pytest.approx(exact, abs=1e-8), tau
        assert (got < 0) == (a * tau < math.pi / 2)


def _pade_closed_loop(K, s: ref.System, tau: float, order: int):
    """Closed loop w → z with u(t − τ) replaced by a Padé approximant (python-control) of order
    `order` acting on u = K x: states [x; ξ], returned as a python-control StateSpace."""
    Ad, Bd, Cd, Dd = control.ssdata(control.ss(control.tf(*control.pade(tau, order))))
    n, q = s.A.shape[0], Ad.shape[0]
    A = np.block([[s.A + s.B @ Dd @ K, s.B @ Cd], [Bd @ K, Ad]])
    B = np.vstack([s.E, np.zeros((q, s.E.shape[1]))])
    C = np.hstack([s.C + s.D @ Dd @ K, s.D @ Cd])
    assert A.shape == (n + q, n + q)
    return control.ss(A, B, C, 0)


def test_delay_response_and_stability_match_pade():
    """Independent evaluation: Padé approximants of increasing order (python-control) converge to
    the exact-delay frequency response and to the spectral rightmost root."""
    spec = ref.nominal_spec()
    s = ref.vertices(spec)[1]
    tau = 0.01
    for K in (np.array([[80.0, -10.0, -0.3, 0.004]]), np.array([[0.0, -500.0, 0.0, 0.0]])):
        om = np.logspace(-1, 2.5, 40)
        exact = ref.closed_loop_response(K, s, tau, om)
        roots = []
        for order in (6, 10):
            cl = _pade_closed_loop(K, s, tau, order)
            roots.append(np.max(np.linalg.eigvals(cl.A).real))
            if order == 10 and roots[-1] < 0:
                resp = cl(1j * om)  # (n_z, n_w, n_om)
                np.testing.assert_allclose(np.moveaxis(resp, 2, 0), exact, rtol=1e-6, atol=1e-9)
        assert roots[0] == pytest.approx(roots[1], abs=1e-6)  # Padé converged
        assert ref.rightmost_root(s.A, s.B @ K, tau) == pytest.approx(roots[1], abs=1e-6)


def test_hinf_sweep_matches_dense_grid():
    spec = ref.nominal_spec()
    s = ref.vertices(spec)[1]
    K = np.zeros((1, 4))
    peak, w_peak = ref.hinf_sweep(K, s, 0.0, spec.W)
    sys = control.ss(s.A, s.E @ np.diag(spec.W), s.C, 0)
    om = np.linspace(0.5 * w_peak, 2 * w_peak, 20001)
    dense = np.linalg.svd(np.moveaxis(sys(1j * om), 2, 0), compute_uv=False)[:, 0].max()
    assert peak == pytest.approx(dense, rel=1e-6)
    assert peak == pytest.approx(1.7714, abs=1e-3)  # passive seat at ρ = 1 (this module)


def test_nominal_design_is_feasible(design, spec):
    g, gamma_des, r = design
    # Reference value of this module for the math.md §5 defaults (τ̄ = 10 ms, w_max = 0.05,
    # ρ ∈ [0.1, 1]): γ_min = 1.481 at ε = 1.
    assert g.gamma_min == pytest.approx(1.481, rel=5e-3)
    assert g.eps == 1.0
    # Physical lower bound: G1(0) = k1/k2 = 1 and a/ẍ_b → 1 at DC for any stabilising K.
    assert g.gamma_min > 1.0
    # Bracket: feasible at γ_min, infeasible 1 % below for every ε of the grid.
    assert g.result.feasible and g.result.max_eig_phi < 0
    for eps in EPS_GRID:
        assert not ref.theorem2_feasible(0.99 * g.gamma_min, eps=eps, spec=spec).feasible
    # The design constraints (33) hold: β K X Kᵀ ≤ u_max², β C_x X C_xᵀ ≤ x_max² (scaled).
    beta = gamma_des**2 * spec.w_max
    assert beta * (r.K_scaled @ r.X @ r.K_scaled.T).item() <= spec.u_max**2 * (1 + 1e-6)
    assert beta * 0.04**2 * r.X[0, 0] <= spec.x_max**2 * (1 + 1e-6)


def test_design_gain_passes_theorem1_and_exact_delay_checks(design, spec):
    g, gamma_des, r = design
    a = ref.theorem1_check(r.K, gamma_des, spec=spec)
    assert a.feasible, a
    # Theorem 1 has no ε bound, so it certifies at least what Theorem 2 did.
    assert ref.theorem1_gamma_min(r.K, spec=spec) <= gamma_des
    # Exact delay: stable for constant τ ∈ [0, τ̄] and ‖T_{w̃z}‖∞ ≤ γ, at the vertices and at
    # interior ρ (the certificate covers the whole interval).
    interior = [ref.augmented(rho, 80.0, 4500.0, 426.0, spec.k_u[0], spec) for rho in (0.3, 0.6)]
    post = ref.posterior_check(r.K, spec, systems=ref.vertices(spec) + interior)
    assert post.stable, post
    assert post.max_real_root < 0
    assert post.hinf <= gamma_des
    # DC: the acceleration channel transmits ẍ_b with gain 1 whatever K is.
    G0 = ref.closed_loop_response(r.K, ref.vertices(spec)[1], spec.tau_bar, np.array([1e-6]))
    assert abs(G0[0, 0, 0]) == pytest.approx(1.0, abs=1e-4)


def test_rho_min_zero_is_infeasible(design, spec):
    """At ρ = 0 the filter state x3 of variant A is decoupled (ẋ3 = 0) and observed by z1, so no
    K can make the closed loop asymptotically stable (math.md §2.3)."""
    _, gamma_des, _ = design
    s0 = ref.nominal_spec(rho_range=(0.0, 1.0))
    for gamma in (gamma_des, 10.0):
        for eps in (0.1, 1.0):
            r = ref.theorem2_feasible(gamma, eps=eps, spec=s0)
            assert not r.feasible, (gamma, eps)
            assert r.margin > 0


def test_absurd_delay_is_infeasible(design, spec):
    """τ̄ = 1 s at the γ that is comfortably feasible at 10 ms is infeasible for every ε. (K = 0 is
    stable for any delay, so τ̄ = 1 s does become feasible once γ exceeds what the passive seat
    certifies: ≈ 3 at ε = 0.01.)"""
    _, gamma_des, _ = design
    for eps in spec.eps_grid:
        assert not ref.theorem2_feasible(gamma_des, tau_bar=1.0, eps=eps, spec=spec).feasible, eps


def test_destabilising_gains_fail_the_checks(spec):
    # Positive velocity feedback: k_u·K2 = 820 N·s/m of negative damping > c_s = 426: unstable even
    # without delay.
    K_pos = np.array([0.0, 20.0, 0.0, 0.0])
    post = ref.posterior_check(K_pos, spec)
    assert not post.stable and math.isinf(post.hinf)
    assert ref.rightmost_root(ref.vertices(spec)[0].A, ref.vertices(spec)[0].B @ K_pos[None], 0) > 0
    assert not ref.theorem1_check(K_pos, 10.0, spec=spec).feasible
    assert math.isinf(ref.theorem1_gamma_min(K_pos, spec=spec))
    # Heavy skyhook-like damping (k_u·|K2|/m ≈ 256 1/s): stable at τ = 0, destabilised by τ̄ = 10 ms
    # (for ẍ = −g ẋ(t − τ) the bound is g τ < π/2).
    K_sky = np.array([0.0, -500.0, 0.0, 0.0])
    v = ref.vertices(spec)[1]
    assert ref.rightmost_root(v.A, v.B @ K_sky[None], 0.0) < 0
    assert ref.rightmost_root(v.A, v.B @ K_sky[None], spec.tau_bar) > 0
    assert not ref.posterior_check(K_sky, spec).stable
    assert not ref.theorem1_check(K_sky, 10.0, spec=spec).feasible


def test_target_gain_pass_returns_a_reachable_target_and_certifies_an_unreachable_one(design, spec):
    """Consequences of the second pass (min μ ≥ (K̃ − K̃_t) X (K̃ − K̃_t)ᵀ over (32)–(33)): a target
    that is itself a certified gain at γ is returned (μ* = 0 forces K̃ = K̃_t since X ≻ 0), and for
    a target outside the certified set (3× the pass-1 gain) the pass returns a gain that Theorem 1
    certifies at γ, with μ* > 0 and no farther than the pass-1 point, which is feasible for it.
    (CLARABEL stops with a SolverError on some far targets, e.g. K_t = [0, −100, 0, 0]: the
    reference then reports solver_error, which a test would see as not feasible.)"""
    g, gamma_des, r = design
    reach = ref.theorem2_target_gain(gamma_des, g.eps, r.K, spec)
    assert reach.feasible, reach.status
    assert reach.mu < 1e-6  # CLARABEL's tolerances ~1e-9 on the scaled variables
    np.testing.assert_allclose(reach.K, r.K, rtol=1e-3, atol=1e-3 * np.abs(r.K).max())
    K_far = 3.0 * r.K.ravel()
    far = ref.theorem2_target_gain(gamma_des, g.eps, K_far, spec)
    assert far.feasible, far.status
    assert far.mu > 1e-2
    assert ref.theorem1_check(far.K, gamma_des, spec=spec).feasible
    # The pass-1 point (X_r, Y_r, …) meets (32)–(33) with margin 2e-3 ≫ 1e-7, so it is a
    # candidate of the pass: the optimum is at most its distance (1e-6 for solver tolerance).
    assert r.max_eig_phi < -10 * ref.STRICT_MARGIN
    Kt = K_far[None] @ np.diag(spec.S)
    dist = ((r.K_scaled - Kt) @ r.X @ (r.K_scaled - Kt).T).item()
    assert far.mu <= dist * (1 + 1e-6)
