// The offline design procedure of math.md §3.7: γ_min (Theorem 2 over the ε grid), a second pass
// at γ = (1 + δ)·γ_min, and the certification levels of the resulting gain (Theorem 1).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>

#include "plant/plant_params.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/synthesis_result.hpp"
#include "synthesis/theorem1.hpp"

namespace activeseat {

/// What the second pass optimises once γ_min is known.
enum class DesignMode {
  /// The γ-optimal gain of pass 1 as it is. It tends to flatten T(f) near 1 and to isolate
  /// little above resonance (math.md §6 item 10).
  kGammaOptimal,
  /// Default. At γ = (1 + δ)·γ_min, the point of (32)–(33) whose gain is closest to an isolating
  /// target K_t (SolveTheorem2TargetGain): skyhook damping on the absolute velocity carried by x3
  /// and partial cancellation of the passive relative damping c_s, which transmits above
  /// resonance. The LMIs keep γ, τ̄ and the constraints certified; the target only selects
  /// among certified gains.
  kIsolation,
  /// At γ = (1 + δ)·γ_min, the smallest X-weighted gain (target K_t = 0): a gain bound.
  kMinimumGain,
  /// The deformation-scheduled law of issue 13, u = K(σ)·ξ with K(σ) = σ·K + (1 − σ)·K_stroke:
  /// SolveTheorem2ScheduledTargetGain at γ = (1 + δ)·γ_min with two targets, the isolation
  /// target K_t at σ = 1 and the stroke-keeping target K_t + ΔK_t at σ = 0 (relative stiffness
  /// and damping, StrokeTargetIncrement), one common Lyapunov matrix. Certified for every
  /// scheduling signal within [0, 1] (CheckTheorem1 with gain vertices).
  kScheduled,
};

/// Short lower-case name of `mode`, e.g. "isolation".
const char* DesignModeName(DesignMode mode);

/// Options of DesignController. Defaults: the isolation study of issue 3 (see
/// IsolationDesignSpec for the weights that go with them).
struct DesignOptions {
  DesignMode mode = DesignMode::kIsolation;  ///< what the second pass optimises
  /// Relative tolerance of the γ_min bisection [-], > 0. 1e-3.
  double gamma_rel_tol = 1e-3;
  /// δ of the second pass, γ = (1 + δ)·γ_min [-], >= 0. [study] 1.0: R over 2.5–3 Hz of the linear
  /// loop grows 0.43 / 0.61 / 0.73 / 0.80 for δ = 0.1 / 0.25 / 0.5 / 1 (x_rms 11 → 19 mm).
  double delta = 1.0;
  /// ε of the second pass [-], > 0. [study] 1: the pass-1 optimum ε (0.3 for the default) keeps
  /// the gain away from the target (R ≤ 0.70 even at δ = 9).
  double second_pass_epsilon = 1.0;
  /// c_sky, skyhook damping of the target at ρ = 1 [N·s/m], >= 0. [study] 1500.
  double skyhook_N_s_per_m = 1500.0;
  /// c_cancel, passive relative damping the target cancels [N·s/m], >= 0 (< c_s). [study] 250.
  double damping_cancellation_N_s_per_m = 250.0;
  /// Whether to attempt level 2 (Theorem 1 over the full box of FullBox, 32 vertices; slow).
  bool certify_full_box = true;

