// Internal: the generic Ceres driver shared by the component and plant fits. Included only from
// ident/*.cpp (it pulls in Ceres, which stays out of the public headers).
//
// A Model describes one or more records ("blocks") of samples:
//   int NumBlocks() const;                      number of records
//   int BlockSize(int b) const;                 samples of record b
//   const std::vector<double>& Measured(int b) const;   measured output y of record b
//   template <class T> bool Predict(int b, const T* p, T* yhat) const;
// where p holds every parameter (free and fixed, in physical units, model order) and yhat the
// predicted output; Predict returns false on a non-finite prediction. The residual is ŷ − y.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/config_error.hpp"
#include "ident/fit_options.hpp"
#include "ident/fit_parameter.hpp"
#include "ident/fit_result.hpp"
#include "ident/solver_log.hpp"

namespace activeseat::ident_detail {

/// Most free parameters a fit supports (the autodiff Jet width).
inline constexpr int kMaxFreeParameters = 16;

/// r̃ = sgn(r)·√ρ(r²) for the losses of LossKind (½Σr̃² = ½Σρ).
template <class T>
T Robustify(const T& r, LossKind loss, double a) {
  using std::abs;
  using std::log;
  using std::sqrt;
  switch (loss) {
    case LossKind::kTrivial:
      return r;
    case LossKind::kHuber: {
      if (abs(r) <= T(a)) return r;
      const T s = sqrt(T(2.0 * a) * abs(r) - T(a * a));
      return r < T(0.0) ? -s : s;
    }
    case LossKind::kCauchy: {
      const T x = r * r / T(a * a);
      if (x < T(1e-8)) return r * (T(1.0) - x / T(4.0));
      return r * sqrt(log(T(1.0) + x) / x);
    }
  }
  return r;
}

/// One record as a Ceres cost function of the free parameters, scaled θ_j = p_i / scale_i (one
/// parameter block of size p). Autodiff through the model's templated Predict.
template <class Model>
class RecordCost final : public ceres::CostFunction {
 public:
  RecordCost(const Model* model, int block, const std::vector<FitParameter>* params,
             const std::vector<int>* free, LossKind loss, double loss_scale)
      : model_(model), block_(block), params_(params), free_(free), loss_(loss), a_(loss_scale) {
    set_num_residuals(model->BlockSize(block));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(free->size()));
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const int nf = static_cast<int>(free_->size());
    if (jacobians == nullptr || jacobians[0] == nullptr) return EvaluateDouble(x[0], residuals);
    if (nf <= 4) return EvaluateJet<4>(x[0], residuals, jacobians[0]);
    if (nf <= 8) return EvaluateJet<8>(x[0], residuals, jacobians[0]);
    if (nf <= 12) return EvaluateJet<12>(x[0], residuals, jacobians[0]);
    return EvaluateJet<kMaxFreeParameters>(x[0], residuals, jacobians[0]);
  }

 private:
  bool EvaluateDouble(const double* theta, double* residuals) const {
    const auto& ps = *params_;
    std::vector<double> p(ps.size());
    for (std::size_t i = 0; i < ps.size(); ++i) p[i] = ps[i].value;
    for (std::size_t j = 0; j < free_->size(); ++j) {
      const int i = (*free_)[j];
      p[i] = theta[j] * ps[i].scale;
    }
    const int n = num_residuals();
    if (!model_->Predict(block_, p.data(), residuals)) return false;
    const auto& y = model_->Measured(block_);
    for (int k = 0; k < n; ++k) {
      residuals[k] = Robustify(residuals[k] - y[k], loss_, a_);
      if (!std::isfinite(residuals[k])) return false;
    }
    return true;
  }

  template <int N>
  bool EvaluateJet(const double* theta, double* residuals, double* jac) const {
    using J = ceres::Jet<double, N>;
    const auto& ps = *params_;
    const int nf = static_cast<int>(free_->size());
    std::vector<J> p(ps.size());
    for (std::size_t i = 0; i < ps.size(); ++i) p[i] = J(ps[i].value);
    for (int j = 0; j < nf; ++j) {
      const int i = (*free_)[j];
      p[i] = J(theta[j] * ps[i].scale);
      p[i].v[j] = ps[i].scale;  // ∂p_i/∂θ_j
    }
    const int n = num_residuals();
    std::vector<J> yhat(n);
    if (!model_->Predict(block_, p.data(), yhat.data())) return false;
    const auto& y = model_->Measured(block_);
    for (int k = 0; k < n; ++k) {
      const J r = Robustify(yhat[k] - J(y[k]), loss_, a_);
      if (!std::isfinite(r.a)) return false;
      residuals[k] = r.a;
      for (int j = 0; j < nf; ++j) {
        if (!std::isfinite(r.v[j])) return false;
        jac[k * nf + j] = r.v[j];
      }
    }
    return true;
  }

