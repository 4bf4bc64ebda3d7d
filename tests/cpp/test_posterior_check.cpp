// Tests of the a posteriori checks (cpp/synthesis/posterior_check.*) against analytic references:
// Lambert-W roots of ẋ = −b x(t − τ) and its stability boundary bτ = π/2, closed-form H∞ norms
// of first- and second-order systems, Lyapunov gramians (energy-to-peak of delay-free systems),
// and Parseval's integral of |G(jω)|² for a loop with delay. The seat problem is cross-checked
// against the independent Python reference in tests/python/test_posterior_check.py.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <vector>

#include "common/config_error.hpp"
#include "plant/plant_params.hpp"
#include "synthesis/augmented_system.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/posterior_check.hpp"

namespace activeseat {
namespace {

using cd = std::complex<double>;

// Principal branch W0(z) of the Lambert W function by Halley's iteration (test-local reference,
// independent of the spectral method). Initial guess: branch-point series near −1/e, else the
// asymptotic log z − log log z.
cd LambertW0(cd z) {
  const double e = std::exp(1.0);
  cd w;
  if (std::abs(z + 1.0 / e) < 0.5) {
    const cd p = std::sqrt(2.0 * (e * z + 1.0));
    w = -1.0 + p - p * p / 3.0 + (11.0 / 72.0) * p * p * p;
  } else {
    const cd l = std::log(z);
    w = l - std::log(l);
  }
  for (int i = 0; i < 100; ++i) {
    const cd ew = std::exp(w);
    const cd f = w * ew - z;
    const cd dw = f / (ew * (w + 1.0) - (w + 2.0) * f / (2.0 * w + 2.0));
    w -= dw;
    if (std::abs(dw) < 1e-15 * (1.0 + std::abs(w))) break;
  }
  return w;
}

Eigen::MatrixXd Scalar(double v) { return Eigen::MatrixXd::Constant(1, 1, v); }

TEST(PosteriorRoots, ScalarDelayEquationMatchesLambertW) {
  // ẋ = −b x(t − τ): λ = W_k(−bτ)/τ, the rightmost on the principal branch; stable iff bτ < π/2.
  const double b = 1.0;
  for (double tau : {0.3, 1.0, 1.5, 1.6, 3.0}) {
    const cd exact = LambertW0(cd(-b * tau, 0.0)) / tau;
    ASSERT_LT(std::abs(exact * tau * std::exp(exact * tau) + b * tau), 1e-12);  // W is right
    const RightmostRoot r = DelayRightmostRoot(Scalar(0.0), Scalar(-b), tau);
    EXPECT_TRUE(r.converged) << tau;
    EXPECT_TRUE(r.newton_refined) << tau;
    EXPECT_NEAR(r.real, exact.real(), 1e-10) << tau;
    EXPECT_NEAR(r.root.imag(), std::abs(exact.imag()), 1e-9) << tau;
    EXPECT_EQ(r.real < 0.0, b * tau < M_PI / 2) << tau;
  }
}

TEST(PosteriorRoots, SpectralEstimateWithoutNewtonIsAccurate) {
  SpectralOptions o;
  o.newton_refine = false;
  const double tau = 1.0;
  const cd exact = LambertW0(cd(-2.0 * tau, 0.0)) / tau;
  const RightmostRoot r = DelayRightmostRoot(Scalar(0.0), Scalar(-2.0), tau, o);
  EXPECT_FALSE(r.newton_refined);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.discrepancy, 1e-6);
  EXPECT_NEAR(r.real, exact.real(), 1e-6);
}

TEST(PosteriorRoots, StabilityBoundaryOfScalarDelayEquation) {
  // At bτ = π/2 the rightmost pair is exactly ±jπ/(2τ).
  const double tau = 0.01, b = M_PI / 2 / tau;
  const RightmostRoot r = DelayRightmostRoot(Scalar(0.0), Scalar(-b), tau);
  EXPECT_NEAR(r.real, 0.0, 1e-9 * b);
  EXPECT_NEAR(r.root.imag(), M_PI / (2 * tau), 1e-9 * b);
  EXPECT_LT(DelayRightmostRoot(Scalar(0.0), Scalar(-0.99 * b), tau).real, 0.0);
  EXPECT_GT(DelayRightmostRoot(Scalar(0.0), Scalar(-1.01 * b), tau).real, 0.0);
}

TEST(PosteriorRoots, MixedScalarEquationMatchesLambertW) {
  // ẋ = a x + b x(t − τ): (s − a) e^{(s−a)τ} = bτ e^{−aτ} ⇒ s = a + W0(bτ e^{−aτ})/τ.
  const double a = -3.0, b = -4.0, tau = 0.7;
  const cd exact = a + LambertW0(cd(b * tau * std::exp(-a * tau), 0.0)) / tau;
  const RightmostRoot r = DelayRightmostRoot(Scalar(a), Scalar(b), tau);
  EXPECT_NEAR(r.real, exact.real(), 1e-10);
  EXPECT_NEAR(r.root.imag(), std::abs(exact.imag()), 1e-9);
}

TEST(PosteriorRoots, ZeroDelayIsTheEigenvalueOfTheSum) {
  Eigen::MatrixXd A0(2, 2), A1(2, 2);
  A0 << 0, 1, -4, -0.4;
  A1 << 0, 0, 1, 0;  // A0 + A1: ω0² = 3, 2ζω0 = 0.4 → λ = −0.2 ± j√(3 − 0.04)
  const RightmostRoot r = DelayRightmostRoot(A0, A1, 0.0);
  EXPECT_NEAR(r.real, -0.2, 1e-12);
  EXPECT_NEAR(r.root.imag(), std::sqrt(3.0 - 0.04), 1e-12);
  EXPECT_TRUE(r.converged);
}

TEST(PosteriorHinf, FirstOrderWithOutputDelayEqualsDelayFreeNorm) {
  // ẋ = −a x + w, z = c x(t − τ): |G(jω)| = c/|jω + a| (|e^{−jωτ}| = 1), peak c/a at ω → 0.
  const double a = 2.0, c = 3.0;
  DelaySystem s;
  s.A0 = Scalar(-a);
  s.A1 = Scalar(0.0);
  s.E = Scalar(1.0);
  s.C0 = Scalar(0.0);
  s.C1 = Scalar(c);
  FrequencySweepOptions o;
  o.omega_min_rad_per_s = 1e-6;
  for (double tau : {0.0, 0.01, 0.5}) {
    const HinfPeak p = DelayHinfNorm(s, tau, o);
    EXPECT_NEAR(p.norm, c / a, 1e-10 * c / a) << tau;
    EXPECT_LT(p.omega_rad_per_s, 1e-5);
  }
}

TEST(PosteriorHinf, SecondOrderResonancePeakMatchesClosedForm) {
  // ẍ + 2ζω0 ẋ + ω0² x = w, z = x: peak 1/(2ζ√(1−ζ²) ω0²) at ω0√(1 − 2ζ²).
  const double w0 = 10.0, zeta = 0.05;
  DelaySystem s;
  s.A0.resize(2, 2);
  s.A0 << 0, 1, -w0 * w0, -2 * zeta * w0;
  s.A1 = Eigen::MatrixXd::Zero(2, 2);
  s.E = Eigen::Vector2d(0, 1);
  s.C0 = Eigen::RowVector2d(1, 0);
  const HinfPeak p = DelayHinfNorm(s, 0.0);
  const double peak = 1.0 / (2 * zeta * std::sqrt(1 - zeta * zeta) * w0 * w0);
  EXPECT_NEAR(p.norm, peak, 1e-10 * peak);
  EXPECT_NEAR(p.omega_rad_per_s, w0 * std::sqrt(1 - 2 * zeta * zeta), 1e-4);
  // The same loop closed through a delayed feedback path with the stiffness in A1: at τ = 0
  // identical; the sweep value is the sup of σ_max on a dense independent grid at τ > 0.
  DelaySystem d = s;
  d.A0 << 0, 1, 0, -2 * zeta * w0;
  d.A1 << 0, 0, -w0 * w0, 0;
  EXPECT_NEAR(DelayHinfNorm(d, 0.0).norm, peak, 1e-10 * peak);
  const double tau = 0.002;
  ASSERT_LT(DelayRightmostRoot(d.A0, d.A1, tau).real, 0.0);
  double dense = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const double w = 5.0 + 10.0 * i / 200000.0;
    const cd g = 1.0 / (cd(-w * w, 2 * zeta * w0 * w) + w0 * w0 * std::exp(cd(0, -w * tau)));
    dense = std::max(dense, std::abs(g));
  }
  const HinfPeak pd = DelayHinfNorm(d, tau);
  EXPECT_GE(pd.norm, dense * (1 - 1e-12));
  EXPECT_NEAR(pd.norm, dense, 1e-7 * dense);
}

