#include "plant/seat_plant.hpp"

#include <algorithm>
#include <cmath>

namespace activeseat {
namespace {

// The end-stop law of SeatPlant::EndStopForce; file-local so that the right-hand side inlines it
// (a public member function of a -fPIC library is called through the PLT).
inline double EndStopForceOf(const EndStopParams& es, double x_contact, double x,
                             double xdot) noexcept {
  const double depth = std::abs(x) - x_contact;
  if (depth <= 0.0) return 0.0;
  const double sgn = x > 0.0 ? 1.0 : -1.0;
  const double engage = std::min(1.0, depth / es.damping_ramp_m);
  const double push = es.k_stop_N_per_m * depth + es.c_stop_N_s_per_m * engage * sgn * xdot;
  return sgn * std::max(0.0, push);
}

}  // namespace

SeatPlant::SeatPlant(const PlantParams& params) : p_(params), scissor_(params.scissor) {
  Validate(p_);
  const auto& ds = p_.driver_seat;
  seat_mass_ = ds.rigid_driver ? ds.m_s_kg + ds.m_d_kg : ds.m_s_kg;
  inv_seat_mass_ = 1.0 / seat_mass_;
  inv_driver_mass_ = 1.0 / ds.m_d_kg;
  inv_v_eps_ = 1.0 / p_.friction.v_eps_m_per_s;
  x_contact_ = p_.end_stop.x_max_m + p_.end_stop.clearance_m;
  f_static_ = p_.friction.static_ratio * p_.friction.f_c_N;
  const double f_lp = p_.actuator.lowpass_hz;
  lowpass_rad_per_s_ = (f_lp > 0.0 && std::isfinite(f_lp)) ? 2.0 * M_PI * f_lp : 0.0;
  gain_h0_ = scissor_.ForceGain(p_.scissor.h0_m);
  modes_ = p_.friction.model == FrictionModel::kStickSlip && p_.friction.f_c_N > 0.0;
}

double SeatPlant::ElasticForce(double x) const noexcept {
  if (p_.suspension.elastic_model == ElasticModel::kLinear) return p_.suspension.k_s_N_per_m * x;
  return scissor_.RestoringForce(p_.scissor.h0_m + x);
}

double SeatPlant::EndStopForce(double x, double xdot) const noexcept {
  return EndStopForceOf(p_.end_stop, x_contact_, x, xdot);
}

double SeatPlant::ForceGain(double x) const noexcept {
  if (p_.actuator.gain_model == ActuatorGainModel::kConstant) return gain_h0_;
  return scissor_.ForceGain(p_.scissor.h0_m + x);
}

// `inline`: private and used only in this file, so the right-hand side can inline it.
inline double SeatPlant::NonFrictionForce(const PlantState& s, double u_delayed,
                                          PlantOutputs* out) const noexcept {
  const double x = s[kDeformation];
  const double v = s[kDeformationRate];
  const auto& ds = p_.driver_seat;
  const double f_cushion =
      ds.rigid_driver ? 0.0 : ds.k_d_N_per_m * s[kCushion] + ds.c_d_N_s_per_m * s[kCushionRate];
  // Elastic force and force gain share the scissor span s(h) (one square root per call).
  double f_el, gain;
  const bool scissor_el = p_.suspension.elastic_model == ElasticModel::kScissor;
  const bool scissor_gain = p_.actuator.gain_model == ActuatorGainModel::kScissor;
  if (scissor_el || scissor_gain) {
    const double h = p_.scissor.h0_m + x;
    const double span = scissor_.Span(h);
    const double inv_span = 1.0 / span;
    f_el = scissor_el ? scissor_.RestoringForceFromSpan(h, span, inv_span)
                      : p_.suspension.k_s_N_per_m * x;
    gain = scissor_gain ? scissor_.ForceGainFromInverseSpan(inv_span) : gain_h0_;
  } else {
    f_el = p_.suspension.k_s_N_per_m * x;
    gain = gain_h0_;
  }
  double f_damp = p_.suspension.c_viscous_N_s_per_m * v;
  if (p_.bouc_wen.enabled)
    f_damp += BoucWenForce(v, s[kHysteresis], p_.bouc_wen.c_h_N_s_per_m, p_.bouc_wen.alpha_N_per_m);
  const double f_stop = EndStopForceOf(p_.end_stop, x_contact_, x, v);
  double f_act = 0.0;
  if (p_.actuator.enabled) {
    const double u_eff = lowpass_rad_per_s_ > 0.0 ? s[kFilteredCommand] : u_delayed;
    f_act = std::clamp(gain * u_eff, -p_.actuator.F_max_N, p_.actuator.F_max_N);
  }
  if (out) {
    out->elastic_force_N = f_el;
    out->damping_force_N = f_damp;
    out->end_stop_force_N = f_stop;
    out->actuator_force_N = f_act;
    out->cushion_force_N = f_cushion;
    out->force_gain_N_per_V = gain;
  }
  return f_cushion - f_el - f_damp - f_stop + f_act;
}

double SeatPlant::StickingFrictionDemand(const PlantState& s, double u_delayed,
                                         const PlatformMotion& platform) const noexcept {
  PlantState stuck = s;
  stuck[kDeformationRate] = 0.0;
  return NonFrictionForce(stuck, u_delayed, nullptr) -
         seat_mass_kg() * platform.acceleration_m_per_s2;
}

FrictionMode SeatPlant::ModeAtRest(const PlantState& s, double u_delayed,
                                   const PlatformMotion& platform) const noexcept {
  const double demand = StickingFrictionDemand(s, u_delayed, platform);
  if (std::abs(demand) <= f_static_) return FrictionMode::kStick;
  return demand > 0.0 ? FrictionMode::kSlipPositive : FrictionMode::kSlipNegative;
}

void SeatPlant::Derivative(const PlantState& s, FrictionMode mode, double u_delayed,
                           const PlatformMotion& platform, PlantState* ds,
                           PlantOutputs* out) const noexcept {
  const auto& dsp = p_.driver_seat;
  const bool stuck = modes_ && mode == FrictionMode::kStick;
  PlantState st = s;
  if (stuck) st[kDeformationRate] = 0.0;
  const double v = st[kDeformationRate];
  const double f_other = NonFrictionForce(st, u_delayed, out);
  const double ab = platform.acceleration_m_per_s2;

  double f_fric = 0.0;
  double xdd = 0.0;
  if (stuck) {
    f_fric = f_other - seat_mass_kg() * ab;  // whatever holds the seat: |f_fric| <= f_s
  } else {
    switch (p_.friction.model) {
      case FrictionModel::kOff:
        break;
      case FrictionModel::kSmooth:
        f_fric = SmoothCoulombForce(v, p_.friction.f_c_N, inv_v_eps_, std::true_type{});
        break;
      case FrictionModel::kStickSlip:
        f_fric = mode == FrictionMode::kSlipNegative ? -p_.friction.f_c_N : p_.friction.f_c_N;
        break;
    }
    xdd = (f_other - f_fric) * inv_seat_mass_ - ab;
  }
  const double seat_acc = xdd + ab;
  const double driver_acc =
      dsp.rigid_driver ? seat_acc
                       : -(dsp.k_d_N_per_m * st[kCushion] + dsp.c_d_N_s_per_m * st[kCushionRate]) *
                             inv_driver_mass_;

  (*ds)[kDeformation] = v;
  (*ds)[kDeformationRate] = xdd;
  (*ds)[kCushion] = dsp.rigid_driver ? 0.0 : st[kCushionRate];
  (*ds)[kCushionRate] = dsp.rigid_driver ? 0.0 : driver_acc - seat_acc;
  const auto& bw = p_.bouc_wen;
  (*ds)[kHysteresis] =
      bw.enabled ? BoucWenRate(v, st[kHysteresis], bw.A, bw.beta_per_m, bw.gamma_per_m, bw.n) : 0.0;
  (*ds)[kFilteredCommand] =
      lowpass_rad_per_s_ > 0.0 ? lowpass_rad_per_s_ * (u_delayed - st[kFilteredCommand]) : 0.0;
  if (out) {
    out->friction_force_N = f_fric;
    out->seat_acceleration_m_per_s2 = seat_acc;
    out->driver_acceleration_m_per_s2 = driver_acc;
  }
}

}  // namespace activeseat
