// ISO 8608 random road profile traversed at constant speed, as a platform displacement.
#pragma once

#include <cstdint>

#include "plant/sampled_excitation.hpp"

namespace activeseat {

/// ISO 8608 road roughness classes, A (very good) … H (very poor).
enum class Iso8608Class { kA, kB, kC, kD, kE, kF, kG, kH };

/// Class letter "A" … "H".
const char* Iso8608ClassName(Iso8608Class road_class) noexcept;

/// G_d(n0) [m³] of a class: the ISO 8608 geometric mean 16·4^i × 10⁻⁶ m³ for class index i (A = 0),
/// i.e. A 16, B 64, C 256, D 1024, E 4096, F 16384, G 65536, H 262144 × 10⁻⁶ m³
/// (standards.md §2.3; the class limits are half and twice these values).
double Iso8608ReferencePsd(Iso8608Class road_class) noexcept;

/// Spatial displacement PSD G_d(n) = G_d(n0)·(n/n0)⁻², n0 = 0.1 cycle/m [m³], for n > 0 [cycle/m].
double Iso8608SpatialPsd(Iso8608Class road_class, double n_cycles_per_m) noexcept;

/// Parameters of Iso8608RoadExcitation.
struct Iso8608RoadParams {
  /// Road class. Default C (average road).
  Iso8608Class road_class = Iso8608Class::kC;
  /// V: vehicle speed [m/s], (0, ∞). Default 10 m/s (36 km/h, a loader or crane on site roads).
  double speed_m_per_s = 10.0;
  /// Record length T [s], rounded to the sample grid.
  double duration_s = 60.0;
  /// fs: grid rate [Hz], (0, ∞), ≥ 2·max_frequency_hz.
  double sample_rate_hz = 200.0;
  /// n_c: low-frequency cut [cycle/m], ≥ 0; f_c = n_c·V. Default 0.01 cycle/m (standards.md §2.3,
  /// "n00 ≈ 0.01") keeps the displacement bounded; 0 = pure n⁻² down to the lowest frequency bin.
  double cutoff_cycles_per_m = 0.01;
  /// f_max: highest temporal frequency generated [Hz], (f_c, fs/2]. Default 20 Hz (ISO 7096 band).
  double max_frequency_hz = 20.0;
  /// Cosine taper of the displacement at each end [s], [0, T/2].
  double taper_s = 0.5;
  /// Random seed; equal seeds give identical records (see SynthesizeGaussianRecord).
  std::uint64_t seed = 1;
};

/// Vertical platform displacement z(t) of a rigid point following an ISO 8608 profile at speed V:
/// z(t) = z_road(V t). Its one-sided temporal PSD (n = f/V, G_z(f) = G_d(n)/V) is
///   G_z(f) = G_d(n0)·n0²·V / (f² + f_c²)   for 0 < f ≤ f_max,   0 above,
/// i.e. the ISO n⁻² law with a first-order low-frequency cut at f_c = n_c·V (the integrated,
/// high-pass-filtered white-noise road model: G_z → G_d(n0) n0² V/f² for f ≫ f_c). The displacement
/// is synthesized directly (SynthesizeGaussianRecord with SpectrumQuantity::kDisplacement, so its
/// level is absolute: no rescaling), tapered, and represented as the cubic spline through its nodes
/// (SampledExcitation::FromDisplacement); the acceleration is that spline's exact second
/// derivative. The platform starts and ends at rest at 0. Immutable; RT-safe Evaluate.
class Iso8608RoadExcitation : public SampledExcitation {
 public:
  /// @throws ConfigError naming the offending field of `params`.
  explicit Iso8608RoadExcitation(const Iso8608RoadParams& params);

  /// The parameters as given.
  const Iso8608RoadParams& params() const noexcept { return params_; }
  /// Target one-sided temporal displacement PSD G_z(f) [m²/Hz] (formula above).
  double TargetDisplacementPsd(double f_hz) const noexcept;

 private:
  Iso8608RoadParams params_;
};

}  // namespace activeseat
