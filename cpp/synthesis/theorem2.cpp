#include "synthesis/theorem2.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "common/config_error.hpp"
#include "synthesis/augmented_system.hpp"
#include "synthesis/gamma_search.hpp"
#include "synthesis/lmi_builder.hpp"
#include "synthesis/lmi_margins.hpp"
#include "synthesis/sdp_backend.hpp"

namespace activeseat {
namespace {

using Eigen::MatrixXd;

MatrixXd Eye(int n) { return MatrixXd::Identity(n, n); }

// True if the margin problem stopped early at a point that satisfies its blocks, with a gap so
// small compared with the objective t that the optimal t is certainly above −margin/2: the
// backend's dual bound d ≥ t − rel_gap·(1 + |t| + |d|) then excludes a certificate.
bool InfeasibleByDualBound(const LmiSolution& sol, double margin) {
  const double t = sol.objective();
  const double gap = sol.sdp.relative_gap;
  if (!std::isfinite(t) || !std::isfinite(gap) || gap < 0.0 || gap > 1e-3) return false;
  if (!sol.sdp.SatisfiesBlocks(1e-7)) return false;
  // |d| ≤ |t| + 1 for a small gap, so the gap in absolute terms is at most gap·(2 + 2|t|).
  const double lower = t - gap * (2.0 + 2.0 * std::abs(t));
  return lower > -0.5 * margin;
}

}  // namespace

namespace {

// What SolveTheorem2Impl solves.
enum class Theorem2Problem {
  kMargin,      // fixed γ: min t s.t. Φ̄_i ⪯ tI, (33)
  kTargetGain,  // fixed γ: min μ (distance to the target gain) s.t. Φ̄_i ≺ 0, (33)
  kGammaBound,  // γ² = g free: min g s.t. Φ̄_i(g) ≺ 0, without (33)
};

// Theorem 2 at (γ, ε) for kMargin and kTargetGain; for kGammaBound γ is unused (pass 1). With
// several targets (a scheduled gain) there is one Ỹ_j per target and Φ̄_ij at every vertex i and
// gain j, with the common (X, Z̄, N̄1, N̄2); μ bounds every X-weighted distance.
SynthesisResult SolveTheorem2Impl(const PlantParams& plant, const DesignSpec& spec, double gamma,
                                  double epsilon, const GainVertices* target,
                                  const std::vector<double>& weights, const SdpOptions& options,
                                  Theorem2Problem problem = Theorem2Problem::kMargin) {
  Validate(plant);
  Validate(spec);
  Validate(options);
  RequirePositive("gamma", gamma);
  RequirePositive("epsilon", epsilon);
  if (target != nullptr) problem = Theorem2Problem::kTargetGain;
  const bool free_gamma = problem == Theorem2Problem::kGammaBound;

  constexpr int n = kAugmentedStateDim;
  constexpr int nw = kDisturbanceDim;
  const int nz = OutputCount(spec);
  const double tau = spec.tau_bar_s;
  const bool delayed = tau > 0.0;
  const double beta = gamma * gamma * spec.w_max;
  const double sqrt_beta = std::sqrt(beta);
  const double u_max = UMax(spec);
  const double x_max = spec.x_max_m;
  const double margin = kTheorem2StrictMargin;

  const std::vector<Vertex> vertices = EnumerateVertices(spec);
  const int gains = target != nullptr ? static_cast<int>(target->size()) : 1;
  if (gains < 1) throw ConfigError("target_gain", "has no gain vertex");

  SynthesisResult result;
  result.gamma = gamma;
  result.epsilon = epsilon;
  result.tau_bar = tau;
  result.vertex_count = static_cast<int>(vertices.size()) * gains;
  result.solve_count = 1;

  LmiBuilder lmi;
  lmi.SetDefaultStrictMargin(margin);
  const LmiVar X = lmi.Symmetric(n, "X");
  const LmiVar Zb = lmi.Symmetric(n, "Zbar");
  std::vector<LmiVar> Ys = {lmi.Full(1, n, "Y")};
  for (int j = 1; j < gains; ++j) Ys.push_back(lmi.Full(1, n, "Y" + std::to_string(j)));
  const LmiVar& Y = Ys.front();
  const LmiVar N1 = lmi.Full(n, n, "N1bar");
  const LmiVar N2 = lmi.Full(n, n, "N2bar");
  const LmiVar t = lmi.Scalar(free_gamma ? "gamma2" : "t");
  const LmiExpr Xe = X, Ze = Zb, N1e = N1, N2e = N2, te = t;
  // −γ²I of the w-block: a constant, or −g·I with g = γ² the decision variable t.
  const LmiExpr minus_g2 =
      free_gamma ? LmiExpr(-(te * Eye(nw))) : LmiExpr(MatrixXd(-gamma * gamma * Eye(nw)));

  lmi.AddLmi(Xe, LmiRelation::kPositiveDefinite, "X");
  if (delayed) lmi.AddLmi(Ze, LmiRelation::kPositiveDefinite, "Zbar");

  std::vector<LmiExpr> phis;
  for (size_t i = 0; i < vertices.size(); ++i)
    for (int j = 0; j < gains; ++j) {
      const LmiExpr Ye = Ys[j];
      const AugmentedSystem& s = vertices[i].scaled;
      const MatrixXd A = s.A, B = s.B, E = s.E, C = s.C, D = s.D, F = s.F;
      LmiExpr phi;
      if (delayed) {
        const LmiExpr r11 = A * Xe + Xe * MatrixXd(A.transpose()) + N1e + N1e.Transpose();
        const LmiExpr r21 = Ye.Transpose() * MatrixXd(B.transpose()) - N1e.Transpose() + N2e;
        const LmiExpr r22 = -(N2e + N2e.Transpose());
        const LmiExpr r33 = minus_g2;
        const LmiExpr r44 = tau * (epsilon * epsilon * Ze - 2.0 * epsilon * Xe);
        phi = SymmetricBlockMatrix({
            {r11},
            {r21, r22},
            {LmiExpr(MatrixXd(E.transpose())), LmiExpr::Zero(nw, n), r33},
            {tau * N1e.Transpose(), tau * N2e.Transpose(), LmiExpr::Zero(n, nw), r44},
            {tau * (A * Xe), tau * (B * Ye), LmiExpr(MatrixXd(tau * E)), LmiExpr::Zero(n, n),
             -tau * Ze},
            {C * Xe, D * Ye, LmiExpr(F), LmiExpr::Zero(nz, n), LmiExpr::Zero(nz, n),
             LmiExpr(MatrixXd(-Eye(nz)))},
        });
      } else {
        // τ̄ = 0: x(t − τ) = x(t); bounded-real lemma of A + BK with Y = K X.
        const LmiExpr r11 = A * Xe + Xe * MatrixXd(A.transpose()) + B * Ye +
                            Ye.Transpose() * MatrixXd(B.transpose());
        phi = SymmetricBlockMatrix({
            {r11},
            {LmiExpr(MatrixXd(E.transpose())), minus_g2},
            {C * Xe + D * Ye, LmiExpr(F), LmiExpr(MatrixXd(-Eye(nz)))},
        });
      }
      const int size = phi.rows();
      const std::string name = gains == 1
                                   ? "phi[" + std::to_string(i) + "]"
                                   : "phi[" + std::to_string(i) + "," + std::to_string(j) + "]";
      if (problem == Theorem2Problem::kMargin) {
        lmi.AddLmi(phi - te * Eye(size), LmiRelation::kNegativeSemidefinite, name);
      } else {
        lmi.AddLmi(phi, LmiRelation::kNegativeDefinite, name);
      }
      phis.push_back(phi);
    }
  // (33): |u| ≤ u_max and |x| ≤ x_max for ‖w̃‖₂² ≤ w_max, β = γ² w_max.
  const MatrixXd Cx = vertices.front().scaled.C_x;  // 1×n, C_x S
  std::vector<LmiExpr> con_u;
  for (const LmiVar& Yj : Ys)
    con_u.push_back(SymmetricBlockMatrix(
        {{-Xe}, {sqrt_beta * LmiExpr(Yj), LmiExpr(MatrixXd::Constant(1, 1, -u_max * u_max))}}));
  auto con_u_name = [&](int j) {
    return gains == 1 ? std::string("u_max") : "u_max[" + std::to_string(j) + "]";
  };
  const LmiExpr con_x = SymmetricBlockMatrix(
      {{-Xe}, {sqrt_beta * (Cx * Xe), LmiExpr(MatrixXd::Constant(1, 1, -x_max * x_max))}});
  if (!free_gamma) {
    for (int j = 0; j < gains; ++j)
      lmi.AddLmi(con_u[j], LmiRelation::kNegativeDefinite, con_u_name(j));
    lmi.AddLmi(con_x, LmiRelation::kNegativeDefinite, "x_max");
  }
  if (target == nullptr) {
    lmi.Minimize(te);
  } else {
    // (K̃_j − K̃_tj) X (K̃_j − K̃_tj)ᵀ ≤ μ_j as [[μ_j, Ỹ_j − K̃_tj X], [*, X]] ⪰ 0; one target:
    // μ_0 = t; several: t ≥ Σ_j w_j μ_j, so the weights trade one vertex's distance for another's.
    LmiExpr weighted_sum = LmiExpr::Scalar(0.0);
    for (int j = 0; j < gains; ++j) {
      const std::string field =
          gains == 1 ? std::string("target_gain") : "target_gain[" + std::to_string(j) + "]";
      for (int i = 0; i < 4; ++i)
        RequireFinite(field + "[" + std::to_string(i) + "]", (*target)[j](i));
      const MatrixXd Kt = ScaleGain((*target)[j], spec);
      const LmiExpr mu = gains == 1 ? te : LmiExpr(lmi.Scalar("mu" + std::to_string(j)));
      weighted_sum = weighted_sum + (weights.empty() ? 1.0 : weights[j]) * mu;
      const LmiExpr con_target =
          SymmetricBlockMatrix({{mu}, {(LmiExpr(Ys[j]) - Kt * Xe).Transpose(), Xe}});
      lmi.AddLmi(con_target, LmiRelation::kPositiveSemidefinite,
                 gains == 1 ? std::string("target") : "target[" + std::to_string(j) + "]");
    }
    if (gains > 1) lmi.AddLmi(te - weighted_sum, LmiRelation::kPositiveSemidefinite, "target_sum");
    lmi.Minimize(te);
  }

  const LmiSolution sol = lmi.Solve(SolverFor(options.backend), options);
  result.iterations = sol.sdp.iterations;
  result.solve_time_s = sol.sdp.solve_time_s;
  const std::string sdp_info = SdpInfo(sol);
  if (sol.sdp.y.size() == 0) {
    result.status = SynthesisStatus::kNumericalTrouble;
    result.message = "no point computed: " + sdp_info;
    return result;
  }

  result.X = sol.Value(X);
  result.Y = sol.Value(Y);
  std::vector<Eigen::RowVector4d> Y_values;
  for (const LmiVar& Yj : Ys) Y_values.push_back(sol.Value(Yj));
  if (delayed) {
    result.Zbar = sol.Value(Zb);
    result.N1bar = sol.Value(N1);
    result.N2bar = sol.Value(N2);
  } else {
    result.Zbar.setZero();
    result.N1bar.setZero();
    result.N2bar.setZero();
  }
  const Eigen::Matrix4d Xs = 0.5 * (result.X + result.X.transpose());
  // Strict LMIs: X, Z̄ ≻ 0 and (33) ≺ 0 need a positive recomputed margin; Φ̄_i needs λ_max(Φ̄_i)
  // ≤ −margin/2 (the reference's tolerance for the margin problem's floating-point optimum).
  MarginCheck check(result.margins);
  check.PositiveDefinite("X", Xs);
  if (delayed) check.PositiveDefinite("Zbar", result.Zbar);
  for (size_t i = 0; i < phis.size(); ++i) check.VertexLmi(i, sol.Value(phis[i]), margin);
  if (!free_gamma) {
    for (int j = 0; j < gains; ++j) check.NegativeDefinite(con_u_name(j), sol.Value(con_u[j]));
    check.NegativeDefinite("x_max", sol.Value(con_x));
  }
  if (target != nullptr) result.margins.push_back({"target", sol.Value(te)(0, 0)});
  if (free_gamma) {
    // The verified point certifies γ = √g (Φ̄_i(g) ≺ 0; (33) not imposed), and the backend's
    // dual bound gives γ_lb ≤ the smallest γ for which Φ̄_i(γ²) ⪯ −margin·I has a solution.
    const double g = sol.Value(te)(0, 0);
    result.gamma = g > 0.0 ? std::sqrt(g) : std::nan("");
    const double gap = sol.sdp.relative_gap;
    const double g_low = std::isfinite(gap) && gap >= 0.0 && gap <= 1e-2
                             ? g - gap * (2.0 + 2.0 * std::abs(g))
                             : std::nan("");
    result.gamma_lower_bound = g_low > 0.0 ? std::sqrt(g_low) : std::nan("");
  }

  bool y_finite = true;
  for (const auto& Yv : Y_values) y_finite = y_finite && Yv.allFinite();
  if (result.X.allFinite() && y_finite && MinSymmetricEigenvalue(Xs) > 0.0) {
    const Eigen::RowVector4d K_scaled = result.Y * Xs.inverse();
    result.K = UnscaleGain(K_scaled, spec);
    if (gains > 1)
      for (const auto& Yv : Y_values)
        result.K_vertices.push_back(UnscaleGain(Yv * Xs.inverse(), spec));
  } else {
    check.Fail();
  }
  const bool ok = check.ok();
  const double worst_phi = check.worst_phi();

  const std::string where =
      (free_gamma ? "gamma free (min gamma^2 without (33))" : "gamma = " + FormatG(gamma)) +
      ", epsilon = " + FormatG(epsilon) + ", tau_bar = " + FormatG(tau) + " s, " +
      std::to_string(vertices.size()) + " vertices" +
      (gains == 1 ? "" : " x " + std::to_string(gains) + " gain vertices");
  if (ok) {
    result.status = SynthesisStatus::kFeasible;
    result.message = "feasible (" + where + "): max eig of phi = " + FormatG(worst_phi) +
                     (target != nullptr ? ", X-weighted distance to the target gain mu = " +
                                              FormatG(sol.Value(te)(0, 0))
                                        : std::string()) +
                     "; " + sdp_info;
  } else if (target != nullptr || free_gamma) {
    // Strict LMIs without a margin variable: DSDP's verified infeasibility is the evidence.
    result.status = sol.status() == SdpStatus::kInfeasible ? SynthesisStatus::kInfeasible
                                                           : SynthesisStatus::kNumericalTrouble;
    result.message =
        std::string(result.status == SynthesisStatus::kInfeasible ? "infeasible"
                                                                  : "no verified point") +
        " (" + where + (free_gamma ? ", gamma bound" : ", target-gain pass") + "): min margin " +
        FormatG(result.MinMargin()) + "; " + sdp_info;
  } else if (sol.status() == SdpStatus::kSolved || sol.status() == SdpStatus::kIterationLimit ||
             sol.status() == SdpStatus::kInfeasible) {
    // The margin problem is always feasible; at its (verified) optimum some Φ̄_i is not
    // negative definite, so no certificate exists at these scalars.
    result.status = SynthesisStatus::kInfeasible;
    result.message = "infeasible (" + where + "): min margin " + FormatG(result.MinMargin()) +
                     ", max eig of phi = " + FormatG(worst_phi) + "; " + sdp_info;
  } else if (InfeasibleByDualBound(sol, margin)) {
    result.status = SynthesisStatus::kInfeasible;
    result.message = "infeasible (" + where + "): min margin " + FormatG(result.MinMargin()) +
                     ", max eig of phi = " + FormatG(worst_phi) +
                     ", and the optimal t is > 0 by the relative gap; " + sdp_info;
  } else {
    result.status = SynthesisStatus::kNumericalTrouble;
    result.message = "no verified certificate (" + where + "): min margin " +
                     FormatG(result.MinMargin()) + "; " + sdp_info;
  }
  return result;
}

}  // namespace

SynthesisResult SolveTheorem2(const PlantParams& plant, const DesignSpec& spec, double gamma,
                              double epsilon, const SdpOptions& options) {
  return SolveTheorem2Impl(plant, spec, gamma, epsilon, nullptr, {}, options);
}

SynthesisResult SolveTheorem2TargetGain(const PlantParams& plant, const DesignSpec& spec,
                                        double gamma, double epsilon,
                                        const Eigen::RowVector4d& target_gain,
                                        const SdpOptions& options) {
  const GainVertices targets = {target_gain};
  return SolveTheorem2Impl(plant, spec, gamma, epsilon, &targets, {}, options);
}

SynthesisResult SolveTheorem2ScheduledTargetGain(const PlantParams& plant, const DesignSpec& spec,
                                                 double gamma, double epsilon,
                                                 const GainVertices& target_gains,
                                                 const std::vector<double>& target_weights,
                                                 const SdpOptions& options) {
  if (!target_weights.empty() && target_weights.size() != target_gains.size())
    throw ConfigError("target_weights", "has " + std::to_string(target_weights.size()) +
                                            " entries for " + std::to_string(target_gains.size()) +
                                            " target gains");
  for (std::size_t j = 0; j < target_weights.size(); ++j)
    RequirePositive("target_weights[" + std::to_string(j) + "]", target_weights[j]);
  return SolveTheorem2Impl(plant, spec, gamma, epsilon, &target_gains, target_weights, options);
}

SynthesisResult Theorem2GammaBound(const PlantParams& plant, const DesignSpec& spec, double epsilon,
                                   const SdpOptions& options) {
  return SolveTheorem2Impl(plant, spec, 1.0, epsilon, nullptr, {}, options,
                           Theorem2Problem::kGammaBound);
}

SynthesisResult MinimizeGamma(const PlantParams& plant, const DesignSpec& spec, double rel_tol,
                              GammaSearchMethod method) {
  Validate(plant);
  Validate(spec);
  RequirePositive("rel_tol", rel_tol);
  static const std::vector<double> kGrid = {1.0, 1.25, 1.6, 2.0, 3.0, 5.0, 10.0, 30.0, 100.0};

  SynthesisResult best;
  int iterations = 0, solves = 0;
  double time_s = 0.0;
  std::string per_eps;
  auto count = [&](const SynthesisResult& r) {
    iterations += r.iterations;
    time_s += r.solve_time_s;
    ++solves;
  };
  for (double eps : spec.epsilon_grid) {
    SynthesisResult eps_best;
    std::vector<double> grid = kGrid;
    double floor = 1e-3;
    if (method == GammaSearchMethod::kBoundThenVerify) {
      // γ_lb(ε) ≤ γ_min(ε) because (33) only shrinks the feasible set. If even γ_lb cannot beat
      // the incumbent, skip ε. Otherwise scan from just above the bound's point (then the coarse
      // grid above it) and bisect down to γ_lb: if (33) is inactive the first value is feasible
      // and the bracket [γ_lb, √g·(1 + rel_tol/2)] is already (or almost) rel_tol wide.
      const SynthesisResult bound = Theorem2GammaBound(plant, spec, eps);
      count(bound);
      const double lb = bound.gamma_lower_bound;  // NaN if unknown: no pruning, no bracket
      if (bound.status == SynthesisStatus::kInfeasible || (best.feasible() && lb >= best.gamma)) {
        per_eps += " eps=" + FormatG(eps) + ":>" + FormatG(lb);
        continue;
      }
      if (bound.feasible() && lb > 0.0) {  // false for NaN
        const double start = std::max(bound.gamma, lb) * (1.0 + 0.5 * rel_tol);
        grid.assign(1, start);
        for (double g : kGrid)
          if (g > start) grid.push_back(g);
        floor = lb;
      }
    }
    const GammaSearch s = SmallestFeasibleGamma(
        [&](double g) {
          SynthesisResult r = SolveTheorem2(plant, spec, g, eps);
          count(r);
          const bool ok = r.feasible();
          if (ok && (!eps_best.feasible() || g < eps_best.gamma)) eps_best = std::move(r);
          return ok;
        },
        grid, rel_tol, floor, best.feasible() ? best.gamma : 0.0);
    per_eps += " eps=" + FormatG(eps) + ":" + (s.found ? FormatG(s.gamma) : std::string("-"));
    if (s.found && (!best.feasible() || eps_best.gamma < best.gamma)) best = std::move(eps_best);
  }

  if (!best.feasible()) {
    best = SynthesisResult{};
    best.status = SynthesisStatus::kInfeasible;
    best.tau_bar = spec.tau_bar_s;
    best.vertex_count = static_cast<int>(EnumerateVertices(spec).size());
    best.message = "no feasible gamma in [1, 100] for any epsilon:" + per_eps;
  } else {
    best.message = "gamma_min = " + FormatG(best.gamma) + " at epsilon = " + FormatG(best.epsilon) +
                   " (per epsilon:" + per_eps + "); " + best.message;
  }
  best.iterations = iterations;
  best.solve_time_s = time_s;
  best.solve_count = solves;
  return best;
}

SynthesisResult MaximizeTauBar(const PlantParams& plant, const DesignSpec& spec, double gamma,
                               double rel_tol, double tau_limit_s) {
  Validate(plant);
  Validate(spec);
  RequirePositive("gamma", gamma);
  RequirePositive("rel_tol", rel_tol);
  RequirePositive("tau_limit_s", tau_limit_s);
  constexpr double kTauFloor = 1e-5;
  int iterations = 0, solves = 0;
  double time_s = 0.0;
  SynthesisResult best;
  auto feasible = [&](double tau) {
    DesignSpec s = spec;
    s.tau_bar_s = tau;
    for (double eps : spec.epsilon_grid) {
      SynthesisResult r = SolveTheorem2(plant, s, gamma, eps);
      iterations += r.iterations;
      time_s += r.solve_time_s;
      ++solves;
      if (r.feasible()) {
        if (!best.feasible() || tau > best.tau_bar) best = std::move(r);
        return true;
      }
    }
    return false;
  };
  double lo = 0.0, hi = 0.0;  // feasible lo, infeasible hi
  double tau = std::max(spec.tau_bar_s, kTauFloor);
  if (feasible(tau)) {
    lo = tau;
    while (true) {
      tau = std::min(2.0 * tau, tau_limit_s);
      if (!feasible(tau)) {
        hi = tau;
        break;
      }
      lo = tau;
      if (tau >= tau_limit_s) break;
    }
  } else {
    hi = tau;
    while (tau > kTauFloor) {
      tau = std::max(0.5 * tau, kTauFloor);
      if (feasible(tau)) {
        lo = tau;
        break;
      }
      hi = tau;
    }
  }
  if (lo > 0.0 && hi > 0.0) {
    while (hi - lo > rel_tol * lo) {
      const double mid = 0.5 * (lo + hi);
      if (feasible(mid)) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
  }
  if (!best.feasible()) {
    best = SynthesisResult{};
    best.status = SynthesisStatus::kInfeasible;
    best.gamma = gamma;
    best.vertex_count = static_cast<int>(EnumerateVertices(spec).size());
    best.message = "no tau_bar >= 1e-05 s is feasible at gamma = " + FormatG(gamma);
  } else {
    best.message = "tau_bar_max = " + FormatG(best.tau_bar) + " s at gamma = " + FormatG(gamma) +
                   (hi > 0.0 ? " (infeasible at " + FormatG(hi) + " s)"
                             : " (feasible up to the limit " + FormatG(tau_limit_s) + " s)") +
                   "; " + best.message;
  }
  best.iterations = iterations;
  best.solve_time_s = time_s;
  best.solve_count = solves;
  return best;
}

}  // namespace activeseat
