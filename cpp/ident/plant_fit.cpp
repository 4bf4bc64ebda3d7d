#include "ident/plant_fit.hpp"

#include <cmath>
#include <string>

#include "common/config_error.hpp"
#include "ident/bouc_wen_step.hpp"
#include "ident/ceres_fit.hpp"
#include "ident/fine_grid.hpp"
#include "ident/record_checks.hpp"

namespace activeseat {

namespace {

enum PlantIndex : int { kM = 0, kK, kC, kFc, kVeps, kAlpha, kA, kBeta, kGamma, kN, kKu, kCount };

constexpr int kMinRecordSamples = 8;

struct PreparedPlant {
  std::vector<double> time, x, command, accel_fine;  // empty command/accel_fine = absent
};

class PlantModel {
 public:
  // With `fitted_x0`, record b starts from x = p[kCount + b] (a fitted nuisance parameter),
  // otherwise from its first measured sample.
  PlantModel(std::vector<PreparedPlant> recs, int substeps, bool n_free, bool bouc_wen,
             bool fitted_x0)
      : recs_(std::move(recs)),
        substeps_(substeps),
        n_free_(n_free),
        bouc_wen_(bouc_wen),
        fitted_x0_(fitted_x0) {}

  int NumBlocks() const { return static_cast<int>(recs_.size()); }
  int BlockSize(int b) const { return static_cast<int>(recs_[b].time.size()); }
  const std::vector<double>& Measured(int b) const { return recs_[b].x; }

  template <class T>
  bool Predict(int b, const T* p, T* x_out, T* v_out = nullptr, T* z_out = nullptr) const {
    const PreparedPlant& r = recs_[b];
    const int n = static_cast<int>(r.time.size());
    const int s_per = substeps_;
    const int p_fine = 2 * s_per;
    const T inv_m = T(1.0) / p[kM];
    T x = fitted_x0_ ? p[kCount + b] : T(r.x[0]);
    T v(0.0), z(0.0);
    for (int k = 0; k < n; ++k) {
      x_out[k] = x;
      if (v_out) v_out[k] = v;
      if (z_out) z_out[k] = z;
      if (!std::isfinite(ScalarOfT(x)) || !std::isfinite(ScalarOfT(z))) return false;
      if (k + 1 == n) break;
      const double h = (r.time[k + 1] - r.time[k]) / s_per;
      const T force_u = r.command.empty() ? T(0.0) : p[kKu] * r.command[k];
      const double* af = r.accel_fine.empty()
                             ? nullptr
                             : r.accel_fine.data() + static_cast<std::size_t>(k) * p_fine;
      for (int s = 0; s < s_per; ++s) {
        const double a0 = af ? af[2 * s] : 0.0, am = af ? af[2 * s + 1] : 0.0,
                     a1 = af ? af[2 * s + 2] : 0.0;
        T dx1, dv1, dz1, dx2, dv2, dz2, dx3, dv3, dz3, dx4, dv4, dz4;
        Rhs(x, v, z, force_u, a0, p, inv_m, &dx1, &dv1, &dz1);
        Rhs(x + (0.5 * h) * dx1, v + (0.5 * h) * dv1, z + (0.5 * h) * dz1, force_u, am, p, inv_m,
            &dx2, &dv2, &dz2);
        Rhs(x + (0.5 * h) * dx2, v + (0.5 * h) * dv2, z + (0.5 * h) * dz2, force_u, am, p, inv_m,
            &dx3, &dv3, &dz3);
        Rhs(x + h * dx3, v + h * dv3, z + h * dz3, force_u, a1, p, inv_m, &dx4, &dv4, &dz4);
        x = x + (h / 6.0) * (dx1 + 2.0 * dx2 + 2.0 * dx3 + dx4);
        v = v + (h / 6.0) * (dv1 + 2.0 * dv2 + 2.0 * dv3 + dv4);
        z = z + (h / 6.0) * (dz1 + 2.0 * dz2 + 2.0 * dz3 + dz4);
      }
    }
    return true;
  }

 private:
  template <class T>
  static double ScalarOfT(const T& x) {
    return ident_detail::ScalarOf(x);
  }

  template <class T>
  void Rhs(const T& x, const T& v, const T& z, const T& force_u, double accel, const T* p,
           const T& inv_m, T* dx, T* dv, T* dz) const {
    using std::tanh;
    *dx = v;
    T f = force_u - p[kK] * x - p[kC] * v - p[kFc] * tanh(v / p[kVeps]);
    if (bouc_wen_) {
      f = f - p[kAlpha] * z;
      *dz = ident_detail::BoucWenRateN(v, z, p[kA], p[kBeta], p[kGamma], p[kN], n_free_);
    } else {
      *dz = T(0.0);
    }
    *dv = f * inv_m - accel;
  }

