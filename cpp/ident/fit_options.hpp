// Options shared by the component and plant fits (Ceres Levenberg–Marquardt, multi-start).
#pragma once

#include <cstdint>
#include <functional>

namespace activeseat {

/// Robust loss ρ applied to every residual r_k (one sample), scale a = FitOptions::loss_scale:
/// kTrivial ρ = r², kHuber ρ = r² (|r| <= a) or 2a|r| − a² (beyond), kCauchy ρ = a²·ln(1 + r²/a²).
/// The fit minimises ½·Σ ρ(r_k). Implemented as the square-root form r̃_k = sgn(r_k)·√ρ(r_k)
/// inside the residual, so the Gauss–Newton model is that of the reweighted problem.
enum class LossKind : int { kTrivial = 0, kHuber = 1, kCauchy = 2 };

/// How FitResult::std_errors and the covariance are estimated.
///  - kClassic: σ̂²·(JᵀJ)⁻¹ (ceres::Covariance), right for white residuals;
///  - kSandwich: the heteroskedasticity- and autocorrelation-consistent (Newey–West) sandwich
///    (JᵀJ)⁻¹·(Σ_l w_l Σ_k g_k g_{k−l}ᵀ)·(JᵀJ)⁻¹ with g_k = J_kᵀ·r_k, Bartlett weights
///    w_l = 1 − |l|/(L + 1) up to lag L = FitOptions::hac_lag, within each record. Honest when
///    the residuals are correlated (unmodelled dynamics, filtered sensor noise).
enum class StdErrorKind : int { kClassic = 0, kSandwich = 1 };

/// Progress report after each start of a multi-start fit: starts done, starts in total and the
/// best cost so far. Called on the fitting thread.
using FitProgressCallback = std::function<void(int done, int total, double best_cost)>;

/// Solver and multi-start options of FitComponent and FitPlant1Dof.
struct FitOptions {
  LossKind loss = LossKind::kTrivial;  ///< robust loss, see LossKind
  double loss_scale =
      1.0;  ///< a, in the unit of the residual (N or m), > 0. Only for Huber/Cauchy.
  int max_iterations = 200;            ///< Levenberg–Marquardt iterations per start, >= 1
  double function_tolerance = 1e-14;   ///< Ceres: stop when |Δcost|/cost < this, > 0
  double gradient_tolerance = 1e-14;   ///< Ceres: stop when max |projected gradient| < this, > 0
  double parameter_tolerance = 1e-12;  ///< Ceres: stop when |Δθ| < this·(|θ| + this), > 0
  /// Number of starts, >= 1: the first is the parameters' `value`, the others are drawn from
  /// [start_lower, start_upper] of each free parameter with a std::mt19937_64 seeded by `seed`.
  /// With several starts the search has two phases: every start runs at most
  /// `screening_iterations`, then the start with the lowest cost continues to convergence (up to
  /// max_iterations more). A single start runs to convergence directly.
  int num_starts = 1;
  int screening_iterations = 15;  ///< iterations per start in the screening phase, >= 1
  std::uint64_t seed = 1;         ///< seed of the multi-start draws
  /// Identifiability threshold: the fit is "not identifiable" when σ_min/σ_max of the Jacobian
  /// with unit-norm columns (free parameters) is below this, in (0, 1). 1e-6 means a parameter
  /// combination is determined 10⁶ times worse than the best one.
  double identifiability_rcond = 1e-6;
  FitProgressCallback progress;                      ///< optional, see FitProgressCallback
  StdErrorKind std_errors = StdErrorKind::kClassic;  ///< see StdErrorKind
  /// L of the sandwich, >= 0; 0 = automatic: twice the first lag at which the pooled residual
  /// autocorrelation falls below 0.1, at least the Newey–West rule ⌊4·(N/100)^(2/9)⌋, at most
  /// N/10 (N: samples of the shortest record).
  int hac_lag = 0;
};

/// Throws ConfigError("options.<field>", ...) for an invalid option.
void Validate(const FitOptions& options);

}  // namespace activeseat
