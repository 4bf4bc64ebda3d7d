// Coulomb friction of the scissor mechanism (math.md §4, eq. 42).
#pragma once

#include <cmath>
#include <type_traits>

#include "plant/plant_params.hpp"

namespace activeseat {

/// Friction mode of the Karnopp stick/slip machine (FrictionModel::kStickSlip). With kSmooth or
/// kOff the plant stays in kSlipPositive and the sign comes from the velocity.
enum class FrictionMode : int {
  kSlipPositive = 0,  ///< sliding with ẋ >= 0: F_f = +f_c (or the smooth/off law, any sign)
  kSlipNegative = 1,  ///< sliding with ẋ <= 0: F_f = −f_c
  kStick = 2,         ///< stuck: ẋ ≡ 0, the friction force balances the others up to f_s
};

/// Smooth Coulomb law F_f = f_c·tanh(ẋ/v_ε) [N] (positive opposes extension). RT-safe.
/// Generic scalar version (autodiff Jets in identification).
template <class T>
inline T SmoothCoulombForce(const T& xdot, double f_c, double v_eps) {
  using std::tanh;
  return f_c * tanh(xdot / v_eps);
}

/// tanh(q) = sgn(q)·(1 − e)/(1 + e), e = exp(−2|q|): one exp instead of glibc's expm1-based tanh
/// (measured 25 % of the simulator's right-hand side); absolute error <= 2.2e-16. RT-safe.
inline double FastTanh(double q) noexcept {
  const double e = std::exp(-2.0 * std::abs(q));
  return std::copysign((1.0 - e) / (1.0 + e), q);
}

/// SmoothCoulombForce for doubles, with the precomputed 1/v_ε. RT-safe.
inline double SmoothCoulombForce(double xdot, double f_c, double inv_v_eps,
                                 std::true_type) noexcept {
  return f_c * FastTanh(xdot * inv_v_eps);
}

}  // namespace activeseat