  std::vector<PreparedPlant> recs_;
  int substeps_;
  bool n_free_;
  bool bouc_wen_;
  bool fitted_x0_;
};

FitParameter Param(const char* name, double value, double lo, double hi, bool fixed, double scale,
                   double s_lo, double s_hi) {
  FitParameter p;
  p.name = name;
  p.value = value;
  p.lower = lo;
  p.upper = hi;
  p.fixed = fixed;
  p.scale = scale;
  p.start_lower = s_lo;
  p.start_upper = s_hi;
  return p;
}

void ValidateConfig(const Plant1DofConfig& c) {
  ValidateParameters(c.parameters, "config.parameters");
  const auto ref = DefaultPlant1DofParameters();
  if (c.parameters.size() != ref.size())
    throw ConfigError("config.parameters", "has " + std::to_string(c.parameters.size()) +
                                               " entries (the 1-DOF plant model has " +
                                               std::to_string(ref.size()) + ")");
  for (std::size_t i = 0; i < ref.size(); ++i)
    if (c.parameters[i].name != ref[i].name)
      throw ConfigError("config.parameters[" + std::to_string(i) + "]",
                        "is '" + c.parameters[i].name + "', expected '" + ref[i].name + "'");
  if (c.parameters[kM].lower <= 0.0)
    throw ConfigError("config.parameters.m_kg.lower",
                      "= " + FormatValue(c.parameters[kM].lower) + " (must be > 0)");
  if (c.parameters[kVeps].lower <= 0.0)
    throw ConfigError("config.parameters.v_eps_m_per_s.lower",
                      "= " + FormatValue(c.parameters[kVeps].lower) + " (must be > 0)");
  if (c.parameters[kN].value < 1.0 || (!c.parameters[kN].fixed && c.parameters[kN].lower < 1.0))
    throw ConfigError("config.parameters.n", "must be >= 1 (value and lower bound)");
  if (c.substeps < 1 || c.substeps > 100)
    throw ConfigError("config.substeps", "= " + std::to_string(c.substeps) + " (must be 1..100)");
}

// The effective parameters: terms switched off and absent inputs fix their parameters.
std::vector<FitParameter> EffectiveParameters(const Plant1DofConfig& c, bool any_command) {
  std::vector<FitParameter> p = c.parameters;
  if (!c.terms.friction) {
    p[kFc].value = 0.0;
    p[kFc].lower = std::min(p[kFc].lower, 0.0);
    p[kFc].fixed = true;
    p[kVeps].fixed = true;
  }
  if (!c.terms.bouc_wen) {
    p[kAlpha].value = 0.0;
    p[kAlpha].lower = std::min(p[kAlpha].lower, 0.0);
    for (int i : {kAlpha, kA, kBeta, kGamma, kN}) p[i].fixed = true;
  }
  if (!any_command) p[kKu].fixed = true;
  return p;
}

PreparedPlant Prepare(const PlantRecord& r, const std::string& field, int substeps) {
  RequireLoggedTime(field + ".time_s", r.time_s, kMinRecordSamples, true);
  const std::size_t n = r.time_s.size();
  RequireLoggedSignal(field + ".deformation_m", r.deformation_m, n);
  RequireVaryingSignal(field + ".deformation_m", r.deformation_m);
  if (r.command_V.empty() && r.platform_acceleration_m_per_s2.empty())
    throw ConfigError(field, "has neither command_V nor platform_acceleration_m_per_s2 (no input)");
  PreparedPlant p;
  p.time = r.time_s;
  p.x = r.deformation_m;
  if (!r.command_V.empty()) {
    RequireLoggedSignal(field + ".command_V", r.command_V, n);
    RequireVaryingSignal(field + ".command_V", r.command_V);
    p.command = r.command_V;
  }
  if (!r.platform_acceleration_m_per_s2.empty()) {
    RequireLoggedSignal(field + ".platform_acceleration_m_per_s2", r.platform_acceleration_m_per_s2,
                        n);
    RequireVaryingSignal(field + ".platform_acceleration_m_per_s2",
                         r.platform_acceleration_m_per_s2);
    p.accel_fine = FineGrid(r.platform_acceleration_m_per_s2, 2 * substeps);
  }
  return p;
}

PlantModel MakeModel(const std::vector<PlantRecord>& recs, const std::string& field,
                     const Plant1DofConfig& c, const std::vector<FitParameter>& eff,
                     bool fitted_x0 = false) {
  std::vector<PreparedPlant> prepared;
  for (std::size_t i = 0; i < recs.size(); ++i)
    prepared.push_back(Prepare(recs[i], field + "[" + std::to_string(i) + "]", c.substeps));
  return PlantModel(std::move(prepared), c.substeps, !eff[kN].fixed, c.terms.bouc_wen, fitted_x0);
}

// One nuisance parameter x0_m[b] per fit record: its initial deformation, started at the first
// measured sample, free unless config.estimate_initial_deformation is false.
void AppendInitialDeformations(const std::vector<PlantRecord>& recs, bool estimate,
                               std::vector<FitParameter>* params) {
  for (std::size_t b = 0; b < recs.size(); ++b) {
    const double x0 = recs[b].deformation_m[0];
    params->push_back(Param("", x0, -1.0, 1.0, !estimate, 1e-3, x0, x0));
    params->back().name = "x0_m[" + std::to_string(b) + "]";
  }
}

bool AnyCommand(const std::vector<PlantRecord>& recs) {
  for (const auto& r : recs)
    if (!r.command_V.empty()) return true;
  return false;
}

// ---- 2-DOF ------------------------------------------------------------------------------------

enum Plant2DofIndex : int {
  kMs = 0,
  kMd,
  kKd,
  kCd,
  k2K,
  k2C,
  k2Fc,
  k2Veps,
  k2Alpha,
  k2A,
  k2Beta,
  k2Gamma,
  k2N,
  k2Ku,
  k2Count
};

// State [x, ẋ, y, ẏ, z]; the record starts at rest with y = 0.
class Plant2DofModel {
 public:
  Plant2DofModel(std::vector<PreparedPlant> recs, int substeps, bool n_free, bool bouc_wen,
                 bool fitted_x0)
      : recs_(std::move(recs)),
        substeps_(substeps),
        n_free_(n_free),
        bouc_wen_(bouc_wen),
        fitted_x0_(fitted_x0) {}

