#include "synthesis/sdp_problem.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "common/config_error.hpp"

namespace activeseat {

namespace {

std::string Index(int i) { return "[" + std::to_string(i) + "]"; }

}  // namespace

SdpProblem::SdpProblem(int num_variables) { SetNumVariables(num_variables); }

void SdpProblem::SetNumVariables(int num_variables) {
  if (!blocks_.empty())
    throw ConfigError("sdp.num_variables", "cannot change once blocks are stored");
  if (num_variables < 1)
    throw ConfigError("sdp.num_variables",
                      "= " + std::to_string(num_variables) + " (must be >= 1)");
  objective_ = Eigen::VectorXd::Zero(num_variables);
}

int SdpProblem::AddBlock(int size, const std::string& name) {
  if (num_variables() < 1)
    throw ConfigError("sdp.num_variables", "= 0 (set the number of variables before blocks)");
  if (size < 1 || size > kMaxBlockSize)
    throw ConfigError(
        "sdp.block" + Index(num_blocks()) + ".size",
        "= " + std::to_string(size) + " (must be in [1, " + std::to_string(kMaxBlockSize) + "])");
  Block b;
  b.size = size;
  b.name = name;
  b.matrices.resize(static_cast<std::size_t>(num_variables()) + 1);
  blocks_.push_back(std::move(b));
  return num_blocks() - 1;
}

void SdpProblem::CheckBlock(int block) const {
  if (block < 0 || block >= num_blocks())
    throw ConfigError("sdp.block", "= " + std::to_string(block) + " (must be in [0, " +
                                       std::to_string(num_blocks()) + "))");
}

void SdpProblem::CheckVariable(int variable) const {
  if (variable < 0 || variable >= num_variables())
    throw ConfigError("sdp.variable", "= " + std::to_string(variable) + " (must be in [0, " +
                                          std::to_string(num_variables()) + "))");
}

int SdpProblem::block_size(int block) const {
  CheckBlock(block);
  return blocks_[static_cast<std::size_t>(block)].size;
}

const std::string& SdpProblem::block_name(int block) const {
  CheckBlock(block);
  return blocks_[static_cast<std::size_t>(block)].name;
}

std::string SdpProblem::MatrixField(int block, int matrix) const {
  const std::string& name = blocks_[static_cast<std::size_t>(block)].name;
  std::string field = "sdp.block[" + std::to_string(block);
  if (!name.empty()) field += " '" + name + "'";
  field += "]";
  field += matrix == 0 ? ".F0" : ".F" + Index(matrix - 1);
  return field;
}

void SdpProblem::AddEntry(int block, int matrix, int row, int col, double value) {
  Block& b = blocks_[static_cast<std::size_t>(block)];
  const std::string pos = "(" + std::to_string(row) + "," + std::to_string(col) + ")";
  if (row < 0 || col < 0 || row >= b.size || col >= b.size)
    throw ConfigError(MatrixField(block, matrix) + pos,
                      "index out of range (block size " + std::to_string(b.size) + ")");
  if (!std::isfinite(value))
    throw ConfigError(MatrixField(block, matrix) + pos,
                      "= " + FormatValue(value) + " (must be finite)");
  if (row < col) std::swap(row, col);
  b.matrices[static_cast<std::size_t>(matrix)].push_back(SdpEntry{row, col, value});
}

void SdpProblem::AddDense(int block, int matrix, const Eigen::MatrixXd& m) {
  const int n = blocks_[static_cast<std::size_t>(block)].size;
  const std::string field = MatrixField(block, matrix);
  if (m.rows() != n || m.cols() != n)
    throw ConfigError(field, "is " + std::to_string(m.rows()) + "x" + std::to_string(m.cols()) +
                                 ", block size is " + std::to_string(n));
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(m(i, j)))
        throw ConfigError(field + "(" + std::to_string(i) + "," + std::to_string(j) + ")",
                          "= " + FormatValue(m(i, j)) + " (must be finite)");
    }
  }
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  for (int j = 0; j < n; ++j) {
    for (int i = j + 1; i < n; ++i) {
      if (std::abs(m(i, j) - m(j, i)) > 1e-10 * scale)
        throw ConfigError(field, "not symmetric: M(" + std::to_string(i) + "," + std::to_string(j) +
                                     ") = " + FormatValue(m(i, j)) + " but M(" + std::to_string(j) +
                                     "," + std::to_string(i) + ") = " + FormatValue(m(j, i)));
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) {
      const double v = i == j ? m(i, i) : 0.5 * (m(i, j) + m(j, i));
      if (v != 0.0) AddEntry(block, matrix, i, j, v);
    }
  }
}

void SdpProblem::AddConstantEntry(int block, int row, int col, double value) {
  CheckBlock(block);
  AddEntry(block, 0, row, col, value);
}

void SdpProblem::AddCoefficientEntry(int block, int variable, int row, int col, double value) {
  CheckBlock(block);
  CheckVariable(variable);
  AddEntry(block, variable + 1, row, col, value);
}

