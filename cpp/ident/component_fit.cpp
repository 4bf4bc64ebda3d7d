#include "ident/component_fit.hpp"

#include <cmath>
#include <string>

#include "common/config_error.hpp"
#include "ident/bouc_wen_step.hpp"
#include "ident/ceres_fit.hpp"
#include "ident/fine_grid.hpp"
#include "ident/record_checks.hpp"
#include "ident/smoothed_derivative.hpp"
#include "plant/plant_params.hpp"

namespace activeseat {

namespace {

enum ComponentIndex : int { kFc = 0, kVeps, kCh, kAlpha, kA, kBeta, kGamma, kN, kK0, kF0, kCount };

constexpr int kMinRecordSamples = 8;

// A record prepared for the model: rate samples and the rate on the RK4 sub-grid.
struct PreparedComponent {
  std::vector<double> time, x, rate, force, rate_fine;
};

class ComponentModel {
 public:
  ComponentModel(std::vector<PreparedComponent> recs, int substeps, bool n_free)
      : recs_(std::move(recs)), substeps_(substeps), n_free_(n_free) {}

  int NumBlocks() const { return static_cast<int>(recs_.size()); }
  int BlockSize(int b) const { return static_cast<int>(recs_[b].time.size()); }
  const std::vector<double>& Measured(int b) const { return recs_[b].force; }

