// Outcome of one Theorem 2 synthesis (math.md §3.4): status, the fixed scalars of the solve, the
// gain and the certificate, and the verified (recomputed) LMI margins.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

namespace activeseat {

/// The vertex gains of a scheduled gain K(σ) = Σ_j λ_j(σ)·K_j (convex weights): for the law
/// K(σ) = σ·K + (1 − σ)·K_stroke, σ ∈ [0, 1], the two gains {K, K_stroke}. A single entry is a
/// constant gain. Physical units [V/m, V·s/m, V·s²/m, V/m].
using GainVertices = std::vector<Eigen::RowVector4d>;

/// Outcome of a synthesis. Starts at kNotRun.
enum class SynthesisStatus {
  kNotRun,    ///< nothing solved yet
  kFeasible,  ///< the returned certificate satisfies every LMI by recomputed eigenvalues
  /// the SDP was solved and its optimum violates (32) (no certificate at this γ, ε, τ̄)
  kInfeasible,
  /// the backend stopped without a verified solution and without a verified optimum
  kNumericalTrouble,
};

/// Short lower-case name of `status`, e.g. "numerical_trouble".
inline const char* SynthesisStatusName(SynthesisStatus status) {
  switch (status) {
    case SynthesisStatus::kNotRun:
      return "not_run";
    case SynthesisStatus::kFeasible:
      return "feasible";
    case SynthesisStatus::kInfeasible:
      return "infeasible";
    case SynthesisStatus::kNumericalTrouble:
      return "numerical_trouble";
  }
  return "unknown";
}

/// Recomputed margin of one LMI of the synthesis at the returned point, in the convention of
/// LmiMargin: λ_min(−M) for M ≺ 0 (= −λ_max(M)), λ_min(M) for M ≻ 0. Positive means it holds.
struct SynthesisMargin {
  std::string name;              ///< "X", "Zbar", "phi[i]" (vertex i), "u_max", "x_max"
  double margin = std::nan("");  ///< recomputed margin; > 0: holds
};

/// Result of SolveTheorem2 / MinimizeGamma.
struct SynthesisResult {
  SynthesisStatus status = SynthesisStatus::kNotRun;  ///< outcome of the synthesis
  std::string message = "synthesis not run";          ///< what happened, in words
  double gamma = std::nan("");                        ///< γ of the solve [-]
  double epsilon = std::nan("");  ///< ε of the bound −XZ̄⁻¹X ≤ ε²Z̄ − 2εX [-]
  double tau_bar = std::nan("");  ///< τ̄ [s]
  /// K = Ỹ X̃⁻¹ S⁻¹, the physical gain u = K x [V/m, V·s/m, V·s²/m, V/-] (NaN unless feasible or
  /// a point was computed).
  Eigen::RowVector4d K = Eigen::RowVector4d::Constant(std::nan(""));
  /// Scheduled synthesis only: the gain at every gain vertex, K_j = Y_j X⁻¹ (K is the first).
  GainVertices K_vertices;
  // Certificate on the scaled system (x = S x̃, w = W w̃); empty if no point was computed.
  Eigen::Matrix4d X = Eigen::Matrix4d::Constant(std::nan(""));        ///< X of Theorem 2 (scaled)
  Eigen::Matrix4d Zbar = Eigen::Matrix4d::Constant(std::nan(""));     ///< Z̄ of Theorem 2 (scaled)
  Eigen::RowVector4d Y = Eigen::RowVector4d::Constant(std::nan(""));  ///< Y of Theorem 2 (scaled)
  Eigen::Matrix4d N1bar = Eigen::Matrix4d::Constant(std::nan(""));  ///< N̄1 of Theorem 2 (scaled)
  Eigen::Matrix4d N2bar = Eigen::Matrix4d::Constant(std::nan(""));  ///< N̄2 of Theorem 2 (scaled)
  /// The recomputed margin of every LMI (see SynthesisMargin), in the order stated.
  std::vector<SynthesisMargin> margins;
  int iterations = 0;         ///< interior-point iterations (summed over solves for MinimizeGamma)
  double solve_time_s = 0.0;  ///< wall-clock time (summed over solves for MinimizeGamma) [s]
  int vertex_count = 0;       ///< number of vertices of the parameter box
  int solve_count = 0;        ///< number of SDP solves behind this result
  /// Theorem2GammaBound only: a lower bound of γ_min(ε) from the backend's dual bound [-] (NaN
  /// elsewhere, or when the bound is not available).
  double gamma_lower_bound = std::nan("");

  bool feasible() const { return status == SynthesisStatus::kFeasible; }
  /// Smallest recomputed margin (NaN if none).
  double MinMargin() const {
    double m = std::nan("");
    for (const auto& x : margins)
      if (!(m <= x.margin)) m = x.margin;
    return m;
  }
};

}  // namespace activeseat
