// Internal: the Bouc–Wen rate with a possibly free exponent n, shared by the component and
// plant models (templated for ceres::Jet).
#pragma once

#include <ceres/jet.h>

#include <cmath>

#include "plant/bouc_wen.hpp"

namespace activeseat::ident_detail {

inline double ScalarOf(double x) { return x; }
template <class T, int N>
double ScalarOf(const ceres::Jet<T, N>& x) {
  return x.a;
}

/// ż of eq. (43). With `n_free` false, n = n_value (a double, the plant's BoucWenRate); with
/// `n_free`, n is the scalar `n` (autodiff through |z|^n, guarded at z = 0).
template <class T>
T BoucWenRateN(const T& xdot, const T& z, const T& A, const T& beta, const T& gamma, const T& n,
               bool n_free) {
  using std::abs;
  using std::pow;
  if (!n_free) return BoucWenRate(xdot, z, A, beta, gamma, ScalarOf(n));
  const T az = abs(z);
  if (!(az > T(1e-300))) return A * xdot;
  const T pn = pow(az, n);
  const T pz = pn / az * z;
  return A * xdot - beta * abs(xdot) * pz - gamma * xdot * pn;
}

}  // namespace activeseat::ident_detail
