// The outcome of an identification fit (component or plant).
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

namespace activeseat {

/// Status of a fit. Starts at kNotRun.
enum class FitStatus : int {
  kNotRun = 0,
  kConverged = 1,        ///< Ceres converged and the Jacobian has full rank: values are valid
  kNoConvergence = 2,    ///< the iteration limit was hit; values are the last iterate
  kNotIdentifiable = 3,  ///< converged, but the Jacobian is rank-deficient (see `message`)
  kFailed = 4,           ///< the solver failed (e.g. non-finite model output at every start)
};

/// Name of a FitStatus ("not_run", "converged", ...).
const char* FitStatusName(FitStatus status);

/// Result of FitComponent / FitPlant1Dof. Vectors indexed like `names` hold every parameter (free
/// and fixed); the covariance and correlation matrices are over `free_names` only.
struct FitResult {
  FitStatus status = FitStatus::kNotRun;  ///< outcome of the fit
  std::string message;                    ///< what happened, in words
  std::string model;                      ///< "component" or "plant_1dof"
  std::vector<std::string> names;         ///< all parameters, in the model's order
  std::vector<double> values;             ///< fitted (or fixed) values; NaN where not identifiable
  /// Standard errors [unit of the name] by FitOptions::std_errors: √diag(σ̂²·(JᵀJ)⁻¹) from
  /// ceres::Covariance, with σ̂² = Σr²/(N − p), or the sandwich; 0 for fixed parameters, NaN
  /// when not identifiable.
  std::vector<double> std_errors;
  /// The classic √diag(σ̂²·(JᵀJ)⁻¹) whatever FitOptions::std_errors (equal to std_errors for
  /// kClassic).
  std::vector<double> classic_std_errors;
  std::string std_error_method = "classic";  ///< "classic" or "sandwich"
  int hac_lag = 0;                           ///< L used by the sandwich (0 for classic)
  std::vector<bool> fixed;                   ///< true for parameters held fixed
  std::vector<std::string> free_names;       ///< the fitted parameters
  Eigen::MatrixXd covariance;   ///< over free_names [units of the names]; empty if not known
  Eigen::MatrixXd correlation;  ///< over free_names [-]; empty if not known
  /// Names of the free parameters in the near-null space of the Jacobian (kNotIdentifiable).
  std::vector<std::string> unidentifiable;
  double cost = 0.0;          ///< final ½·Σρ(r_k) of the fit data (with the robust loss)
  double residual_std = 0.0;  ///< σ̂ = √(Σr²/(N − p)) on the fit data [unit of the residual]
  /// NRMSE = RMS(ŷ − y)/(max y − min y) and R² = 1 − Σ(ŷ − y)²/Σ(y − ȳ)² on the fit data.
  double fit_nrmse = 0.0;
  double fit_r2 = 0.0;            ///< R² on the fit records [-]
  double validation_nrmse = 0.0;  ///< the same on the validation records; NaN if none given
  double validation_r2 = 0.0;     ///< R² on the validation records [-]
  double jacobian_rcond = 0.0;    ///< σ_min/σ_max of the column-normalised Jacobian [-]
  /// Durbin–Watson statistic of the fit residuals, Σ(r_k − r_{k−1})²/Σr_k² within records
  /// (≈ 2 for white residuals, → 0 for strongly positively correlated ones) [-].
  double durbin_watson = NAN;
  double residual_lag1 = NAN;  ///< lag-1 autocorrelation of the residuals, within records [-]
  /// True when |residual_lag1| > 0.5 (Durbin–Watson < 1): the classic standard errors are then
  /// too small; use StdErrorKind::kSandwich or a richer model (see `message`).
  bool residuals_autocorrelated = false;
  int failed_starts = 0;  ///< starts whose solve failed (e.g. non-finite model output)
  /// Ceres/glog lines logged during the fit ("WARNING: ..."), kept off stderr.
  std::vector<std::string> solver_log;
  int num_residuals = 0;     ///< N, samples of the fit data
  int iterations = 0;        ///< Levenberg–Marquardt iterations of the winning start
  int total_iterations = 0;  ///< over all starts
  int num_starts = 0;        ///< starts run
  int best_start = -1;       ///< index of the winning start (0 = the given initial values)
  double wall_time_s = 0.0;  ///< total time of the fit, all starts and the covariance [s]

  /// Value of parameter `name`; throws ConfigError for an unknown name.
  double Value(const std::string& name) const;
  /// Standard error of parameter `name`; throws ConfigError for an unknown name.
  double StdError(const std::string& name) const;
};

}  // namespace activeseat
