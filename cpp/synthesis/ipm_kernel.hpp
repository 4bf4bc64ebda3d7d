// The numerical core of IpmSolver: a homogeneous self-dual primal-dual interior-point method for
// block-diagonal LMIs, with Nesterov–Todd scaling and Mehrotra's predictor–corrector.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cmath>
#include <string>
#include <vector>

#include "synthesis/sdp_problem.hpp"

namespace activeseat {

/// One LMI block of the kernel's problem, F0 + Σ_k y_{vars[k]} F_{vars[k]} ⪰ 0 (n × n).
struct IpmBlock {
  int n = 0;
  Eigen::MatrixXd f0;     ///< dense symmetric F0 (n × n)
  std::vector<int> vars;  ///< variables with a nonzero F in this block (ascending)
  /// vec(F_{vars[k]}) in column k (n² rows, column-major vec, both triangles stored).
  Eigen::SparseMatrix<double> a;
  /// Low-rank splitting F_k = E_C G_kᵀ + G_k E_Cᵀ of every F_k, C a vertex cover of its pattern:
  /// the G_k side by side (n × R), the block column of each factor column (size R), and the first
  /// factor column of each variable (size vars.size() + 1).
  Eigen::MatrixXd factors;
  std::vector<int> pivots;
  std::vector<int> offsets;
};

/// Builds the sparse vec storage and the low-rank splitting of `block` from `coefficients`
/// (the lower-triangle entries of F_{vars[k]}, one list per entry of block.vars; duplicates add
/// up). block.n and block.vars must be set.
void FactorBlock(IpmBlock& block, const std::vector<std::vector<SdpEntry>>& coefficients);

/// The kernel's problem: minimise cᵀy s.t. every block ⪰ 0. Every variable must appear in some
/// block (otherwise the Schur matrix is singular).
struct IpmProblem {
  Eigen::VectorXd c;             ///< objective (size m)
  std::vector<IpmBlock> blocks;  ///< the blocks
};

/// Why the kernel stopped.
enum class IpmStop {
  kNotRun,
  kConverged,         ///< relative gap and residuals within tolerance
  kPrimalInfeasible,  ///< Z is a Farkas certificate: 𝒜ᵀZ ≈ 0, ⟨F0, Z⟩ < 0
  kDualInfeasible,    ///< y is a ray: 𝒜(y) ⪰ 0 approximately, cᵀy < 0
  kIterationLimit,    ///< max_iterations reached
  kStalled,           ///< step lengths collapsed (no progress)
  kNumerical,         ///< a factorisation failed
};

/// Short name of `stop`, e.g. "converged".
const char* IpmStopName(IpmStop stop);

/// Tolerances of RunIpm.
struct IpmSettings {
  double gap_tolerance = 1e-8;       ///< relative gap |p − d| / (1 + |p| + |d|)
  double residual_tolerance = 1e-9;  ///< relative primal and dual residuals
  /// Primal infeasibility is declared once Z proves that no y with max|y_i| < 2·y_bound is
  /// feasible: ‖𝒜ᵀZ‖₁·2·y_bound ≤ −⟨F0, Z⟩.
  double y_bound = 1e7;
  int max_iterations = 200;
};

/// Wall-clock time of the kernel's phases [s].
struct IpmProfile {
  double scaling_s = 0.0;  ///< Cholesky factors and NT scaling of every block
  double schur_s = 0.0;    ///< Schur matrix assembly
  double factor_s = 0.0;   ///< Cholesky of the Schur matrix
  double solve_s = 0.0;    ///< right-hand sides, back substitutions, directions
  double step_s = 0.0;     ///< step lengths (block eigenvalues) and the corrector terms
  double total_s = 0.0;    ///< the whole kernel
};

/// What RunIpm returns. y and Z are the last iterate divided by τ (for kConverged) or raw (for
/// the infeasibility certificates, where τ → 0).
struct IpmResult {
  IpmStop stop = IpmStop::kNotRun;
  std::string detail;                      ///< e.g. the failed factorisation
  Eigen::VectorXd y;                       ///< size m
  std::vector<Eigen::MatrixXd> z;          ///< dual matrix per block
  double primal_objective = std::nan("");  ///< cᵀy
  double dual_objective = std::nan("");    ///< −⟨F0, Z⟩
  double relative_gap = std::nan("");
  double primal_residual = std::nan("");  ///< ‖S − 𝒜y − F0‖ / (1 + ‖F0‖)
  double dual_residual = std::nan("");    ///< ‖𝒜ᵀZ − c‖ / (1 + ‖c‖)
  double tau = std::nan("");
  double kappa = std::nan("");
  int iterations = 0;
  IpmProfile profile;
};

/// Runs the homogeneous self-dual embedding from S = Z = I, y = 0, τ = κ = 1. Never throws for
/// numerical reasons; failures are stops.
IpmResult RunIpm(const IpmProblem& problem, const IpmSettings& settings);

}  // namespace activeseat
