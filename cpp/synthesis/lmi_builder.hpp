// A small LMI modelling layer (in the spirit of YALMIP / LMI Lab) on top of SdpProblem/SdpSolver:
// the builder that declares variables and collects LMIs of the expressions of lmi_expr.hpp.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "synthesis/lmi_expr.hpp"
#include "synthesis/sdp_problem.hpp"
#include "synthesis/sdp_solver.hpp"

namespace activeseat {

/// The sense of a matrix inequality M ∘ 0 stated with LmiBuilder::AddLmi.
enum class LmiRelation {
  kNegativeDefinite,      ///< M ≺ 0, imposed as M ⪯ −margin·I
  kNegativeSemidefinite,  ///< M ⪯ 0
  kPositiveDefinite,      ///< M ≻ 0, imposed as M ⪰ margin·I
  kPositiveSemidefinite,  ///< M ⪰ 0
};

/// Recomputed margin of one LMI at a solution: for ≺/⪯ it is λ_min(−M), for ≻/⪰ λ_min(M), so a
/// positive margin means the inequality holds strictly.
struct LmiMargin {
  std::string name;                                           ///< name given to AddLmi
  LmiRelation relation = LmiRelation::kPositiveSemidefinite;  ///< the stated sense
  double required = 0.0;  ///< strictness margin imposed in the SDP (0 for ⪯, ⪰)
  double margin = 0.0;    ///< recomputed eigenvalue margin at the solution (NaN if none)
  /// True if the inequality holds: margin > 0 for strict, margin ≥ −tol for non-strict.
  bool Holds(double tol = 0.0) const;
};

/// Result of LmiBuilder::Solve(): the raw SDP outcome, the variables mapped back to matrices,
/// and the recomputed margin of every LMI, so callers can verify strictness themselves.
class LmiSolution {
 public:
  /// Status of the underlying SDP solve (kNotRun until solved).
  SdpStatus status() const { return sdp.status; }
  /// Message of the underlying SDP solve.
  const std::string& message() const { return sdp.message; }
  /// Value of the stated objective at the solution (NaN if none was computed).
  double objective() const { return objective_; }
  /// Value of `var` at the solution, unscaled (throws ConfigError for a foreign handle or
  /// if no solution was computed).
  Eigen::MatrixXd Value(const LmiVar& var) const;
  /// Value of the expression `e` at the solution.
  Eigen::MatrixXd Value(const LmiExpr& e) const;
  /// The recomputed margin of every LMI, in the order they were added.
  const std::vector<LmiMargin>& Margins() const { return margins_; }
  /// Smallest margin over all LMIs (NaN if none).
  double MinMargin() const;
  /// True if a solution was computed and every LMI holds (LmiMargin::Holds(tol)).
  bool AllHold(double tol = 0.0) const;

  /// The raw SDP solution; y is in the solver's (scaled) variables.
  SdpSolution sdp;

 private:
  friend class LmiBuilder;
  int owner_ = -1;
  Eigen::VectorXd x_;  // unscaled unknowns (scale ⊙ y)
  std::vector<LmiVar> vars_;
  double objective_ = std::nan("");
  std::vector<LmiMargin> margins_;
};

/// Declares matrix decision variables, collects LMIs and a linear objective, turns them into an
/// SdpProblem and maps the solution back. Example (bounded-real lemma, γ² as a decision scalar):
///
///     LmiBuilder lmi;
///     LmiVar P = lmi.Symmetric(n, "P"), g2 = lmi.Scalar("gamma2");
///     lmi.AddLmi(P, LmiRelation::kPositiveDefinite, "P");
///     lmi.AddLmi(SymmetricBlockMatrix({{A.transpose() * P + P * A},
///                                      {B.transpose() * P, -g2 * I_m},
///                                      {C, D, -I_p}}),
///                LmiRelation::kNegativeDefinite, "BRL");
///     lmi.Minimize(g2);
///     LmiSolution s = lmi.Solve(DsdpSolver());
///     double gamma = std::sqrt(s.Value(g2)(0, 0));
///
/// Scaling: each unknown may carry a positive scale s (SetScale), meaning X_entry = s·ỹ with ỹ
/// the solver's variable; choose s near the expected magnitude so that ỹ is of order one.
class LmiBuilder {
 public:
  /// An empty builder; strict LMIs default to a margin of 1e-8.
  LmiBuilder();