  const Model* model_;
  int block_;
  const std::vector<FitParameter>* params_;
  const std::vector<int>* free_;
  LossKind loss_;
  double a_;
};

inline std::vector<int> FreeIndices(const std::vector<FitParameter>& params) {
  std::vector<int> free;
  for (std::size_t i = 0; i < params.size(); ++i)
    if (!params[i].fixed) free.push_back(static_cast<int>(i));
  return free;
}

/// Goodness of fit of predictions ŷ = y + r against y (pooled over records).
struct FitMetrics {
  double nrmse = NAN;
  double r2 = NAN;
  double sum_sq = 0.0;
  int n = 0;
};

inline FitMetrics Metrics(const std::vector<double>& y, const std::vector<double>& r) {
  FitMetrics m;
  m.n = static_cast<int>(y.size());
  if (y.empty()) return m;
  double mean = 0.0, lo = y[0], hi = y[0];
  for (double v : y) {
    mean += v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  mean /= m.n;
  double ss_tot = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    m.sum_sq += r[k] * r[k];
    ss_tot += (y[k] - mean) * (y[k] - mean);
  }
  m.nrmse = std::sqrt(m.sum_sq / m.n) / (hi - lo);
  m.r2 = 1.0 - m.sum_sq / ss_tot;
  return m;
}

/// Plain (trivial-loss) residuals of every record at physical parameter values `p`, and
/// optionally the Jacobian with respect to the free parameters in physical units. Returns false
/// if the model output is not finite.
template <class Model>
bool EvaluateModel(const Model& model, const std::vector<FitParameter>& params,
                   std::vector<double>* residuals, std::vector<double>* measured,
                   Eigen::MatrixXd* jacobian) {
  const std::vector<int> free = FreeIndices(params);
  const int nf = static_cast<int>(free.size());
  std::vector<double> theta(nf);
  for (int j = 0; j < nf; ++j) theta[j] = params[free[j]].value / params[free[j]].scale;
  int total = 0;
  for (int b = 0; b < model.NumBlocks(); ++b) total += model.BlockSize(b);
  residuals->assign(total, 0.0);
  if (measured) measured->clear();
  if (jacobian) jacobian->setZero(total, nf);
  int row = 0;
  for (int b = 0; b < model.NumBlocks(); ++b) {
    RecordCost<Model> cost(&model, b, &params, &free, LossKind::kTrivial, 1.0);
    const int n = model.BlockSize(b);
    const double* x[] = {theta.data()};
    std::vector<double> jac(jacobian && nf > 0 ? static_cast<std::size_t>(n) * nf : 0);
    double* jacs[] = {jac.data()};
    if (!cost.Evaluate(x, residuals->data() + row, jacobian && nf > 0 ? jacs : nullptr))
      return false;
    if (jacobian && nf > 0)
      for (int k = 0; k < n; ++k)
        for (int j = 0; j < nf; ++j)
          (*jacobian)(row + k, j) = jac[k * nf + j] / params[free[j]].scale;
    if (measured) {
      const auto& y = model.Measured(b);
      measured->insert(measured->end(), y.begin(), y.end());
    }
    row += n;
  }
  return true;
}

/// Durbin–Watson statistic and lag-l autocorrelations (l = 0..max_lag) of residuals r stacked
/// by records of `sizes`, pooled within records.
struct ResidualCorrelation {
  double durbin_watson = NAN;
  std::vector<double> rho;  // rho[l], rho[0] = 1
};

