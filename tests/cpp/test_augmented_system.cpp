// Design spec and augmented system (math.md §2.3–2.6, §3.5) against independent references: the
// §2.6 test vector, the §5 verified values, the filter transfer functions (7)–(8) evaluated in the
// frequency domain, and the scaling's invariance of the closed-loop spectrum.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <random>
#include <set>
#include <string>
#include <tuple>

#include "common/config_error.hpp"
#include "plant/plant_params.hpp"
#include "synthesis/augmented_system.hpp"
#include "synthesis/design_spec.hpp"

namespace activeseat {
namespace {

// Expects `fn` to throw ConfigError whose field() is `field`.
void ExpectConfigError(const std::function<void()>& fn, const std::string& field) {
  try {
    fn();
    ADD_FAILURE() << "no ConfigError for " << field;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

DesignSpec Nominal() { return NominalDesignSpec(PlantParams{}); }

TEST(DesignSpec, DefaultsAreMathMdSection5) {
  const DesignSpec s;
  EXPECT_NO_THROW(Validate(s));
  EXPECT_NEAR(s.omega_c_rad_per_s, 50.27, 0.005);  // 2π·8
  EXPECT_EQ(s.tau_bar_s, 0.010);
  EXPECT_EQ(s.w_max, 0.05);
  // math.md §5 [V]: k_u(h0 ∓ x_max) = 39.52 / 43.18 N/V, u_max = F_max/k̄_u = 9.26 V.
  EXPECT_NEAR(s.k_u_N_per_V.min, 39.52, 0.005);
  EXPECT_NEAR(s.k_u_N_per_V.max, 43.18, 0.005);
  EXPECT_EQ(s.k_u_envelope_N_per_V, s.k_u_N_per_V.max);
  EXPECT_NEAR(UMax(s), 9.26, 0.005);
  // ε grid logspace(−2, 2, 9) (math.md §3.5).
  ASSERT_EQ(s.epsilon_grid.size(), 9u);
  for (size_t i = 0; i < 9; ++i)
    EXPECT_NEAR(s.epsilon_grid[i], std::pow(10.0, -2.0 + 0.5 * i), 1e-12 * s.epsilon_grid[i]);
  EXPECT_EQ(OutputCount(s), 2);
  // The default spec is the one derived from the default plant.
  const DesignSpec p = DesignSpecFromPlant(PlantParams{});
  EXPECT_EQ(p.k_u_N_per_V.min, s.k_u_N_per_V.min);
  EXPECT_EQ(p.k_u_N_per_V.max, s.k_u_N_per_V.max);
  EXPECT_EQ(p.x_max_m, s.x_max_m);
  EXPECT_EQ(p.F_max_N, s.F_max_N);
  EXPECT_EQ(p.m_s_kg, s.m_s_kg);
}

TEST(DesignSpec, FromPlantFollowsPlantAndNominalCollapsesTheBox) {
  PlantParams plant;
  plant.actuator.tau_bar_s = 0.02;
  plant.end_stop.x_max_m = 0.03;
  plant.actuator.F_max_N = 300.0;
  const DesignSpec s = DesignSpecFromPlant(plant);
  EXPECT_EQ(s.tau_bar_s, 0.02);
  EXPECT_EQ(s.x_max_m, 0.03);
  EXPECT_EQ(s.F_max_N, 300.0);
  // k_u(h) = 2·i·k_T/√(L² − h²) at h0 ∓ x_max (eq. 39), written out independently.
  const auto ku = [](double h) { return 2.0 * 20.0 * 0.38 / std::sqrt(0.16 - h * h); };
  EXPECT_NEAR(s.k_u_N_per_V.min, ku(0.12), 1e-12);
  EXPECT_NEAR(s.k_u_N_per_V.max, ku(0.18), 1e-12);
  EXPECT_NEAR(UMax(s), 300.0 / ku(0.18), 1e-12);

  const DesignSpec n = NominalDesignSpec(PlantParams{});
  EXPECT_TRUE(n.m_d_kg.IsDegenerate());
  EXPECT_EQ(n.m_d_kg.min, 65.0);
  EXPECT_EQ(n.k_s_N_per_m.min, 4500.0);
  EXPECT_EQ(n.c_s_N_s_per_m.min, 426.0);
  EXPECT_NEAR(n.k_u_N_per_V.min, 40.99, 0.005);  // math.md §5 [V] k_u(h0)
  EXPECT_TRUE(n.k_u_N_per_V.IsDegenerate());
  EXPECT_NEAR(UMax(n), 9.26, 0.005);  // the envelope stays k_u(h0 + x_max)
}

TEST(DesignSpec, InvalidSpecsNameTheField) {
  const auto bad = [](const std::function<void(DesignSpec&)>& edit, const std::string& field) {
    DesignSpec s;
    edit(s);
    ExpectConfigError([&] { Validate(s); }, field);
    // Every entry point validates.
    ExpectConfigError([&] { EnumerateVertices(s); }, field);
    ExpectConfigError([&] { MakeAugmentedSystem(s, ParameterPoint{}); }, field);
  };
  bad([](DesignSpec& s) { s.a_rho = 0.0; }, "a_rho");  // ρ_min = 0
  bad([](DesignSpec& s) { s.a_rho = -0.1; }, "a_rho");
  bad([](DesignSpec& s) { s.a_rho = 1.5; }, "a_rho");
  bad([](DesignSpec& s) { s.a_rho = NAN; }, "a_rho");
  bad([](DesignSpec& s) { s.b_rho_m = 0.0; }, "b_rho_m");
  bad([](DesignSpec& s) { s.tau_bar_s = -1e-3; }, "tau_bar_s");
  bad([](DesignSpec& s) { s.tau_bar_s = NAN; }, "tau_bar_s");
  bad([](DesignSpec& s) { s.omega_c_rad_per_s = NAN; }, "omega_c_rad_per_s");
  bad([](DesignSpec& s) { s.k3 = 0.0; }, "k3");
  bad([](DesignSpec& s) { s.w_max = 0.0; }, "w_max");
  bad([](DesignSpec& s) { s.epsilon_grid.clear(); }, "epsilon_grid");
  bad([](DesignSpec& s) { s.epsilon_grid[3] = -1.0; }, "epsilon_grid[3]");
  bad([](DesignSpec& s) { s.x_max_m = 0.0; }, "x_max_m");
  bad([](DesignSpec& s) { s.F_max_N = INFINITY; }, "F_max_N");
  bad([](DesignSpec& s) { s.k_s_N_per_m = {5400.0, 4500.0}; }, "k_s_N_per_m");  // inverted
  bad([](DesignSpec& s) { s.m_d_kg.min = NAN; }, "m_d_kg.min");
  bad([](DesignSpec& s) { s.m_d_kg = {0.0, 65.0}; }, "m_d_kg.min");
  bad([](DesignSpec& s) { s.c_s_N_s_per_m = {-1.0, 554.0}; }, "c_s_N_s_per_m.min");
  bad([](DesignSpec& s) { s.k_u_N_per_V.max = INFINITY; }, "k_u_N_per_V.max");
  bad([](DesignSpec& s) { s.k_u_envelope_N_per_V = 40.0; }, "k_u_envelope_N_per_V");
  bad([](DesignSpec& s) { s.r_u = 0.0; }, "r_u");
  bad([](DesignSpec& s) { s.state_scaling[1] = 0.0; }, "state_scaling[1]");
  bad([](DesignSpec& s) { s.disturbance_scaling[0] = -1.0; }, "disturbance_scaling[0]");

  // Degenerate ranges and τ̄ = 0 are valid, and c_s = 0 is.
  DesignSpec ok = Nominal();
  ok.tau_bar_s = 0.0;
  ok.c_s_N_s_per_m = Interval::Point(0.0);
  ok.a_rho = 1.0;
  EXPECT_NO_THROW(Validate(ok));
  // A bad plant is reported with the plant's field name.
  PlantParams plant;
  plant.driver_seat.m_s_kg = -1.0;
  ExpectConfigError([&] { DesignSpecFromPlant(plant); }, "driver_seat.m_s_kg");
}

TEST(DesignSpec, BadParameterPointNamesTheField) {
  const DesignSpec s;
  ParameterPoint p;
  p.m_kg = 0.0;
  ExpectConfigError([&] { MakeAugmentedSystem(s, p); }, "point.m_kg");
  p = ParameterPoint{};
  p.rho = -0.5;
  ExpectConfigError([&] { MakeAugmentedSystem(s, p); }, "point.rho");
  p = ParameterPoint{};
  p.k_u_N_per_V = NAN;
  ExpectConfigError([&] { MakeAffineSplit(s, p); }, "point.k_u_N_per_V");
}

TEST(Rho, BothFormsBoundsAndValues) {
  DesignSpec s;
  for (RhoForm form : {RhoForm::kGaussian, RhoForm::kRational}) {
    s.rho_form = form;
    EXPECT_DOUBLE_EQ(Rho(0.0, s), 1.0);
    double prev = 1.0;
    for (double x = 0.001; x < 0.5; x += 0.001) {
      const double r = Rho(x, s);
      EXPECT_EQ(r, Rho(-x, s));  // even
      EXPECT_LE(r, prev);        // decreasing in |x|
      EXPECT_GE(r, s.a_rho);     // a_ρ < ρ ≤ 1 (= a_ρ in floating point once exp underflows)
      if (x < 0.1) EXPECT_GT(r, s.a_rho);
      EXPECT_LE(r, 1.0);
      prev = r;
    }
  }
  // math.md §5 [A]: a_ρ = 0.1, b_ρ = 0.02 → ρ(b_ρ) = 0.43, ρ(x_max) = 0.116 (Gaussian).
  s.rho_form = RhoForm::kGaussian;
  EXPECT_NEAR(Rho(0.02, s), 0.43, 0.005);
  EXPECT_NEAR(Rho(0.04, s), 0.116, 0.0005);
  EXPECT_NEAR(Rho(0.04, s), 0.1 + 0.9 * std::exp(-4.0), 1e-15);
  // Rational: ρ(b_ρ) = (1 + a_ρ)/2, ρ(2 b_ρ) = (1 + 4 a_ρ)/5.
  s.rho_form = RhoForm::kRational;
  EXPECT_NEAR(Rho(0.02, s), 0.55, 1e-15);
  EXPECT_NEAR(Rho(0.04, s), 0.28, 1e-15);
  // Large |x|: ρ → a_ρ.
  EXPECT_NEAR(Rho(100.0, s), 0.1, 1e-6);
}

TEST(Rho, LmiIntervalChoices) {
  DesignSpec s;
  Interval r = RhoBounds(s);
  EXPECT_EQ(r.min, 0.1);  // [a_ρ, 1]
  EXPECT_EQ(r.max, 1.0);
  s.rho_interval = RhoInterval::kWithinStroke;
  r = RhoBounds(s);
  EXPECT_NEAR(r.min, 0.1 + 0.9 * std::exp(-4.0), 1e-15);  // [ρ(x_max), 1]
  EXPECT_EQ(r.max, 1.0);
  s.rho_form = RhoForm::kRational;
  EXPECT_NEAR(RhoBounds(s).min, 0.28, 1e-15);
}

TEST(AugmentedSystem, MathMdTestVector) {
  // math.md §2.6 test vector [V]: m = 80 kg, k_s = 4500 N/m, c_s = 426 N·s/m, k_u = k_u(h0) =
  // 40.99 N/V, ω_c = 50.27 rad/s, k1..k4 = 1, ρ = 1. Tolerances follow the printed digits.
  const DesignSpec s = Nominal();
  ParameterPoint p{1.0, 80.0, 4500.0, 426.0, s.k_u_N_per_V.min};
  const AugmentedSystem sys = MakeAugmentedSystem(s, p);
  Eigen::Matrix4d A_ref;
  A_ref << 0, 1, 0, 0,              //
      -56.25, -5.325, 0, 0,         //
      -2827.4, -267.66, -50.27, 0,  //
      50.27, 0, 0, -50.27;
  Eigen::Matrix4d tol;
  tol << 0, 0, 0, 0,          //
      1e-9, 1e-9, 0, 0,       //
      0.05, 0.005, 0.005, 0,  //
      0.005, 0, 0, 0.005;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      EXPECT_NEAR(sys.A(i, j), A_ref(i, j), tol(i, j) + 1e-12) << "A(" << i << "," << j << ")";
  EXPECT_EQ(sys.B(0), 0.0);
  EXPECT_NEAR(sys.B(1), 0.5124, 5e-5);
  EXPECT_NEAR(sys.B(2), 25.756, 5e-4);
  EXPECT_EQ(sys.B(3), 0.0);
  Eigen::Matrix<double, 4, 2> E_ref;
  E_ref << 0, 0, -1, 0.0125, 0, 0.6283, 0, 0;
  EXPECT_LT((sys.E - E_ref).cwiseAbs().maxCoeff(), 5e-5);
  Eigen::MatrixXd C_ref(2, 4);
  C_ref << 0, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_EQ(sys.C, C_ref);
  EXPECT_EQ(sys.D, Eigen::VectorXd::Zero(2));
  EXPECT_EQ(sys.F, Eigen::MatrixXd::Zero(2, 2));
  EXPECT_EQ(sys.C_x, Eigen::RowVector4d(1, 0, 0, 0));
}

TEST(AugmentedSystem, FiltersMatchTransferFunctions7And8) {
  // Independent structural check: with the plant's response at s = jω, the filter states must be
  // x3 = G1(s; ρ)·a and x4 = G2(s)·x, a = (−k_s x − c_s ẋ + k_u u + f_d)/m (eqs. 7–9).
  for (FilterVariant variant : {FilterVariant::kA, FilterVariant::kB}) {
    DesignSpec s;
    s.filter_variant = variant;
    s.k1 = 1.7;
    s.k2 = 0.6;
    s.k3 = 5.0;
    s.k4 = 2.0;
    const ParameterPoint p{0.37, 71.0, 5000.0, 480.0, 41.5};
    const AugmentedSystem sys = MakeAugmentedSystem(s, p);
    const double wc = s.omega_c_rad_per_s;
    for (double om : {0.3, 7.0, 60.0, 900.0}) {
      const std::complex<double> jw(0.0, om);
      Eigen::Matrix<std::complex<double>, 4, 3> rhs;
      rhs << sys.B.cast<std::complex<double>>(), sys.E.cast<std::complex<double>>();
      const Eigen::Matrix4cd M =
          jw * Eigen::Matrix4cd::Identity() - sys.A.cast<std::complex<double>>();
      const Eigen::Matrix<std::complex<double>, 4, 3> X = M.partialPivLu().solve(rhs);
      for (int col = 0; col < 3; ++col) {  // inputs u, ẍ_b, f_d
        const double u = col == 0, f_d = col == 2;
        const std::complex<double> a =
            (-p.k_s_N_per_m * X(0, col) - p.c_s_N_s_per_m * X(1, col) + p.k_u_N_per_V * u + f_d) /
            p.m_kg;
        const std::complex<double> g1 =
            variant == FilterVariant::kA
                ? s.k1 * p.rho * wc / (jw + s.k2 * p.rho * wc)
                : p.rho * s.k1 * wc / (jw + s.k2 * wc);  // variant B: ρ as input weight
        const std::complex<double> g2 = s.k3 * wc / (jw + s.k4 * wc);
        EXPECT_LT(std::abs(X(2, col) - g1 * a), 1e-12 * (1.0 + std::abs(g1 * a)));
        EXPECT_LT(std::abs(X(3, col) - g2 * X(0, col)), 1e-12 * (1.0 + std::abs(X(0, col))));
        // ẋ = jω·x and the base acceleration enters the relative motion as −ẍ_b.
        EXPECT_LT(std::abs(X(1, col) - jw * X(0, col)), 1e-12 * (1.0 + std::abs(X(1, col))));
      }
    }
  }
}

TEST(AugmentedSystem, AffineSplitReproducesAOfRho) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (FilterVariant variant : {FilterVariant::kA, FilterVariant::kB}) {
    DesignSpec s;
    s.filter_variant = variant;
    s.r_u = 0.3;
    for (int trial = 0; trial < 50; ++trial) {
      const ParameterPoint p{2.0 * U(rng), 60.0 + 30.0 * U(rng), 4000.0 + 2000.0 * U(rng),
                             600.0 * U(rng), 35.0 + 10.0 * U(rng)};
      const AffineSplit split = MakeAffineSplit(s, p);
      const AugmentedSystem sys = MakeAugmentedSystem(s, p);
      const double r = p.rho;
      EXPECT_LT((split.A0 + r * split.A1 - sys.A).cwiseAbs().maxCoeff(), 1e-10);
      EXPECT_LT((split.B0 + r * split.B1 - sys.B).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((split.E0 + r * split.E1 - sys.E).cwiseAbs().maxCoeff(), 1e-12);
      // A0, B0, E0 are the matrices at ρ = 0; the corrections are confined to row 3.
      ParameterPoint p0 = p;
      p0.rho = 0.0;
      const AugmentedSystem sys0 = MakeAugmentedSystem(s, p0);
      EXPECT_EQ(split.A0, sys0.A);
      EXPECT_EQ(split.B0, sys0.B);
      EXPECT_EQ(split.E0, sys0.E);
      Eigen::Matrix4d a1 = split.A1;
      a1.row(2).setZero();
      EXPECT_EQ(a1, Eigen::Matrix4d::Zero());
      const double c1 = s.k1 * s.omega_c_rad_per_s;
      EXPECT_NEAR(split.A1(2, 0), -c1 * p.k_s_N_per_m / p.m_kg, 1e-9);
      EXPECT_NEAR(split.A1(2, 2), variant == FilterVariant::kA ? -s.k2 * s.omega_c_rad_per_s : 0.0,
                  1e-12);
      EXPECT_NEAR(split.B1(2), c1 * p.k_u_N_per_V / p.m_kg, 1e-12);
      EXPECT_NEAR(split.E1(2, 1), c1 / p.m_kg, 1e-12);
      EXPECT_EQ(split.B1.norm(), std::abs(split.B1(2)));
      EXPECT_EQ(split.C, sys.C);
      EXPECT_EQ(split.D, sys.D);
    }
  }
}

TEST(AugmentedSystem, EffortRow) {
  DesignSpec s;
  s.r_u = 0.25;
  EXPECT_EQ(OutputCount(s), 3);
  const AugmentedSystem sys = MakeAugmentedSystem(s, ParameterPoint{});
  ASSERT_EQ(sys.C.rows(), 3);
  ASSERT_EQ(sys.D.size(), 3);
  EXPECT_EQ(sys.C.row(2), Eigen::RowVector4d::Zero());
  EXPECT_EQ(sys.D, Eigen::Vector3d(0.0, 0.0, 0.25));
  EXPECT_EQ(sys.F.rows(), 3);
  EXPECT_EQ(sys.F.cols(), 2);
}

TEST(Vertices, CountsAndDedupe) {
  using Key = std::tuple<double, double, double, double, double>;
  const auto keys = [](const std::vector<Vertex>& vs) {
    std::set<Key> k;
    for (const Vertex& v : vs)
      k.insert({v.point.rho, v.point.m_kg, v.point.k_s_N_per_m, v.point.c_s_N_s_per_m,
                v.point.k_u_N_per_V});
    return k;
  };
  // Full box: 2⁵ = 32 distinct vertices, all corners present.
  DesignSpec full;
  const std::vector<Vertex> vs = EnumerateVertices(full);
  ASSERT_EQ(vs.size(), 32u);
  EXPECT_EQ(keys(vs).size(), 32u);
  for (double r : {0.1, 1.0})
    for (double m : {67.0, 80.0})
      for (double k : {4500.0, 5400.0})
        for (double c : {426.0, 554.0})
          for (double ku : {full.k_u_N_per_V.min, full.k_u_N_per_V.max})
            EXPECT_EQ(keys(vs).count({r, m, k, c, ku}), 1u);
  // Documented order: ρ slowest, k_u fastest.
  EXPECT_EQ(vs.front().point.rho, 0.1);
  EXPECT_EQ(vs.back().point.rho, 1.0);
  EXPECT_EQ(vs[0].point.k_u_N_per_V, full.k_u_N_per_V.min);
  EXPECT_EQ(vs[1].point.k_u_N_per_V, full.k_u_N_per_V.max);
  EXPECT_EQ(vs[0].m_d_kg, 52.0);
  EXPECT_EQ(vs[0].point.m_kg, 67.0);

  // Nominal design: only ρ is uncertain.
  const std::vector<Vertex> nom = EnumerateVertices(Nominal());
  ASSERT_EQ(nom.size(), 2u);
  EXPECT_EQ(nom[0].point.rho, 0.1);
  EXPECT_EQ(nom[1].point.rho, 1.0);
  EXPECT_EQ(nom[0].point.m_kg, 80.0);
  // One degenerate range halves the count; a degenerate ρ interval too.
  DesignSpec ku_fixed = full;
  ku_fixed.k_u_N_per_V = Interval::Point(41.0);
  ku_fixed.k_u_envelope_N_per_V = 43.0;
  EXPECT_EQ(EnumerateVertices(ku_fixed).size(), 16u);
  DesignSpec single = Nominal();
  single.a_rho = 1.0;  // ρ ≡ 1
  EXPECT_EQ(EnumerateVertices(single).size(), 1u);
  // Different m_d values that collapse to the same m are deduplicated.
  DesignSpec coll = Nominal();
  coll.m_s_kg = 1e17;
  coll.m_d_kg = {65.0, 66.0};
  EXPECT_EQ(EnumerateVertices(coll).size(), 2u);
}

TEST(Vertices, MatricesAndScaling) {
  const DesignSpec s;
  const Eigen::Matrix4d S = StateScaling(s);
  const Eigen::Matrix2d W = DisturbanceScaling(s);
  EXPECT_EQ(S.diagonal(), Eigen::Vector4d(0.04, 0.4, 1.0, 1.0));
  EXPECT_EQ(W.diagonal(), Eigen::Vector2d(1.0, 10.0));
  const Eigen::Matrix4d Si = S.inverse();
  for (const Vertex& v : EnumerateVertices(s)) {
    const AugmentedSystem ref = MakeAugmentedSystem(s, v.point);
    EXPECT_EQ(v.system.A, ref.A);
    EXPECT_EQ(v.system.B, ref.B);
    EXPECT_EQ(v.system.E, ref.E);
    EXPECT_NEAR(v.point.m_kg - v.m_d_kg, s.m_s_kg, 1e-12);
    EXPECT_LT((v.scaled.A - Si * ref.A * S).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((v.scaled.B - Si * ref.B).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((v.scaled.E - Si * ref.E * W).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((v.scaled.C - ref.C * S).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_EQ(v.scaled.D, ref.D);
    EXPECT_EQ(v.scaled.C_x, Eigen::RowVector4d(0.04, 0, 0, 0));
  }
  // The closed-loop spectrum is invariant: eig(A + BK) = eig(Ã + B̃K̃) with K̃ = K S.
  const Vertex& v = EnumerateVertices(s)[5];
  const Eigen::RowVector4d K(80.0, -10.0, -0.3, 0.004);
  const Eigen::RowVector4d Kt = ScaleGain(K, s);
  EXPECT_LT((UnscaleGain(Kt, s) - K).cwiseAbs().maxCoeff(), 1e-12);
  Eigen::VectorXcd e1 = Eigen::Matrix4d(v.system.A + v.system.B * K).eigenvalues();
  Eigen::VectorXcd e2 = Eigen::Matrix4d(v.scaled.A + v.scaled.B * Kt).eigenvalues();
  const auto by_re = [](const std::complex<double>& a, const std::complex<double>& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  };
  std::sort(e1.data(), e1.data() + 4, by_re);
  std::sort(e2.data(), e2.data() + 4, by_re);
  for (int i = 0; i < 4; ++i) EXPECT_LT(std::abs(e1(i) - e2(i)), 1e-9 * std::abs(e1(i)));
}

}  // namespace
}  // namespace activeseat