TEST(PosteriorPeak, FirstOrderEnergyToPeakMatchesGramian) {
  // ẋ = −a x + b w, y = x: ∫h² = b²/(2a), worst-case peak sqrt(E b²/(2a)).
  const double a = 3.0, b = 2.0, energy = 0.05;
  DelaySystem s;
  s.A0 = Scalar(-a);
  s.A1 = Scalar(0.0);
  s.E = Scalar(b);
  s.C0 = Scalar(1.0);
  const EnergyToPeakResult r = DelayEnergyToPeak(s, 0.0, energy, a);
  const double exact = std::sqrt(energy * b * b / (2 * a));
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.peak(0), exact, 1e-8 * exact);
  EXPECT_NEAR(r.simulated_peak(0), exact, 1e-6 * exact);
  EXPECT_LE(r.simulated_peak(0), exact * (1 + 1e-9));
  // An output delay shifts h in time and leaves the energy unchanged (ring buffer path).
  DelaySystem d = s;
  d.C0 = Scalar(0.0);
  d.C1 = Scalar(1.0);
  const EnergyToPeakResult rd = DelayEnergyToPeak(d, 0.05, energy, a);
  EXPECT_TRUE(rd.converged);
  EXPECT_NEAR(rd.peak(0), exact, 1e-8 * exact);
  EXPECT_NEAR(rd.simulated_peak(0), exact, 1e-6 * exact);
}

