#include "synthesis/controller_design.hpp"

#include <chrono>

#include "common/config_error.hpp"
#include "plant/scissor.hpp"
#include "synthesis/gamma_search.hpp"
#include "synthesis/theorem2.hpp"

namespace activeseat {

const char* DesignModeName(DesignMode mode) {
  switch (mode) {
    case DesignMode::kGammaOptimal:
      return "gamma_optimal";
    case DesignMode::kIsolation:
      return "isolation";
    case DesignMode::kMinimumGain:
      return "minimum_gain";
    case DesignMode::kScheduled:
      return "scheduled";
  }
  return "unknown";
}

void Validate(const DesignOptions& o) {
  if (o.mode != DesignMode::kGammaOptimal && o.mode != DesignMode::kIsolation &&
      o.mode != DesignMode::kMinimumGain && o.mode != DesignMode::kScheduled)
    throw ConfigError("mode", "unknown value");
  RequirePositive("gamma_rel_tol", o.gamma_rel_tol);
  RequireNonNegative("delta", o.delta);
  RequirePositive("second_pass_epsilon", o.second_pass_epsilon);
  RequireNonNegative("skyhook_N_s_per_m", o.skyhook_N_s_per_m);
  RequireNonNegative("damping_cancellation_N_s_per_m", o.damping_cancellation_N_s_per_m);
  RequireNonNegative("stroke_stiffness_N_per_m", o.stroke_stiffness_N_per_m);
  RequireFinite("stroke_stiffness_N_per_m", o.stroke_stiffness_N_per_m);
  RequireNonNegative("stroke_damping_N_s_per_m", o.stroke_damping_N_s_per_m);
  RequireFinite("stroke_damping_N_s_per_m", o.stroke_damping_N_s_per_m);
  RequirePositive("comfort_target_weight", o.comfort_target_weight);
  RequireFinite("comfort_target_weight", o.comfort_target_weight);
  // The schedule fields are checked where the controller uses them (Validate of
  // AdaptiveWeightedConfig); a schedule without a scheduled gain is meaningless.
  if (o.mode == DesignMode::kScheduled && o.gain_schedule == GainSchedule::kConstant)
    throw ConfigError("gain_schedule", "= constant (the scheduled mode needs a schedule)");
}

Eigen::RowVector4d StrokeTargetIncrement(const PlantParams& plant, const DesignOptions& options) {
  Validate(options);
  const double k_u = Scissor(plant.scissor).ForceGain(plant.scissor.h0_m);
  return Eigen::RowVector4d(-options.stroke_stiffness_N_per_m / k_u,
                            -options.stroke_damping_N_s_per_m / k_u, 0.0, 0.0);
}

Eigen::RowVector4d IsolationTargetGain(const DesignSpec& spec, const PlantParams& plant,
                                       const DesignOptions& options) {
  Validate(spec);
  Validate(options);
  const double k_u = Scissor(plant.scissor).ForceGain(plant.scissor.h0_m);
  return Eigen::RowVector4d(0.0, options.damping_cancellation_N_s_per_m / k_u,
                            -options.skyhook_N_s_per_m / (k_u * spec.k1 * spec.omega_c_rad_per_s),
                            0.0);
}

CertificationLevels CertifyLevels(const PlantParams& plant, const DesignSpec& spec,
                                  const Eigen::RowVector4d& K, bool certify_full_box) {
  CertificationLevels levels;
  levels.level1 = CertifyGain(RhoRobustBox(spec, plant), K);
  if (certify_full_box) levels.level2 = CertifyGain(FullBox(spec, plant), K);
  return levels;
}

CertificationLevels CertifyLevels(const PlantParams& plant, const DesignSpec& spec,
                                  const GainVertices& K, bool certify_full_box) {
  CertificationLevels levels;
  levels.level1 = CertifyGain(RhoRobustBox(spec, plant), K);
  if (certify_full_box) levels.level2 = CertifyGain(FullBox(spec, plant), K);
  return levels;
}

ControllerDesign DesignController(const PlantParams& plant, const DesignSpec& spec,
                                  const DesignOptions& options, const DesignProgress& progress) {
  Validate(plant);
  Validate(spec);
  Validate(options);
  const auto t0 = std::chrono::steady_clock::now();
  ControllerDesign d;
  d.spec = spec;
  d.options = options;
  const int total = 2 + (options.mode != DesignMode::kGammaOptimal) + options.certify_full_box;
  int done = 0;
  auto step = [&](const char* stage) {
    if (progress) progress(stage, ++done, total);
  };
  auto finish = [&]() {
    d.total_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return d;
  };

  d.gamma_min = MinimizeGamma(plant, spec, options.gamma_rel_tol);
  step("gamma_min");
  if (!d.gamma_min.feasible()) {
    d.status = d.gamma_min.status;
    d.message = "pass 1 (gamma_min) failed: " + d.gamma_min.message;
    return finish();
  }
  if (options.mode == DesignMode::kGammaOptimal) {
    d.K = d.gamma_min.K;
  } else {
    d.target_gain = options.mode != DesignMode::kMinimumGain
                        ? IsolationTargetGain(spec, plant, options)
                        : Eigen::RowVector4d::Zero();
    const double gamma = (1.0 + options.delta) * d.gamma_min.gamma;
    if (options.mode == DesignMode::kScheduled) {
      d.target_gain_stroke = d.target_gain + StrokeTargetIncrement(plant, options);
      d.second_pass = SolveTheorem2ScheduledTargetGain(
          plant, spec, gamma, options.second_pass_epsilon, {d.target_gain, d.target_gain_stroke},
          {options.comfort_target_weight, 1.0});
    } else {
      d.second_pass =
          SolveTheorem2TargetGain(plant, spec, gamma, options.second_pass_epsilon, d.target_gain);
    }
    step("second_pass");
    if (!d.second_pass.feasible()) {
      d.status = d.second_pass.status;
      d.message = "pass 2 (" + std::string(DesignModeName(options.mode)) +
                  " at gamma = " + FormatG(gamma) + ") failed: " + d.second_pass.message;
      return finish();
    }
    d.K = d.second_pass.K;
    if (d.scheduled()) d.K_stroke = d.second_pass.K_vertices.at(1);
  }
  d.certification.level1 = CertifyGain(RhoRobustBox(spec, plant), d.gain_vertices());
  step("level1");
  if (options.certify_full_box) {
    d.certification.level2 = CertifyGain(FullBox(spec, plant), d.gain_vertices());
    step("level2");
  }
  const CertificationLevels& c = d.certification;
  if (!c.level1.certified()) {
    d.status = SynthesisStatus::kInfeasible;
    d.message = "the designed gain is not certified at level 1: " + c.level1.message;
    return finish();
  }
  d.status = SynthesisStatus::kFeasible;
  d.message = std::string(DesignModeName(options.mode)) +
              " design: gamma_min = " + FormatG(d.gamma_min.gamma) +
              " (epsilon = " + FormatG(d.gamma_min.epsilon) +
              "); level 1 certified gamma = " + FormatG(c.level1.gamma) + "; level 2 " +
              (!options.certify_full_box ? std::string("not attempted")
               : c.level2.certified()    ? "certified gamma = " + FormatG(c.level2.gamma)
                                         : std::string("not reached"));
  return finish();
}

}  // namespace activeseat
