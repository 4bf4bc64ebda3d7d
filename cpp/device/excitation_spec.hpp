// The excitation strings of the control socket's start_excitation (docs/rig.md) and the platform
// motion of the sim backend that such an excitation is switched into while the loop runs.
#pragma once

#include <atomic>
#include <cmath>
#include <memory>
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
/// Numbers must be finite; frequencies and amplitudes > 0 (the shock peak != 0), f0 < f1.
/// Throws ConfigError("excitation", ...) naming the string, or ("duration_s", ...).
std::unique_ptr<Excitation> MakeExcitationFromSpec(const std::string& spec, double duration_s);

/// The platform motion of the daemon's sim backend: a base motion (the [sim] sine) plus at most one
/// switched-in excitation e, x_b(t) = base(t) + w(t)·e(t − t0), with w = 1 until a stop and a
/// raised-cosine fade to 0 over fade_s after it (x, ẋ, ẍ stay exact derivatives of each other:
/// ẋ = w'e + wė, ẍ = w''e + 2w'ė + wë), so stopping mid-record leaves no displacement jump.
/// Start and Stop (control thread) publish an immutable segment with an atomic pointer; t0 and
/// the stop instant lie in the future of the plant's clock, so the integrator (RT thread) sees the
/// switch at a sample boundary. Every excitation and segment is kept until destruction (no free
/// while the RT thread may read one). Evaluate is RT-safe.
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

 private:
  struct Segment {
    const Excitation* e = nullptr;
    std::string name;
    double t0 = 0.0;
    double stop = INFINITY;  // fade start
    double fade = 0.5;
    double end = INFINITY;  // t0 + e's duration, or stop + fade
  };
  std::unique_ptr<Excitation> base_;
  std::vector<std::unique_ptr<Excitation>> kept_;
  std::vector<std::unique_ptr<Segment>> segments_;
  std::atomic<const Segment*> head_{nullptr};
};

}  // namespace activeseat
