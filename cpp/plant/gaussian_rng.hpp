// Reproducible standard-normal random numbers for the seeded excitation generators.
#pragma once

#include <cstdint>
#include <random>

namespace activeseat {

/// Standard-normal generator that gives the same sequence for the same seed with every compiler:
/// std::mt19937_64 (whose output sequence the C++ standard fully specifies) feeding a hand-written
/// Box–Muller transform (std::normal_distribution is implementation-defined). Uniforms are
/// u = (⌊r/2¹¹⌋ + 1)·2⁻⁵³ ∈ (0, 1] from one engine output r each; a pair (u1, u2) gives
/// z0 = √(−2 ln u1)·cos(2π u2), then z1 = √(−2 ln u1)·sin(2π u2) on the next call. The integer
/// stream is bit-exact everywhere; the normals inherit libm's log/cos/sin, so on another C library
/// they may differ in the last bit. Not thread-safe (one generator per thread); not RT-safe.
class GaussianRng {
 public:
  /// @param seed any 64-bit value; equal seeds give equal sequences.
  explicit GaussianRng(std::uint64_t seed) : engine_(seed) {}

  /// Next uniform deviate in (0, 1].
  double Uniform() { return (static_cast<double>(engine_() >> 11) + 1.0) * 0x1.0p-53; }

  /// Next standard-normal deviate (mean 0, variance 1).
  double Next();

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace activeseat
