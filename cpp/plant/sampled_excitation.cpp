#include "plant/sampled_excitation.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <utility>

#include "common/config_error.hpp"
#include "common/dsp.hpp"
#include "plant/fade_envelope.hpp"
#include "plant/natural_spline.hpp"

namespace activeseat {
namespace {

void RequireTaperFits(double taper_s, double duration_s) {
  RequireNonNegative("taper_s", taper_s);
  if (2.0 * taper_s > duration_s) {
    throw ConfigError("taper_s", "= " + FormatValue(taper_s) +
                                     " (two tapers exceed the record of " +
                                     FormatValue(duration_s) + " s)");
  }
}

// Multiplies x_k by the cosine taper FadeEnvelope(taper_s, taper_s, T).
void ApplyTaper(std::vector<double>* x, double h, double taper_s) {
  if (taper_s <= 0.0) return;
  const double duration = h * static_cast<double>(x->size() - 1);
  const FadeEnvelope taper(taper_s, taper_s, duration);
  for (std::size_t k = 0; k < x->size(); ++k) {
    (*x)[k] *= taper.At(h * static_cast<double>(k)).value;
  }
}

}  // namespace

SampledExcitation::SampledExcitation(std::vector<double> acceleration_m_per_s2,
                                     double sample_period_s, double initial_displacement_m,
                                     double initial_velocity_m_per_s, std::string name)
    : acceleration_(std::move(acceleration_m_per_s2)),
      sample_period_s_(sample_period_s),
      name_(std::move(name)) {
  RequireSignal("acceleration_m_per_s2", acceleration_, 2);
  RequirePositive("sample_period_s", sample_period_s);
  RequireFinite("initial_displacement_m", initial_displacement_m);
  RequireFinite("initial_velocity_m_per_s", initial_velocity_m_per_s);
  const std::size_t n = acceleration_.size();
  const double h = sample_period_s_;
  inverse_period_per_s_ = 1.0 / h;
  duration_s_ = h * static_cast<double>(n - 1);
  velocity_.resize(n);
  displacement_.resize(n);
  velocity_[0] = initial_velocity_m_per_s;
  displacement_[0] = initial_displacement_m;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double a0 = acceleration_[k];
    const double a1 = acceleration_[k + 1];
    velocity_[k + 1] = velocity_[k] + 0.5 * h * (a0 + a1);
    displacement_[k + 1] = displacement_[k] + h * velocity_[k] + h * h * (2.0 * a0 + a1) / 6.0;
  }
}

SampledExcitation SampledExcitation::FromAcceleration(std::vector<double> acceleration_m_per_s2,
                                                      double sample_period_s, double taper_s,
                                                      std::string name) {
  std::vector<double>& a = acceleration_m_per_s2;
  RequireSignal("acceleration_m_per_s2", a, 4);
  RequirePositive("sample_period_s", sample_period_s);
  const std::size_t n = a.size();
  const double h = sample_period_s;
  const double duration = h * static_cast<double>(n - 1);
  RequireTaperFits(taper_s, duration);

  // 1. From rest. 2. Least-squares cubic through (t_k, X_k), in u = 2t/T − 1 ∈ [−1, 1] for
  //    conditioning: X ≈ Σ_j d_j u^j, solved by the 4×4 normal equations.
  const SampledExcitation from_rest(a, h);
  Eigen::Matrix4d gram = Eigen::Matrix4d::Zero();
  Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    const double u = 2.0 * static_cast<double>(k) / static_cast<double>(n - 1) - 1.0;
    const Eigen::Vector4d basis(1.0, u, u * u, u * u * u);
    gram += basis * basis.transpose();
    rhs += basis * from_rest.displacement_[k];
  }
  const Eigen::Vector4d d = gram.ldlt().solve(rhs);
  // With u = s·t − 1, s = 2/T: P(0) = d0 − d1 + d2 − d3, P'(0) = s(d1 − 2d2 + 3d3),
  // P''(t) = s²(2d2 + 6d3 u).
  const double s = 2.0 / duration;
  const double x0 = -(d[0] - d[1] + d[2] - d[3]);
  const double v0 = -s * (d[1] - 2.0 * d[2] + 3.0 * d[3]);
  for (std::size_t k = 0; k < n; ++k) {
    const double u = 2.0 * static_cast<double>(k) / static_cast<double>(n - 1) - 1.0;
    a[k] -= s * s * (2.0 * d[2] + 6.0 * d[3] * u);
  }
  if (taper_s <= 0.0) return SampledExcitation(std::move(a), h, x0, v0, std::move(name));
  // 3. Taper the displacement and rebuild it as a spline.
  SampledExcitation detrended(std::move(a), h, x0, v0);
  return FromDisplacement(std::move(detrended.displacement_), h, taper_s, std::move(name));
}

SampledExcitation SampledExcitation::FromDisplacement(std::vector<double> displacement_m,
                                                      double sample_period_s, double taper_s,
                                                      std::string name) {
  std::vector<double>& x = displacement_m;
  RequireSignal("displacement_m", x, 4);
  RequirePositive("sample_period_s", sample_period_s);
  const std::size_t n = x.size();
  const double h = sample_period_s;
  RequireTaperFits(taper_s, h * static_cast<double>(n - 1));
  ApplyTaper(&x, h, taper_s);

  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = h * static_cast<double>(k);
  std::vector<double> m = NaturalSplineSecondDerivatives(t, x);
  const double v0 = (x[1] - x[0]) / h - h * (2.0 * m[0] + m[1]) / 6.0;
  return SampledExcitation(std::move(m), h, x[0], v0, std::move(name));
}

PlatformMotion SampledExcitation::Evaluate(double t_s) const noexcept {
  if (!(t_s >= 0.0)) return {displacement_.front(), 0.0, 0.0};  // t < 0 or NaN
  if (t_s > duration_s_) return {displacement_.back(), 0.0, 0.0};
  const std::size_t last = acceleration_.size() - 1;
  std::size_t k = static_cast<std::size_t>(t_s * inverse_period_per_s_);
  if (k >= last) k = last - 1;
  const double tau = t_s - sample_period_s_ * static_cast<double>(k);
  const double a0 = acceleration_[k];
  const double slope = (acceleration_[k + 1] - a0) * inverse_period_per_s_;
  const double v0 = velocity_[k];
  return {displacement_[k] + tau * (v0 + tau * (0.5 * a0 + tau * slope / 6.0)),
          v0 + tau * (a0 + 0.5 * tau * slope), a0 + slope * tau};
}

}  // namespace activeseat
