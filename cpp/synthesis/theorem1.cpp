#include "synthesis/theorem1.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common/config_error.hpp"
#include "synthesis/augmented_system.hpp"
#include "synthesis/dsdp_solver.hpp"
#include "synthesis/gamma_search.hpp"
#include "synthesis/lmi_builder.hpp"
#include "synthesis/lmi_margins.hpp"
#include "synthesis/sdp_backend.hpp"

namespace activeseat {
namespace {

using Eigen::MatrixXd;

MatrixXd Eye(int n) { return MatrixXd::Identity(n, n); }

void RequireFiniteGain(const Eigen::RowVector4d& K, const std::string& name = "K") {
  for (int i = 0; i < 4; ++i) RequireFinite(name + "[" + std::to_string(i) + "]", K(i));
}

void RequireFiniteGains(const GainVertices& Ks) {
  if (Ks.empty()) throw ConfigError("K", "has no gain vertex");
  if (Ks.size() == 1) return RequireFiniteGain(Ks.front());
  for (size_t j = 0; j < Ks.size(); ++j)
    RequireFiniteGain(Ks[j], "K_vertices[" + std::to_string(j) + "]");
}

GainVertices ScaleGains(const GainVertices& Ks, const DesignSpec& spec) {
  GainVertices out;
  for (const auto& K : Ks) out.push_back(ScaleGain(K, spec));
  return out;
}

// The variables and LMIs of Theorem 1 for a fixed gain, or for the vertex gains of a scheduled
// gain (one Φ per plant vertex and gain vertex, plant vertex outer). `neg_gamma2` is the (3,3)
// block −γ²·I (a constant, or −g·I with g a decision scalar).
struct Theorem1Lmis {
  LmiVar P, Z, N1, N2;
  std::vector<LmiExpr> phis;
  std::vector<LmiExpr> con_u;  // one per gain vertex
  LmiExpr con_x;
};

Theorem1Lmis AddTheorem1(LmiBuilder& lmi, const DesignSpec& spec,
                         const std::vector<Vertex>& vertices, const GainVertices& gains,
                         const LmiExpr& neg_gamma2, const LmiExpr* t) {
  constexpr int n = kAugmentedStateDim;
  constexpr int nw = kDisturbanceDim;
  const int nz = OutputCount(spec);
  const double tau = spec.tau_bar_s;
  const bool delayed = tau > 0.0;
  Theorem1Lmis out;
  out.P = lmi.Symmetric(n, "P");
  out.Z = lmi.Symmetric(n, "Z");
  out.N1 = lmi.Full(n, n, "N1");
  out.N2 = lmi.Full(n, n, "N2");
  const LmiExpr P = out.P, Z = out.Z, N1 = out.N1, N2 = out.N2;
  lmi.AddLmi(P, LmiRelation::kPositiveDefinite, "P");
  if (delayed) lmi.AddLmi(Z, LmiRelation::kPositiveDefinite, "Z");
  for (size_t i = 0; i < vertices.size(); ++i)
    for (size_t j = 0; j < gains.size(); ++j) {
      const MatrixXd K = gains[j];  // 1×n, on the scaled system
      const AugmentedSystem& s = vertices[i].scaled;
      const MatrixXd A = s.A, B = s.B, E = s.E, C = s.C, D = s.D, F = s.F;
      const MatrixXd BK = B * K, DK = D * K;
      LmiExpr phi;
      if (delayed) {
        // (15) in lower-triangular block form; columns [x | x(t−τ) | w | N | Z | z].
        phi = SymmetricBlockMatrix({
            {P * A + MatrixXd(A.transpose()) * P + N1 + N1.Transpose()},
            {MatrixXd(BK.transpose()) * P - N1.Transpose() + N2, -(N2 + N2.Transpose())},
            {MatrixXd(E.transpose()) * P, LmiExpr::Zero(nw, n), neg_gamma2},
            {tau * N1.Transpose(), tau * N2.Transpose(), LmiExpr::Zero(n, nw), -tau * Z},
            {tau * (Z * A), tau * (Z * BK), tau * (Z * E), LmiExpr::Zero(n, n), -tau * Z},
            {LmiExpr(C), LmiExpr(DK), LmiExpr(F), LmiExpr::Zero(nz, n), LmiExpr::Zero(nz, n),
             LmiExpr(MatrixXd(-Eye(nz)))},
        });
      } else {
        const MatrixXd Acl = A + BK, Ccl = C + DK;
        phi = SymmetricBlockMatrix({
            {P * Acl + MatrixXd(Acl.transpose()) * P},
            {MatrixXd(E.transpose()) * P, neg_gamma2},
            {LmiExpr(Ccl), LmiExpr(F), LmiExpr(MatrixXd(-Eye(nz)))},
        });
      }
      const std::string name = gains.size() == 1
                                   ? "phi[" + std::to_string(i) + "]"
                                   : "phi[" + std::to_string(i) + "," + std::to_string(j) + "]";
      if (t != nullptr) {
        lmi.AddLmi(phi - (*t) * Eye(phi.rows()), LmiRelation::kNegativeSemidefinite, name);
      } else {
        lmi.AddLmi(phi, LmiRelation::kNegativeDefinite, name);
      }
      out.phis.push_back(phi);
    }
  return out;
}

// Theorem 1 implies stability at τ = 0, so an unstable A_i + B_i K at some vertex excludes any
// certificate. Returns a message naming the vertex, or "" if every vertex is stable.
std::string UnstableDelayFreeVertex(const std::vector<Vertex>& vertices, const GainVertices& Ks) {
  for (size_t i = 0; i < vertices.size(); ++i)
    for (size_t j = 0; j < Ks.size(); ++j) {
      const Eigen::Matrix4d Acl = vertices[i].system.A + vertices[i].system.B * Ks[j];
      const double re = Acl.eigenvalues().real().maxCoeff();
      if (!(re < 0.0))
        return "the delay-free closed loop A + BK at vertex " + std::to_string(i) +
               (Ks.size() == 1 ? "" : " and gain vertex " + std::to_string(j)) +
               " has an eigenvalue with real part " + FormatG(re) + " >= 0";
    }
  return "";
}

}  // namespace

namespace {

CertificationResult CheckTheorem1Once(const DesignSpec& spec, const GainVertices& K, double gamma,
                                      bool with_constraints, const SdpOptions& options) {
  Validate(spec);
  Validate(options);
  RequirePositive("gamma", gamma);
  RequireFiniteGains(K);
  const std::vector<Vertex> vertices = EnumerateVertices(spec);
  const GainVertices Ks = ScaleGains(K, spec);
  const double margin = kTheorem1StrictMargin;
  const bool delayed = spec.tau_bar_s > 0.0;
  const double beta = gamma * gamma * spec.w_max;
  const double u_max = UMax(spec), x_max = spec.x_max_m;

  CertificationResult result;
  result.gamma = gamma;
  result.tau_bar = spec.tau_bar_s;
  result.with_constraints = with_constraints;
  result.K = K.front();
  if (K.size() > 1) result.K_vertices = K;
  result.vertex_count = static_cast<int>(vertices.size() * K.size());
  result.solve_count = 1;

  LmiBuilder lmi;
  lmi.SetDefaultStrictMargin(margin);
  const LmiVar t = lmi.Scalar("t");
  const LmiExpr te = t;
  Theorem1Lmis v = AddTheorem1(lmi, spec, vertices, Ks,
                               LmiExpr(MatrixXd(-gamma * gamma * Eye(kDisturbanceDim))), &te);
  // (16) as K̃ P⁻¹ K̃ᵀ ≤ u_max²/β and C̃_x P⁻¹ C̃_xᵀ ≤ x_max²/β (Schur complements, strict).
  const LmiExpr P = v.P;
  const MatrixXd Cx = vertices.front().scaled.C_x;
  if (with_constraints) {
    for (const auto& Kj : Ks)
      v.con_u.push_back(
          SymmetricBlockMatrix({{LmiExpr(MatrixXd::Constant(1, 1, -u_max * u_max / beta))},
                                {LmiExpr(MatrixXd(Kj.transpose())), -P}}));
    v.con_x = SymmetricBlockMatrix({{LmiExpr(MatrixXd::Constant(1, 1, -x_max * x_max / beta))},
                                    {LmiExpr(MatrixXd(Cx.transpose())), -P}});
    for (size_t j = 0; j < v.con_u.size(); ++j)
      lmi.AddLmi(v.con_u[j], LmiRelation::kNegativeDefinite,
                 v.con_u.size() == 1 ? "u_max" : "u_max[" + std::to_string(j) + "]");
    lmi.AddLmi(v.con_x, LmiRelation::kNegativeDefinite, "x_max");
  }
  lmi.Minimize(te);
  const LmiSolution sol = lmi.Solve(SolverFor(options.backend), options);
  result.iterations = sol.sdp.iterations;
  result.solve_time_s = sol.sdp.solve_time_s;
  const std::string sdp_info = SdpInfo(sol);
  const std::string where =
      "gamma = " + FormatG(gamma) + ", tau_bar = " + FormatG(spec.tau_bar_s) + " s, " +
      std::to_string(vertices.size()) + " vertices" +
      (K.size() == 1 ? "" : " x " + std::to_string(K.size()) + " gain vertices") +
      (with_constraints ? "" : ", without (16)");
  if (sol.sdp.y.size() == 0) {
    result.status = SynthesisStatus::kNumericalTrouble;
    result.message = "no point computed (" + where + "): " + sdp_info;
    return result;
  }
  result.P = sol.Value(v.P);
  if (delayed) {
    result.Z = sol.Value(v.Z);
    result.N1 = sol.Value(v.N1);
    result.N2 = sol.Value(v.N2);
  } else {
    result.Z.setZero();
    result.N1.setZero();
    result.N2.setZero();
  }
  MarginCheck check(result.margins);
  check.PositiveDefinite("P", result.P);
  if (delayed) check.PositiveDefinite("Z", result.Z);
  for (size_t i = 0; i < v.phis.size(); ++i) check.VertexLmi(i, sol.Value(v.phis[i]), margin);
  if (with_constraints) {
    for (size_t j = 0; j < v.con_u.size(); ++j)
      check.NegativeDefinite(v.con_u.size() == 1 ? "u_max" : "u_max[" + std::to_string(j) + "]",
                             sol.Value(v.con_u[j]));
    check.NegativeDefinite("x_max", sol.Value(v.con_x));
  }
  const double worst_phi = check.worst_phi();
  if (check.ok()) {
    result.status = SynthesisStatus::kFeasible;
    result.message =
        "certified (" + where + "): max eig of phi = " + FormatG(worst_phi) + "; " + sdp_info;
  } else if (sol.status() == SdpStatus::kSolved || sol.status() == SdpStatus::kIterationLimit ||
             sol.status() == SdpStatus::kInfeasible) {
    result.status = SynthesisStatus::kInfeasible;
    result.message = "not certified (" + where + "): min margin " + FormatG(result.MinMargin()) +
                     ", max eig of phi = " + FormatG(worst_phi) + "; " + sdp_info;
  } else if (const std::string why = UnstableDelayFreeVertex(vertices, K); !why.empty()) {
    result.status = SynthesisStatus::kInfeasible;
    result.message = "not certified (" + where + "): " + why + "; " + sdp_info;
  } else {
    result.status = SynthesisStatus::kNumericalTrouble;
    result.message = "no verified certificate (" + where + "): min margin " +
                     FormatG(result.MinMargin()) + "; " + sdp_info;
  }
  return result;
}

}  // namespace

CertificationResult CheckTheorem1(const DesignSpec& spec, const Eigen::RowVector4d& K, double gamma,
                                  bool with_constraints, const SdpOptions& options) {
  return CheckTheorem1(spec, GainVertices{K}, gamma, with_constraints, options);
}

CertificationResult CheckTheorem1(const DesignSpec& spec, const GainVertices& K, double gamma,
                                  bool with_constraints, const SdpOptions& options) {
  // DSDP's conditioning degrades with the safeguard box |y| ≤ y_bound (it stops early with an
  // indefinite Schur matrix), while a certificate usually has modest entries: try the box
  // 1e3, then 1e5, then options.y_bound, and keep the first certified answer (else the last).
  CertificationResult r;
  int iterations = 0, solves = 0;
  double time_s = 0.0;
  for (double y_bound : {1e3, 1e5, options.y_bound}) {
    if (y_bound > options.y_bound) continue;
    SdpOptions o = options;
    o.y_bound = y_bound;
    r = CheckTheorem1Once(spec, K, gamma, with_constraints, o);
    iterations += r.iterations;
    time_s += r.solve_time_s;
    ++solves;
    if (r.certified()) break;
  }
  r.iterations = iterations;
  r.solve_time_s = time_s;
  r.solve_count = solves;
  return r;
}

CertificationResult CertifyGain(const DesignSpec& spec, const Eigen::RowVector4d& K,
                                bool with_constraints, double rel_tol) {
  return CertifyGain(spec, GainVertices{K}, with_constraints, rel_tol);
}

CertificationResult CertifyGain(const DesignSpec& spec, const GainVertices& K,
                                bool with_constraints, double rel_tol) {
  Validate(spec);
  RequireFiniteGains(K);
  RequirePositive("rel_tol", rel_tol);
  const std::vector<Vertex> vertices = EnumerateVertices(spec);
  const GainVertices Ks = ScaleGains(K, spec);
  if (const std::string why = UnstableDelayFreeVertex(vertices, K); !why.empty()) {
    CertificationResult r;
    r.status = SynthesisStatus::kInfeasible;
    r.message = "no gamma certifies this gain: " + why;
    r.tau_bar = spec.tau_bar_s;
    r.with_constraints = with_constraints;
    r.K = K.front();
    if (K.size() > 1) r.K_vertices = K;
    r.vertex_count = static_cast<int>(vertices.size() * K.size());
    return r;
  }

  // Lower bound: min γ² s.t. (15) at every vertex (no constraints).
  LmiBuilder lmi;
  lmi.SetDefaultStrictMargin(kTheorem1StrictMargin);
  const LmiVar g2 = lmi.Scalar("gamma2");
  const LmiExpr g2e = g2;
  const Theorem1Lmis v =
      AddTheorem1(lmi, spec, vertices, Ks, -(g2e * Eye(kDisturbanceDim)), nullptr);
  lmi.Minimize(g2e);
  SdpOptions lb_options;
  lb_options.y_bound = 1e3;  // see CheckTheorem1; γ ≤ 31 fits, larger γ falls back below
  LmiSolution sol = lmi.Solve(DsdpSolver(), lb_options);
  int iterations = sol.sdp.iterations, solves = 1;
  double time_s = sol.sdp.solve_time_s;
  if (sol.sdp.status != SdpStatus::kSolved) {
    sol = lmi.Solve(DsdpSolver());
    iterations += sol.sdp.iterations;
    time_s += sol.sdp.solve_time_s;
    ++solves;
  }
  double gamma_lb = std::nan("");
  bool lb_ok = sol.sdp.y.size() > 0;
  if (lb_ok) {
    for (const LmiExpr& phi : v.phis) lb_ok = lb_ok && MaxSymmetricEigenvalue(sol.Value(phi)) < 0.0;
    lb_ok = lb_ok && MinSymmetricEigenvalue(sol.Value(v.P)) > 0.0;
    const double g = sol.Value(g2)(0, 0);
    lb_ok = lb_ok && std::isfinite(g) && g > 0.0;
    if (lb_ok) gamma_lb = std::sqrt(g);
  }

  auto finish = [&](CertificationResult r) {
    r.iterations = iterations;
    r.solve_time_s = time_s;
    r.solve_count = solves;
    return r;
  };
  if (!lb_ok) {
    // No γ at all: confirm with the margin problem at a huge γ (its message says why).
    CertificationResult r = CheckTheorem1Once(spec, K, 1e6, false, SdpOptions{});
    iterations += r.iterations;
    time_s += r.solve_time_s;
    ++solves;
    if (r.certified()) {
      r.status = SynthesisStatus::kNumericalTrouble;
      r.message = "the gamma minimisation failed (" + std::string(SdpStatusName(sol.status())) +
                  ") although gamma = 1e6 is certified; " + r.message;
    } else {
      r.message = "no gamma certifies this gain: (15) fails at gamma = 1e6; " + r.message;
    }
    return finish(r);
  }

  // From the lower bound upwards, with the constraints (or just (15) to confirm γ_lb).
  // γ_lb is a true lower bound only at a verified optimum; DSDP often stops early (indefinite
  // Schur matrix) at a feasible point, whose γ is then above the optimum: scan from below it.
  const bool lb_exact = sol.sdp.status == SdpStatus::kSolved && sol.sdp.relative_gap <= 1e-6;
  std::vector<double> grid;
  if (!lb_exact)
    for (double f : {0.5, 0.7, 0.8, 0.9, 0.95}) grid.push_back(gamma_lb * f);
  for (double f : {1.0 + rel_tol, 1.01, 1.03, 1.1, 1.3, 1.6, 2.0, 3.0, 5.0, 10.0, 30.0, 100.0})
    grid.push_back(gamma_lb * f);
  CertificationResult best;
  const GammaSearch s = SmallestFeasibleGamma(
      [&](double g) {
        CertificationResult r = CheckTheorem1(spec, K, g, with_constraints);
        iterations += r.iterations;
        time_s += r.solve_time_s;
        ++solves;
        const bool ok = r.certified();
        if (ok && (!best.certified() || g < best.gamma)) best = std::move(r);
        return ok;
      },
      grid, rel_tol, lb_exact ? gamma_lb : 0.25 * gamma_lb);
  if (!s.found) {
    CertificationResult r = CheckTheorem1(spec, K, grid.back(), with_constraints);
    ++solves;
    r.message = "gamma >= " + FormatG(gamma_lb) + " is needed by (15), and " +
                (with_constraints ? "the constraints (16) fail" : "(15) fails") +
                " for every gamma in [" + FormatG(grid.front()) + ", " + FormatG(grid.back()) +
                "]; " + r.message;
    return finish(r);
  }
  best.message = "smallest certified gamma = " + FormatG(best.gamma) +
                 " (from (15) alone: " + FormatG(gamma_lb) +
                 (lb_exact ? ", verified optimum" : ", early stop") + "); " + best.message;
  return finish(best);
}

}  // namespace activeseat