  template <class T>
  bool Predict(int b, const T* p, T* f, T* z_out = nullptr) const {
    using std::tanh;
    const PreparedComponent& r = recs_[b];
    const int n = static_cast<int>(r.time.size());
    const int s_per = substeps_;
    const int p_fine = 2 * s_per;
    T z(0.0);
    for (int k = 0; k < n; ++k) {
      const T v(r.rate[k]);
      f[k] = p[kK0] * r.x[k] + p[kF0] + p[kFc] * tanh(v / p[kVeps]) + p[kCh] * v + p[kAlpha] * z;
      if (z_out) z_out[k] = z;
      if (!std::isfinite(ident_detail::ScalarOf(f[k]))) return false;
      if (k + 1 == n) break;
      const double h = (r.time[k + 1] - r.time[k]) / s_per;
      const double* vf = r.rate_fine.data() + static_cast<std::size_t>(k) * p_fine;
      for (int s = 0; s < s_per; ++s) {
        const T v0(vf[2 * s]), vm(vf[2 * s + 1]), v1(vf[2 * s + 2]);
        const T k1 = Rate(v0, z, p);
        const T k2 = Rate(vm, z + (0.5 * h) * k1, p);
        const T k3 = Rate(vm, z + (0.5 * h) * k2, p);
        const T k4 = Rate(v1, z + h * k3, p);
        z = z + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
    }
    return true;
  }

  const PreparedComponent& record(int b) const { return recs_[b]; }

 private:
  template <class T>
  T Rate(const T& v, const T& z, const T* p) const {
    return ident_detail::BoucWenRateN(v, z, p[kA], p[kBeta], p[kGamma], p[kN], n_free_);
  }

  std::vector<PreparedComponent> recs_;
  int substeps_;
  bool n_free_;
};

void ValidateConfig(const ComponentFitConfig& c) {
  RequireParameterLayout(c.parameters, DefaultComponentParameters(), "config.parameters",
                         "the component model");
  RequirePositiveLowerBound(c.parameters, kVeps, "config.parameters");
  if (c.parameters[kN].lower < 1.0 && !c.parameters[kN].fixed)
    throw ConfigError("config.parameters.n.lower",
                      "= " + FormatValue(c.parameters[kN].lower) + " (must be >= 1)");
  if (c.parameters[kN].value < 1.0)
    throw ConfigError("config.parameters.n.value",
                      "= " + FormatValue(c.parameters[kN].value) + " (must be >= 1)");
  RequireSubsteps("config.substeps", c.substeps);
  if (c.rate_half_window < 1 || c.rate_half_window > 1000)
    throw ConfigError("config.rate_half_window",
                      "= " + std::to_string(c.rate_half_window) + " (must be 1..1000)");
}

// `for_fit`: the record must have a varying force and motion (a prediction needs no force and
// takes any motion).
PreparedComponent Prepare(const ComponentRecord& r, const std::string& field,
                          const ComponentFitConfig& c, bool for_fit = true) {
  RequireLoggedTime(field + ".time_s", r.time_s, kMinRecordSamples, true);
  const std::size_t n = r.time_s.size();
  RequireLoggedSignal(field + ".deformation_m", r.deformation_m, n);
  if (for_fit || !r.force_N.empty()) RequireLoggedSignal(field + ".force_N", r.force_N, n);
  if (!r.deformation_rate_m_per_s.empty())
    RequireLoggedSignal(field + ".deformation_rate_m_per_s", r.deformation_rate_m_per_s, n);
  if (for_fit) {
    RequireVaryingSignal(field + ".deformation_m", r.deformation_m);
    RequireVaryingSignal(field + ".force_N", r.force_N);
  }
  PreparedComponent p;
  p.time = r.time_s;
  p.x = r.deformation_m;
  p.force = r.force_N.empty() ? std::vector<double>(n, 0.0) : r.force_N;
  p.rate = r.deformation_rate_m_per_s.empty()
               ? SmoothedDerivative(r.time_s, r.deformation_m, c.rate_half_window)
               : r.deformation_rate_m_per_s;
  if (for_fit) RequireVaryingSignal(field + ".deformation_rate_m_per_s", p.rate);
  p.rate_fine = FineGrid(p.rate, 2 * c.substeps);
  return p;
}

ComponentModel MakeModel(const std::vector<ComponentRecord>& recs, const std::string& field,
                         const ComponentFitConfig& c, bool for_fit = true) {
  std::vector<PreparedComponent> prepared;
  for (std::size_t i = 0; i < recs.size(); ++i)
    prepared.push_back(Prepare(recs[i], field + "[" + std::to_string(i) + "]", c, for_fit));
  return ComponentModel(std::move(prepared), c.substeps, !c.parameters[kN].fixed);
}

}  // namespace

std::vector<FitParameter> DefaultComponentParameters() {
  // Starting values of the nominal plant (PlantParams' defaults); bounds and ranges are the fit's.
  const FrictionParams f;
  const BoucWenParams bw;
  // name, value, lower, upper, fixed, scale, start_lo, start_hi
  return {
      MakeFitParameter("f_c_N", f.f_c_N, 0.0, 1e4, false, 10.0, 2.0, 200.0),
      MakeFitParameter("v_eps_m_per_s", f.v_eps_m_per_s, 1e-5, 0.1, false, 0.005, 1e-3, 0.02),
      MakeFitParameter("c_h_N_s_per_m", bw.c_h_N_s_per_m, 0.0, 1e5, false, 100.0, 20.0, 2000.0),
      MakeFitParameter("alpha_N_per_m", bw.alpha_N_per_m, 0.0, 1e6, false, 1000.0, 200.0, 2e4),
      MakeFitParameter("A", bw.A, 1e-3, 1e3, true, 1.0, 0.5, 2.0),
      MakeFitParameter("beta_per_m", bw.beta_per_m, -1e4, 1e4, false, 100.0, 0.0, 1000.0),
      MakeFitParameter("gamma_per_m", bw.gamma_per_m, -1e4, 1e4, false, 100.0, -500.0, 500.0),
      MakeFitParameter("n", bw.n, 1.0, 4.0, true, 1.0, 1.0, 2.0),
      MakeFitParameter("k0_N_per_m", 0.0, -1e6, 1e6, true, 1000.0, -1e3, 1e3),
      MakeFitParameter("f0_N", 0.0, -1e4, 1e4, true, 10.0, -10.0, 10.0),
  };
}

FitResult FitComponent(const std::vector<ComponentRecord>& fit,
                       const std::vector<ComponentRecord>& validation,
                       const ComponentFitConfig& config, const FitOptions& options) {
  ValidateConfig(config);
  Validate(options);
  if (fit.empty()) throw ConfigError("fit", "no record given");
  const ComponentModel model = MakeModel(fit, "fit", config);
  return ident_detail::RunFitWithValidation(
      model, validation,
      [&](const std::vector<ComponentRecord>& v) { return MakeModel(v, "validation", config); },
      config.parameters, options, "component");
}

ComponentPrediction PredictComponent(const ComponentRecord& record,
                                     const ComponentFitConfig& config,
                                     const std::vector<double>& values) {
  ValidateConfig(config);
  RequireParameterValues(values, config.parameters);
  const ComponentModel model = MakeModel({record}, "record", config, false);
  const int n = model.BlockSize(0);
  ComponentPrediction out;
  out.force_N.assign(n, NAN);
  out.hysteresis_state.assign(n, NAN);
  model.Predict<double>(0, values.data(), out.force_N.data(), out.hysteresis_state.data());
  out.deformation_rate_m_per_s = model.record(0).rate;
  return out;
}

void ComponentResiduals(const std::vector<ComponentRecord>& records,
                        const ComponentFitConfig& config, std::vector<double>* residuals,
                        Eigen::MatrixXd* jacobian) {
  ValidateConfig(config);
  if (records.empty()) throw ConfigError("records", "no record given");
  const ComponentModel model = MakeModel(records, "records", config);
  ident_detail::ModelResiduals(model, config.parameters, residuals, jacobian);
}

}  // namespace activeseat
