#include "sim/rk4_integrator.hpp"

#include <cmath>

namespace activeseat {

Rk4Integrator::Rk4Integrator(const SeatPlant& plant, const Excitation& excitation,
                             double nominal_step_s)
    : plant_(plant), excitation_(excitation), h_nominal_(nominal_step_s) {}

void Rk4Integrator::Reset(double t0, const PlantState& s0, FrictionMode mode) {
  t_ = t0;
  s_ = s0;
  mode_ = mode;
}

void Rk4Integrator::RkStep(double h, double u, PlantState* out) noexcept {
  PlantState k1, k2, k3, k4, tmp;
  const PlatformMotion p0 = excitation_.Evaluate(t_);
  const PlatformMotion pm = excitation_.Evaluate(t_ + 0.5 * h);
  const PlatformMotion p1 = excitation_.Evaluate(t_ + h);
  plant_.Derivative(s_, mode_, u, p0, &k1);
  for (int i = 0; i < kNumPlantStates; ++i) tmp[i] = s_[i] + 0.5 * h * k1[i];
  plant_.Derivative(tmp, mode_, u, pm, &k2);
  for (int i = 0; i < kNumPlantStates; ++i) tmp[i] = s_[i] + 0.5 * h * k2[i];
  plant_.Derivative(tmp, mode_, u, pm, &k3);
  for (int i = 0; i < kNumPlantStates; ++i) tmp[i] = s_[i] + h * k3[i];
  plant_.Derivative(tmp, mode_, u, p1, &k4);
  for (int i = 0; i < kNumPlantStates; ++i)
    (*out)[i] = s_[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  stats_.rhs_evals += 4;
}

template <class F>
double Rk4Integrator::Bracket(F&& f, double h_hi, double f_lo, double f_hi) noexcept {
  // Illinois variant of regula falsi on [0, h_hi]; f(0) = f_lo >= 0 > f_hi = f(h_hi).
  double a = 0.0, b = h_hi, fa = f_lo, fb = f_hi;
  int side = 0;
  double c = b;
  for (int it = 0; it < 80 && (b - a) > 1e-13; ++it) {
    c = (fa == fb) ? 0.5 * (a + b) : (a * fb - b * fa) / (fb - fa);
    if (!(c > a && c < b)) c = 0.5 * (a + b);
    const double fc = f(c);
    if (fc == 0.0) return c;
    if ((fc > 0.0) == (fa > 0.0)) {
      a = c;
      fa = fc;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      b = c;
      fb = fc;
      if (side == 1) fa *= 0.5;
      side = 1;
    }
  }
  return b;  // the end past the crossing, so the event is never missed
}

int Rk4Integrator::Events(const PlantState& s, double t, double u, double* g) const noexcept {
  // g[i] changes sign at an event; every event is a point where the right-hand side is not
  // smooth, so the step is cut there and RK4 keeps its order.
  int n = 0;
  const bool modes = plant_.uses_friction_modes();
  if (modes && mode_ == FrictionMode::kStick) {
    g[n++] = plant_.static_friction_N() -
             std::abs(plant_.StickingFrictionDemand(s, u, excitation_.Evaluate(t)));
  } else if (modes || plant_.params().bouc_wen.enabled) {
    // Velocity reversal: friction direction (stick/slip) or the |ẋ| kink of Bouc–Wen (43).
    g[n++] = s[kDeformationRate];
  } else {
    g[n++] = 1.0;
  }
  const double xc = plant_.contact_deformation_m();
  g[n++] = s[kDeformation] - xc;  // end-stop contact: the bump force has a kink there
  g[n++] = s[kDeformation] + xc;
  // |z|^n of Bouc–Wen (43) has a kink at z = 0 for n = 1.
  g[n++] = plant_.params().bouc_wen.enabled ? s[kHysteresis] : 1.0;
  return n;
}

void Rk4Integrator::Step(double h, double u) noexcept {
  double remaining = h;
  int events = 0;
  PlantState s1, trial;
  double g0[kMaxEvents], g1[kMaxEvents], gt[kMaxEvents];
  while (remaining > 0.0) {
    RkStep(remaining, u, &s1);
    ++stats_.steps;
    const int n = Events(s_, t_, u, g0);
    Events(s1, t_ + remaining, u, g1);
    // Earliest event inside the step.
    int which = -1;
    double h_star = remaining;
    for (int i = 0; i < n && events < 64; ++i) {
      // The stick event is "demand reaches f_s" (g falls through 0); a slip reversal is any
      // sign change of ẋ; contacts are sign changes of x ∓ x_c.
      if (!(g0[i] * g1[i] < 0.0) &&
          !(i == 0 && g0[i] == 0.0 && g1[i] < 0.0 && plant_.uses_friction_modes() &&
            mode_ == FrictionMode::kStick))
        continue;
      const double sign0 = g0[i] != 0.0 ? (g0[i] > 0.0 ? 1.0 : -1.0) : (g1[i] > 0.0 ? -1.0 : 1.0);
      const double hi = Bracket(
          [&](double hh) {
            RkStep(hh, u, &trial);
            Events(trial, t_ + hh, u, gt);
            return sign0 * gt[i];
          },
          remaining, sign0 * g0[i], sign0 * g1[i]);
      if (hi < h_star || which < 0) {
        h_star = hi;
        which = i;
      }
    }
    if (which < 0) {
      s_ = s1;
      if (plant_.uses_friction_modes() && mode_ == FrictionMode::kStick) s_[kDeformationRate] = 0.0;
      t_ += remaining;
      return;
    }
    ++events;
    RkStep(h_star, u, &s1);
    s_ = s1;
    t_ += h_star;
    remaining -= h_star;
    if (which == 0 && plant_.uses_friction_modes()) {
      FrictionMode next;
      s_[kDeformationRate] = 0.0;
      if (mode_ == FrictionMode::kStick) {
        const double d = plant_.StickingFrictionDemand(s_, u, excitation_.Evaluate(t_));
        next = d > 0.0 ? FrictionMode::kSlipPositive : FrictionMode::kSlipNegative;
      } else {
        next = plant_.ModeAtRest(s_, u, excitation_.Evaluate(t_));
      }
      if (next != mode_) ++stats_.mode_switches;
      mode_ = next;
    }
  }
}

bool Rk4Integrator::Advance(double t1, double u) noexcept {
  const double span = t1 - t_;
  if (!(span > 0.0)) return true;
  const int n = std::max(1, static_cast<int>(std::ceil(span / h_nominal_ - 1e-9)));
  const double h = span / n;
  const double t_start = t_;
  for (int i = 0; i < n; ++i) {
    const double t_target = (i == n - 1) ? t1 : t_start + (i + 1) * h;
    Step(t_target - t_, u);
  }
  t_ = t1;
  return true;
}

}  // namespace activeseat
