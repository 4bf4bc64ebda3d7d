#include "synthesis/lmi_builder.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "common/config_error.hpp"

namespace activeseat {

namespace {

using lmi_detail::KronIdentity;
using lmi_detail::Size;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

int NextOwnerId() {
  static std::atomic<int> next{0};
  return next++;
}

// Position of X(i, j), i ≥ j, among the n(n+1)/2 unknowns of a symmetric variable (columns of
// the lower triangle, in order).
int SymmetricIndex(int i, int j, int n) { return j * (2 * n - j + 1) / 2 + (i - j); }

double MinEigenvalue(const Eigen::MatrixXd& m) {
  if (m.size() == 0 || !m.allFinite()) return kNan;
  if (m.rows() == 1) return m(0, 0);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m, Eigen::EigenvaluesOnly);
  return es.info() == Eigen::Success ? es.eigenvalues()(0) : kNan;
}

bool IsNegative(LmiRelation r) {
  return r == LmiRelation::kNegativeDefinite || r == LmiRelation::kNegativeSemidefinite;
}

bool IsStrict(LmiRelation r) {
  return r == LmiRelation::kNegativeDefinite || r == LmiRelation::kPositiveDefinite;
}

}  // namespace

// ---- LmiMargin / LmiSolution --------------------------------------------------------------------

bool LmiMargin::Holds(double tol) const {
  return IsStrict(relation) ? margin > 0.0 : margin >= -tol;
}

Eigen::MatrixXd LmiSolution::Value(const LmiVar& var) const {
  if (var.owner_ != owner_ || var.id_ < 0)
    throw ConfigError("LmiSolution::Value",
                      "variable '" + var.name() + "' does not belong to the solved builder");
  if (x_.size() == 0) throw ConfigError("LmiSolution::Value", "no solution was computed");
  const int o = var.offset_, r = var.rows_, c = var.cols_;
  Eigen::MatrixXd x(r, c);
  switch (var.kind_) {
    case LmiVariableKind::kSymmetric:
      for (int j = 0; j < r; ++j)
        for (int i = j; i < r; ++i) x(i, j) = x(j, i) = x_(o + SymmetricIndex(i, j, r));
      break;
    case LmiVariableKind::kFull:
      for (int j = 0; j < c; ++j)
        for (int i = 0; i < r; ++i) x(i, j) = x_(o + i + j * r);
      break;
    case LmiVariableKind::kScalar:
      x(0, 0) = x_(o);
      break;
  }
  return x;
}

Eigen::MatrixXd LmiSolution::Value(const LmiExpr& e) const {
  e.RequireNonEmpty("LmiSolution::Value");
  Eigen::MatrixXd out = e.constant_;
  for (const auto& t : e.terms_) {
    if (t.owner != owner_)
      throw ConfigError("LmiSolution::Value",
                        "expression uses variable '" + t.var_name + "' of another builder");
    if (t.var >= static_cast<int>(vars_.size()))
      throw ConfigError("LmiSolution::Value",
                        "variable '" + t.var_name + "' was declared after the solve");
    Eigen::MatrixXd x = Value(vars_[static_cast<std::size_t>(t.var)]);
    if (t.transposed) x.transposeInPlace();
    out += t.left * KronIdentity(x, t.kron) * t.right;
  }
  return out;
}

double LmiSolution::MinMargin() const {
  double m = kNan;
  for (const auto& lm : margins_)
    if (std::isnan(m) || lm.margin < m) m = lm.margin;
  return m;
}

bool LmiSolution::AllHold(double tol) const {
  if (x_.size() == 0 || margins_.empty()) return false;
  return std::all_of(margins_.begin(), margins_.end(),
                     [tol](const LmiMargin& m) { return m.Holds(tol); });
}

// ---- LmiBuilder ---------------------------------------------------------------------------------

LmiBuilder::LmiBuilder() : owner_(NextOwnerId()) {}

