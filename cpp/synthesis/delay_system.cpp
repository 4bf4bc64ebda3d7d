#include "synthesis/delay_system.hpp"

#include <string>

#include "common/config_error.hpp"

namespace activeseat {
namespace {

void RequireMatrix(const std::string& field, const Eigen::MatrixXd& M, Eigen::Index rows,
                   Eigen::Index cols) {
  if (M.rows() != rows || M.cols() != cols)
    throw ConfigError(field, "has size " + std::to_string(M.rows()) + "x" +
                                 std::to_string(M.cols()) + " (expected " + std::to_string(rows) +
                                 "x" + std::to_string(cols) + ")");
  if (!M.allFinite()) throw ConfigError(field, "has non-finite entries");
}

void RequireSquare(const std::string& field, const Eigen::MatrixXd& M) {
  if (M.rows() == 0 || M.rows() != M.cols())
    throw ConfigError(field, "must be square and non-empty (is " + std::to_string(M.rows()) + "x" +
                                 std::to_string(M.cols()) + ")");
  if (!M.allFinite()) throw ConfigError(field, "has non-finite entries");
}

}  // namespace

void Validate(const DelaySystem& sys, bool need_io) {
  RequireSquare("A0", sys.A0);
  const Eigen::Index n = sys.A0.rows();
  RequireMatrix("A1", sys.A1, n, n);
  if (!need_io) return;
  if (sys.E.rows() != n || sys.E.cols() == 0)
    throw ConfigError("E", "has size " + std::to_string(sys.E.rows()) + "x" +
                               std::to_string(sys.E.cols()) + " (expected " + std::to_string(n) +
                               "xm, m >= 1)");
  RequireMatrix("E", sys.E, n, sys.E.cols());
  if (sys.C0.cols() != n || sys.C0.rows() == 0)
    throw ConfigError("C0", "has size " + std::to_string(sys.C0.rows()) + "x" +
                                std::to_string(sys.C0.cols()) + " (expected px" +
                                std::to_string(n) + ", p >= 1)");
  RequireMatrix("C0", sys.C0, sys.C0.rows(), n);
  if (sys.C1.size() > 0) RequireMatrix("C1", sys.C1, sys.C0.rows(), n);
  if (sys.F.size() > 0) RequireMatrix("F", sys.F, sys.C0.rows(), sys.E.cols());
}

}  // namespace activeseat
