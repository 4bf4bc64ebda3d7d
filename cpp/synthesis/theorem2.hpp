// Theorem 2 of math.md §3.4: state-feedback synthesis u = K x for the delayed, constrained,
// vertex-robust H∞ problem, as an SDP on the scaled system (§3.5), solved with the backend of
// SdpOptions::backend (DSDP by default).
#pragma once

#include "plant/plant_params.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/sdp_solver.hpp"
#include "synthesis/synthesis_result.hpp"

namespace activeseat {

/// Strictness margin of the LMIs of SolveTheorem2 (after scaling): X, Z̄ ⪰ margin·I, the
/// constraints (33) ⪯ −margin·I, and Φ̄_i counts as negative definite iff λ_max(Φ̄_i) ≤ −margin.
inline constexpr double kTheorem2StrictMargin = 1e-8;

/// Solves (32)–(33) at the given γ, ε (and the spec's τ̄, w_max, u_max = UMax(spec), x_max) over
/// every vertex of `spec` (EnumerateVertices) with one common (X, Z̄, Y, N̄1, N̄2) on the scaled
/// system. The SDP is the always-feasible margin problem: minimise t s.t. Φ̄_i ⪯ t·I for all i,
/// X, Z̄ ≻ 0, (33) ≺ 0; the status is kFeasible iff the recomputed λ_max(Φ̄_i) ≤ −margin for
/// every vertex and the other LMIs hold by recomputed eigenvalues, whatever DSDP reports. K =
/// Y X⁻¹ is unscaled (UnscaleGain). For τ̄ = 0 the N- and Z̄-columns are dropped (delay-free
/// bounded-real LMI with A + BK; Z̄, N̄1, N̄2 are then zero). `plant` is validated together with
/// `spec` (its data are already in `spec`; kept for the API of later slices). Throws ConfigError
/// only for invalid input (spec, γ ≤ 0, ε ≤ 0, non-finite, options); an infeasible problem is a
/// status.
SynthesisResult SolveTheorem2(const PlantParams& plant, const DesignSpec& spec, double gamma,
                              double epsilon, const SdpOptions& options = {});

/// The second pass of the design (math.md §3.7 step 2, §6 item 10): at a fixed γ (typically
/// (1 + δ)·γ_min) and ε, among all points of (32)–(33) — imposed strictly, Φ̄_i ⪯ −margin·I —
/// pick the one whose gain is closest to `target_gain` K_t in the X-weighted sense:
///   minimise μ  s.t.  [[μ, Ỹ − K̃_t X], [*, X]] ⪰ 0   ⇔   (K̃ − K̃_t) X (K̃ − K̃_t)ᵀ ≤ μ,
/// with K̃ = Ỹ X⁻¹ and K̃_t = K_t S on the scaled system. The problem is convex; X is bounded below
/// by the bounded-real part of (32), so μ is a genuine distance. K_t = 0 gives the minimum
/// X-weighted gain (a gain bound that keeps K away from the high-gain limit of the feasible set).
/// `target_gain` is physical [V/m, V·s/m, V·s²/m, V/m]. The result is kFeasible iff every LMI holds
/// by recomputed eigenvalues; an empty feasible set is kInfeasible. `margins` adds "target" (μ).
SynthesisResult SolveTheorem2TargetGain(const PlantParams& plant, const DesignSpec& spec,
                                        double gamma, double epsilon,
                                        const Eigen::RowVector4d& target_gain,
                                        const SdpOptions& options = {});

/// The scheduled second pass (issue 13, lpv.md §1–3): a gain K(σ) = Σ_j λ_j(σ)·K_j with one
/// Ỹ_j per target K_tj and one common (X, Z̄, N̄1, N̄2), so K_j = Ỹ_j X⁻¹ and, since Ỹ(σ) is affine
/// in σ with X constant, K(σ) = Ỹ(σ)X⁻¹ is the same convex combination of the K_j. Φ̄_ij ≺ 0 at
/// every vertex i and gain vertex j and (33) for every Ỹ_j: the delayed term B_i·Ỹ(σ(t − τ))
/// enters Φ̄ affinely, and the vertex test covers every pair (ρ(t), σ(t − τ)) of the box (lpv.md
/// §3), for any scheduling signal within [0, 1]. Minimises Σ_j w_j·μ_j with μ_j ≥ (K̃_j − K̃_tj)
/// X (K̃_j − K̃_tj)ᵀ (`target_weights` w_j > 0, all 1 when empty): a larger w_j keeps K_j closer
/// to its target. The result's K is K_0 and K_vertices holds every K_j. With one target it is
/// SolveTheorem2TargetGain.
SynthesisResult SolveTheorem2ScheduledTargetGain(const PlantParams& plant, const DesignSpec& spec,
                                                 double gamma, double epsilon,
                                                 const GainVertices& target_gains,
                                                 const std::vector<double>& target_weights = {},
                                                 const SdpOptions& options = {});

/// The γ bound of Theorem 2 at ε: one SDP with g = γ² a decision variable, minimise g subject to
/// Φ̄_i(g) ≺ 0 at every vertex and X, Z̄ ≻ 0, *without* the constraints (33) (their β = γ²w_max
/// makes them non-convex in γ). Since (33) only removes points, √g_min ≤ γ_min(ε). The result's
/// gamma is √g of the verified point (kFeasible: the recomputed Φ̄_i hold at that γ, which is
/// then an upper bound of the unconstrained minimum); gamma_lower_bound is √(g − gap·(2 + 2g))
/// from the backend's relative gap, a lower bound of γ_min(ε) (NaN if the gap is unknown or
/// above 1e-2). kInfeasible if DSDP proves that no gain meets Φ̄_i ≺ 0 at any γ.
SynthesisResult Theorem2GammaBound(const PlantParams& plant, const DesignSpec& spec, double epsilon,
                                   const SdpOptions& options = {});

/// How MinimizeGamma searches γ for each ε.
enum class GammaSearchMethod {
  /// Theorem2GammaBound first: skip ε if its lower bound γ_lb cannot beat the incumbent; else
  /// the scan starts at max(√g, γ_lb)·(1 + rel_tol/2) (then the coarse grid above it) and
  /// bisects down to γ_lb. When (33) is inactive the first value is feasible and at most one or
  /// two bisection steps remain: 2–4 solves per ε.
  kBoundThenVerify,
  /// The coarse scan and geometric bisection alone (about 9 solves per ε).
  kScanBisection,
};

/// γ_min of Theorem 2. For each ε of spec.epsilon_grid (with the default method, after the
/// bound of kBoundThenVerify), a coarse γ scan (1, 1.25, 1.6, 2, 3, 5, 10, 30, 100) finds the
/// first feasible γ (feasibility is not monotone in γ since β = γ²w_max), then a geometric
/// bisection between it and the previous grid value to relative width `rel_tol`. An ε whose
/// bracket cannot beat the incumbent is not bisected. Returns the best (smallest γ)
/// verified-feasible result, with iterations, solve_time_s and solve_count summed over all
/// solves; kInfeasible (message naming the search) if no γ of the grid is feasible.
SynthesisResult MinimizeGamma(const PlantParams& plant, const DesignSpec& spec,
                              double rel_tol = 1e-3,
                              GammaSearchMethod method = GammaSearchMethod::kBoundThenVerify);

/// τ̄_max of Theorem 2 at a fixed γ (math.md §3.5, "τ̄_max for a given γ can also be found by
/// bisection"): a τ̄ counts as feasible if SolveTheorem2 is feasible for some ε of
/// spec.epsilon_grid (tried in order, first success wins). Starting from spec.tau_bar_s the
/// bracket is found by doubling (up to `tau_limit_s`) or halving (down to 1e-5 s), then bisected
/// to relative width `rel_tol`. Returns the feasible result at the largest τ̄ found (its tau_bar
/// field is τ̄_max), kInfeasible if no τ̄ ≥ 1e-5 s is feasible, with solve counts and times
/// summed. Feasibility in τ̄ is assumed monotone (a certificate for τ̄ holds for any smaller
/// bound), which the bisection needs.
SynthesisResult MaximizeTauBar(const PlantParams& plant, const DesignSpec& spec, double gamma,
                               double rel_tol = 1e-2, double tau_limit_s = 1.0);

}  // namespace activeseat
