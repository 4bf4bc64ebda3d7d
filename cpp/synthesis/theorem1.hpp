// Theorem 1 of math.md §3.3: analysis of a given state-feedback gain u = K x for the delayed,
// constrained, vertex-robust H∞ problem, as an SDP on the scaled system (§3.5), solved with the
// backend of SdpOptions::backend (DSDP by default; CertifyGain always uses DSDP).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "synthesis/design_spec.hpp"
#include "synthesis/sdp_solver.hpp"
#include "synthesis/synthesis_result.hpp"

namespace activeseat {

/// Strictness margin of the LMIs of CheckTheorem1 (after scaling), as kTheorem2StrictMargin.
inline constexpr double kTheorem1StrictMargin = 1e-8;

/// Outcome of a Theorem 1 analysis of a fixed gain. Starts at kNotRun. The certificate
/// (P, Z, N1, N2) is on the scaled system x = S x̃ (math.md §3.5).
struct CertificationResult {
  SynthesisStatus status = SynthesisStatus::kNotRun;  ///< outcome of the analysis
  std::string message = "certification not run";      ///< what happened, in words
  double gamma = std::nan("");                        ///< the certified (or tested) γ [-]
  double tau_bar = std::nan("");                      ///< τ̄ [s]
  bool with_constraints = true;  ///< whether (16) (|u| ≤ u_max, |x| ≤ x_max) was imposed
  Eigen::RowVector4d K = Eigen::RowVector4d::Constant(std::nan(""));  ///< the analysed gain
  /// For a scheduled gain: every vertex gain (K is then the first); empty for a constant gain.
  GainVertices K_vertices;
  Eigen::Matrix4d P = Eigen::Matrix4d::Constant(std::nan(""));   ///< P of Theorem 1 (scaled)
  Eigen::Matrix4d Z = Eigen::Matrix4d::Constant(std::nan(""));   ///< Z of Theorem 1 (scaled)
  Eigen::Matrix4d N1 = Eigen::Matrix4d::Constant(std::nan(""));  ///< N1 of Theorem 1 (scaled)
  Eigen::Matrix4d N2 = Eigen::Matrix4d::Constant(std::nan(""));  ///< N2 of Theorem 1 (scaled)
  /// Recomputed margins: "P", "Z", "phi[i]" per vertex, "u_max", "x_max" (LmiMargin convention).
  std::vector<SynthesisMargin> margins;
  int iterations = 0;         ///< interior-point iterations (summed over solves)
  double solve_time_s = 0.0;  ///< wall-clock time of the SDP solves (summed) [s]
  int vertex_count = 0;       ///< vertices of the box of the spec
  int solve_count = 0;        ///< SDP solves behind this result

  bool certified() const { return status == SynthesisStatus::kFeasible; }
  double MinMargin() const {
    double m = std::nan("");
    for (const auto& x : margins)
      if (!(m <= x.margin)) m = x.margin;
    return m;
  }
};

/// Theorem 1 at a fixed γ: searches P ≻ 0, Z ≻ 0, N1, N2 with Φ_i ≺ 0 (15) at every vertex of
/// `spec` (EnumerateVertices) and, if `with_constraints`, (16) for u_max = UMax(spec), x_max and
/// β = γ²·w_max. Solved as the always-feasible margin SDP min t s.t. Φ_i ⪯ t·I; certified iff the
/// recomputed λ_max(Φ_i) ≤ −margin/2 for every vertex and the other LMIs hold by recomputed
/// eigenvalues. τ̄ = 0 is the delay-free bounded-real lemma of A + BK (Z, N1, N2 dropped, zero).
/// K is the physical gain [V/m, V·s/m, V·s²/m, V/m]; it is scaled internally (ScaleGain).
/// Throws ConfigError for invalid input (spec, γ ≤ 0, non-finite K, options); a gain that cannot
/// be certified is a status.
CertificationResult CheckTheorem1(const DesignSpec& spec, const Eigen::RowVector4d& K, double gamma,
                                  bool with_constraints = true, const SdpOptions& options = {});

/// Theorem 1 for a scheduled gain (lpv.md §2–3): one common (P, Z, N1, N2) with Φ_ij ≺ 0 at every
/// plant vertex i and gain vertex j, and (16) for every K_j. Φ is affine in the delayed gain
/// K(σ(t − τ)) and the plant matrices are multi-affine in (ρ(t), θ), so the vertex test covers
/// every σ(t − τ) in the hull of the K_j together with every ρ(t) of the box, whatever their rates
/// and however they are related: any measured scheduling signal within [0, 1] is covered.
/// vertex_count is plant vertices × gain vertices. Throws as CheckTheorem1.
CertificationResult CheckTheorem1(const DesignSpec& spec, const GainVertices& K, double gamma,
                                  bool with_constraints = true, const SdpOptions& options = {});

/// The smallest γ that Theorem 1 certifies for K (within rel_tol): one SDP minimising γ² subject
/// to (15) alone gives γ_lb (a lower bound when DSDP verifies its optimum; otherwise the scan
/// starts at γ_lb/2); with constraints, a scan upwards to 100·γ_lb to the first certified γ is
/// followed by bisection (SmallestFeasibleGamma).
/// Returns the certified result (kFeasible, smallest γ), or kInfeasible with a message saying
/// whether (15) itself or the constraints (16) fail. Timings and counts are summed.
CertificationResult CertifyGain(const DesignSpec& spec, const Eigen::RowVector4d& K,
                                bool with_constraints = true, double rel_tol = 1e-3);

/// CertifyGain of a scheduled gain (the vertex form of CheckTheorem1 above).
CertificationResult CertifyGain(const DesignSpec& spec, const GainVertices& K,
                                bool with_constraints = true, double rel_tol = 1e-3);

}  // namespace activeseat
