// Tests of the Theorem 1 analysis (cpp/synthesis/theorem1.*, math.md §3.3). References: the exact
// H∞ norm by a frequency sweep (the bounded-real lemma is exact for one vertex without delay), the
// H∞ norm with the exact delay e^{−jωτ} (a lower bound of any certified γ), Theorem 2's own
// certificate (a Theorem 2 point maps to a Theorem 1 point at the same γ), and an unstable loop.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>

#include "common/config_error.hpp"
#include "plant/plant_params.hpp"
#include "synthesis/augmented_system.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/theorem1.hpp"
#include "synthesis/theorem2.hpp"

namespace activeseat {
namespace {

using cd = std::complex<double>;

// σ_max of the scaled closed loop w̃ → z at ω with a constant delay τ on the state feedback:
// (jωI − Ã − B̃K̃e^{−jωτ})⁻¹Ẽ, z = C̃x + D K̃ x e^{−jωτ}.
double Gain(const AugmentedSystem& s, const Eigen::RowVector4d& Ks, double w, double tau) {
  const cd d = std::exp(cd(0.0, -w * tau));
  const Eigen::Matrix4cd M =
      cd(0.0, w) * Eigen::Matrix4cd::Identity() - s.A.cast<cd>() - d * (s.B * Ks).cast<cd>();
  const Eigen::MatrixXcd X = M.partialPivLu().solve(s.E.cast<cd>());
  const Eigen::MatrixXcd Ccl = s.C.cast<cd>() + d * (s.D * Ks).cast<cd>();
  const Eigen::MatrixXcd T = Ccl * X + s.F.cast<cd>();
  return Eigen::JacobiSVD<Eigen::MatrixXcd>(T).singularValues()(0);
}

// sup_ω σ_max by a log sweep 1e-3..1e4 rad/s and golden-section refinement of the best point.
double HinfNorm(const AugmentedSystem& s, const Eigen::RowVector4d& Ks, double tau) {
  const int n = 4000;
  double best = 0.0, w_best = 1.0;
  for (int i = 0; i < n; ++i) {
    const double w = std::pow(10.0, -3.0 + 7.0 * i / (n - 1));
    const double g = Gain(s, Ks, w, tau);
    if (g > best) best = g, w_best = w;
  }
  double a = w_best / 1.01, b = w_best * 1.01;
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 80; ++it) {
    const double c = b - r * (b - a), d = a + r * (b - a);
    if (Gain(s, Ks, c, tau) > Gain(s, Ks, d, tau))
      b = d;
    else
      a = c;
  }
  return std::max(best, Gain(s, Ks, 0.5 * (a + b), tau));
}

DesignSpec OneVertexSpec() {
  DesignSpec spec = NominalDesignSpec(PlantParams{});
  spec.a_rho = 1.0;  // ρ ≡ 1: one vertex
  return spec;
}

// A stabilising gain of the nominal design (independent cvxpy reference, γ-optimal at ε = 1).
const Eigen::RowVector4d kReferenceGain(52.07, -23.94, -0.8065, 0.0047);

TEST(Theorem1, DelayFreeOneVertexGammaIsTheHinfNorm) {
  DesignSpec spec = OneVertexSpec();
  spec.tau_bar_s = 0.0;
  const std::vector<Vertex> v = EnumerateVertices(spec);
  ASSERT_EQ(v.size(), 1u);
  for (const Eigen::RowVector4d& K : {Eigen::RowVector4d::Zero().eval(), kReferenceGain}) {
    const double hinf = HinfNorm(v[0].scaled, ScaleGain(K, spec), 0.0);
    const CertificationResult r = CertifyGain(spec, K, /*with_constraints=*/false, 1e-4);
    ASSERT_TRUE(r.certified()) << r.message;
    EXPECT_NEAR(r.gamma, hinf, 2e-3 * hinf) << r.message;
    // Just below the norm nothing can be certified.
    EXPECT_FALSE(CheckTheorem1(spec, K, 0.99 * hinf, false).certified());
  }
}

TEST(Theorem1, CertifiedGammaBoundsTheExactDelayNormAtEveryVertex) {
  const DesignSpec spec = NominalDesignSpec(PlantParams{});  // ρ and τ̄ = 10 ms
  const CertificationResult r = CertifyGain(spec, kReferenceGain, true);
  ASSERT_TRUE(r.certified()) << r.message;
  EXPECT_EQ(r.vertex_count, 2);
  const Eigen::RowVector4d Ks = ScaleGain(kReferenceGain, spec);
  for (const Vertex& v : EnumerateVertices(spec)) {
    const double hinf = HinfNorm(v.scaled, Ks, spec.tau_bar_s);
    EXPECT_LE(hinf, r.gamma) << "rho = " << v.point.rho;
    EXPECT_GT(hinf, 0.3 * r.gamma) << "the certificate is implausibly loose";
  }
  // (16) read off the certificate: β K̃ P⁻¹ K̃ᵀ ≤ u_max², β C̃_x P⁻¹ C̃_xᵀ ≤ x_max².
  const double beta = r.gamma * r.gamma * spec.w_max;
  const Eigen::Matrix4d Pinv = r.P.inverse();
  EXPECT_LE(beta * (Ks * Pinv * Ks.transpose())(0, 0), UMax(spec) * UMax(spec));
  const Eigen::RowVector4d Cx = EnumerateVertices(spec).front().scaled.C_x;
  EXPECT_LE(beta * (Cx * Pinv * Cx.transpose())(0, 0), spec.x_max_m * spec.x_max_m);
}

TEST(Theorem1, Theorem2GainIsCertifiedAtItsOwnGamma) {
  DesignSpec spec = NominalDesignSpec(PlantParams{});
  spec.epsilon_grid = {1.0};
  const SynthesisResult syn = MinimizeGamma(PlantParams{}, spec, 1e-2);
  ASSERT_TRUE(syn.feasible()) << syn.message;
  // Theorem 2's bound −XZ̄⁻¹X ≤ ε²Z̄ − 2εX is conservative, so Theorem 1 must certify the same γ.
  const CertificationResult at = CheckTheorem1(spec, syn.K, syn.gamma);
  EXPECT_TRUE(at.certified()) << at.message;
  const CertificationResult best = CertifyGain(spec, syn.K);
  ASSERT_TRUE(best.certified()) << best.message;
  EXPECT_LE(best.gamma, syn.gamma * (1.0 + 1e-3));
}

TEST(Theorem1, DestabilisingGainIsNotCertifiedAndDoesNotThrow) {
  const DesignSpec spec = NominalDesignSpec(PlantParams{});
  // +60 V·s/m on the deformation rate is ≈ −2460 N·s/m of damping: the loop is unstable.
  const Eigen::RowVector4d K(0.0, 60.0, 0.0, 0.0);
  const Vertex v = EnumerateVertices(spec).back();
  const Eigen::Vector4cd eig = (v.system.A + v.system.B * K).eigenvalues();
  ASSERT_GT(eig.real().maxCoeff(), 0.0);
  CertificationResult r;
  ASSERT_NO_THROW(r = CertifyGain(spec, K, true));
  EXPECT_EQ(r.status, SynthesisStatus::kInfeasible) << r.message;
  EXPECT_FALSE(r.certified());
}

TEST(Theorem1, InvalidInputNamesTheField) {
  const DesignSpec spec = NominalDesignSpec(PlantParams{});
  Eigen::RowVector4d K = kReferenceGain;
  K(1) = std::nan("");
  try {
    CheckTheorem1(spec, K, 2.0);
    FAIL() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("K[1]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CheckTheorem1(spec, kReferenceGain, -1.0), ConfigError);
  DesignSpec bad = spec;
  bad.tau_bar_s = -0.01;
  EXPECT_THROW(CertifyGain(bad, kReferenceGain), ConfigError);
}

}  // namespace
}  // namespace activeseat