  // ---- kScheduled only: the stroke-keeping target and the runtime schedule -------------------
  /// k_stroke, relative stiffness the σ = 0 target adds [N/m], >= 0. [study] 4100 (100 V/m at
  /// k_u(h0) = 41 N/V: the seat follows platform motion below about 1.6 Hz).
  double stroke_stiffness_N_per_m = 4100.0;
  /// c_stroke, relative damping the σ = 0 target adds [N·s/m], >= 0. [study] 1640 (40 V·s/m).
  double stroke_damping_N_s_per_m = 1640.0;
  /// w_c, weight of the σ = 1 (comfort) target against the σ = 0 one in the second pass [-], > 0
  /// (SolveTheorem2ScheduledTargetGain's w_0; w_1 = 1): the common Lyapunov matrix cannot keep
  /// both vertices at their targets, and a larger w_c keeps the comfort gain nearer the
  /// isolation law at the cost of a weaker stroke vertex. [study] 1 (stroke_study.py: 10 kept
  /// the comfort vertex nearer but left end-stop contact on random 2 m/s² and 1.5 g shocks)
  double comfort_target_weight = 1.0;
  /// The schedule the controller file gets (AdaptiveWeightedConfig fields of the same names).
  GainSchedule gain_schedule = GainSchedule::kStoppingPoint;
  double schedule_width_m = 0.028;              ///< b_σ [m], > 0. [study]
  double schedule_exponent = 4.0;               ///< p [-], in [1, 16]. [study]
  double stopping_deceleration_m_per_s2 = 3.0;  ///< a_p [m/s²], > 0. [study]
};

/// Throws ConfigError naming the first invalid field.
void Validate(const DesignOptions& options);

/// The isolating target gain of DesignMode::kIsolation in physical units: with k̄ = k_u(h0) and
/// variant-B/low-pole x3 ≈ k1·ω_c·ρ·v_abs above k2·ω_c,
///   K_t = [0, c_cancel/k̄, −c_sky/(k̄·k1·ω_c), 0]   [V/m, V·s/m, V·s²/m, V/m].
Eigen::RowVector4d IsolationTargetGain(const DesignSpec& spec, const PlantParams& plant,
                                       const DesignOptions& options);

/// The stroke-keeping increment of the σ = 0 target of DesignMode::kScheduled, with
/// k̄ = k_u(h0): ΔK_t = [−k_stroke/k̄, −c_stroke/k̄, 0, 0] [V/m, V·s/m, V·s²/m, V/m].
Eigen::RowVector4d StrokeTargetIncrement(const PlantParams& plant, const DesignOptions& options);

/// Certification levels of a gain (issue 3), never more than was proven.
struct CertificationLevels {
  CertificationResult level1;  ///< Theorem 1 over RhoRobustBox (ρ interval, k_u range, nominal)
  CertificationResult level2;  ///< Theorem 1 over FullBox (kNotRun if not attempted)
  /// The highest of 1 and 2 reached in sequence (0 if level 1 fails). Level 3 (frozen-vertex a
  /// posteriori checks) is reported separately.
  int highest() const { return level1.certified() ? (level2.certified() ? 2 : 1) : 0; }
};

/// Result of DesignController. Starts at kNotRun.
struct ControllerDesign {
  SynthesisStatus status = SynthesisStatus::kNotRun;  ///< outcome of the design
  std::string message = "design not run";             ///< what happened, in words
  DesignSpec spec;                                    ///< the spec the gain was synthesised on
  DesignOptions options;                              ///< the options used
  SynthesisResult gamma_min;                          ///< pass 1: γ_min over spec.epsilon_grid
  SynthesisResult second_pass;                        ///< pass 2 (kNotRun for kGammaOptimal)
  Eigen::RowVector4d K = Eigen::RowVector4d::Constant(std::nan(""));  ///< the designed gain
  Eigen::RowVector4d target_gain = Eigen::RowVector4d::Zero();        ///< K_t of pass 2
  /// kScheduled: the gain at σ = 0 (NaN otherwise) and its target K_t + ΔK_t (zero otherwise).
  Eigen::RowVector4d K_stroke = Eigen::RowVector4d::Constant(std::nan(""));
  /// KScheduled: K_t + ΔK_t of σ = 0.
  Eigen::RowVector4d target_gain_stroke = Eigen::RowVector4d::Zero();
  CertificationLevels certification;  ///< levels 1 and 2 of K
  double total_time_s = 0.0;          ///< wall-clock time of the whole design [s]
  bool ok() const { return status == SynthesisStatus::kFeasible; }
  /// Whether the design is the scheduled law (K and K_stroke).
  bool scheduled() const { return options.mode == DesignMode::kScheduled; }
  /// {K} or, scheduled, {K, K_stroke}: the gain vertices the certificate covers.
  GainVertices gain_vertices() const {
    return scheduled() ? GainVertices{K, K_stroke} : GainVertices{K};
  }
};

/// Progress callback: a stage name ("gamma_min", "second_pass", "level1", "level2"), the number
/// of stages done and the total.
using DesignProgress = std::function<void(const std::string& stage, int done, int total)>;

/// The whole offline design: pass 1 MinimizeGamma(plant, spec); pass 2 per options.mode at
/// γ = (1 + δ)·γ_min and ε = second_pass_epsilon; then CertifyGain on RhoRobustBox(spec) and,
/// if asked, FullBox(spec). The status is kFeasible iff a gain was synthesised and level 1 holds;
/// infeasible passes are statuses with the reason in `message`. Throws ConfigError only for
/// invalid input.
ControllerDesign DesignController(const PlantParams& plant, const DesignSpec& spec,
                                  const DesignOptions& options = {},
                                  const DesignProgress& progress = nullptr);

/// Certification levels 1 and 2 of any gain K for the weights of `spec` (CertifyGain).
CertificationLevels CertifyLevels(const PlantParams& plant, const DesignSpec& spec,
                                  const Eigen::RowVector4d& K, bool certify_full_box = true);
/// CertifyLevels of a scheduled gain (its gain vertices).
CertificationLevels CertifyLevels(const PlantParams& plant, const DesignSpec& spec,
                                  const GainVertices& K, bool certify_full_box = true);

}  // namespace activeseat
