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
  }
  return "unknown";
}

void Validate(const DesignOptions& o) {
  if (o.mode != DesignMode::kGammaOptimal && o.mode != DesignMode::kIsolation &&
      o.mode != DesignMode::kMinimumGain)
    throw ConfigError("mode", "unknown value");
  RequirePositive("gamma_rel_tol", o.gamma_rel_tol);
  RequireNonNegative("delta", o.delta);
  RequirePositive("second_pass_epsilon", o.second_pass_epsilon);
  RequireNonNegative("skyhook_N_s_per_m", o.skyhook_N_s_per_m);
  RequireNonNegative("damping_cancellation_N_s_per_m", o.damping_cancellation_N_s_per_m);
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
    d.target_gain = options.mode == DesignMode::kIsolation
                        ? IsolationTargetGain(spec, plant, options)
                        : Eigen::RowVector4d::Zero();
    const double gamma = (1.0 + options.delta) * d.gamma_min.gamma;
    d.second_pass =
        SolveTheorem2TargetGain(plant, spec, gamma, options.second_pass_epsilon, d.target_gain);
    step("second_pass");
    if (!d.second_pass.feasible()) {
      d.status = d.second_pass.status;
      d.message = "pass 2 (" + std::string(DesignModeName(options.mode)) +
                  " at gamma = " + FormatG(gamma) + ") failed: " + d.second_pass.message;
      return finish();
    }
    d.K = d.second_pass.K;
  }
  d.certification.level1 = CertifyGain(RhoRobustBox(spec, plant), d.K);
  step("level1");
  if (options.certify_full_box) {
    d.certification.level2 = CertifyGain(FullBox(spec, plant), d.K);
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
