// Fixed-step classical Runge–Kutta (order 4) aligned to the sample grid.
#pragma once

#include "sim/plant_integrator.hpp"

namespace activeseat {

/// Classical RK4 with nominal step T_s/substeps; an interval [t, t1] is covered by
/// ceil((t1 − t)/h) equal steps, so every breakpoint is a step boundary. Inside a step, every
/// point where the right-hand side is not smooth is located by Illinois regula falsi on the step
/// length (to 1e-13 s) and the step is cut there: velocity reversals (the |ẋ| of Bouc–Wen, and
/// the friction direction), stick break-away |F_req| = f_s, end-stop contact x = ±x_c, and z = 0
/// (the |z|^n of Bouc–Wen). At a
/// friction event the Karnopp mode machine chooses the next mode. Actuator saturation is not
/// located (its kink costs local order only while saturated).
class Rk4Integrator final : public PlantIntegrator {
 public:
  Rk4Integrator(const SeatPlant& plant, const Excitation& excitation, double nominal_step_s);
  void Reset(double t0_s, const PlantState& s0, FrictionMode mode) override;
  bool Advance(double t1_s, double u_delayed_V) noexcept override;
  double time() const noexcept override { return t_; }
  const PlantState& state() const noexcept override { return s_; }
  FrictionMode mode() const noexcept override { return mode_; }
  const IntegratorStats& stats() const noexcept override { return stats_; }
  std::string message() const override { return "ok"; }
  std::string name() const override { return "rk4"; }

 private:
  // One RK4 step of length h from (t_, s_) in mode_, result in *out.
  void RkStep(double h, double u, PlantState* out) noexcept;
  // One step of length h, cut at events (friction modes, ẋ = 0 kinks, end-stop contact).
  void Step(double h, double u) noexcept;
  // Event functions at (s, t); returns how many were written to g.
  int Events(const PlantState& s, double t, double u, double* g) const noexcept;
  static constexpr int kMaxEvents = 4;
  // Finds h* in (0, h_hi] where f changes sign; f(0) and f(h_hi) must bracket.
  template <class F>
  double Bracket(F&& f, double h_hi, double f_lo, double f_hi) noexcept;

  const SeatPlant& plant_;
  const Excitation& excitation_;
  double h_nominal_;
  double t_ = 0.0;
  PlantState s_{};
  FrictionMode mode_ = FrictionMode::kSlipPositive;
  IntegratorStats stats_;
};

}  // namespace activeseat