TEST(PosteriorPeak, SecondOrderEnergyToPeakMatchesGramian) {
  // ẍ + 2ζω0 ẋ + ω0² x = w: P11 = 1/(4ζω0³), P22 = 1/(4ζω0) (controllability gramian).
  const double w0 = 8.0, zeta = 0.2, energy = 2.0;
  DelaySystem s;
  s.A0.resize(2, 2);
  s.A0 << 0, 1, -w0 * w0, -2 * zeta * w0;
  s.A1 = Eigen::MatrixXd::Zero(2, 2);
  s.E = Eigen::Vector2d(0, 1);
  s.C0 = Eigen::Matrix2d::Identity();
  const EnergyToPeakResult r = DelayEnergyToPeak(s, 0.0, energy, zeta * w0);
  ASSERT_TRUE(r.converged);
  const double p11 = std::sqrt(energy / (4 * zeta * w0 * w0 * w0));
  const double p22 = std::sqrt(energy / (4 * zeta * w0));
  EXPECT_NEAR(r.peak(0), p11, 1e-8 * p11);
  EXPECT_NEAR(r.peak(1), p22, 1e-8 * p22);
  EXPECT_NEAR(r.simulated_peak(0), p11, 1e-6 * p11);
  EXPECT_NEAR(r.simulated_peak(1), p22, 1e-6 * p22);
}

TEST(PosteriorPeak, DelayedLoopEnergyMatchesParsevalIntegral) {
  // ẋ = −b x(t − τ) + w, y = x: ∫h² = (1/π)∫₀^∞ dω / |jω + b e^{−jωτ}|² (Parseval), evaluated by
  // Simpson's rule to Ω with the tail ∫_Ω^∞ dω/ω² = 1/Ω.
  const double b = 1.0, tau = 0.5;
  const double Omega = 2e4;
  const long n = 2000000;  // even
  auto f = [&](double w) { return 1.0 / std::norm(cd(0, w) + b * std::exp(cd(0, -w * tau))); };
  double sum = f(0) + f(Omega);
  for (long i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(Omega * i / n);
  const double integral = sum * (Omega / n) / 3.0 + 1.0 / Omega;
  const double energy_l2 = integral / M_PI;
  DelaySystem s;
  s.A0 = Scalar(0.0);
  s.A1 = Scalar(-b);
  s.E = Scalar(1.0);
  s.C0 = Scalar(1.0);
  const RightmostRoot root = DelayRightmostRoot(s.A0, s.A1, tau);
  ASSERT_LT(root.real, 0.0);
  const EnergyToPeakResult r = DelayEnergyToPeak(s, tau, 1.0, -root.real);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.peak(0) * r.peak(0), energy_l2, 1e-7 * energy_l2);
  EXPECT_NEAR(r.simulated_peak(0), r.peak(0), 1e-6 * r.peak(0));
}