inline ResidualCorrelation CorrelationOf(const std::vector<double>& r,
                                         const std::vector<int>& sizes, int max_lag) {
  ResidualCorrelation out;
  double ss = 0.0, diff = 0.0;
  std::vector<double> acov(max_lag + 1, 0.0);
  int row = 0;
  for (int n : sizes) {
    for (int k = 0; k < n; ++k) {
      ss += r[row + k] * r[row + k];
      if (k > 0) diff += (r[row + k] - r[row + k - 1]) * (r[row + k] - r[row + k - 1]);
      for (int l = 0; l <= max_lag && l <= k; ++l) acov[l] += r[row + k] * r[row + k - l];
    }
    row += n;
  }
  if (!(ss > 0.0)) return out;
  out.durbin_watson = diff / ss;
  for (double a : acov) out.rho.push_back(a / ss);
  return out;
}

/// The automatic HAC lag of FitOptions::hac_lag.
inline int AutomaticHacLag(const std::vector<double>& rho, int shortest) {
  const int nw = static_cast<int>(std::floor(4.0 * std::pow(shortest / 100.0, 2.0 / 9.0)));
  int first = static_cast<int>(rho.size());
  for (std::size_t l = 1; l < rho.size(); ++l)
    if (std::abs(rho[l]) < 0.1) {
      first = static_cast<int>(l);
      break;
    }
  return std::max(1, std::min(std::max(2 * first, nw), std::max(1, shortest / 10)));
}

/// Newey–West sandwich covariance of the free parameters (physical units) from the Jacobian
/// `jac` (physical units) and residuals `r`, stacked by records of `sizes`.
inline Eigen::MatrixXd SandwichCovariance(const Eigen::MatrixXd& jac, const std::vector<double>& r,
                                          const std::vector<int>& sizes, int lag) {
  const int nf = static_cast<int>(jac.cols());
  Eigen::VectorXd norms = jac.colwise().norm();
  for (int j = 0; j < nf; ++j)
    if (!(norms(j) > 0.0)) norms(j) = 1.0;
  const Eigen::MatrixXd jn = jac * norms.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd bread =
      (jn.transpose() * jn).ldlt().solve(Eigen::MatrixXd::Identity(nf, nf));
  Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(nf, nf);
  int row = 0;
  for (int n : sizes) {
    Eigen::MatrixXd g(n, nf);
    for (int k = 0; k < n; ++k) g.row(k) = jn.row(row + k) * r[row + k];
    meat += g.transpose() * g;
    for (int l = 1; l <= lag && l < n; ++l) {
      const double w = 1.0 - static_cast<double>(l) / (lag + 1);
      const Eigen::MatrixXd c = g.bottomRows(n - l).transpose() * g.topRows(n - l);
      meat += w * (c + c.transpose());
    }
    row += n;
  }
  const Eigen::MatrixXd cn = bread * meat * bread;
  return norms.cwiseInverse().asDiagonal() * cn * norms.cwiseInverse().asDiagonal();
}

