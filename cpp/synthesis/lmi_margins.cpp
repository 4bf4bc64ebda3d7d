#include "synthesis/lmi_margins.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "synthesis/sdp_solver.hpp"

namespace activeseat {

double MaxSymmetricEigenvalue(const Eigen::MatrixXd& m) {
  const Eigen::MatrixXd s = 0.5 * (m + m.transpose());
  if (!s.allFinite()) return std::nan("");
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(s, Eigen::EigenvaluesOnly);
  return es.eigenvalues().maxCoeff();
}

double MinSymmetricEigenvalue(const Eigen::MatrixXd& m) { return -MaxSymmetricEigenvalue(-m); }

std::string SdpInfo(const LmiSolution& solution) {
  return std::string("SDP ") + SdpStatusName(solution.status()) + " (" + solution.message() + ")";
}

void MarginCheck::Add(const std::string& name, double margin, double required) {
  margins_.push_back({name, margin});
  if (!(margin >= required)) ok_ = false;
}

void MarginCheck::PositiveDefinite(const std::string& name, const Eigen::MatrixXd& value) {
  Add(name, MinSymmetricEigenvalue(value), std::numeric_limits<double>::min());
}

void MarginCheck::NegativeDefinite(const std::string& name, const Eigen::MatrixXd& value) {
  Add(name, -MaxSymmetricEigenvalue(value), std::numeric_limits<double>::min());
}

void MarginCheck::VertexLmi(size_t vertex, const Eigen::MatrixXd& phi, double strict_margin) {
  const double max_eig = MaxSymmetricEigenvalue(phi);
  worst_phi_ = std::max(worst_phi_, max_eig);
  Add("phi[" + std::to_string(vertex) + "]", -max_eig, 0.5 * strict_margin);
}

}  // namespace activeseat