TEST(PosteriorPeak, RejectsFeedThroughAndBadInput) {
  DelaySystem s;
  s.A0 = Scalar(-1.0);
  s.A1 = Scalar(0.0);
  s.E = Scalar(1.0);
  s.C0 = Scalar(1.0);
  s.F = Scalar(1.0);
  try {
    DelayEnergyToPeak(s, 0.0, 1.0, 1.0);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "F");
  }
  s.F.resize(0, 0);
  EXPECT_THROW(DelayEnergyToPeak(s, -1.0, 1.0, 1.0), ConfigError);
  EXPECT_THROW(DelayEnergyToPeak(s, 0.0, 0.0, 1.0), ConfigError);
  s.A1 = Eigen::MatrixXd::Zero(2, 2);
  try {
    DelayRightmostRoot(s.A0, s.A1, 0.1);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "A1");
  }
}

// ---- the seat -----------------------------------------------------------------------------------

// A gain of the nominal Theorem-2 design (u = K x, physical units), as in the brief.
const Eigen::RowVector4d kNominalGain(52.07, -23.94, -0.8065, 0.0047);

// Energy-to-peak by the Lyapunov gramian: A P + P Aᵀ + E Eᵀ = 0 (Kronecker solve), peak_i =
// sqrt(w_max · c_i P c_iᵀ).
Eigen::Vector2d GramianPeaks(const Eigen::Matrix4d& A, const Eigen::Matrix<double, 4, 2>& E,
                             const Eigen::Matrix<double, 2, 4>& C, double w_max) {
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  Eigen::MatrixXd L(16, 16);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      L.block(4 * i, 4 * j, 4, 4) = A(i, j) * I + (i == j ? A : Eigen::Matrix4d::Zero());
  // vec(AP + PAᵀ) = (I⊗A + A⊗I) vec P; the block (i, j) above is A(i, j) I + δ_ij A.
  const Eigen::Matrix4d Q = E * E.transpose();
  const Eigen::VectorXd p = L.fullPivLu().solve(-Eigen::Map<const Eigen::VectorXd>(Q.data(), 16));
  const Eigen::Matrix4d P = Eigen::Map<const Eigen::Matrix4d>(p.data());
  Eigen::Vector2d out;
  for (int i = 0; i < 2; ++i) out(i) = std::sqrt(w_max * (C.row(i) * P * C.row(i).transpose())(0));
  return out;
}

TEST(PosteriorCheck, DelayFreeSeatPeaksMatchGramianAtEveryVertex) {
  DesignSpec spec;  // full §3.5 box, 32 vertices
  PosteriorCheckOptions o;
  o.peak_at_zero_delay = true;
  o.tau_grid_points = 3;
  const PosteriorCheckResult r = CheckPosterior(kNominalGain, spec, o);
  const auto vertices = EnumerateVertices(spec);
  ASSERT_EQ(r.vertices.size(), vertices.size());
  ASSERT_EQ(vertices.size(), 32u);
  for (size_t i = 0; i < vertices.size(); ++i) {
    const PosteriorVertexResult& v = r.vertices[i];
    if (!v.stable) continue;
    ASSERT_EQ(v.peaks.size(), 2u);
    const PosteriorPeak& p0 = v.peaks[1];
    ASSERT_EQ(p0.tau_s, 0.0);
    const AugmentedSystem& s = vertices[i].system;  // physical: w = W w̃ enters as E W
    const Eigen::Matrix4d Acl = s.A + s.B * kNominalGain;
    Eigen::Matrix<double, 2, 4> C;
    C.row(0) = kNominalGain;
    C.row(1) = s.C_x;
    const Eigen::Vector2d g = GramianPeaks(Acl, s.E * DisturbanceScaling(spec), C, spec.w_max);
    EXPECT_NEAR(p0.u_peak_V, g(0), 1e-6 * g(0)) << i;
    EXPECT_NEAR(p0.x_peak_m, g(1), 1e-6 * g(1)) << i;
    EXPECT_NEAR(p0.u_peak_simulated_V, g(0), 1e-5 * g(0)) << i;
    EXPECT_NEAR(p0.x_peak_simulated_m, g(1), 1e-5 * g(1)) << i;
    EXPECT_TRUE(p0.converged) << i;
  }
}