  int NumBlocks() const { return static_cast<int>(recs_.size()); }
  int BlockSize(int b) const { return static_cast<int>(recs_[b].time.size()); }
  const std::vector<double>& Measured(int b) const { return recs_[b].x; }

  template <class T>
  bool Predict(int b, const T* p, T* x_out, T* v_out = nullptr, T* z_out = nullptr) const {
    const PreparedPlant& r = recs_[b];
    const int n = static_cast<int>(r.time.size());
    const int s_per = substeps_;
    const int p_fine = 2 * s_per;
    T s[5] = {fitted_x0_ ? p[k2Count + b] : T(r.x[0]), T(0.0), T(0.0), T(0.0), T(0.0)};
    for (int k = 0; k < n; ++k) {
      x_out[k] = s[0];
      if (v_out) v_out[k] = s[1];
      if (z_out) z_out[k] = s[4];
      if (!std::isfinite(ident_detail::ScalarOf(s[0])) ||
          !std::isfinite(ident_detail::ScalarOf(s[4])))
        return false;
      if (k + 1 == n) break;
      const double h = (r.time[k + 1] - r.time[k]) / s_per;
      const T force_u = r.command.empty() ? T(0.0) : p[k2Ku] * r.command[k];
      const double* af = r.accel_fine.empty()
                             ? nullptr
                             : r.accel_fine.data() + static_cast<std::size_t>(k) * p_fine;
      for (int j = 0; j < s_per; ++j) {
        const double a0 = af ? af[2 * j] : 0.0, am = af ? af[2 * j + 1] : 0.0,
                     a1 = af ? af[2 * j + 2] : 0.0;
        T k1[5], k2[5], k3[5], k4[5], y[5];
        Rhs(s, force_u, a0, p, k1);
        for (int i = 0; i < 5; ++i) y[i] = s[i] + (0.5 * h) * k1[i];
        Rhs(y, force_u, am, p, k2);
        for (int i = 0; i < 5; ++i) y[i] = s[i] + (0.5 * h) * k2[i];
        Rhs(y, force_u, am, p, k3);
        for (int i = 0; i < 5; ++i) y[i] = s[i] + h * k3[i];
        Rhs(y, force_u, a1, p, k4);
        for (int i = 0; i < 5; ++i)
          s[i] = s[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
      }
    }
    return true;
  }

 private:
  template <class T>
  void Rhs(const T* s, const T& force_u, double accel, const T* p, T* d) const {
    using std::tanh;
    const T cushion = p[kKd] * s[2] + p[kCd] * s[3];
    T f = cushion + force_u - p[k2K] * s[0] - p[k2C] * s[1] - p[k2Fc] * tanh(s[1] / p[k2Veps]);
    if (bouc_wen_) {
      f = f - p[k2Alpha] * s[4];
      d[4] = ident_detail::BoucWenRateN(s[1], s[4], p[k2A], p[k2Beta], p[k2Gamma], p[k2N], n_free_);
    } else {
      d[4] = T(0.0);
    }
    const T xdd = f / p[kMs] - accel;        // relative seat acceleration ẍ
    const T driver_acc = -cushion / p[kMd];  // ẍ_d (absolute)
    d[0] = s[1];
    d[1] = xdd;
    d[2] = s[3];
    d[3] = driver_acc - (xdd + accel);  // ÿ = ẍ_d − ẍ_s
  }

  std::vector<PreparedPlant> recs_;
  int substeps_;
  bool n_free_;
  bool bouc_wen_;
  bool fitted_x0_;
};

void ValidateConfig(const Plant2DofConfig& c) {
  ValidateParameters(c.parameters, "config.parameters");
  const auto ref = DefaultPlant2DofParameters();
  if (c.parameters.size() != ref.size())
    throw ConfigError("config.parameters", "has " + std::to_string(c.parameters.size()) +
                                               " entries (the 2-DOF plant model has " +
                                               std::to_string(ref.size()) + ")");
  for (std::size_t i = 0; i < ref.size(); ++i)
    if (c.parameters[i].name != ref[i].name)
      throw ConfigError("config.parameters[" + std::to_string(i) + "]",
                        "is '" + c.parameters[i].name + "', expected '" + ref[i].name + "'");
  for (int i : {kMs, kMd})
    if (c.parameters[i].lower <= 0.0)
      throw ConfigError("config.parameters." + c.parameters[i].name + ".lower",
                        "= " + FormatValue(c.parameters[i].lower) + " (must be > 0)");
  if (c.parameters[k2Veps].lower <= 0.0)
    throw ConfigError("config.parameters.v_eps_m_per_s.lower",
                      "= " + FormatValue(c.parameters[k2Veps].lower) + " (must be > 0)");
  if (c.parameters[k2N].value < 1.0 || (!c.parameters[k2N].fixed && c.parameters[k2N].lower < 1.0))
    throw ConfigError("config.parameters.n", "must be >= 1 (value and lower bound)");
  if (c.substeps < 1 || c.substeps > 100)
    throw ConfigError("config.substeps", "= " + std::to_string(c.substeps) + " (must be 1..100)");
}

std::vector<FitParameter> EffectiveParameters(const Plant2DofConfig& c, bool any_command) {
  std::vector<FitParameter> p = c.parameters;
  if (!c.terms.friction) {
    p[k2Fc].value = 0.0;
    p[k2Fc].lower = std::min(p[k2Fc].lower, 0.0);
    p[k2Fc].fixed = true;
    p[k2Veps].fixed = true;
  }
  if (!c.terms.bouc_wen) {
    p[k2Alpha].value = 0.0;
    p[k2Alpha].lower = std::min(p[k2Alpha].lower, 0.0);
    for (int i : {k2Alpha, k2A, k2Beta, k2Gamma, k2N}) p[i].fixed = true;
  }
  if (!any_command) p[k2Ku].fixed = true;
  return p;
}

Plant2DofModel Make2DofModel(const std::vector<PlantRecord>& recs, const std::string& field,
                             const Plant2DofConfig& c, const std::vector<FitParameter>& eff,
                             bool fitted_x0 = false) {
  std::vector<PreparedPlant> prepared;
  for (std::size_t i = 0; i < recs.size(); ++i)
    prepared.push_back(Prepare(recs[i], field + "[" + std::to_string(i) + "]", c.substeps));
  return Plant2DofModel(std::move(prepared), c.substeps, !eff[k2N].fixed, c.terms.bouc_wen,
                        fitted_x0);
}

}  // namespace

std::vector<FitParameter> DefaultPlant1DofParameters() {
  // k_u(h0) = 2·i·k_T/√(L² − h0²) for the nominal scissor (i = 20, k_T = 0.38, L = 0.40,
  // h0 = 0.15), eq. (39).
  const double ku = 2.0 * 20.0 * 0.38 / std::sqrt(0.40 * 0.40 - 0.15 * 0.15);
  return {
      Param("m_kg", 80.0, 1.0, 1000.0, true, 50.0, 20.0, 300.0),
      Param("k_N_per_m", 4500.0, 0.0, 1e6, false, 1000.0, 500.0, 5e4),
      Param("c_N_s_per_m", 426.0, 0.0, 1e5, false, 100.0, 20.0, 3000.0),
      Param("f_c_N", 40.0, 0.0, 1e4, false, 10.0, 2.0, 200.0),
      Param("v_eps_m_per_s", 0.005, 1e-5, 0.1, true, 0.005, 1e-3, 0.02),
      Param("alpha_N_per_m", 4000.0, 0.0, 1e6, false, 1000.0, 200.0, 2e4),
      Param("A", 1.0, 1e-3, 1e3, true, 1.0, 0.5, 2.0),
      Param("beta_per_m", 150.0, -1e4, 1e4, false, 100.0, 0.0, 1000.0),
      Param("gamma_per_m", 50.0, -1e4, 1e4, false, 100.0, -500.0, 500.0),
      Param("n", 1.0, 1.0, 4.0, true, 1.0, 1.0, 2.0),
      Param("k_u_N_per_V", ku, 0.0, 1e5, false, 10.0, 5.0, 200.0),
  };
}

FitResult FitPlant1Dof(const std::vector<PlantRecord>& fit,
                       const std::vector<PlantRecord>& validation, const Plant1DofConfig& config,
                       const FitOptions& options) {
  ValidateConfig(config);
  Validate(options);
  if (fit.empty()) throw ConfigError("fit", "no record given");
  auto eff = EffectiveParameters(config, AnyCommand(fit));
  const PlantModel model = MakeModel(fit, "fit", config, eff, true);
  AppendInitialDeformations(fit, config.estimate_initial_deformation, &eff);
  if (validation.empty())
    return ident_detail::RunFit<PlantModel>(model, nullptr, eff, options, "plant_1dof");
  const PlantModel val = MakeModel(validation, "validation", config, eff);
  return ident_detail::RunFit(model, &val, eff, options, "plant_1dof");
}

Plant1DofPrediction SimulatePlant1Dof(const PlantRecord& record, const Plant1DofConfig& config,
                                      const std::vector<double>& values) {
  ValidateConfig(config);
  if (values.size() != config.parameters.size())
    throw ConfigError("values", "has " + std::to_string(values.size()) + " entries, expected " +
                                    std::to_string(config.parameters.size()));
  for (std::size_t i = 0; i < values.size(); ++i)
    RequireFinite("values[" + std::to_string(i) + "] (" + config.parameters[i].name + ")",
                  values[i]);
  const auto eff = EffectiveParameters(config, !record.command_V.empty());
  const PlantModel model = MakeModel({record}, "record", config, eff);
  std::vector<double> p = values;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (eff[i].fixed && (i == kFc || i == kAlpha) && eff[i].value == 0.0) p[i] = 0.0;
  const int n = model.BlockSize(0);
  Plant1DofPrediction out;
  out.deformation_m.assign(n, NAN);
  out.deformation_rate_m_per_s.assign(n, NAN);
  out.hysteresis_state.assign(n, NAN);
  model.Predict<double>(0, p.data(), out.deformation_m.data(), out.deformation_rate_m_per_s.data(),
                        out.hysteresis_state.data());
  return out;
}

void Plant1DofResiduals(const std::vector<PlantRecord>& records, const Plant1DofConfig& config,
                        std::vector<double>* residuals, Eigen::MatrixXd* jacobian) {
  ValidateConfig(config);
  if (records.empty()) throw ConfigError("records", "no record given");
  const auto eff = EffectiveParameters(config, AnyCommand(records));
  const PlantModel model = MakeModel(records, "records", config, eff);
  std::vector<double> r;
  Eigen::MatrixXd j;
  if (!ident_detail::EvaluateModel(model, eff, &r, nullptr, &j))
    throw ConfigError("config.parameters", "the model output is not finite at these values");
  if (residuals) *residuals = r;
  if (jacobian) *jacobian = j;
}

}  // namespace activeseat

namespace activeseat {

std::vector<FitParameter> DefaultPlant2DofParameters() {
  const double ku = 2.0 * 20.0 * 0.38 / std::sqrt(0.40 * 0.40 - 0.15 * 0.15);
  return {
      Param("m_s_kg", 15.0, 0.1, 500.0, false, 10.0, 3.0, 60.0),
      Param("m_d_kg", 65.0, 1.0, 500.0, true, 50.0, 20.0, 200.0),
      Param("k_d_N_per_m", 50000.0, 0.0, 1e7, false, 1e4, 5e3, 5e5),
      Param("c_d_N_s_per_m", 800.0, 0.0, 1e5, false, 100.0, 50.0, 5000.0),
      Param("k_N_per_m", 4500.0, 0.0, 1e6, false, 1000.0, 500.0, 5e4),
      Param("c_N_s_per_m", 426.0, 0.0, 1e5, false, 100.0, 20.0, 3000.0),
      Param("f_c_N", 40.0, 0.0, 1e4, false, 10.0, 2.0, 200.0),
      Param("v_eps_m_per_s", 0.005, 1e-5, 0.1, true, 0.005, 1e-3, 0.02),
      Param("alpha_N_per_m", 4000.0, 0.0, 1e6, false, 1000.0, 200.0, 2e4),
      Param("A", 1.0, 1e-3, 1e3, true, 1.0, 0.5, 2.0),
      Param("beta_per_m", 150.0, -1e4, 1e4, false, 100.0, 0.0, 1000.0),
      Param("gamma_per_m", 50.0, -1e4, 1e4, false, 100.0, -500.0, 500.0),
      Param("n", 1.0, 1.0, 4.0, true, 1.0, 1.0, 2.0),
      Param("k_u_N_per_V", ku, 0.0, 1e5, false, 10.0, 5.0, 200.0),
  };
}

FitResult FitPlant2Dof(const std::vector<PlantRecord>& fit,
                       const std::vector<PlantRecord>& validation, const Plant2DofConfig& config,
                       const FitOptions& options) {
  ValidateConfig(config);
  Validate(options);
  if (fit.empty()) throw ConfigError("fit", "no record given");
  auto eff = EffectiveParameters(config, AnyCommand(fit));
  const Plant2DofModel model = Make2DofModel(fit, "fit", config, eff, true);
  AppendInitialDeformations(fit, config.estimate_initial_deformation, &eff);
  if (validation.empty())
    return ident_detail::RunFit<Plant2DofModel>(model, nullptr, eff, options, "plant_2dof");
  const Plant2DofModel val = Make2DofModel(validation, "validation", config, eff);
  return ident_detail::RunFit(model, &val, eff, options, "plant_2dof");
}

Plant1DofPrediction SimulatePlant2Dof(const PlantRecord& record, const Plant2DofConfig& config,
                                      const std::vector<double>& values) {
  ValidateConfig(config);
  if (values.size() != config.parameters.size())
    throw ConfigError("values", "has " + std::to_string(values.size()) + " entries, expected " +
                                    std::to_string(config.parameters.size()));
  for (std::size_t i = 0; i < values.size(); ++i)
    RequireFinite("values[" + std::to_string(i) + "] (" + config.parameters[i].name + ")",
                  values[i]);
  const auto eff = EffectiveParameters(config, !record.command_V.empty());
  const Plant2DofModel model = Make2DofModel({record}, "record", config, eff);
  std::vector<double> p = values;
  if (!config.terms.friction) p[k2Fc] = 0.0;
  if (!config.terms.bouc_wen) p[k2Alpha] = 0.0;
  const int n = model.BlockSize(0);
  Plant1DofPrediction out;
  out.deformation_m.assign(n, NAN);
  out.deformation_rate_m_per_s.assign(n, NAN);
  out.hysteresis_state.assign(n, NAN);
  model.Predict<double>(0, p.data(), out.deformation_m.data(), out.deformation_rate_m_per_s.data(),
                        out.hysteresis_state.data());
  return out;
}

void Plant2DofResiduals(const std::vector<PlantRecord>& records, const Plant2DofConfig& config,
                        std::vector<double>* residuals, Eigen::MatrixXd* jacobian) {
  ValidateConfig(config);
  if (records.empty()) throw ConfigError("records", "no record given");
  const auto eff = EffectiveParameters(config, AnyCommand(records));
  const Plant2DofModel model = Make2DofModel(records, "records", config, eff);
  std::vector<double> r;
  Eigen::MatrixXd j;
  if (!ident_detail::EvaluateModel(model, eff, &r, nullptr, &j))
    throw ConfigError("config.parameters", "the model output is not finite at these values");
  if (residuals) *residuals = r;
  if (jacobian) *jacobian = j;
}

}  // namespace activeseat
