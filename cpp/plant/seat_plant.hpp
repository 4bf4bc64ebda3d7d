// The nonlinear 2-DOF driver–seat plant with scissor, friction, Bouc–Wen, end stops and actuator
// (math.md §1.1, §1.3, §4). This is the model the simulators integrate.
#pragma once

#include <array>

#include "plant/bouc_wen.hpp"
#include "plant/excitation.hpp"
#include "plant/friction.hpp"
#include "plant/plant_params.hpp"
#include "plant/scissor.hpp"

namespace activeseat {

/// Continuous state of the plant, relative coordinates (positive upward):
/// [x = x_s − x_b, ẋ, y = x_d − x_s, ẏ, z (Bouc–Wen), u_f (low-passed command)].
/// With a rigid driver y and ẏ stay 0.
using PlantState = std::array<double, 6>;

/// Indices into PlantState.
enum PlantStateIndex : int {
  kDeformation = 0,
  kDeformationRate,
  kCushion,
  kCushionRate,
  kHysteresis,
  kFilteredCommand,
  kNumPlantStates
};

/// Everything the plant computes at one instant (forces act on the seat frame, N, positive upward
/// unless named otherwise).
struct PlantOutputs {
  double seat_acceleration_m_per_s2 = 0.0;    ///< ẍ_s (absolute)
  double driver_acceleration_m_per_s2 = 0.0;  ///< ẍ_d (absolute)
  double elastic_force_N = 0.0;               ///< F_k, restoring (positive pushes the seat down)
  double damping_force_N = 0.0;     ///< F_h + c_viscous·ẋ, gear Bouc–Wen plus viscous damper
  double friction_force_N = 0.0;    ///< F_f, positive opposes extension
  double end_stop_force_N = 0.0;    ///< bump force, positive pushes the seat down
  double actuator_force_N = 0.0;    ///< F_a, positive extends the suspension
  double cushion_force_N = 0.0;     ///< F_kd + F_cd acting up on the seat frame
  double force_gain_N_per_V = 0.0;  ///< k_u(h)
};

/// The plant's constants and its right-hand side. Immutable after construction and RT-safe
/// (noexcept, allocation-free), so one SeatPlant can be shared by many simulations and threads.
class SeatPlant {
 public:
  /// Validates `params` (throws ConfigError naming the field) and precomputes constants.
  explicit SeatPlant(const PlantParams& params);

  const PlantParams& params() const noexcept { return p_; }
  const Scissor& scissor() const noexcept { return scissor_; }
  /// Total suspended mass m = m_d + m_s [kg] (eq. 2).
  double total_mass_kg() const noexcept { return p_.driver_seat.m_d_kg + p_.driver_seat.m_s_kg; }
  /// Deformation where the end-stop bump begins, x_max + clearance [m].
  double contact_deformation_m() const noexcept { return x_contact_; }
  /// Static friction limit f_s = static_ratio·f_c [N] (stick/slip model).
  double static_friction_N() const noexcept { return f_static_; }
  /// True when the stick/slip mode machine is active (FrictionModel::kStickSlip with f_c > 0).
  bool uses_friction_modes() const noexcept { return modes_; }

  /// Elastic restoring force F_k(x) [N]: k_s·x (kLinear) or eq. (40) (kScissor).
  double ElasticForce(double x_m) const noexcept;
  /// End-stop force [N] (positive pushes the seat down), see EndStopParams; 0 for |x| <= x_c.
  double EndStopForce(double x_m, double xdot_m_per_s) const noexcept;
  /// k_u at deformation x [N/V] (eq. 39 or constant, per ActuatorParams::gain_model).
  double ForceGain(double x_m) const noexcept;

  /// Right-hand side ds/dt at time t for friction mode `mode`, delayed command `u_delayed_V` and
  /// platform motion `platform`. Fills `out` if non-null. RT-safe.
  void Derivative(const PlantState& s, FrictionMode mode, double u_delayed_V,
                  const PlatformMotion& platform, PlantState* ds,
                  PlantOutputs* out = nullptr) const noexcept;

  /// Friction force needed to keep the suspension stuck (ẋ = 0) at this instant [N]; sticking
  /// persists while |F_req| <= f_s. Positive: the other forces push the seat up. RT-safe.
  double StickingFrictionDemand(const PlantState& s, double u_delayed_V,
                                const PlatformMotion& platform) const noexcept;

  /// The mode to take at a state with ẋ = 0 reached from slip, or leaving stick: kStick if
  /// |F_req| <= f_s, otherwise slip in the direction of F_req. RT-safe.
  FrictionMode ModeAtRest(const PlantState& s, double u_delayed_V,
                          const PlatformMotion& platform) const noexcept;

 private:
  // Sum of all forces on the seat frame except friction and inertia, with ẋ taken from `s`.
  double NonFrictionForce(const PlantState& s, double u_delayed_V,
                          PlantOutputs* out) const noexcept;
  // Mass that accelerates with the seat frame: m_s, or m_s + m_d with a rigid driver.
  double seat_mass_kg() const noexcept { return seat_mass_; }

  PlantParams p_;
  Scissor scissor_;
  double seat_mass_;
  double inv_seat_mass_;    // 1/seat_mass_
  double inv_driver_mass_;  // 1/m_d
  double inv_v_eps_;        // 1/v_ε
  double x_contact_;
  double f_static_;
  double lowpass_rad_per_s_;  // 0 = disabled
  double gain_h0_;
  bool modes_;
};

}  // namespace activeseat