TEST(PosteriorCheck, SeatRootsAgreeWithNewtonOnTheQuasiPolynomialAndTauGrid) {
  DesignSpec spec;
  PosteriorCheckOptions o;
  o.hinf_on_tau_grid = false;  // H∞ at τ̄ only
  const PosteriorCheckResult r = CheckPosterior(kNominalGain, spec, o);
  ASSERT_EQ(r.tau_grid_s.size(), 11u);
  EXPECT_DOUBLE_EQ(r.tau_grid_s.front(), 0.0);
  EXPECT_DOUBLE_EQ(r.tau_grid_s.back(), spec.tau_bar_s);
  const auto vertices = EnumerateVertices(spec);
  for (size_t i = 0; i < vertices.size(); ++i) {
    const auto& v = r.vertices[i];
    EXPECT_EQ(v.point.rho, vertices[i].point.rho);
    EXPECT_EQ(v.m_d_kg, vertices[i].m_d_kg);
    ASSERT_EQ(v.roots.size(), 11u);
    const AugmentedSystem& s = vertices[i].system;  // physical, unscaled
    for (size_t k = 0; k < v.roots.size(); ++k) {
      const RightmostRoot& root = v.roots[k];
      EXPECT_TRUE(root.converged);
      // The root is a root of the physical quasi-polynomial det(sI − A − BK e^{−sτ}).
      const double tau = r.tau_grid_s[k];
      Eigen::Matrix4cd M =
          -s.A.cast<cd>() - std::exp(-root.root * tau) * (s.B * kNominalGain).cast<cd>();
      M.diagonal().array() += root.root;
      const double smin = Eigen::JacobiSVD<Eigen::Matrix4cd>(M).singularValues()(3);
      EXPECT_LT(smin, 1e-8 * (1.0 + std::abs(root.root))) << i << " " << k;
    }
    EXPECT_EQ(v.stable, v.max_real < 0.0);
    if (v.stable) {
      EXPECT_TRUE(std::isfinite(v.hinf));
      EXPECT_DOUBLE_EQ(v.hinf_tau_s, spec.tau_bar_s);
      // DC lower bound: G1(0) = k1/k2 = 1 and a/ẍ_b → 1 at DC for any stabilising K, so the
      // w̃ → z norm is at least 1 (W_11 = 1 m/s²).
      EXPECT_GT(v.hinf, 1.0 - 1e-6);
      for (const auto& p : v.peaks) {
        EXPECT_NEAR(p.u_peak_simulated_V, p.u_peak_V, 1e-5 * p.u_peak_V);
        EXPECT_NEAR(p.x_peak_simulated_m, p.x_peak_m, 1e-5 * p.x_peak_m);
      }
    }
  }
  EXPECT_NE(r.status, PosteriorStatus::kNotRun);
  EXPECT_FALSE(r.message.empty());
  std::printf("%s\n", r.message.c_str());
}

