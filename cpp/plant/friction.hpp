// Coulomb friction of the scissor mechanism (math.md §4, eq. 42).
#pragma once

#include <cmath>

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
template <class T>
inline T SmoothCoulombForce(const T& xdot, double f_c, double v_eps) {
  using std::tanh;
  return f_c * tanh(xdot / v_eps);
}

}  // namespace activeseat
