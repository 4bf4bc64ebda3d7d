// Component fit: friction and Bouc–Wen hysteresis from force–motion tests (math.md §4, eqs.
// 42–43; the paper's Figure 3 experiment).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "ident/fit_options.hpp"
#include "ident/fit_parameter.hpp"
#include "ident/fit_result.hpp"

namespace activeseat {

/// One force–motion record of the dissipative element (log schema "component", see
/// python/activeseat/io.py). Uniformly sampled (steps within 1 %), strictly increasing time.
struct ComponentRecord {
  std::string name;                   ///< label for messages, e.g. the file name
  std::vector<double> time_s;         ///< t_k [s]
  std::vector<double> deformation_m;  ///< x_k, suspension deformation [m]
  /// ẋ_k [m/s]; empty: derived from deformation_m by SmoothedDerivative with
  /// ComponentFitConfig::rate_half_window.
  std::vector<double> deformation_rate_m_per_s;
  std::vector<double> force_N;  ///< measured force of the element, positive opposing extension [N]
};

/// The component model's parameters in order, with their defaults (initial values from
/// data/params/paper_nominal.toml), bounds [lower, upper], fixed flag, scale and multi-start
/// range [start_lower, start_upper]:
///
/// | name          | value | bounds        | fixed | scale | start range  | eq. |
/// |---------------|-------|---------------|-------|-------|--------------|-----|
/// | f_c_N         | 40    | [0, 1e4]      | no    | 10    | [2, 200]     | 42  |
/// | v_eps_m_per_s | 0.005 | [1e-5, 0.1]   | no    | 0.005 | [1e-3, 0.02] | 42  |
/// | c_h_N_s_per_m | 426   | [0, 1e5]      | no    | 100   | [20, 2000]   | 43  |
/// | alpha_N_per_m | 4000  | [0, 1e6]      | no    | 1000  | [200, 2e4]   | 43  |
/// | A             | 1     | [1e-3, 1e3]   | yes   | 1     | [0.5, 2]     | 43  |
/// | beta_per_m    | 150   | [-1e4, 1e4]   | no    | 100   | [0, 1000]    | 43  |
/// | gamma_per_m   | 50    | [-1e4, 1e4]   | no    | 100   | [-500, 500]  | 43  |
/// | n             | 1     | [1, 4]        | yes   | 1     | [1, 2]       | 43  |
/// | k0_N_per_m    | 0     | [-1e6, 1e6]   | yes   | 1000  | [-1e3, 1e3]  | 43+ |
/// | f0_N          | 0     | [-1e4, 1e4]   | yes   | 10    | [-10, 10]    | 43+ |
///
/// β and γ take either sign (γ < 0 with |γ| > β gives hardening loops without saturation). Only
/// α·A is identifiable, hence A is fixed at 1; free it only with α fixed.
std::vector<FitParameter> DefaultComponentParameters();

/// The component model and its discretisation.
///   F̂_k = k0·x_k + f0 + f_c·tanh(ẋ_k/v_ε) + c_h·ẋ_k + α·z_k,
///   ż = A·ẋ − β·|ẋ|·|z|^(n−1)·z − γ·ẋ·|z|^n,  z(t_0) = 0,
/// z integrated along the measured rate by `substeps` classical RK4 steps per sample interval,
/// with ẋ between samples from the four-point cubic (Catmull–Rom) interpolant of the samples
/// (linear in the first and last interval). Autodiff (ceres::Jet) runs through the integrator.
struct ComponentFitConfig {
  std::vector<FitParameter> parameters = DefaultComponentParameters();  ///< the model's parameters
  int substeps = 1;          ///< RK4 steps per sample interval, 1..100
  int rate_half_window = 5;  ///< m of SmoothedDerivative when a record has no rate, 1..1000
};

/// The model's output along one record for given parameter values (order of config.parameters).
struct ComponentPrediction {
  std::vector<double> force_N;                   ///< F̂_k [N]
  std::vector<double> hysteresis_state;          ///< z_k [m^(1/n)·…, m for n = 1 and A = 1]
  std::vector<double> deformation_rate_m_per_s;  ///< ẋ_k used (measured or derived) [m/s]
};

/// Fits the component model to `fit` records (jointly; each starts at z = 0) and reports NRMSE
/// and R² of the force on `validation` records (may be empty). Throws ConfigError naming the
/// record field for NaN, unsorted or repeated time, mismatched lengths, a record shorter than 8
/// samples, constant deformation or force, and for invalid parameters, config or options. The
/// outcome (converged, no convergence, not identifiable, failed) is FitResult::status.
FitResult FitComponent(const std::vector<ComponentRecord>& fit,
                       const std::vector<ComponentRecord>& validation,
                       const ComponentFitConfig& config, const FitOptions& options);

/// Evaluates the model along `record` at `values` (one per config.parameters entry). The record
/// needs no force (force_N may be empty) and its motion may be constant.
ComponentPrediction PredictComponent(const ComponentRecord& record,
                                     const ComponentFitConfig& config,
                                     const std::vector<double>& values);

/// Residuals F̂ − F of all records stacked, and their Jacobian with respect to the free
/// parameters (columns in the order of the free entries of config.parameters, physical units)
/// by the same autodiff the fit uses, at the parameters' `value`s. For testing and diagnostics.
void ComponentResiduals(const std::vector<ComponentRecord>& records,
                        const ComponentFitConfig& config, std::vector<double>* residuals,
                        Eigen::MatrixXd* jacobian);

}  // namespace activeseat