  /// Declares an n×n symmetric variable.
  LmiVar Symmetric(int n, const std::string& name);
  /// Declares an n×m full variable.
  LmiVar Full(int rows, int cols, const std::string& name);
  /// Declares a scalar variable.
  LmiVar Scalar(const std::string& name);
  /// Number of scalar unknowns declared so far (the size of y).
  int num_unknowns() const { return static_cast<int>(scale_.size()); }
  /// The declared variables, in declaration order.
  const std::vector<LmiVar>& variables() const { return vars_; }

  /// Sets the scale of every unknown of `var` to `scale` (finite, > 0).
  void SetScale(const LmiVar& var, double scale);
  /// Sets entrywise scales (same shape as `var`, finite, > 0; symmetric for symmetric `var`).
  void SetScale(const LmiVar& var, const Eigen::MatrixXd& scale);

  /// Sets the margin used for strict LMIs that do not give their own (finite, ≥ 0).
  void SetDefaultStrictMargin(double margin);
  /// The default strictness margin.
  double default_strict_margin() const { return default_margin_; }

  /// States `m` ∘ 0 for the square, symmetric expression `m`. Strict relations use
  /// `strict_margin` (default: default_strict_margin()). Throws ConfigError (naming the LMI) if
  /// `m` is empty, not square, not symmetric in every coefficient, or uses foreign variables.
  /// Returns the LMI's index.
  int AddLmi(const LmiExpr& m, LmiRelation relation, const std::string& name = "",
             std::optional<double> strict_margin = std::nullopt);
  /// Number of LMIs stated.
  int num_lmis() const { return static_cast<int>(lmis_.size()); }

  /// Sets the objective: minimise the 1×1 expression `f` (e.g. a scalar variable, or
  /// Trace(P)). Replaces any previous objective.
  void Minimize(const LmiExpr& f);
  /// Sets the objective: maximise the 1×1 expression `f`.
  void Maximize(const LmiExpr& f);
  /// Removes the objective (a feasibility problem).
  void ClearObjective();

  /// The SDP in the scaled unknowns ỹ: one block per LMI, in order (named after the LMI).
  SdpProblem BuildProblem() const;
  /// Builds the SDP, solves it with `solver` and maps the result back. Throws ConfigError for
  /// invalid models or options; solver outcomes are in the returned status.
  LmiSolution Solve(const SdpSolver& solver, const SdpOptions& options = SdpOptions{}) const;

 private:
  struct Coefficient {
    int unknown = 0;
    Eigen::MatrixXd matrix;
  };
  struct Lmi {
    std::string name;
    LmiRelation relation = LmiRelation::kPositiveSemidefinite;
    double margin = 0.0;
    Eigen::MatrixXd constant;
    std::vector<Coefficient> coefficients;  // unscaled, symmetric, one per unknown used
  };
  LmiVar Declare(LmiVariableKind kind, int rows, int cols, const std::string& name);
  void CheckOwned(const LmiVar& var, const std::string& field) const;
  void CheckOwned(const LmiExpr& e, const std::string& field) const;
  // Dense coefficient matrix of every unknown in `e` (sums over terms).
  std::vector<Coefficient> Coefficients(const LmiExpr& e) const;

  int owner_;
  std::vector<LmiVar> vars_;
  Eigen::VectorXd scale_;
  double default_margin_ = 1e-8;
  std::vector<Lmi> lmis_;
  bool has_objective_ = false;
  double objective_sign_ = 1.0;    // +1 minimise, −1 maximise the stated f
  Eigen::VectorXd objective_;      // unscaled coefficients of the minimised function
  double objective_constant_ = 0;  // constant of the minimised function
};

}  // namespace activeseat