void SdpProblem::AddConstant(int block, const Eigen::MatrixXd& m) {
  CheckBlock(block);
  AddDense(block, 0, m);
}

void SdpProblem::AddCoefficient(int block, int variable, const Eigen::MatrixXd& m) {
  CheckBlock(block);
  CheckVariable(variable);
  AddDense(block, variable + 1, m);
}

int SdpProblem::AddLinearInequality(const Eigen::VectorXd& a, double a0, const std::string& name) {
  const std::string field = "sdp.linear_inequality" + Index(num_blocks());
  if (a.size() != num_variables())
    throw ConfigError(field + ".a", "has size " + std::to_string(a.size()) + ", expected " +
                                        std::to_string(num_variables()));
  for (int i = 0; i < a.size(); ++i)
    if (!std::isfinite(a(i)))
      throw ConfigError(field + ".a" + Index(i), "= " + FormatValue(a(i)) + " (must be finite)");
  RequireFinite(field + ".a0", a0);
  const int b = AddBlock(1, name);
  if (a0 != 0.0) AddEntry(b, 0, 0, 0, a0);
  for (int i = 0; i < a.size(); ++i)
    if (a(i) != 0.0) AddEntry(b, i + 1, 0, 0, a(i));
  return b;
}

void SdpProblem::SetObjective(const Eigen::VectorXd& c) {
  if (c.size() != num_variables())
    throw ConfigError("sdp.objective", "has size " + std::to_string(c.size()) + ", expected " +
                                           std::to_string(num_variables()));
  for (int i = 0; i < c.size(); ++i) RequireFinite("sdp.objective" + Index(i), c(i));
  objective_ = c;
}

void SdpProblem::SetObjectiveCoefficient(int variable, double value) {
  CheckVariable(variable);
  RequireFinite("sdp.objective" + Index(variable), value);
  objective_(variable) = value;
}

const std::vector<SdpEntry>& SdpProblem::constant_entries(int block) const {
  CheckBlock(block);
  return blocks_[static_cast<std::size_t>(block)].matrices[0];
}

const std::vector<SdpEntry>& SdpProblem::coefficient_entries(int block, int variable) const {
  CheckBlock(block);
  CheckVariable(variable);
  return blocks_[static_cast<std::size_t>(block)].matrices[static_cast<std::size_t>(variable) + 1];
}

bool SdpProblem::BlockHasVariables(int block) const {
  CheckBlock(block);
  const auto& mats = blocks_[static_cast<std::size_t>(block)].matrices;
  return std::any_of(mats.begin() + 1, mats.end(), [](const auto& v) { return !v.empty(); });
}

Eigen::MatrixXd SdpProblem::BlockValue(int block, const Eigen::VectorXd& y) const {
  CheckBlock(block);
  if (y.size() != num_variables())
    throw ConfigError("sdp.y", "has size " + std::to_string(y.size()) + ", expected " +
                                   std::to_string(num_variables()));
  const Block& b = blocks_[static_cast<std::size_t>(block)];
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(b.size, b.size);
  for (std::size_t k = 0; k < b.matrices.size(); ++k) {
    const double w = k == 0 ? 1.0 : y(static_cast<Eigen::Index>(k) - 1);
    if (w == 0.0) continue;
    for (const SdpEntry& e : b.matrices[k]) {
      m(e.row, e.col) += w * e.value;
      if (e.row != e.col) m(e.col, e.row) += w * e.value;
    }
  }
  return m;
}

Eigen::VectorXd SdpProblem::BlockMinEigenvalues(const Eigen::VectorXd& y) const {
  Eigen::VectorXd out(num_blocks());
  for (int b = 0; b < num_blocks(); ++b) {
    const Eigen::MatrixXd m = BlockValue(b, y);
    if (!m.allFinite()) {
      out(b) = std::numeric_limits<double>::quiet_NaN();
    } else if (m.rows() == 1) {
      out(b) = m(0, 0);
    } else {
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m, Eigen::EigenvaluesOnly);
      out(b) = es.info() == Eigen::Success ? es.eigenvalues()(0)
                                           : std::numeric_limits<double>::quiet_NaN();
    }
  }
  return out;
}

double SdpProblem::BlockScale(int block) const {
  CheckBlock(block);
  double scale = 0.0;
  for (const auto& entries : blocks_[static_cast<std::size_t>(block)].matrices)
    for (const SdpEntry& e : entries) scale = std::max(scale, std::abs(e.value));
  return scale;
}

double SdpProblem::ObjectiveValue(const Eigen::VectorXd& y) const {
  if (y.size() != num_variables())
    throw ConfigError("sdp.y", "has size " + std::to_string(y.size()) + ", expected " +
                                   std::to_string(num_variables()));
  return objective_.dot(y);
}

void SdpProblem::Validate() const {
  if (num_variables() < 1) throw ConfigError("sdp.num_variables", "= 0 (must be >= 1)");
  if (num_blocks() < 1) throw ConfigError("sdp.blocks", "none (need at least one block)");
}

}  // namespace activeseat
