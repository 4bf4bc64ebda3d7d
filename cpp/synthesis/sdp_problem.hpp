// A solver-neutral semidefinite program in LMI form: minimise cᵀy s.t. F0 + Σ y_i F_i ⪰ 0 per
// block.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace activeseat {

/// One stored entry of a sparse symmetric matrix: value at (row, col) and, if row ≠ col, at its
/// mirror (col, row). Always kept in the lower triangle (row ≥ col). Duplicates add up.
struct SdpEntry {
  int row = 0;         ///< row index, 0-based, row ≥ col
  int col = 0;         ///< column index, 0-based
  double value = 0.0;  ///< value of M(row, col) = M(col, row)
};

/// A semidefinite program in "LMI form" over y ∈ ℝᵐ:
///
///     minimise  cᵀy   subject to   F0_b + Σ_i y_i F_{i,b} ⪰ 0   for every block b,
///
/// where each block b is a symmetric n_b × n_b matrix inequality (the blocks together form one
/// block-diagonal LMI). The F are stored sparsely as lower-triangular triplets per block and
/// variable. A scalar (LP-type) inequality a0 + aᵀy ≥ 0 is a 1×1 block (AddLinearInequality).
///
/// Every setter checks its input (indices in range, finite values, dense matrices of the right
/// size and symmetric) and throws ConfigError naming the block, matrix and entry, so a stored
/// problem is always well formed; Validate() checks the problem as a whole before a solve.
class SdpProblem {
 public:
  /// Largest accepted block size (keeps packed indices and dense eigenvalue checks sane).
  static constexpr int kMaxBlockSize = 10000;

  /// An empty problem with no variables; call SetNumVariables() before adding coefficients.
  SdpProblem() = default;
  /// A problem with `num_variables` decision variables (≥ 1) and a zero objective.
  explicit SdpProblem(int num_variables);

  /// Sets the number of decision variables m (≥ 1). Only allowed while no block is stored.
  void SetNumVariables(int num_variables);
  /// Number of decision variables m.
  int num_variables() const { return static_cast<int>(objective_.size()); }
  /// Number of blocks.
  int num_blocks() const { return static_cast<int>(blocks_.size()); }

  /// Appends an empty n×n block (1 ≤ n ≤ kMaxBlockSize) named `name` (used in messages);
  /// returns its index.
  int AddBlock(int size, const std::string& name = "");
  /// Size n_b of block `block`.
  int block_size(int block) const;
  /// Name of block `block` ("" if none was given).
  const std::string& block_name(int block) const;

  /// Adds `value` to F0(row, col) (and its mirror) of `block`.
  void AddConstantEntry(int block, int row, int col, double value);
  /// Adds `value` to F_variable(row, col) (and its mirror) of `block`; `variable` is 0-based.
  void AddCoefficientEntry(int block, int variable, int row, int col, double value);
  /// Adds the dense symmetric matrix `m` (n_b × n_b) to F0 of `block`. Only its nonzero lower
  /// triangle is stored; `m` must be symmetric to 1e-10 relative to its largest entry.
  void AddConstant(int block, const Eigen::MatrixXd& m);
  /// Adds the dense symmetric matrix `m` to F_variable of `block` (same rules as AddConstant).
  void AddCoefficient(int block, int variable, const Eigen::MatrixXd& m);

  /// Adds the scalar inequality a0 + aᵀy ≥ 0 as a 1×1 block; returns the block index.
  int AddLinearInequality(const Eigen::VectorXd& a, double a0, const std::string& name = "");

  /// Sets the objective vector c (size m, finite).
  void SetObjective(const Eigen::VectorXd& c);
  /// Sets c_variable.
  void SetObjectiveCoefficient(int variable, double value);
  /// The objective vector c.
  const Eigen::VectorXd& objective() const { return objective_; }

  /// Stored F0 entries of `block` (lower triangle, possibly with duplicates, in insertion order).
  const std::vector<SdpEntry>& constant_entries(int block) const;
  /// Stored F_variable entries of `block` (same conventions as constant_entries()).
  const std::vector<SdpEntry>& coefficient_entries(int block, int variable) const;
  /// True if some variable has a stored coefficient entry in `block`.
  bool BlockHasVariables(int block) const;

  /// Dense F0_b + Σ y_i F_{i,b} of `block` at `y` (size m).
  Eigen::MatrixXd BlockValue(int block, const Eigen::VectorXd& y) const;
  /// Smallest eigenvalue of every block at `y`, recomputed with Eigen (size num_blocks()).
  Eigen::VectorXd BlockMinEigenvalues(const Eigen::VectorXd& y) const;
  /// Data scale of `block`: the largest |entry| over F0 and all F_i (0 for an empty block).
  double BlockScale(int block) const;
  /// cᵀy.
  double ObjectiveValue(const Eigen::VectorXd& y) const;

  /// Throws ConfigError unless the problem has at least one variable and one block.
  void Validate() const;

 private:
  struct Block {
    int size = 0;
    std::string name;
    std::vector<std::vector<SdpEntry>> matrices;  // [0] = F0, [1 + i] = F_i
  };
  void CheckBlock(int block) const;
  void CheckVariable(int variable) const;
  std::string MatrixField(int block, int matrix) const;  // "sdp.block[b 'name'].F0" or ".F[i]"
  void AddEntry(int block, int matrix, int row, int col, double value);
  void AddDense(int block, int matrix, const Eigen::MatrixXd& m);

  Eigen::VectorXd objective_;
  std::vector<Block> blocks_;
};

}  // namespace activeseat
