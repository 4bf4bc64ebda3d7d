#include "synthesis/scheduled_posterior.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "common/config_error.hpp"
#include "synthesis/augmented_system.hpp"
#include "synthesis/gamma_search.hpp"

namespace activeseat {

Eigen::RowVector4d FrozenGain(const GainVertices& K_vertices, double sigma) {
  if (K_vertices.empty() || K_vertices.size() > 2)
    throw ConfigError("K_vertices", "has " + std::to_string(K_vertices.size()) +
                                        " gains (a schedule has 1 or 2)");
  if (!(sigma >= 0.0 && sigma <= 1.0))
    throw ConfigError("sigma", "= " + FormatValue(sigma) + " (must be in [0, 1])");
  if (K_vertices.size() == 1) return K_vertices.front();
  return sigma * K_vertices[0] + (1.0 - sigma) * K_vertices[1];
}

PosteriorCheckResult CheckPosteriorScheduled(const GainVertices& K_vertices, const DesignSpec& spec,
                                             const PosteriorCheckOptions& options,
                                             std::vector<double> sigma_grid,
                                             const std::vector<double>& rho_grid) {
  if (K_vertices.size() == 1 && rho_grid.empty())
    return CheckPosterior(K_vertices.front(), spec, options);
  if (K_vertices.size() == 1) sigma_grid = {1.0};
  if (sigma_grid.empty())
    for (int k = 0; k <= 8; ++k) sigma_grid.push_back(k / 8.0);
  std::vector<DesignSpec> specs;
  const Interval rho = RhoBounds(spec);
  for (size_t j = 0; j < rho_grid.size(); ++j) {
    if (!(rho_grid[j] >= rho.min && rho_grid[j] <= rho.max))
      throw ConfigError("rho_grid[" + std::to_string(j) + "]",
                        "= " + FormatValue(rho_grid[j]) + " (outside [" + FormatValue(rho.min) +
                            ", " + FormatValue(rho.max) + "])");
    DesignSpec s = spec;
    s.a_rho = rho_grid[j];
    s.rho_interval = RhoInterval::kGlobal;
    specs.push_back(s);
  }
  if (specs.empty()) specs.push_back(spec);
  // The frozen checks are independent: they run on up to hardware_concurrency threads and are
  // merged below in grid order, so the result does not depend on the number of threads.
  const auto t_start = std::chrono::steady_clock::now();
  const size_t n_jobs = specs.size() * sigma_grid.size();
  std::vector<PosteriorCheckResult> results(n_jobs);
  std::vector<std::exception_ptr> errors(n_jobs);
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i; (i = next.fetch_add(1)) < n_jobs;) {
      try {
        const double sigma = sigma_grid[i % sigma_grid.size()];
        results[i] =
            CheckPosterior(FrozenGain(K_vertices, sigma), specs[i / sigma_grid.size()], options);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const size_t n_threads =
      std::min<size_t>(n_jobs, std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (size_t k = 1; k < n_threads; ++k) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);

  PosteriorCheckResult out;
  int severity = -1;  // 0 passed, 1 not converged, 2 failed
  double worst_sigma = 1.0, worst_rho = NAN;
  size_t i = 0;
  for (size_t j = 0; j < specs.size(); ++j)
    for (double sigma : sigma_grid) {
      const PosteriorCheckResult& r = results[i++];
      const int sev = r.status == PosteriorStatus::kFailed         ? 2
                      : r.status == PosteriorStatus::kNotConverged ? 1
                                                                   : 0;
      if (severity < 0) {
        out = r;  // flags, maxima and grids of the first σ
        out.vertices.clear();
        out.covered_count = 0;
        out.elapsed_s = out.stability_time_s = out.hinf_time_s = out.peak_time_s = 0.0;
      } else {
        out.all_stable = out.all_stable && r.all_stable;
        out.hinf_within_gamma = out.hinf_within_gamma && r.hinf_within_gamma;
        out.within_limits = out.within_limits && r.within_limits;
        out.all_converged = out.all_converged && r.all_converged;
        auto worst = [](double& a, double b) {
          a = std::isnan(b) ? a : std::isnan(a) ? b : std::max(a, b);
        };
        worst(out.max_real, r.max_real);
        worst(out.max_hinf_covered, r.max_hinf_covered);
        worst(out.max_hinf, r.max_hinf);
        worst(out.max_u_peak_V, r.max_u_peak_V);
        worst(out.max_x_peak_m, r.max_x_peak_m);
      }
      if (sev > severity) {
        severity = sev;
        worst_sigma = sigma;
        worst_rho = rho_grid.empty() ? NAN : rho_grid[j];
        out.status = r.status;
        out.message = r.message;
      }
      out.vertices.insert(out.vertices.end(), r.vertices.begin(), r.vertices.end());
      out.covered_count += r.covered_count;
      out.stability_time_s += r.stability_time_s;
      out.hinf_time_s += r.hinf_time_s;
      out.peak_time_s += r.peak_time_s;
    }
  out.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  out.K = K_vertices.front();
  out.message =
      "frozen sigma grid of " + std::to_string(sigma_grid.size()) + " points in [" +
      FormatG(sigma_grid.front()) + ", " + FormatG(sigma_grid.back()) + "]" +
      (rho_grid.empty() ? std::string()
                        : " x frozen rho grid of " + std::to_string(rho_grid.size()) + " points") +
      " (worst sigma = " + FormatG(worst_sigma) +
      (rho_grid.empty() ? std::string() : ", rho = " + FormatG(worst_rho)) + "): " + out.message;
  return out;
}

}  // namespace activeseat
