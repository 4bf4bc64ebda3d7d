// Actuation delay of each command sample (math.md §1.3: 0 <= τ(t) <= τ̄, time varying).
#pragma once

#include <cstdint>

namespace activeseat {

/// How the delay τ_k of command sample k is chosen. Command u_k, computed at t_k, reaches the
/// actuator at t_k + τ_k and is held until a newer command arrives; a command that would arrive
/// after a newer one is dropped as stale. For a constant τ this is exactly u(t − τ).
enum class DelayKind {
  kConstant,       ///< τ_k = tau_s
  kUniformRandom,  ///< τ_k uniform in [tau_min_s, tau_s], seeded (mt19937_64, reproducible)
  kSine,  ///< τ_k = tau_s − (tau_s − tau_min_s)·(1 + cos(2π·f·t_k))/2, between min and tau_s
};

/// Delay profile. tau_s <= 0 with kConstant means no delay; NaN tau_s means "use the plant's τ̄".
struct DelayProfile {
  DelayKind kind = DelayKind::kConstant;  ///< how τ_k varies
  double tau_s = NAN;                     ///< τ (constant) or the upper end of the range [s], >= 0
  double tau_min_s = 0.0;                 ///< lower end of the range [s], 0 <= tau_min <= tau
  double frequency_hz = 1.0;              ///< kSine only [Hz], > 0
  std::uint64_t seed = 1;                 ///< kUniformRandom only
};

}  // namespace activeseat
