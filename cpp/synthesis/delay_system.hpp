// A linear retarded system with one constant delay τ ≥ 0,
//   ẋ(t) = A0 x(t) + A1 x(t − τ) + E w(t),    z(t) = C0 x(t) + C1 x(t − τ) + F w(t),
// the object of the delay-exact checks (delay_spectrum.hpp, energy_to_peak.hpp; math.md §2.5,
// §3.3). The seat closed loop is one instance (posterior_check.hpp).
#pragma once

#include <Eigen/Core>

namespace activeseat {

/// ẋ = A0 x + A1 x(t − τ) + E w,  z = C0 x + C1 x(t − τ) + F w (sizes n×n, n×n, n×m, p×n, p×n,
/// p×m). An empty C1 or F means zero.
struct DelaySystem {
  Eigen::MatrixXd A0;  ///< undelayed state matrix
  Eigen::MatrixXd A1;  ///< state matrix of x(t − τ)
  Eigen::MatrixXd E;   ///< disturbance matrix
  Eigen::MatrixXd C0;  ///< undelayed output matrix
  Eigen::MatrixXd C1;  ///< output matrix of x(t − τ); empty: zero
  Eigen::MatrixXd F;   ///< feed-through of w; empty: zero
};

/// Throws ConfigError (fields "A0", "A1", ...) for empty, non-finite or inconsistently sized
/// matrices. `need_io` also requires E, C0 (and sizes of C1, F when not empty).
void Validate(const DelaySystem& sys, bool need_io = true);

}  // namespace activeseat
