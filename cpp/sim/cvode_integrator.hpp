// SUNDIALS CVODE reference integrator (BDF, dense Newton, roots for modes and contact).
#pragma once

#include <memory>

#include "sim/plant_integrator.hpp"

namespace activeseat {

/// CVODE BDF with tight tolerances. Every Advance() call is one smooth interval: CVODE is
/// re-initialised at its start (the input just switched) and stopped exactly at its end
/// (CVodeSetStopTime). Root functions locate the friction events (ẋ = 0 in slip, |F_req| = f_s in
/// stick; with smooth friction and Bouc–Wen, ẋ = 0 too, the kink of |ẋ|) and the end-stop contact
/// points x = ±(x_max + clearance), and z = 0 (the |z|^n kink); at each root the mode machine
/// decides and CVODE restarts. Absolute tolerances are `atol` times a per-state scale [1 cm, 10
/// cm/s, 1 mm, 1 cm/s, 5 mm, 1 V]. SUNDIALS headers stay in the .cpp.
class CvodeIntegrator final : public PlantIntegrator {
 public:
  /// Throws std::runtime_error if SUNDIALS cannot allocate its context or memory.
  CvodeIntegrator(const SeatPlant& plant, const Excitation& excitation,
                  const SimulationOptions& options);
  ~CvodeIntegrator() override;
  void Reset(double t0_s, const PlantState& s0, FrictionMode mode) override;
  bool Advance(double t1_s, double u_delayed_V) noexcept override;
  double time() const noexcept override;
  const PlantState& state() const noexcept override;
  FrictionMode mode() const noexcept override;
  const IntegratorStats& stats() const noexcept override;
  std::string message() const override;
  std::string name() const override { return "cvode"; }

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace activeseat
