// RT-safety: controller steps and the simulator loop allocate nothing after configuration.
// A global operator new counts the C++ allocations made by this thread while counting is on
// (SUNDIALS allocates with C malloc, once, when CVODE is configured; that is not seen here).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <new>

#include "allocation_counter.hpp"
#include "metrics/iso2631_weighting.hpp"
#include "plant/sine_excitation.hpp"
#include "runtime/deformation_feedback_controller.hpp"
#include "sim/controller.hpp"
#include "sim/simulator.hpp"

namespace activeseat::test_support {
thread_local bool g_counting = false;
thread_local long g_allocations = 0;
}  // namespace activeseat::test_support

using activeseat::test_support::g_allocations;
using activeseat::test_support::g_counting;

void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace activeseat {
namespace {

using test_support::AllocationCounter;

TEST(RtSafety, CounterDetectsAllocations) {
  // The hook itself must work, or the tests below prove nothing.
  AllocationCounter c;
  // A direct call, not a new-expression: the compiler may elide a new-expression together with
  // the side effects of the replaced operator new (C++14 [expr.new]), but not a function call.
  void* p = ::operator new[](8 * sizeof(double));
  ::operator delete[](p);
  EXPECT_EQ(c.count(), 1);
}

TEST(RtSafety, ControllerStepsDoNotAllocate) {
  DeformationFeedbackParams cp;
  cp.k_x_V_per_m = 20.0;
  cp.k_xdot_V_s_per_m = -8.0;
  cp.k_skyhook_V_s_per_m = -15.0;
  DeformationFeedbackController feedback(cp);
  PassiveController passive;
  SensorSignals s;
  double sum = 0.0;
  AllocationCounter c;
  for (int k = 0; k < 10000; ++k) {
    s.time_s = k * 0.002;
    s.seat_displacement_m = 0.01 * std::sin(0.01 * k);
    s.seat_acceleration_m_per_s2 = std::cos(0.02 * k);
    sum += feedback.Step(s).command_V + passive.Step(s).command_V;
  }
  feedback.Reset();
  EXPECT_EQ(c.count(), 0);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(RtSafety, WeightingFilterStepDoesNotAllocate) {
  WeightingFilter f(Weighting::kWk, 500.0);
  double y = 0.0;
  AllocationCounter c;
  for (int k = 0; k < 10000; ++k) y += f.Step(std::sin(0.05 * k));
  EXPECT_EQ(c.count(), 0);
  EXPECT_TRUE(std::isfinite(y));
}

long SimulationAllocations(double duration_s, IntegratorKind kind) {
  PlantParams p;
  p.friction.model = FrictionModel::kStickSlip;
  const SeatPlant plant(p);
  SineParams sp;
  sp.frequency_hz = 2.0;
  sp.displacement_amplitude_m = 0.01;
  sp.duration_s = duration_s;
  const SineExcitation exc(sp);
  DeformationFeedbackController ctrl(DeformationFeedbackParams{});
  SimulationOptions opt;
  opt.integrator = kind;
  AllocationCounter c;
  const SimulationResult r = Simulate(plant, exc, ctrl, opt);
  EXPECT_EQ(r.status, SimulationStatus::kOk);
  return c.count();
}

TEST(RtSafety, SimulatorLoopAllocatesNothingPerSample) {
  // Set-up allocates a fixed amount; the sample loop none: 10x the samples, same count.
  for (IntegratorKind kind : {IntegratorKind::kFixedStepRk4, IntegratorKind::kCvode}) {
    EXPECT_EQ(SimulationAllocations(1.0, kind), SimulationAllocations(10.0, kind))
        << "integrator " << static_cast<int>(kind);
  }
}

}  // namespace
}  // namespace activeseat