LmiVar LmiBuilder::Declare(LmiVariableKind kind, int rows, int cols, const std::string& name) {
  const std::string field = "lmi.variable['" + name + "']";
  if (rows < 1 || cols < 1 || rows > SdpProblem::kMaxBlockSize || cols > SdpProblem::kMaxBlockSize)
    throw ConfigError(field, "size " + Size(rows, cols) + " (each dimension must be in [1, " +
                                 std::to_string(SdpProblem::kMaxBlockSize) + "])");
  LmiVar v;
  v.owner_ = owner_;
  v.id_ = static_cast<int>(vars_.size());
  v.offset_ = num_unknowns();
  v.rows_ = rows;
  v.cols_ = cols;
  v.kind_ = kind;
  v.name_ = name;
  const int n = v.num_unknowns();
  scale_.conservativeResize(v.offset_ + n);
  scale_.tail(n).setOnes();
  vars_.push_back(v);
  return v;
}

LmiVar LmiBuilder::Symmetric(int n, const std::string& name) {
  return Declare(LmiVariableKind::kSymmetric, n, n, name);
}

LmiVar LmiBuilder::Full(int rows, int cols, const std::string& name) {
  return Declare(LmiVariableKind::kFull, rows, cols, name);
}

LmiVar LmiBuilder::Scalar(const std::string& name) {
  return Declare(LmiVariableKind::kScalar, 1, 1, name);
}

void LmiBuilder::CheckOwned(const LmiVar& var, const std::string& field) const {
  if (var.owner_ != owner_ || var.id_ < 0 || var.id_ >= static_cast<int>(vars_.size()))
    throw ConfigError(field, "variable '" + var.name() + "' does not belong to this builder");
}

void LmiBuilder::CheckOwned(const LmiExpr& e, const std::string& field) const {
  for (const auto& t : e.terms_)
    if (t.owner != owner_)
      throw ConfigError(field, "uses variable '" + t.var_name + "' of another builder");
}

void LmiBuilder::SetScale(const LmiVar& var, double scale) {
  const std::string field = "lmi.scale['" + var.name() + "']";
  CheckOwned(var, field);
  RequirePositive(field, scale);
  scale_.segment(var.offset(), var.num_unknowns()).setConstant(scale);
}

void LmiBuilder::SetScale(const LmiVar& var, const Eigen::MatrixXd& scale) {
  const std::string field = "lmi.scale['" + var.name() + "']";
  CheckOwned(var, field);
  if (scale.rows() != var.rows() || scale.cols() != var.cols())
    throw ConfigError(field, "is " + Size(scale.rows(), scale.cols()) + ", variable is " +
                                 Size(var.rows(), var.cols()));
  for (int j = 0; j < var.cols(); ++j)
    for (int i = 0; i < var.rows(); ++i)
      RequirePositive(field + "(" + std::to_string(i) + "," + std::to_string(j) + ")", scale(i, j));
  const int o = var.offset();
  switch (var.kind()) {
    case LmiVariableKind::kSymmetric:
      for (int j = 0; j < var.rows(); ++j) {
        for (int i = j; i < var.rows(); ++i) {
          if (scale(i, j) != scale(j, i))
            throw ConfigError(
                field, "not symmetric at (" + std::to_string(i) + "," + std::to_string(j) + ")");
          scale_(o + SymmetricIndex(i, j, var.rows())) = scale(i, j);
        }
      }
      break;
    case LmiVariableKind::kFull:
      for (int j = 0; j < var.cols(); ++j)
        for (int i = 0; i < var.rows(); ++i) scale_(o + i + j * var.rows()) = scale(i, j);
      break;
    case LmiVariableKind::kScalar:
      scale_(o) = scale(0, 0);
      break;
  }
}

void LmiBuilder::SetDefaultStrictMargin(double margin) {
  RequireNonNegative("lmi.default_strict_margin", margin);
  default_margin_ = margin;
}