TEST(PosteriorCheck, DestabilisingGainsFail) {
  DesignSpec spec;
  // Strong positive velocity feedback: k_u K2 = 40·50 N·s/m > c_s (negative damping).
  // Large negative stiffness: u = K1 x with k_u K1 ≈ 2e4 N/m > k_s (static divergence).
  for (const Eigen::RowVector4d K :
       {Eigen::RowVector4d(0, 50, 0, 0), Eigen::RowVector4d(500, 0, 0, 0)}) {
    PosteriorCheckOptions o;
    o.gamma = 10.0;
    const PosteriorCheckResult r = CheckPosterior(K, spec, o);
    EXPECT_EQ(r.status, PosteriorStatus::kFailed);
    EXPECT_FALSE(r.all_stable);
    EXPECT_FALSE(r.hinf_within_gamma);
    EXPECT_FALSE(r.within_limits);
    EXPECT_GT(r.max_real, 0.0);
    for (const auto& v : r.vertices) {
      EXPECT_FALSE(v.stable);
      EXPECT_TRUE(std::isinf(v.hinf));
      EXPECT_TRUE(std::isinf(v.u_peak_V));
    }
    EXPECT_NE(r.message.find("unstable"), std::string::npos) << r.message;
  }
  // Static divergence is a real positive root: the closed-loop stiffness is k_s − k_u K1 < 0 and
  // (with K3 = K4 = 0) the filter states do not feed back, so at τ = 0
  // m s² + c s + (k_s − k_u K1) = 0 → s = (−c + sqrt(c² − 4 m (k_s − k_u K1)))/(2m).
  const auto v0 = EnumerateVertices(spec)[0];
  const PosteriorCheckResult r = CheckPosterior(Eigen::RowVector4d(500, 0, 0, 0), spec);
  EXPECT_NEAR(r.vertices[0].roots[0].root.imag(), 0.0, 1e-9);
  const double m = v0.point.m_kg, c = v0.point.c_s_N_s_per_m;
  const double k = v0.point.k_s_N_per_m - v0.point.k_u_N_per_V * 500.0;
  EXPECT_NEAR(r.vertices[0].roots[0].real, (-c + std::sqrt(c * c - 4 * m * k)) / (2 * m), 1e-9);
}

TEST(PosteriorCheck, GammaAndCoverage) {
  DesignSpec spec;
  PosteriorCheckOptions o;
  o.tau_grid_points = 2;
  o.peak.simulate_worst_case = false;
  const PosteriorCheckResult base = CheckPosterior(kNominalGain, spec, o);
  ASSERT_TRUE(base.all_stable) << base.message;
  EXPECT_FALSE(base.hinf_within_gamma);  // no γ given
  EXPECT_EQ(base.covered_count, 32);
  // γ just above / below the largest norm.
  o.gamma = base.max_hinf * (1 + 1e-9);
  EXPECT_TRUE(CheckPosterior(kNominalGain, spec, o).hinf_within_gamma);
  o.gamma = base.max_hinf * (1 - 1e-6);
  const PosteriorCheckResult below = CheckPosterior(kNominalGain, spec, o);
  EXPECT_FALSE(below.hinf_within_gamma);
  EXPECT_EQ(below.status, PosteriorStatus::kFailed);
  // Only the ρ = ρ_max half of the box covered (certified_spec with ρ ∈ [1, 1]): the max over
  // covered vertices is the max over the second half (ρ varies slowest).
  DesignSpec cert = spec;
  cert.a_rho = 1.0;
  o.certified_spec = cert;
  o.gamma = 100.0;
  const PosteriorCheckResult half = CheckPosterior(kNominalGain, spec, o);
  EXPECT_EQ(half.covered_count, 16);
  double expected = 0.0;
  for (int i = 0; i < 32; ++i) {
    EXPECT_EQ(half.vertices[i].covered, i >= 16);
    if (i >= 16) expected = std::max(expected, base.vertices[i].hinf);
  }
  EXPECT_DOUBLE_EQ(half.max_hinf_covered, expected);
  // Explicit flags take precedence.
  o.covered.assign(32, false);
  o.covered[3] = true;
  const PosteriorCheckResult one = CheckPosterior(kNominalGain, spec, o);
  EXPECT_EQ(one.covered_count, 1);
  EXPECT_DOUBLE_EQ(one.max_hinf_covered, base.vertices[3].hinf);
}

