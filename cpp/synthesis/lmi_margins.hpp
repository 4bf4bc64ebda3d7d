// Recomputed eigenvalue margins of the Theorem 1 and Theorem 2 LMIs at a solved point: the
// verification that CheckTheorem1 and SolveTheorem2 share (a certificate is accepted on these
// recomputed eigenvalues, never on the backend's word).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "synthesis/lmi_builder.hpp"
#include "synthesis/synthesis_result.hpp"

namespace activeseat {

/// λ_max of the symmetric part ½(M + Mᵀ) of `m`; NaN if `m` has a non-finite entry.
double MaxSymmetricEigenvalue(const Eigen::MatrixXd& m);
/// λ_min of the symmetric part ½(M + Mᵀ) of `m`; NaN if `m` has a non-finite entry.
double MinSymmetricEigenvalue(const Eigen::MatrixXd& m);

/// "SDP <status> (<backend message>)", the suffix of every synthesis message.
std::string SdpInfo(const LmiSolution& solution);

/// Collects the recomputed margins of one solve into a result's `margins` (SynthesisMargin
/// convention: −λ_max(M) for M ≺ 0, λ_min(M) for M ≻ 0, positive means it holds) and whether
/// every margin reached its required value (a NaN margin never does).
class MarginCheck {
 public:
  /// Appends to `margins`, which must outlive the check.
  explicit MarginCheck(std::vector<SynthesisMargin>& margins) : margins_(margins) {}

  /// Records margin `margin` of LMI `name`; fails the check unless margin >= required.
  void Add(const std::string& name, double margin, double required);
  /// M ≻ 0 (e.g. "P", "X"): margin λ_min(M), required > 0 (the smallest normal double).
  void PositiveDefinite(const std::string& name, const Eigen::MatrixXd& value);
  /// M ≺ 0 (e.g. "u_max", "x_max"): margin −λ_max(M), required > 0.
  void NegativeDefinite(const std::string& name, const Eigen::MatrixXd& value);
  /// Φ_i of vertex i ("phi[i]"): margin −λ_max(Φ_i), required strict_margin/2 (the tolerance of
  /// the margin problem's floating-point optimum); the largest λ_max(Φ_i) is kept.
  void VertexLmi(size_t vertex, const Eigen::MatrixXd& phi, double strict_margin);

  /// True if every recorded margin reached its required value.
  bool ok() const { return ok_; }
  /// Marks the check failed for a reason outside the margins (e.g. a non-invertible X).
  void Fail() { ok_ = false; }
  /// max_i λ_max(Φ_i) over the vertex LMIs recorded (−inf if none).
  double worst_phi() const { return worst_phi_; }

 private:
  std::vector<SynthesisMargin>& margins_;
  bool ok_ = true;
  double worst_phi_ = -std::numeric_limits<double>::infinity();
};

}  // namespace activeseat