std::vector<LmiBuilder::Coefficient> LmiBuilder::Coefficients(const LmiExpr& e) const {
  std::vector<Eigen::MatrixXd> acc(static_cast<std::size_t>(num_unknowns()));
  auto add = [&](int u, const Eigen::MatrixXd& m) {
    auto& a = acc[static_cast<std::size_t>(u)];
    if (a.size() == 0) {
      a = m;
    } else {
      a += m;
    }
  };
  for (const auto& t : e.terms_) {
    const int k = t.kron, o = t.var_offset;
    auto lc = [&](int a) { return t.left.middleCols(a * k, k); };
    auto rr = [&](int b) { return t.right.middleRows(b * k, k); };
    switch (t.kind) {
      case LmiVariableKind::kScalar:
        add(o, t.left * t.right);
        break;
      case LmiVariableKind::kFull:
        for (int j = 0; j < t.var_cols; ++j)
          for (int i = 0; i < t.var_rows; ++i)
            add(o + i + j * t.var_rows,
                t.transposed ? Eigen::MatrixXd(lc(j) * rr(i)) : Eigen::MatrixXd(lc(i) * rr(j)));
        break;
      case LmiVariableKind::kSymmetric:
        for (int j = 0; j < t.var_rows; ++j) {
          for (int i = j; i < t.var_rows; ++i) {
            Eigen::MatrixXd m = lc(i) * rr(j);
            if (i != j) m += lc(j) * rr(i);
            add(o + SymmetricIndex(i, j, t.var_rows), m);
          }
        }
        break;
    }
  }
  std::vector<Coefficient> out;
  for (int u = 0; u < num_unknowns(); ++u)
    if (acc[static_cast<std::size_t>(u)].size() != 0)
      out.push_back(Coefficient{u, std::move(acc[static_cast<std::size_t>(u)])});
  return out;
}

namespace {

// "P(1,0)" for the unknown at position u.
std::string UnknownName(const std::vector<LmiVar>& vars, int u) {
  for (const LmiVar& v : vars) {
    const int r = u - v.offset();
    if (r < 0 || r >= v.num_unknowns()) continue;
    switch (v.kind()) {
      case LmiVariableKind::kScalar:
        return v.name();
      case LmiVariableKind::kFull:
        return v.name() + "(" + std::to_string(r % v.rows()) + "," + std::to_string(r / v.rows()) +
               ")";
      case LmiVariableKind::kSymmetric:
        for (int j = 0; j < v.rows(); ++j)
          for (int i = j; i < v.rows(); ++i)
            if (SymmetricIndex(i, j, v.rows()) == r)
              return v.name() + "(" + std::to_string(i) + "," + std::to_string(j) + ")";
    }
  }
  return "y[" + std::to_string(u) + "]";
}

// Throws unless m is symmetric to 1e-9 relative to its largest entry; returns (m + mᵀ)/2.
Eigen::MatrixXd Symmetrised(const Eigen::MatrixXd& m, const std::string& field) {
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  const double asym = (m - m.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-9 * scale)
    throw ConfigError(field, "not symmetric: max |M - M^T| = " + FormatValue(asym) +
                                 " (largest entry " + FormatValue(scale) + ")");
  return 0.5 * (m + m.transpose());
}

}  // namespace

int LmiBuilder::AddLmi(const LmiExpr& m, LmiRelation relation, const std::string& name,
                       std::optional<double> strict_margin) {
  Lmi lmi;
  lmi.name = name.empty() ? "lmi" + std::to_string(lmis_.size()) : name;
  const std::string field = "lmi['" + lmi.name + "']";
  if (m.empty()) throw ConfigError(field, "empty expression");
  if (m.rows() != m.cols() || m.rows() < 1)
    throw ConfigError(
        field, "expression is " + Size(m.rows(), m.cols()) + ", must be square and nonempty");
  CheckOwned(m, field);
  lmi.relation = relation;
  if (IsStrict(relation)) {
    lmi.margin = strict_margin.value_or(default_margin_);
    RequireNonNegative(field + ".strict_margin", lmi.margin);
  }
  lmi.constant = Symmetrised(m.constant(), field + ".constant");
  lmi.coefficients = Coefficients(m);
  for (auto& c : lmi.coefficients)
    c.matrix = Symmetrised(c.matrix, field + "." + UnknownName(vars_, c.unknown));
  lmis_.push_back(std::move(lmi));
  return num_lmis() - 1;
}