TEST(PosteriorCheck, HinfOnTauGridTakesTheWorstDelay) {
  DesignSpec spec = NominalDesignSpec(PlantParams{});
  PosteriorCheckOptions o;
  o.hinf_on_tau_grid = true;
  o.tau_grid_points = 5;
  const PosteriorCheckResult r = CheckPosterior(kNominalGain, spec, o);
  for (const auto& v : r.vertices) {
    ASSERT_TRUE(v.stable);
    double mx = 0.0;
    double tau_mx = 0.0;
    for (size_t k = 0; k < v.hinf_per_tau.size(); ++k) {
      ASSERT_TRUE(std::isfinite(v.hinf_per_tau[k]));
      if (v.hinf_per_tau[k] > mx) {
        mx = v.hinf_per_tau[k];
        tau_mx = r.tau_grid_s[k];
      }
    }
    EXPECT_DOUBLE_EQ(v.hinf, mx);
    EXPECT_DOUBLE_EQ(v.hinf_tau_s, tau_mx);
    // Each entry is the sweep of the physical loop with E W at that τ.
  }
}

TEST(PosteriorCheck, DelayFreeSpecUsesOneDelayAndTheClosedLoopEigenvalues) {
  DesignSpec spec = NominalDesignSpec(PlantParams{});
  spec.tau_bar_s = 0.0;
  const PosteriorCheckResult r = CheckPosterior(kNominalGain, spec);
  ASSERT_EQ(r.tau_grid_s, std::vector<double>{0.0});
  const auto vertices = EnumerateVertices(spec);
  for (size_t i = 0; i < vertices.size(); ++i) {
    const auto& v = r.vertices[i];
    ASSERT_EQ(v.roots.size(), 1u);
    ASSERT_EQ(v.peaks.size(), 1u);
    const Eigen::Matrix4d Acl = vertices[i].system.A + vertices[i].system.B * kNominalGain;
    const double re = Eigen::EigenSolver<Eigen::Matrix4d>(Acl).eigenvalues().real().maxCoeff();
    EXPECT_NEAR(v.roots[0].real, re, 1e-9 * std::max(1.0, std::abs(re)));
  }
}

TEST(PosteriorCheck, UnconvergedPeaksGiveNotConvergedStatus) {
  DesignSpec spec = NominalDesignSpec(PlantParams{});
  PosteriorCheckOptions o;
  o.tau_grid_points = 2;
  o.peak.tolerance = 1e-300;  // unattainable: h vs h/2 never agree to this
  o.peak.max_refinements = 0;
  const PosteriorCheckResult r = CheckPosterior(kNominalGain, spec, o);
  ASSERT_TRUE(r.all_stable);
  ASSERT_TRUE(r.within_limits);
  EXPECT_FALSE(r.all_converged);
  EXPECT_EQ(r.status, PosteriorStatus::kNotConverged);
  EXPECT_NE(r.message.find("not converged"), std::string::npos) << r.message;
}

TEST(PosteriorCheck, ValidationNamesTheField) {
  DesignSpec spec;
  auto field_of = [&](const Eigen::RowVector4d& K, const PosteriorCheckOptions& o) {
    try {
      CheckPosterior(K, spec, o);
    } catch (const ConfigError& e) {
      return e.field();
    }
    return std::string("none");
  };
  PosteriorCheckOptions o;
  EXPECT_EQ(field_of(Eigen::RowVector4d(1, std::nan(""), 0, 0), o), "K[1]");
  o.tau_grid_points = 1;
  EXPECT_EQ(field_of(kNominalGain, o), "options.tau_grid_points");
  o = {};
  o.covered = {true, false};
  EXPECT_EQ(field_of(kNominalGain, o), "options.covered");
  o = {};
  o.gamma = -1.0;
  EXPECT_EQ(field_of(kNominalGain, o), "options.gamma");
  o = {};
  o.spectral.n_max = 4;
  EXPECT_EQ(field_of(kNominalGain, o), "options.spectral.n_max");
  o = {};
  o.sweep.omega_max_rad_per_s = 1e-3;
  EXPECT_EQ(field_of(kNominalGain, o), "options.sweep.omega_max_rad_per_s");
  o = {};
  o.peak.max_step_s = 0.0;
  EXPECT_EQ(field_of(kNominalGain, o), "options.peak.max_step_s");
  spec.tau_bar_s = -1.0;
  EXPECT_EQ(field_of(kNominalGain, PosteriorCheckOptions{}), "tau_bar_s");
}

}  // namespace
}  // namespace activeseat
