// Extended Bouc–Wen hysteresis of the reduction gear (math.md §4, eqs. 43–46).
#pragma once

#include <cmath>

#include "plant/plant_params.hpp"

namespace activeseat {

/// |z|^(n−1)·z and |z|^n for the Bouc–Wen exponent, guarded at z = 0 so that autodiff (Ceres Jets)
/// gets a finite derivative. Templated on the scalar type for identification.
template <class T>
inline void BoucWenPowers(const T& z, double n, T* abs_pow_nm1_z, T* abs_pow_n) {
  using std::abs;
  using std::pow;
  if (n == 1.0) {
    *abs_pow_nm1_z = z;
    *abs_pow_n = abs(z);
    return;
  }
  const T az = abs(z);
  if (az < 1e-300) {
    *abs_pow_nm1_z = T(0.0);
    *abs_pow_n = T(0.0);
    return;
  }
  *abs_pow_n = pow(az, n);
  *abs_pow_nm1_z = *abs_pow_n / az * z;
}

/// Eq. (43): ż = A·ẋ − β·|ẋ|·|z|^(n−1)·z − γ·ẋ·|z|^n, for deformation rate `xdot` [m/s]. RT-safe.
template <class T>
inline T BoucWenRate(const T& xdot, const T& z, const T& A, const T& beta, const T& gamma,
                     double n) {
  using std::abs;
  T pz, pn;
  BoucWenPowers(z, n, &pz, &pn);
  return A * xdot - beta * abs(xdot) * pz - gamma * xdot * pn;
}

/// Eq. (43): F_h = c_h·ẋ + α·z [N], the gear's damping force opposing extension.
template <class T>
inline T BoucWenForce(const T& xdot, const T& z, const T& c_h, const T& alpha) {
  return c_h * xdot + alpha * z;
}

/// Eq. (45): z̄ = (A/(β+γ))^(1/n), the bound of |z| from z(0) = 0 when A > 0, β + γ > 0 and β >= γ
/// [m^(1/n)·…]. Returns +inf when the sufficient condition does not hold.
inline double BoucWenBound(const BoucWenParams& p) {
  if (!(p.A > 0.0) || !(p.beta_per_m + p.gamma_per_m > 0.0) || p.beta_per_m < p.gamma_per_m)
    return INFINITY;
  return std::pow(p.A / (p.beta_per_m + p.gamma_per_m), 1.0 / p.n);
}

}  // namespace activeseat