void LmiBuilder::Minimize(const LmiExpr& f) {
  const std::string field = "lmi.objective";
  if (f.empty()) throw ConfigError(field, "empty expression");
  if (f.rows() != 1 || f.cols() != 1)
    throw ConfigError(field, "expression is " + Size(f.rows(), f.cols()) + ", must be 1x1");
  CheckOwned(f, field);
  objective_ = Eigen::VectorXd::Zero(num_unknowns());
  for (const auto& c : Coefficients(f)) objective_(c.unknown) = c.matrix(0, 0);
  objective_constant_ = f.constant()(0, 0);
  objective_sign_ = 1.0;
  has_objective_ = true;
}

void LmiBuilder::Maximize(const LmiExpr& f) {
  Minimize(-f);
  objective_sign_ = -1.0;
}

void LmiBuilder::ClearObjective() {
  has_objective_ = false;
  objective_.resize(0);
  objective_constant_ = 0.0;
  objective_sign_ = 1.0;
}

SdpProblem LmiBuilder::BuildProblem() const {
  if (num_unknowns() < 1) throw ConfigError("lmi.variables", "none declared");
  if (lmis_.empty()) throw ConfigError("lmi.lmis", "none stated");
  SdpProblem p(num_unknowns());
  for (const Lmi& lmi : lmis_) {
    const int n = static_cast<int>(lmi.constant.rows());
    const double sign = IsNegative(lmi.relation) ? -1.0 : 1.0;
    const int b = p.AddBlock(n, lmi.name);
    Eigen::MatrixXd f0 = sign * lmi.constant;
    f0.diagonal().array() -= lmi.margin;
    p.AddConstant(b, f0);
    for (const auto& c : lmi.coefficients) {
      const double s = sign * scale_(c.unknown);
      for (int j = 0; j < n; ++j)
        for (int i = j; i < n; ++i)
          if (c.matrix(i, j) != 0.0) p.AddCoefficientEntry(b, c.unknown, i, j, s * c.matrix(i, j));
    }
  }
  if (has_objective_) {
    Eigen::VectorXd c = Eigen::VectorXd::Zero(num_unknowns());
    c.head(objective_.size()) = objective_;
    p.SetObjective(c.cwiseProduct(scale_));
  }
  return p;
}

LmiSolution LmiBuilder::Solve(const SdpSolver& solver, const SdpOptions& options) const {
  const SdpProblem problem = BuildProblem();
  LmiSolution s;
  s.sdp = solver.Solve(problem, options);
  s.owner_ = owner_;
  s.vars_ = vars_;
  const bool have_y = s.sdp.y.size() == num_unknowns() && s.sdp.y.allFinite();
  if (have_y) {
    s.x_ = scale_.cwiseProduct(s.sdp.y);
    if (has_objective_) {
      Eigen::VectorXd c = Eigen::VectorXd::Zero(num_unknowns());
      c.head(objective_.size()) = objective_;
      s.objective_ = objective_sign_ * (c.dot(s.x_) + objective_constant_);
    }
  }
  for (const Lmi& lmi : lmis_) {
    LmiMargin m;
    m.name = lmi.name;
    m.relation = lmi.relation;
    m.required = lmi.margin;
    m.margin = kNan;
    if (have_y) {
      Eigen::MatrixXd value = lmi.constant;
      for (const auto& c : lmi.coefficients) value += s.x_(c.unknown) * c.matrix;
      m.margin = MinEigenvalue(IsNegative(lmi.relation) ? Eigen::MatrixXd(-value) : value);
    }
    s.margins_.push_back(std::move(m));
  }
  return s;
}

}  // namespace activeseat
