// The excitation strings of the control socket's start_excitation (docs/rig.md) and the platform
// motion of the sim backend that such an excitation is switched into while the loop runs.
#pragma once

#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "plant/excitation.hpp"

namespace activeseat {

/// Builds the excitation of `spec`, lasting `duration_s` (NaN = the kind's default):
///   "sine:<f_Hz>:<amp_m_per_s2>"              SineExcitation, acceleration amplitude, cosine
///   fade-in
///                                             and fade-out of min(1 s, T/4); default T = 60 s
///   "stepped_sine:<f0_Hz>:<f1_Hz>:<amp_m_per_s2>"  SteppedSineExcitation over 16 log-spaced
///                                             frequencies f0..f1 (its own length; duration_s is
///                                             then a cut-off, see PlatformMix::Start)
///   "random:<rms_m_per_s2>"                   BandLimitedRandomExcitation, 0.5–10 Hz; default 60 s
///   "EM<n>"                                   Iso7096Excitation of class EM1..EM9; default 60 s
///   "shock:<peak_m_per_s2>"                   HalfSineShockExcitation, peak of the main pulse
///                                             (signed); default 3 s
/// Numbers must be finite; frequencies and amplitudes > 0 (the shock peak != 0), f0 < f1, and
/// inside the platform limits below (PlatformLimits: frequency band, displacement and
/// acceleration amplitude, duration). Throws ConfigError("excitation", ...) naming the string and
/// the limit, or ("duration_s", ...).
std::unique_ptr<Excitation> MakeExcitationFromSpec(const std::string& spec, double duration_s);

/// What the rig's vibration platform can do (the limits start_excitation checks): the
/// whole-body band of ISO 2631-1 / ISO 8041-1 (0.5–80 Hz; sines down to 0.1 Hz), the range of
/// its displacement sensor (±50 mm, 100 mm span), 2 g of acceleration, and one hour (random:
/// 10 min, as its signal is generated ahead; about 14 kB per second).
struct PlatformLimits {
  static constexpr double kMinFrequencyHz = 0.1;
  static constexpr double kMaxFrequencyHz = 80.0;
  static constexpr double kMaxDisplacementM = 0.05;
  static constexpr double kMaxAccelerationMPerS2 = 19.62;
  static constexpr double kMaxDurationS = 3600.0;
  static constexpr double kMaxRandomDurationS = 600.0;
};

/// The platform motion of the daemon's sim backend: a base motion (the [sim] sine) plus at most one
/// switched-in excitation e, x_b(t) = base(t) + w(t)·e(t − t0), with w = 1 until a stop and a
/// raised-cosine fade to 0 over fade_s after it (x, ẋ, ẍ stay exact derivatives of each other:
/// ẋ = w'e + wė, ẍ = w''e + 2w'ė + wë), so stopping mid-record leaves no displacement jump.
/// Start and Stop (control thread) publish an immutable segment with an atomic pointer; t0 and
/// the stop instant lie in the future of the plant's clock, so the integrator (RT thread) sees the
/// switch at a sample boundary. Old segments and excitations are freed by the next Start or Stop
/// once the reader no longer holds them (one hazard pointer: Evaluate publishes the segment it
/// reads), so memory stays flat over any number of start/stop cycles. Evaluate is RT-safe and
/// has one reader thread (the plant's integrator); the other methods are serialised by a mutex.
class PlatformMix final : public Excitation {
 public:
  explicit PlatformMix(std::unique_ptr<Excitation> base);

  PlatformMotion Evaluate(double t_s) const noexcept override;
  double duration_s() const noexcept override;
  std::string name() const override;

  /// Switches `e` in at plant time `t0_s` (it must start at rest at 0, as every kind of
  /// MakeExcitationFromSpec does). `cut_s` (finite) stops it at t0 + cut_s with the fade.
  void Start(std::unique_ptr<Excitation> e, const std::string& name, double t0_s, double cut_s,
             double fade_s);
  /// Fades the current excitation out from plant time `t_s` (no-op if none).
  void Stop(double t_s);
  /// The running excitation's name at plant time `t_s`, "" if none (ended, faded out or never
  /// started).
  std::string active_name(double t_s) const;
  /// Excitations held in memory (at most two: the running one and one the reader may hold).
  std::size_t held_excitations() const;

 private:
  struct Segment {
    const Excitation* e = nullptr;
    std::string name;
    double t0 = 0.0;
    double stop = INFINITY;  // fade start
    double fade = 0.5;
    double end = INFINITY;  // t0 + e's duration, or stop + fade
  };
  void ReclaimLocked();  // frees what neither head_ nor hazard_ holds

  std::unique_ptr<Excitation> base_;
  mutable std::mutex mu_;
  std::vector<std::unique_ptr<Excitation>> kept_;
  std::vector<std::unique_ptr<Segment>> segments_;
  std::atomic<const Segment*> head_{nullptr};
  mutable std::atomic<const Segment*> hazard_{nullptr};
};

}  // namespace activeseat
