// Parameters of the motor-driven scissor seat with driver (math.md §1, §4, §5).
//
// Every field carries its SI unit in its name or comment, the paper's symbol, its admissible range
// and the source of its default: the provenance tags of math.md §0 ([T] stated in the paper,
// [A] assumed, [V] verified arithmetic, [S2] sister paper). The defaults are the nominal set of
// data/params/paper_nominal.toml.
#pragma once

#include <string>

namespace activeseat {

/// Driver and seat-frame masses and the cushion between them (eq. 1).
struct DriverSeatParams {
  double m_d_kg = 65.0;          ///< m_d, driver mass [kg], > 0. [T] nominal (52 kg perturbed).
  double m_s_kg = 15.0;          ///< m_s, suspended seat frame and cushion [kg], > 0. [A]
  double k_d_N_per_m = 50000.0;  ///< k_d, cushion/body stiffness [N/m], > 0. [A] mode ≈ 4.4 Hz.
  double c_d_N_s_per_m = 800.0;  ///< c_d, cushion/body damping [N·s/m], >= 0. [A] ζ ≈ 0.22.
  /// If true the driver is rigidly attached to the seat frame (x_d = x_s): the plant collapses to
  /// the 1-DOF model of eq. (2) with m = m_d + m_s, and k_d, c_d are ignored.
  bool rigid_driver = false;
};

/// How the suspension's elastic force is modelled in simulation.
enum class ElasticModel {
  kLinear,   ///< F_ks = k_s·x (eq. 1).
  kScissor,  ///< Horizontal spring through the scissor geometry (eq. 40), height dependent.
};

/// Suspension spring and the viscous part of its damping (eq. 1, 2).
struct SuspensionParams {
  double k_s_N_per_m = 4500.0;  ///< k_s, linearised suspension stiffness [N/m], > 0. [T]
  /// c_s, design (linearised) damping [N·s/m], >= 0, used by the 1-DOF design model (eq. 2) only.
  /// In simulation the damping is the gear's Bouc–Wen element (c_h, α) plus `c_viscous`. [T] 426.
  double c_s_N_s_per_m = 426.0;
  /// Extra viscous damper acting in parallel [N·s/m], >= 0. 0 for the active seat; 600 for the
  /// paper's passive damper baseline ([T], [S2]).
  double c_viscous_N_s_per_m = 0.0;
  ElasticModel elastic_model = ElasticModel::kScissor;  ///< see ElasticModel. [R] math.md §4 (40).
};

/// Single scissor mechanism with the servo motor and gear at the crossing pivot (eqs. 36–41).
struct ScissorParams {
  double arm_length_m = 0.40;   ///< L, scissor arm length [m], > h0 + x_max. [A]
  double h0_m = 0.15;           ///< h0, pivot-to-pivot height at equilibrium [m], > 0. [A]
  double gear_ratio = 20.0;     ///< i, motor reduction ratio [-], > 0. [A]
  double k_T_N_m_per_V = 0.38;  ///< k_T, servo torque gain [N·m/V], > 0. [A] 3.8 N·m at 10 V.
  /// k_h, horizontal spring rate [N/m], > 0. [A, derived] k_s = k_h·tan²θ0 with no preload.
  double k_h_N_per_m = 27500.0;
  /// F_sp0, horizontal-spring preload at h0 [N], >= 0. [R] 0: the static weight is assumed carried
  /// by the ride-height adjuster, so k_eq(h0) = k_h·tan²θ0 (math.md §4 (41)).
  double preload_N = 0.0;
  /// Motor at the centre (crossing) pivot: factor 2 in eq. (36) [T]; false = base hinge, factor 1.
  bool motor_at_centre_pivot = true;
};

/// How friction is represented (eq. 42).
enum class FrictionModel {
  kOff,        ///< No Coulomb friction.
  kSmooth,     ///< F_f = f_c·tanh(ẋ/v_ε): smooth regularisation, stiffness f_c/v_ε.
  kStickSlip,  ///< Karnopp stick/slip mode machine with located switching instants.
};

/// Coulomb friction of the scissor mechanism (eq. 42).
struct FrictionParams {
  FrictionModel model = FrictionModel::kSmooth;  ///< how friction is represented
  double f_c_N = 40.0;           ///< f_c, Coulomb (kinetic) friction force [N], >= 0. [A]
  double v_eps_m_per_s = 0.005;  ///< v_ε, tanh smoothing velocity [m/s], > 0. [A] math.md (42).
  /// Static-to-kinetic ratio f_s/f_c for kStickSlip [-], >= 1. [A] 1 (pure Coulomb).
  double static_ratio = 1.0;
};

/// Extended Bouc–Wen damping of the reduction gear (eq. 43): F_h = c_h·ẋ + α·z,
/// ż = A·ẋ − β·|ẋ|·|z|^(n−1)·z − γ·ẋ·|z|^n.
struct BoucWenParams {
  bool enabled = true;            ///< false removes the whole element (c_h and α·z).
  double c_h_N_s_per_m = 426.0;   ///< c_h, viscous (non-hysteretic) coefficient [N·s/m], >= 0. [A]
  double alpha_N_per_m = 4000.0;  ///< α, hysteretic coefficient [N/m], >= 0. [A]
  double A = 1.0;                 ///< A_bw [-], > 0. [A] only α·A is identifiable.
  double beta_per_m = 150.0;      ///< β_bw [m^-n]. [A] z̄ = (A/(β+γ))^(1/n) = 5 mm.
  double gamma_per_m = 50.0;      ///< γ_bw [m^-n]; β+γ > 0 required. [A]
  double n = 1.0;                 ///< n, loop-shape exponent [-], >= 1. [A]
};

/// End stops: a stiff, damped bump beyond ±(x_max + clearance) (eq. 4 is x_max). With penetration
/// δ = |x| − x_c > 0 the bump pushes back with F = max(0, k_stop·δ + c_stop·min(1, δ/δ_r)·δ̇):
/// the damping fades in over δ_r (Hunt–Crossley style), so the force is continuous at contact and
/// the bump never pulls.
struct EndStopParams {
  double x_max_m = 0.04;             ///< x_max, stroke limit of constraint (4) [m], > 0. [A]
  double clearance_m = 0.005;        ///< free travel beyond x_max before contact [m], >= 0. [A]
  double k_stop_N_per_m = 2.0e5;     ///< contact stiffness [N/m], >= 0. [A]
  double c_stop_N_s_per_m = 2000.0;  ///< contact damping at full engagement [N·s/m], >= 0. [A]
  double damping_ramp_m = 0.002;  ///< δ_r, penetration over which damping fades in [m], > 0. [A]
};

/// How the command-to-force gain k_u is evaluated (eqs. 38–39).
enum class ActuatorGainModel {
  kScissor,   ///< k_u(h) = 2·i·k_T/√(L² − h²), height dependent.
  kConstant,  ///< k_u(h0) for all h.
};

/// Actuator path: command u [V] → delay τ(t) ≤ τ̄ → first-order low-pass → k_u(h) → sat F_max.
struct ActuatorParams {
  bool enabled = true;       ///< false: no actuator (passive seat), commands ignored.
  double F_max_N = 400.0;    ///< F_max, force capacity of constraint (5) [N], > 0. [T]
  double tau_bar_s = 0.010;  ///< τ̄, loop-delay bound [s], >= 0. [A] also try 5–20 ms.
  /// f_lp, cut-off of the first-order low-pass between command and force [Hz], > 0;
  /// <= 0 or inf disables it. [A] 30 Hz (math.md §6 item 16: 20–40 Hz).
  double lowpass_hz = 30.0;
  ActuatorGainModel gain_model = ActuatorGainModel::kScissor;  ///< how k_u depends on the height
};

/// The complete plant: driver–seat, suspension, scissor, friction, Bouc–Wen, end stops, actuator.
struct PlantParams {
  std::string name = "paper_nominal";  ///< name of the parameter set
  double g_m_per_s2 = 9.81;            ///< gravity [m/s²]; enters only through the preload.
  DriverSeatParams driver_seat;        ///< driver and seat-frame masses, cushion
  SuspensionParams suspension;         ///< suspension spring and viscous damping
  ScissorParams scissor;               ///< scissor geometry, gear and servo
  FrictionParams friction;             ///< Coulomb friction
  BoucWenParams bouc_wen;              ///< Bouc–Wen gear damping
  EndStopParams end_stop;              ///< end-stop bumps
  ActuatorParams actuator;             ///< command → delay → low-pass → k_u(h) → saturation
};

/// Throws ConfigError naming the first invalid field (dotted, e.g. "driver_seat.m_d_kg") and its
/// value: non-positive masses, NaN, x_max <= 0, L <= h0 + x_max, β + γ <= 0, n < 1, and so on.
void Validate(const PlantParams& params);

/// Loads a params TOML file (data/params/*.toml). A value is either a plain number/bool/string or
/// a table `{ value = ..., unit = "...", source = "..." }`; unit and source are documentation.
/// Missing keys keep the defaults above; unknown keys are an error. Throws ConfigError naming the
/// file and key on a parse error, a wrong type or an invalid value (the result is validated).
PlantParams LoadPlantParams(const std::string& path);

/// Parses params from TOML text; `origin` names the source in error messages.
PlantParams ParsePlantParams(const std::string& toml_text, const std::string& origin = "<string>");

/// Serialises params as TOML text that ParsePlantParams reads back to the same values.
std::string PlantParamsToToml(const PlantParams& params);

/// The paper's passive-damper baseline (simulation, [T]): the actuator and the gear (with its
/// Bouc–Wen damping) are replaced by a viscous damper of `c_N_s_per_m` (default 600 N·s/m, "tuned
/// on the nominal model"); spring, friction, end stops and masses are those of `active`.
PlantParams PassiveDamperBaseline(const PlantParams& active, double c_N_s_per_m = 600.0);

}  // namespace activeseat
