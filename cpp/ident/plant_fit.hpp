// Plant fit by output error: the 1-DOF reduced seat (math.md eq. 2 with the friction and
// Bouc–Wen elements of §4), driven by platform motion and/or the actuator command.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

#include "ident/fit_options.hpp"
#include "ident/fit_parameter.hpp"
#include "ident/fit_result.hpp"
#include "ident/input_interpolation.hpp"

namespace activeseat {

/// One experiment on the seat (log schema "plant", see python/activeseat/io.py). Uniformly
/// sampled, strictly increasing time. Its initial state is set by the config
/// (Plant1DofConfig::estimate_initial_state, periodic); by default it starts at rest.
struct PlantRecord {
  std::string name;            ///< label for messages
  std::vector<double> time_s;  ///< t_k [s]
  /// ẍ_b, platform acceleration [m/s²]; empty = no platform motion.
  std::vector<double> platform_acceleration_m_per_s2;
  /// u_k, actuator command [V] (or a measured actuator force [N] with k_u = 1 N/V); empty = no
  /// actuator drive.
  std::vector<double> command_V;
  /// Measured response x = x_s − x_b [m]. May be empty for SimulatePlant1Dof/2Dof only.
  std::vector<double> deformation_m;
  /// How command_V is continued between samples (see InputInterpolation): kZoh for a DAC
  /// command, kBandlimited for a measured force.
  InputInterpolation command_interpolation = InputInterpolation::kZoh;
  /// How the platform acceleration is continued between samples.
  InputInterpolation platform_acceleration_interpolation = InputInterpolation::kCubic;
};

/// The initial state of a simulation (SimulatePlant1Dof/2Dof): x0 (NaN: the record's first
/// measured deformation, or 0 without one), ẋ0 and z0; the 2-DOF cushion starts at rest.
struct PlantInitialState {
  double x0_m = NAN;        ///< initial deformation [m]; NaN: the first sample
  double v0_m_per_s = 0.0;  ///< initial deformation rate [m/s]
  double z0_m = 0.0;        ///< Bouc–Wen state [m for A = 1, n = 1]
};

/// Which terms of the 1-DOF model are present; a term switched off has its parameters fixed at
/// zero (friction: f_c; bouc_wen: α, with β, γ, A, n fixed), whatever config.parameters says.
struct Plant1DofTerms {
  bool friction = true;  ///< f_c·tanh(ẋ/v_ε)
  bool bouc_wen = true;  ///< α·z with the Bouc–Wen state
};

/// Parameters of the 1-DOF model in order, with defaults from data/params/paper_nominal.toml
/// (rigid driver m = m_d + m_s, c = c_h, k_u = k_u(h0)):
///
/// | name          | value  | bounds      | fixed | scale | start range  |
/// |---------------|--------|-------------|-------|-------|--------------|
/// | m_kg          | 80     | [1, 1000]   | yes   | 50    | [20, 300]    |
/// | k_N_per_m     | 4500   | [0, 1e6]    | no    | 1000  | [500, 5e4]   |
/// | c_N_s_per_m   | 426    | [0, 1e5]    | no    | 100   | [20, 3000]   |
/// | f_c_N         | 40     | [0, 1e4]    | no    | 10    | [2, 200]     |
/// | v_eps_m_per_s | 0.005  | [1e-5, 0.1] | yes   | 0.005 | [1e-3, 0.02] |
/// | alpha_N_per_m | 4000   | [0, 1e6]    | no    | 1000  | [200, 2e4]   |
/// | A             | 1      | [1e-3, 1e3] | yes   | 1     | [0.5, 2]     |
/// | beta_per_m    | 150    | [-1e4, 1e4] | no    | 100   | [0, 1000]    |
/// | gamma_per_m   | 50     | [-1e4, 1e4] | no    | 100   | [-500, 500]  |
/// | n             | 1      | [1, 4]      | yes   | 1     | [1, 2]       |
/// | k_u_N_per_V   | 40.99  | [0, 1e5]    | no    | 10    | [5, 200]     |
///
/// The response x(t) depends on the forces only through their ratios to m (ẍ = F/m − ẍ_b, also
/// for platform-only records): scaling m, k, c, f_c, α and k_u together changes nothing. One of
/// them must be known; by default m_kg is fixed (set it to the weighed driver + seat mass).
/// Alternatively fix k_u_N_per_V (from the drive's data) and free m_kg. k_u is fixed
/// automatically when no record has a command.
std::vector<FitParameter> DefaultPlant1DofParameters();

/// The 1-DOF model and its discretisation:
///   m·(ẍ + ẍ_b) = k_u·u − k·x − c·ẋ − f_c·tanh(ẋ/v_ε) − α·z,
///   ż = A·ẋ − β·|ẋ|·|z|^(n−1)·z − γ·ẋ·|z|^n,
/// from x(t_0) = x0 (fitted, or the first measured sample), ẋ(t_0) = ẋ0, z(t_0) = z0 (0, or
/// fitted with estimate_initial_state), by `substeps` classical RK4 steps per sample interval;
/// u and ẍ_b between samples from each record's InputInterpolation (the same grid in the fit,
/// its autodiff Jacobian and the simulation). The output is x̂_k; the residual x̂_k − x_k [m].
struct Plant1DofConfig {
  std::vector<FitParameter> parameters = DefaultPlant1DofParameters();  ///< the model's parameters
  Plant1DofTerms terms;                                                 ///< the terms of the model
  int substeps = 2;  ///< RK4 steps per sample interval, 1..100
  /// Fit the initial deformation of every fit record as a nuisance parameter "x0_m[b]" [m]
  /// (appended to FitResult's parameters), started at the first measured sample. Otherwise the
  /// first (noisy) sample is taken as exact, which biases the fit by its noise. Validation
  /// records start from their first sample.
  bool estimate_initial_deformation = true;
  /// Also fit ẋ0 ("v0_m_per_s[b]" [m/s], started at the finite difference of the first samples)
  /// and z0 ("z0_m[b]", started at 0) of every fit record: for records that do not start at
  /// rest (steady state from the first sample).
  bool estimate_initial_state = false;
  /// Leave the first skip_s seconds of every record (fit and validation) out of the cost and
  /// the metrics [s], >= 0 (a transient window); the simulation still starts at t_0.
  double skip_s = 0.0;
  /// The records are one period of a periodic excitation (an integer number of periods): the
  /// model is first run over one extra period (wrapping the inputs around), so the record
  /// starts in the periodic steady state. Bandlimited inputs then use the periodic FFT.
  bool periodic = false;
};

/// The simulated response along one record.
struct Plant1DofPrediction {
  std::vector<double> deformation_m;             ///< x̂_k [m]
  std::vector<double> deformation_rate_m_per_s;  ///< ẋ̂_k [m/s]
  std::vector<double> hysteresis_state;          ///< z_k
};

/// Fits the 1-DOF plant to the `fit` records jointly (e.g. several sweep amplitudes) by output
/// error; NRMSE and R² of the deformation on `validation` records (may be empty). Throws
/// ConfigError naming the field for NaN, unsorted or repeated time, non-uniform sampling,
/// mismatched lengths, a record shorter than 8 samples, a constant deformation, a constant
/// (non-empty) command or platform acceleration, a record with neither input, and invalid
/// parameters, config or options.
FitResult FitPlant1Dof(const std::vector<PlantRecord>& fit,
                       const std::vector<PlantRecord>& validation, const Plant1DofConfig& config,
                       const FitOptions& options);

/// Simulates the 1-DOF model along `record`'s inputs at `values` (one per config.parameters)
/// from `initial` (after one extra period when config.periodic). The record needs no measured
/// deformation and its inputs may be constant (e.g. all zero: the free response).
Plant1DofPrediction SimulatePlant1Dof(const PlantRecord& record, const Plant1DofConfig& config,
                                      const std::vector<double>& values,
                                      const PlantInitialState& initial = {});

/// Residuals and autodiff Jacobian (free parameters, physical units) at the parameters'
/// `value`s, as ComponentResiduals.
void Plant1DofResiduals(const std::vector<PlantRecord>& records, const Plant1DofConfig& config,
                        std::vector<double>* residuals, Eigen::MatrixXd* jacobian);

// ---- 2-DOF plant ---------------------------------------------------------------------------

/// Parameters of the 2-DOF driver–seat model in order (defaults from
/// data/params/paper_nominal.toml; f_c … k_u as in DefaultPlant1DofParameters):
///
/// | name          | value | bounds     | fixed | scale | start range |
/// |---------------|-------|------------|-------|-------|-------------|
/// | m_s_kg        | 15    | [0.1, 500] | no    | 10    | [3, 60]     |
/// | m_d_kg        | 65    | [1, 500]   | yes   | 50    | [20, 200]   |
/// | k_d_N_per_m   | 5e4   | [0, 1e7]   | no    | 1e4   | [5e3, 5e5]  |
/// | c_d_N_s_per_m | 800   | [0, 1e5]   | no    | 100   | [50, 5000]  |
/// | k_N_per_m … k_u_N_per_V: the rows of the 1-DOF table after m_kg                       |
///
/// As for the 1-DOF model the response depends on the forces only through their ratios to the
/// masses: one mass (by default m_d, the weighed driver or sandbag) or k_u must be known.
std::vector<FitParameter> DefaultPlant2DofParameters();

/// The 2-DOF model (math.md eq. 1 with the §4 elements), relative coordinates x = x_s − x_b,
/// y = x_d − x_s:
///   m_s·(ẍ + ẍ_b) = k_d·y + c_d·ẏ + k_u·u − k·x − c·ẋ − f_c·tanh(ẋ/v_ε) − α·z,
///   m_d·ẍ_d = −(k_d·y + c_d·ẏ),  ÿ = ẍ_d − (ẍ + ẍ_b),  ż as eq. (43),
/// from x = x0, ẋ = ẋ0, z = z0 and the cushion at rest (y = ẏ = 0), integrated as
/// Plant1DofConfig; output x̂_k.
struct Plant2DofConfig {
  std::vector<FitParameter> parameters = DefaultPlant2DofParameters();  ///< the model's parameters
  Plant1DofTerms terms;  ///< friction and Bouc–Wen switches, as for the 1-DOF model
  int substeps = 2;      ///< RK4 steps per sample interval, 1..100
  bool estimate_initial_deformation = true;  ///< as Plant1DofConfig
  bool estimate_initial_state = false;       ///< as Plant1DofConfig (ẋ0, z0; y = ẏ = 0)
  double skip_s = 0.0;                       ///< as Plant1DofConfig
  bool periodic = false;                     ///< as Plant1DofConfig
};

/// Fits the 2-DOF plant by output error on the deformation, as FitPlant1Dof (same record checks).
FitResult FitPlant2Dof(const std::vector<PlantRecord>& fit,
                       const std::vector<PlantRecord>& validation, const Plant2DofConfig& config,
                       const FitOptions& options);

/// Simulates the 2-DOF model along `record`'s inputs at `values`, as SimulatePlant1Dof.
Plant1DofPrediction SimulatePlant2Dof(const PlantRecord& record, const Plant2DofConfig& config,
                                      const std::vector<double>& values,
                                      const PlantInitialState& initial = {});

/// Residuals and autodiff Jacobian of the 2-DOF model, as Plant1DofResiduals.
void Plant2DofResiduals(const std::vector<PlantRecord>& records, const Plant2DofConfig& config,
                        std::vector<double>* residuals, Eigen::MatrixXd* jacobian);

}  // namespace activeseat