/// Multi-start Levenberg–Marquardt fit of `model` (and metrics on `validation`, may be null),
/// with bounds, the robust loss, ceres::Covariance and the identifiability check.
template <class Model>
FitResult RunFit(const Model& model, const Model* validation, std::vector<FitParameter> params,
                 const FitOptions& options, const std::string& model_name) {
  const auto t0 = std::chrono::steady_clock::now();
  const SolverLogCapture solver_log;
  FitResult res;
  res.model = model_name;
  const std::vector<int> free = FreeIndices(params);
  const int nf = static_cast<int>(free.size());
  if (nf == 0) throw ConfigError("parameters", "all parameters are fixed (nothing to fit)");
  if (nf > kMaxFreeParameters)
    throw ConfigError("parameters", std::to_string(nf) + " free parameters (at most " +
                                        std::to_string(kMaxFreeParameters) + ")");
  int total = 0;
  for (int b = 0; b < model.NumBlocks(); ++b) total += model.BlockSize(b);
  if (total <= 2 * nf)
    throw ConfigError("records", "have " + std::to_string(total) + " samples in total for " +
                                     std::to_string(nf) +
                                     " free parameters (too short for the model: need > " +
                                     std::to_string(2 * nf) + ")");
  res.num_residuals = total;
  for (const auto& p : params) {
    res.names.push_back(p.name);
    res.fixed.push_back(p.fixed);
  }
  for (int i : free) res.free_names.push_back(params[i].name);

  // Starts: the given values, then seeded draws from the start ranges (within the bounds).
  std::mt19937_64 rng(options.seed);
  std::vector<std::vector<double>> starts;
  for (int s = 0; s < options.num_starts; ++s) {
    std::vector<double> theta(nf);
    for (int j = 0; j < nf; ++j) {
      const FitParameter& p = params[free[j]];
      double v = p.value;
      if (s > 0) {
        std::uniform_real_distribution<double> u01(0.0, 1.0);
        const double lo = p.start_lower, hi = p.start_upper, q = u01(rng);
        v = (lo > 0.0 && hi / lo >= 10.0) ? lo * std::pow(hi / lo, q) : lo + (hi - lo) * q;
        v = std::clamp(v, p.lower, p.upper);
      }
      theta[j] = v / p.scale;
    }
    starts.push_back(std::move(theta));
  }

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;

  // One Levenberg–Marquardt run from theta (updated in place), at most `iterations`.
  auto solve = [&](std::vector<double>* theta, int iterations, ceres::Solver::Summary* summary) {
    ceres::Problem problem;
    for (int b = 0; b < model.NumBlocks(); ++b)
      problem.AddResidualBlock(
          new RecordCost<Model>(&model, b, &params, &free, options.loss, options.loss_scale),
          nullptr, theta->data());
    for (int j = 0; j < nf; ++j) {
      const FitParameter& p = params[free[j]];
      if (p.lower > -1e29) problem.SetParameterLowerBound(theta->data(), j, p.lower / p.scale);
      if (p.upper < 1e29) problem.SetParameterUpperBound(theta->data(), j, p.upper / p.scale);
    }
    so.max_num_iterations = iterations;
    ceres::Solve(so, &problem, summary);
    res.total_iterations += std::max(0, static_cast<int>(summary->iterations.size()) - 1);
    return summary->termination_type == ceres::CONVERGENCE ||
           summary->termination_type == ceres::NO_CONVERGENCE;
  };

  std::vector<double> best;
  double best_cost = INFINITY;
  ceres::TerminationType best_term = ceres::FAILURE;
  std::string last_failure;
  const int num = static_cast<int>(starts.size());
  const int first_budget = num > 1 ? std::min(options.screening_iterations, options.max_iterations)
                                   : options.max_iterations;
  for (int s = 0; s < num; ++s) {
    std::vector<double> theta = starts[s];
    ceres::Solver::Summary summary;
    const bool usable = solve(&theta, first_budget, &summary);
    ++res.num_starts;
    if (usable && std::isfinite(summary.final_cost) && summary.final_cost < best_cost) {
      best_cost = summary.final_cost;
      best = theta;
      best_term = summary.termination_type;
      res.best_start = s;
      res.iterations = static_cast<int>(summary.iterations.size()) - 1;
    } else if (!usable) {
      last_failure = summary.message;
      ++res.failed_starts;
    }
    if (options.progress) options.progress(s + 1, num, best_cost);
  }
  if (num > 1 && !best.empty() && best_term != ceres::CONVERGENCE) {
    // Refinement: the best screened start continues to convergence.
    std::vector<double> theta = best;
    ceres::Solver::Summary summary;
    if (solve(&theta, options.max_iterations, &summary) && std::isfinite(summary.final_cost) &&
        summary.final_cost <= best_cost) {
      best_cost = summary.final_cost;
      best = theta;
      best_term = summary.termination_type;
      res.iterations += static_cast<int>(summary.iterations.size()) - 1;
    }
  }

  auto finish = [&](FitResult& r) {
    r.solver_log = solver_log.Lines();
    if (r.classic_std_errors.empty()) r.classic_std_errors = r.std_errors;
    if (r.failed_starts > 0 && r.status != FitStatus::kFailed)
      r.message += " (" + std::to_string(r.failed_starts) + " of " + std::to_string(r.num_starts) +
                   " starts failed)";
    r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  if (best.empty()) {
    res.status = FitStatus::kFailed;
    res.message = "every start failed; last Ceres message: " + last_failure;
    for (const auto& p : params) {
      res.values.push_back(p.fixed ? p.value : NAN);
      res.std_errors.push_back(p.fixed ? 0.0 : NAN);
    }
    res.cost = NAN;
    return finish(res);
  }
  res.cost = best_cost;
  for (int j = 0; j < nf; ++j) params[free[j]].value = best[j] * params[free[j]].scale;

  // Plain residuals and Jacobian at the optimum (physical units).
  std::vector<double> r, y;
  Eigen::MatrixXd jac;
  EvaluateModel(model, params, &r, &y, &jac);
  const FitMetrics fm = Metrics(y, r);
  res.fit_nrmse = fm.nrmse;
  res.fit_r2 = fm.r2;
  const double sigma2 = fm.sum_sq / std::max(1, total - nf);
  res.residual_std = std::sqrt(sigma2);
  std::vector<int> sizes;
  int shortest = total;
  for (int b = 0; b < model.NumBlocks(); ++b) {
    sizes.push_back(model.BlockSize(b));
    shortest = std::min(shortest, model.BlockSize(b));
  }
  const ResidualCorrelation rc_res = CorrelationOf(r, sizes, std::max(1, shortest / 10));
  res.durbin_watson = rc_res.durbin_watson;
  res.residual_lag1 = rc_res.rho.size() > 1 ? rc_res.rho[1] : NAN;
  res.residuals_autocorrelated = std::abs(res.residual_lag1) > 0.5;
  res.validation_nrmse = NAN;
  res.validation_r2 = NAN;
  if (validation) {
    std::vector<double> rv, yv;
    if (EvaluateModel(*validation, params, &rv, &yv, nullptr)) {
      const FitMetrics vm = Metrics(yv, rv);
      res.validation_nrmse = vm.nrmse;
      res.validation_r2 = vm.r2;
    }
  }
  for (const auto& p : params) res.values.push_back(p.value);
  res.std_errors.assign(params.size(), 0.0);
  for (int i : free) res.std_errors[i] = NAN;

  // Identifiability: singular values of the Jacobian with unit-norm columns.
  Eigen::VectorXd norms = jac.colwise().norm();
  Eigen::MatrixXd jn = jac;
  for (int j = 0; j < nf; ++j) jn.col(j) /= norms(j) > 0.0 ? norms(j) : 1.0;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(jn, Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  res.jacobian_rcond = sv(0) > 0.0 ? sv(nf - 1) / sv(0) : 0.0;
  for (int j = 0; j < nf; ++j)
    if (!(norms(j) > 0.0)) res.jacobian_rcond = 0.0;
  const std::string term =
      best_term == ceres::CONVERGENCE ? "converged" : "hit the iteration limit";
  auto not_identifiable = [&](const std::string& why) {
    res.status = FitStatus::kNotIdentifiable;
    // Parameter j is flagged when its relative standard-error factor
    // √(Σ_q V_jq²/s_q²) (s_q = σ_q/σ_max of the normalised Jacobian) exceeds
    // 1/identifiability_rcond: every parameter with a share in a near-null direction, not only
    // the largest components.
    std::vector<bool> flagged(nf, false);
    for (int j = 0; j < nf; ++j) {
      double factor = 0.0;
      for (int q = 0; q < nf; ++q) {
        const double sq = sv(0) > 0.0 ? sv(q) / sv(0) : 0.0;
        const double v = svd.matrixV()(j, q);
        if (v == 0.0) continue;
        factor = sq > 0.0 ? factor + v * v / (sq * sq) : INFINITY;
      }
      if (!(std::sqrt(factor) * options.identifiability_rcond < 1.0)) flagged[j] = true;
    }
    for (int j = 0; j < nf; ++j)
      if (!(norms(j) > 0.0)) flagged[j] = true;
    std::string names;
    for (int j = 0; j < nf; ++j)
      if (flagged[j]) {
        res.unidentifiable.push_back(params[free[j]].name);
        res.values[free[j]] = NAN;
        names += (names.empty() ? "" : ", ") + params[free[j]].name;
      }
    res.message = "not identifiable: " + why + "; parameters in the near-null space: " +
                  (names.empty() ? "(none isolated)" : names) +
                  ". Fix some of them or record a richer excitation.";
  };
  std::ostringstream rc;
  rc << res.jacobian_rcond;
  if (!(res.jacobian_rcond >= options.identifiability_rcond)) {
    not_identifiable("Jacobian reciprocal condition " + rc.str() + " < " +
                     std::to_string(options.identifiability_rcond));
    return finish(res);
  }

  // Covariance of the scaled parameters (J has full rank here), then to physical units.
  std::vector<double> theta = best;
  ceres::Problem cov_problem;
  for (int b = 0; b < model.NumBlocks(); ++b)
    cov_problem.AddResidualBlock(
        new RecordCost<Model>(&model, b, &params, &free, LossKind::kTrivial, 1.0), nullptr,
        theta.data());
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.num_threads = 1;
  co.apply_loss_function = false;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> blocks = {{theta.data(), theta.data()}};
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c_theta(nf, nf);
  if (!covariance.Compute(blocks, &cov_problem) ||
      !covariance.GetCovarianceBlock(theta.data(), theta.data(), c_theta.data())) {
    not_identifiable("ceres::Covariance found JᵀJ singular (rcond " + rc.str() + ")");
    return finish(res);
  }
  res.covariance.resize(nf, nf);
  for (int a = 0; a < nf; ++a)
    for (int b = 0; b < nf; ++b)
      res.covariance(a, b) = sigma2 * c_theta(a, b) * params[free[a]].scale * params[free[b]].scale;
  res.classic_std_errors.assign(params.size(), 0.0);
  for (int a = 0; a < nf; ++a) res.classic_std_errors[free[a]] = std::sqrt(res.covariance(a, a));
  if (options.std_errors == StdErrorKind::kSandwich) {
    res.std_error_method = "sandwich";
    res.hac_lag = options.hac_lag > 0 ? options.hac_lag : AutomaticHacLag(rc_res.rho, shortest);
    res.covariance = SandwichCovariance(jac, r, sizes, res.hac_lag);
  }
  res.correlation.resize(nf, nf);
  for (int a = 0; a < nf; ++a) {
    res.std_errors[free[a]] = std::sqrt(res.covariance(a, a));
    for (int b = 0; b < nf; ++b)
      res.correlation(a, b) =
          res.covariance(a, b) / std::sqrt(res.covariance(a, a) * res.covariance(b, b));
  }
  if (best_term == ceres::CONVERGENCE) {
    res.status = FitStatus::kConverged;
    res.message = "converged after " + std::to_string(res.iterations) + " iterations (start " +
                  std::to_string(res.best_start) + " of " + std::to_string(res.num_starts) + ")";
  } else {
    res.status = FitStatus::kNoConvergence;
    res.message = "the best start " + term + " (" + std::to_string(options.max_iterations) +
                  " iterations); values are the last iterate";
  }
  if (res.residuals_autocorrelated) {
    std::ostringstream w;
    w.precision(3);
    w << "; the residuals are strongly autocorrelated (lag-1 " << res.residual_lag1
      << ", Durbin–Watson " << res.durbin_watson << ")"
      << (res.std_error_method == "classic"
              ? ": the classic standard errors are too small (use the sandwich ones), and "
                "the model or its input interpolation may miss part of the data"
              : ": the model or its input interpolation may miss part of the data");
    res.message += w.str();
  }
  return finish(res);
}

/// RunFit of `model`, with metrics on the model that `make_validation(validation)` builds from the
/// validation records if there are any.
template <class Model, class Record, class MakeValidation>
FitResult RunFitWithValidation(const Model& model, const std::vector<Record>& validation,
                               const MakeValidation& make_validation,
                               std::vector<FitParameter> params, const FitOptions& options,
                               const std::string& model_name) {
  if (validation.empty())
    return RunFit<Model>(model, nullptr, std::move(params), options, model_name);
  const Model val = make_validation(validation);
  return RunFit(model, &val, std::move(params), options, model_name);
}

/// The public *Residuals functions: plain residuals and the Jacobian (free parameters, physical
/// units) at the parameters' values, copied to the outputs that are not null. Throws
/// ConfigError("config.parameters", ...) if the model output is not finite.
template <class Model>
void ModelResiduals(const Model& model, const std::vector<FitParameter>& params,
                    std::vector<double>* residuals, Eigen::MatrixXd* jacobian) {
  std::vector<double> r;
  Eigen::MatrixXd j;
  if (!EvaluateModel(model, params, &r, nullptr, &j))
    throw ConfigError("config.parameters", "the model output is not finite at these values");
  if (residuals) *residuals = std::move(r);
  if (jacobian) *jacobian = std::move(j);
}

}  // namespace activeseat::ident_detail
