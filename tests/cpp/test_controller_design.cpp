// Tests of the offline design procedure (cpp/synthesis/controller_design.*). The reference is the
// independent cvxpy/CLARABEL implementation of the same two passes in tests/python/lmi_reference.py
// (γ_min over ε, then the X-weighted target-gain pass at γ = 2·γ_min, ε = 1) on
// IsolationDesignSpec's weights. The live comparison (reference vs the shipped default gain and a
// live C++ design, full ε grid) is tests/python/test_reference_design.py; this C++ test cannot call
// cvxpy and keeps the reference's numbers as regression data. The isolating property itself is
// checked on the linear closed loop here.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <cstdio>

#include "plant/plant_params.hpp"
#include "synthesis/augmented_system.hpp"
#include "synthesis/controller_design.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/theorem2.hpp"

namespace activeseat {
namespace {

// Regression data, not golden values: the output of the cvxpy reference for this test's ε grid
// {0.3, 1, 3}, printed by `PYTHONPATH=tests/python .venv/bin/python
// tests/python/test_reference_design.py` (lmi_reference.design and theorem1_gamma_min, CLARABEL
// 0.11, cvxpy 1.9): γ_min = 1.00087 (ε = 0.3), K = [0.636619, 5.25934, −35.4493, −0.000219480],
// level 1 γ = 1.29158. Rerun it if the reference or the spec changes.
constexpr double kRefGammaMin = 1.00087;
const Eigen::RowVector4d kRefK(0.636619, 5.25934, -35.4493, -0.000219480);
constexpr double kRefLevel1Gamma = 1.29158;

const ControllerDesign& Design() {
  static const ControllerDesign d = [] {
    const PlantParams plant;
    DesignSpec spec = IsolationDesignSpec(plant);
    spec.epsilon_grid = {0.3, 1.0, 3.0};
    DesignOptions opt;
    opt.certify_full_box = false;
    return DesignController(plant, spec, opt);
  }();
  return d;
}

// |T(jω)| = |absolute acceleration / base acceleration| of the 1-DOF linear loop with the
// design's gain, ρ frozen, no delay (the state-space matrices of eq. 10 give a = ẍ + ẍ_b).
double Transmissibility(const DesignSpec& spec, const Eigen::RowVector4d& K, double f_hz,
                        double rho) {
  ParameterPoint p;
  p.rho = rho;
  p.m_kg = spec.m_s_kg + spec.m_d_kg.min;
  p.k_s_N_per_m = spec.k_s_N_per_m.min;
  p.c_s_N_s_per_m = spec.c_s_N_s_per_m.min;
  p.k_u_N_per_V = 0.5 * (spec.k_u_N_per_V.min + spec.k_u_N_per_V.max);
  const AugmentedSystem s = MakeAugmentedSystem(spec, p);
  using cd = std::complex<double>;
  const double w = 2.0 * M_PI * f_hz;
  const Eigen::Matrix4d Acl = s.A + s.B * K;
  const Eigen::Vector4cd x = (cd(0.0, w) * Eigen::Matrix4cd::Identity() - Acl.cast<cd>())
                                 .partialPivLu()
                                 .solve(s.E.col(0).cast<cd>());         // per unit ẍ_b
  const cd xddot_rel = (Acl.row(1).cast<cd>() * x)(0) + cd(s.E(1, 0));  // ẍ, row 2 of the loop
  return std::abs(xddot_rel + 1.0);                                     // absolute = ẍ + ẍ_b
}

TEST(ControllerDesign, IsolationDesignMatchesTheCvxpyReference) {
  const ControllerDesign& d = Design();
  ASSERT_TRUE(d.ok()) << d.message;
  std::printf("%s\nK = [%g, %g, %g, %g], %.2f s\n", d.message.c_str(), d.K(0), d.K(1), d.K(2),
              d.K(3), d.total_time_s);
  // 1 %: issue 19's standard for agreement with the reference (see test_reference_design.py).
  EXPECT_NEAR(d.gamma_min.gamma, kRefGammaMin, 0.01 * kRefGammaMin);
  // Gains: entries 1–3 relative to themselves; K_4 acts on x4, the low-passed relative
  // displacement, i.e. on the same signal as K_1, and is compared on the scale of |K_1|.
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(d.K(i), kRefK(i), 0.01 * std::abs(kRefK(i))) << "K[" << i << "]";
  EXPECT_NEAR(d.K(3), kRefK(3), 0.01 * std::abs(kRefK(0))) << "K[3]";
  ASSERT_TRUE(d.certification.level1.certified()) << d.certification.level1.message;
  EXPECT_NEAR(d.certification.level1.gamma, kRefLevel1Gamma, 0.01 * kRefLevel1Gamma);
  EXPECT_EQ(d.certification.highest(), 1);
}

TEST(ControllerDesign, IsolationGainIsolatesAboveResonanceUnlikeTheGammaOptimalGain) {
  const ControllerDesign& d = Design();
  ASSERT_TRUE(d.ok()) << d.message;
  // The 600 N·s/m damper on the same 80 kg, 4500 N/m seat: T = |k + jωc| / |k − mω² + jωc|.
  auto damper = [](double f) {
    const double w = 2 * M_PI * f, m = 80.0, k = 4500.0, c = 600.0;
    return std::hypot(k, w * c) / std::hypot(k - m * w * w, w * c);
  };
  for (double f : {2.5, 2.75, 3.0}) {
    const double t_iso = Transmissibility(d.spec, d.K, f, 1.0);
    const double t_gam = Transmissibility(d.spec, d.gamma_min.K, f, 1.0);
    EXPECT_LT(t_iso, 0.5 * damper(f)) << f << " Hz";
    EXPECT_GT(t_gam, damper(f)) << f << " Hz: the gamma-optimal gain was expected not to isolate";
  }
}

}  // namespace
}  // namespace activeseat
