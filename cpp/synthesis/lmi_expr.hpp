// Affine matrix expressions in decision variables (LmiVar, LmiExpr): the algebra of the LMI
// modelling layer (lmi_builder.hpp), in the spirit of YALMIP / LMI Lab.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace activeseat {

class LmiBuilder;
class LmiSolution;

/// Structure of a matrix decision variable.
enum class LmiVariableKind {
  kSymmetric,  ///< n×n symmetric, n(n+1)/2 scalar unknowns
  kFull,       ///< n×m unstructured, n·m scalar unknowns
  kScalar,     ///< 1×1, one unknown; acts as a scalar in products with matrices
};

/// Handle to a decision variable declared by an LmiBuilder. Cheap to copy; converts implicitly
/// to an LmiExpr. Only valid with the builder that declared it.
class LmiVar {
 public:
  /// An invalid handle (use LmiBuilder::Symmetric/Full/Scalar).
  LmiVar() = default;
  /// Number of rows.
  int rows() const { return rows_; }
  /// Number of columns.
  int cols() const { return cols_; }
  /// Structure of the variable.
  LmiVariableKind kind() const { return kind_; }
  /// Name given at declaration (used in messages).
  const std::string& name() const { return name_; }
  /// Index of the variable in its builder (declaration order), −1 if invalid.
  int id() const { return id_; }
  /// Index of the first of its scalar unknowns in the builder's (and SdpProblem's) y.
  int offset() const { return offset_; }
  /// Number of scalar unknowns.
  int num_unknowns() const;

 private:
  friend class LmiBuilder;
  friend class LmiExpr;
  friend class LmiSolution;
  int owner_ = -1;
  int id_ = -1;
  int offset_ = 0;
  int rows_ = 0;
  int cols_ = 0;
  LmiVariableKind kind_ = LmiVariableKind::kScalar;
  std::string name_;
};

/// An affine matrix expression in the decision variables:
///
///     E = C + Σ_t L_t · (op_t(X_t) ⊗ I_{k_t}) · R_t,   op_t(X) = X or Xᵀ,
///
/// with constant matrices C, L_t, R_t. This covers constant matrices, L·X·R, L·Xᵀ·R and
/// scalar·M (a scalar variable x is x ⊗ I_k). Build expressions with the operators below: +, −,
/// multiplication by doubles and by Eigen matrices on either side, Transpose(), Trace(),
/// BlockMatrix() and SymmetricBlockMatrix(). A 1×1 expression times a matrix is a scalar
/// product (x·M, as in YALMIP). Size mismatches and non-finite matrices throw ConfigError.
///
/// A default-constructed expression is "empty": a placeholder for a block that
/// SymmetricBlockMatrix() or BlockMatrix() fills in (by symmetry, or with zeros).
class LmiExpr {
 public:
  /// The empty placeholder (see class comment).
  LmiExpr() = default;
  /// The variable itself.
  LmiExpr(const LmiVar& var);  // NOLINT(runtime/explicit): implicit by design
  /// A constant matrix (must be finite).
  LmiExpr(const Eigen::MatrixXd& constant);  // NOLINT(runtime/explicit)
  /// A constant matrix from any Eigen expression (e.g. `-Eigen::MatrixXd::Identity(n, n)`).
  template <class Derived>
  LmiExpr(const Eigen::MatrixBase<Derived>& constant)  // NOLINT(runtime/explicit)
      : LmiExpr(Eigen::MatrixXd(constant)) {}
  /// The rows×cols zero matrix.
  static LmiExpr Zero(int rows, int cols);
  /// The constant 1×1 expression `value`.
  static LmiExpr Scalar(double value);

  /// True for the placeholder.
  bool empty() const { return empty_; }
  /// Number of rows (0 for the placeholder).
  int rows() const { return static_cast<int>(constant_.rows()); }
  /// Number of columns (0 for the placeholder).
  int cols() const { return static_cast<int>(constant_.cols()); }
  /// The transpose Eᵀ.
  LmiExpr Transpose() const;
  /// The constant part C.
  const Eigen::MatrixXd& constant() const { return constant_; }

  /// m·E (matrix product; if E is 1×1, the scalar product E·m). The operator* overloads
  /// with Eigen matrices forward here.
  LmiExpr LeftMultiply(const Eigen::MatrixXd& m) const;
  /// E·m (matrix product; if E is 1×1, the scalar product E·m).
  LmiExpr RightMultiply(const Eigen::MatrixXd& m) const;
  /// E += other (same size).
  LmiExpr& operator+=(const LmiExpr& other);
  /// E −= other (same size).
  LmiExpr& operator-=(const LmiExpr& other);

 private:
  friend class LmiBuilder;
  friend class LmiSolution;
  friend LmiExpr operator-(const LmiExpr& e);
  friend LmiExpr operator*(double s, const LmiExpr& e);
  friend LmiExpr Trace(const LmiExpr& e);
  friend LmiExpr BlockMatrix(const std::vector<std::vector<LmiExpr>>& blocks);

  struct Term {
    int owner = -1;
    int var = -1;
    int var_offset = 0;
    int var_rows = 0;
    int var_cols = 0;
    LmiVariableKind kind = LmiVariableKind::kScalar;
    std::string var_name;
    bool transposed = false;
    int kron = 1;
    Eigen::MatrixXd left;   // rows × (op(X).rows·kron)
    Eigen::MatrixXd right;  // (op(X).cols·kron) × cols
  };
  void RequireNonEmpty(const char* what) const;

  bool empty_ = true;
  Eigen::MatrixXd constant_;
  std::vector<Term> terms_;
};

/// a + b (same size).
LmiExpr operator+(const LmiExpr& a, const LmiExpr& b);
/// a − b (same size).
LmiExpr operator-(const LmiExpr& a, const LmiExpr& b);
/// −e.
LmiExpr operator-(const LmiExpr& e);
/// s·e.
LmiExpr operator*(double s, const LmiExpr& e);
/// e·s.
LmiExpr operator*(const LmiExpr& e, double s);
/// m·e (matrix product; if e is 1×1, the scalar product e·m). A template, so that products of
/// two Eigen matrices never consider it.
template <class Derived>
LmiExpr operator*(const Eigen::MatrixBase<Derived>& m, const LmiExpr& e) {
  return e.LeftMultiply(m);
}
/// e·m (matrix product; if e is 1×1, the scalar product e·m).
template <class Derived>
LmiExpr operator*(const LmiExpr& e, const Eigen::MatrixBase<Derived>& m) {
  return e.RightMultiply(m);
}
/// The 1×1 expression tr(e) of a square e.
LmiExpr Trace(const LmiExpr& e);
/// The block matrix [[E_00, E_01, …], [E_10, …], …]. All rows must have the same number of
/// blocks; empty blocks become zeros sized by the other blocks of their block row and column.
LmiExpr BlockMatrix(const std::vector<std::vector<LmiExpr>>& blocks);
/// A symmetric block matrix from one triangle. Block row i may hold i + 1 blocks (the lower
/// triangle) or all of them; a missing or empty (i, j) block is the transpose of (j, i), or zero
/// if both are empty. Given both, they must be each other's transpose (checked by AddLmi).
LmiExpr SymmetricBlockMatrix(const std::vector<std::vector<LmiExpr>>& blocks);

namespace lmi_detail {
/// "rows×cols" for messages.
std::string Size(Eigen::Index rows, Eigen::Index cols);
/// a ⊗ I_p.
Eigen::MatrixXd KronIdentity(const Eigen::MatrixXd& a, int p);
}  // namespace lmi_detail

}  // namespace activeseat
