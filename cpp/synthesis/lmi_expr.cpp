#include "synthesis/lmi_expr.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "common/config_error.hpp"

namespace activeseat {

namespace lmi_detail {

std::string Size(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

Eigen::MatrixXd KronIdentity(const Eigen::MatrixXd& a, int p) {
  if (p == 1) return a;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(a.rows() * p, a.cols() * p);
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      if (a(i, j) != 0.0)
        for (int r = 0; r < p; ++r) out(i * p + r, j * p + r) = a(i, j);
  return out;
}

}  // namespace lmi_detail

namespace {

using lmi_detail::KronIdentity;
using lmi_detail::Size;

void RequireFiniteMatrix(const std::string& field, const Eigen::MatrixXd& m) {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (!std::isfinite(m(i, j)))
        throw ConfigError(field, "entry (" + std::to_string(i) + "," + std::to_string(j) +
                                     ") = " + FormatValue(m(i, j)) + " (must be finite)");
}

}  // namespace

// ---- LmiVar -------------------------------------------------------------------------------------

int LmiVar::num_unknowns() const {
  switch (kind_) {
    case LmiVariableKind::kSymmetric:
      return rows_ * (rows_ + 1) / 2;
    case LmiVariableKind::kFull:
      return rows_ * cols_;
    case LmiVariableKind::kScalar:
      return 1;
  }
  return 0;
}

// ---- LmiExpr ------------------------------------------------------------------------------------

LmiExpr::LmiExpr(const LmiVar& var) {
  if (var.owner_ < 0 || var.id_ < 0)
    throw ConfigError("LmiExpr", "invalid variable handle (declare variables with LmiBuilder)");
  empty_ = false;
  constant_ = Eigen::MatrixXd::Zero(var.rows(), var.cols());
  Term t;
  t.owner = var.owner_;
  t.var = var.id_;
  t.var_offset = var.offset_;
  t.var_rows = var.rows_;
  t.var_cols = var.cols_;
  t.kind = var.kind_;
  t.var_name = var.name_;
  t.left = Eigen::MatrixXd::Identity(var.rows(), var.rows());
  t.right = Eigen::MatrixXd::Identity(var.cols(), var.cols());
  terms_.push_back(std::move(t));
}

LmiExpr::LmiExpr(const Eigen::MatrixXd& constant) {
  RequireFiniteMatrix("LmiExpr constant", constant);
  empty_ = false;
  constant_ = constant;
}

LmiExpr LmiExpr::Zero(int rows, int cols) {
  if (rows < 0 || cols < 0) throw ConfigError("LmiExpr::Zero", "negative size " + Size(rows, cols));
  return LmiExpr(Eigen::MatrixXd::Zero(rows, cols));
}

LmiExpr LmiExpr::Scalar(double value) {
  RequireFinite("LmiExpr::Scalar", value);
  return LmiExpr(Eigen::MatrixXd::Constant(1, 1, value));
}

void LmiExpr::RequireNonEmpty(const char* what) const {
  if (empty_) throw ConfigError(what, "empty expression (placeholder) used as an operand");
}

LmiExpr LmiExpr::Transpose() const {
  RequireNonEmpty("LmiExpr::Transpose");
  LmiExpr out;
  out.empty_ = false;
  out.constant_ = constant_.transpose();
  out.terms_ = terms_;
  for (Term& t : out.terms_) {
    Eigen::MatrixXd left = t.right.transpose();
    t.right = t.left.transpose();
    t.left = std::move(left);
    if (t.kind == LmiVariableKind::kFull) t.transposed = !t.transposed;
  }
  return out;
}

LmiExpr& LmiExpr::operator+=(const LmiExpr& other) {
  RequireNonEmpty("LmiExpr operator+");
  other.RequireNonEmpty("LmiExpr operator+");
  if (rows() != other.rows() || cols() != other.cols())
    throw ConfigError("LmiExpr operator+", "size mismatch: " + Size(rows(), cols()) + " vs " +
                                               Size(other.rows(), other.cols()));
  constant_ += other.constant_;
  terms_.insert(terms_.end(), other.terms_.begin(), other.terms_.end());
  return *this;
}

LmiExpr& LmiExpr::operator-=(const LmiExpr& other) {
  other.RequireNonEmpty("LmiExpr operator-");
  return *this += -other;
}

LmiExpr operator+(const LmiExpr& a, const LmiExpr& b) {
  LmiExpr out = a;
  out += b;
  return out;
}

LmiExpr operator-(const LmiExpr& a, const LmiExpr& b) {
  LmiExpr out = a;
  out -= b;
  return out;
}

LmiExpr operator-(const LmiExpr& e) { return -1.0 * e; }

LmiExpr operator*(double s, const LmiExpr& e) {
  e.RequireNonEmpty("LmiExpr operator*");
  RequireFinite("LmiExpr operator* (scalar)", s);
  LmiExpr out = e;
  out.constant_ *= s;
  for (auto& t : out.terms_) t.left *= s;
  return out;
}

LmiExpr operator*(const LmiExpr& e, double s) { return s * e; }

LmiExpr LmiExpr::LeftMultiply(const Eigen::MatrixXd& m) const {
  const LmiExpr& e = *this;
  e.RequireNonEmpty("LmiExpr operator*");
  RequireFiniteMatrix("LmiExpr operator* (matrix)", m);
  LmiExpr out = e;
  if (e.rows() == 1 && e.cols() == 1) {
    // Scalar product: L' = L ⊗ I_p, R' = (R ⊗ I_p)·m, k' = k·p, so L'(X ⊗ I_k')R' = (LXR)·m.
    const int p = static_cast<int>(m.rows());
    out.constant_ = e.constant_(0, 0) * m;
    for (auto& t : out.terms_) {
      t.left = KronIdentity(t.left, p);
      t.right = KronIdentity(t.right, p) * m;
      t.kron *= p;
    }
    return out;
  }
  if (m.cols() != e.rows())
    throw ConfigError("LmiExpr operator*", "size mismatch: " + Size(m.rows(), m.cols()) + " * " +
                                               Size(e.rows(), e.cols()));
  out.constant_ = m * e.constant_;
  for (auto& t : out.terms_) t.left = m * t.left;
  return out;
}

LmiExpr LmiExpr::RightMultiply(const Eigen::MatrixXd& m) const {
  const LmiExpr& e = *this;
  e.RequireNonEmpty("LmiExpr operator*");
  if (e.rows() == 1 && e.cols() == 1) return e.LeftMultiply(m);
  RequireFiniteMatrix("LmiExpr operator* (matrix)", m);
  if (e.cols() != m.rows())
    throw ConfigError("LmiExpr operator*", "size mismatch: " + Size(e.rows(), e.cols()) + " * " +
                                               Size(m.rows(), m.cols()));
  LmiExpr out = e;
  out.constant_ = e.constant_ * m;
  for (auto& t : out.terms_) t.right = t.right * m;
  return out;
}

LmiExpr Trace(const LmiExpr& e) {
  e.RequireNonEmpty("Trace");
  if (e.rows() != e.cols())
    throw ConfigError("Trace", "expression is " + Size(e.rows(), e.cols()) + ", not square");
  LmiExpr out = LmiExpr::Scalar(e.constant_.trace());
  for (const auto& t : e.terms_) {
    for (int i = 0; i < e.rows(); ++i) {
      auto ti = t;
      ti.left = t.left.row(i);
      ti.right = t.right.col(i);
      out.terms_.push_back(std::move(ti));
    }
  }
  return out;
}

LmiExpr BlockMatrix(const std::vector<std::vector<LmiExpr>>& blocks) {
  const std::string field = "BlockMatrix";
  if (blocks.empty() || blocks[0].empty()) throw ConfigError(field, "no blocks");
  const std::size_t nr = blocks.size(), nc = blocks[0].size();
  for (std::size_t i = 0; i < nr; ++i)
    if (blocks[i].size() != nc)
      throw ConfigError(field, "block row " + std::to_string(i) + " has " +
                                   std::to_string(blocks[i].size()) + " blocks, row 0 has " +
                                   std::to_string(nc));
  std::vector<int> h(nr, -1), w(nc, -1);
  for (std::size_t i = 0; i < nr; ++i) {
    for (std::size_t j = 0; j < nc; ++j) {
      const LmiExpr& b = blocks[i][j];
      if (b.empty()) continue;
      const std::string where = "block (" + std::to_string(i) + "," + std::to_string(j) + ") is " +
                                Size(b.rows(), b.cols());
      if (h[i] >= 0 && h[i] != b.rows())
        throw ConfigError(field, where + " but block row " + std::to_string(i) + " has height " +
                                     std::to_string(h[i]));
      if (w[j] >= 0 && w[j] != b.cols())
        throw ConfigError(field, where + " but block column " + std::to_string(j) + " has width " +
                                     std::to_string(w[j]));
      h[i] = b.rows();
      w[j] = b.cols();
    }
  }
  for (std::size_t i = 0; i < nr; ++i)
    if (h[i] < 0)
      throw ConfigError(field, "block row " + std::to_string(i) +
                                   " has only empty blocks: its height is unknown");
  for (std::size_t j = 0; j < nc; ++j)
    if (w[j] < 0)
      throw ConfigError(field, "block column " + std::to_string(j) +
                                   " has only empty blocks: its width is unknown");
  int rows = 0, cols = 0;
  std::vector<int> r0(nr), c0(nc);
  for (std::size_t i = 0; i < nr; ++i) r0[i] = rows, rows += h[i];
  for (std::size_t j = 0; j < nc; ++j) c0[j] = cols, cols += w[j];
  LmiExpr out = LmiExpr::Zero(rows, cols);
  for (std::size_t i = 0; i < nr; ++i) {
    for (std::size_t j = 0; j < nc; ++j) {
      const LmiExpr& b = blocks[i][j];
      if (b.empty()) continue;
      out.constant_.block(r0[i], c0[j], h[i], w[j]) = b.constant_;
      for (const auto& t : b.terms_) {
        auto tt = t;
        tt.left = Eigen::MatrixXd::Zero(rows, t.left.cols());
        tt.left.middleRows(r0[i], h[i]) = t.left;
        tt.right = Eigen::MatrixXd::Zero(t.right.rows(), cols);
        tt.right.middleCols(c0[j], w[j]) = t.right;
        out.terms_.push_back(std::move(tt));
      }
    }
  }
  return out;
}

LmiExpr SymmetricBlockMatrix(const std::vector<std::vector<LmiExpr>>& blocks) {
  const std::size_t k = blocks.size();
  if (k == 0) throw ConfigError("SymmetricBlockMatrix", "no blocks");
  std::vector<std::vector<LmiExpr>> grid(k, std::vector<LmiExpr>(k));
  for (std::size_t i = 0; i < k; ++i) {
    if (blocks[i].size() != i + 1 && blocks[i].size() != k)
      throw ConfigError("SymmetricBlockMatrix", "block row " + std::to_string(i) + " has " +
                                                    std::to_string(blocks[i].size()) +
                                                    " blocks (expected " + std::to_string(i + 1) +
                                                    " or " + std::to_string(k) + ")");
    for (std::size_t j = 0; j < blocks[i].size(); ++j) grid[i][j] = blocks[i][j];
  }
  for (std::size_t i = 0; i < k; ++i)
    for (std::size_t j = 0; j < k; ++j)
      if (i != j && grid[i][j].empty() && !grid[j][i].empty()) grid[i][j] = grid[j][i].Transpose();
  return BlockMatrix(grid);
}

}  // namespace activeseat
