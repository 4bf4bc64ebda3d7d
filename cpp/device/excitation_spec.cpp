#include "device/excitation_spec.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>

#include "common/config_error.hpp"
#include "plant/iso7096_spectrum.hpp"
#include "plant/random_excitation.hpp"
#include "plant/shock_excitation.hpp"
#include "plant/sine_excitation.hpp"
#include "plant/stepped_sine_excitation.hpp"

namespace activeseat {

namespace {

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t c = s.find(':', start);
    parts.push_back(s.substr(start, c == std::string::npos ? std::string::npos : c - start));
    if (c == std::string::npos) return parts;
    start = c + 1;
  }
}

double Number(const std::string& spec, const std::string& text, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
    throw ConfigError("excitation",
                      "= \"" + spec + "\" (" + what + " \"" + text + "\" is not a finite number)");
  return v;
}

double Positive(const std::string& spec, const std::string& text, const char* what) {
  const double v = Number(spec, text, what);
  if (!(v > 0.0)) throw ConfigError("excitation", "= \"" + spec + "\" (" + what + " must be > 0)");
  return v;
}

[[noreturn]] void Bad(const std::string& spec) {
  throw ConfigError(
      "excitation",
      "= \"" + spec +
          "\" (expected sine:<f_Hz>:<amp_m_per_s2>, stepped_sine:<f0_Hz>:<f1_Hz>:"
          "<amp_m_per_s2>, random:<rms_m_per_s2>, EM<1..9> or shock:<peak_m_per_s2>)");
}

using L = PlatformLimits;

void Check(const std::string& spec, bool ok, const std::string& what) {
  if (!ok) throw ConfigError("excitation", "= \"" + spec + "\" (" + what + ")");
}

void CheckFrequency(const std::string& spec, double f, const char* what) {
  Check(spec, f >= L::kMinFrequencyHz && f <= L::kMaxFrequencyHz,
        std::string(what) + " " + FormatValue(f) + " Hz is outside the platform's band " +
            FormatValue(L::kMinFrequencyHz) + "–" + FormatValue(L::kMaxFrequencyHz) + " Hz");
}

void CheckAcceleration(const std::string& spec, double a, const char* what) {
  Check(spec, std::fabs(a) <= L::kMaxAccelerationMPerS2,
        std::string(what) + " " + FormatValue(a) + " m/s² exceeds the platform's " +
            FormatValue(L::kMaxAccelerationMPerS2) + " m/s²");
}

// A sine of amplitude `a` at `f`: its displacement a/ω² (capped at `cap_m`, as a stepped sine
// caps it) must fit in the platform's stroke.
void CheckSineDisplacement(const std::string& spec, double f, double a,
                           double cap_m = std::numeric_limits<double>::infinity()) {
  const double x = std::min(a / std::pow(2.0 * M_PI * f, 2), cap_m);
  Check(spec, x <= L::kMaxDisplacementM,
        "displacement amplitude " + FormatValue(x) + " m at " + FormatValue(f) +
            " Hz exceeds the platform's " + FormatValue(L::kMaxDisplacementM) + " m");
}

}  // namespace

std::unique_ptr<Excitation> MakeExcitationFromSpec(const std::string& spec, double duration_s) {
  if (!std::isnan(duration_s)) {
    RequirePositive("duration_s", duration_s);
    const double max = spec.rfind("random:", 0) == 0 ? L::kMaxRandomDurationS : L::kMaxDurationS;
    if (duration_s > max)
      throw ConfigError("duration_s", "= " + FormatValue(duration_s) + " (the platform limit for " +
                                          spec.substr(0, spec.find(':')) + " is " +
                                          FormatValue(max) + " s)");
  }
  const std::vector<std::string> p = Split(spec);
  const std::string& kind = p[0];
  try {
    if (kind == "sine" && p.size() == 3) {
      SineParams sp;
      sp.frequency_hz = Positive(spec, p[1], "the frequency");
      sp.acceleration_amplitude_m_per_s2 = Positive(spec, p[2], "the amplitude");
      CheckFrequency(spec, sp.frequency_hz, "the frequency");
      CheckAcceleration(spec, sp.acceleration_amplitude_m_per_s2, "the amplitude");
      CheckSineDisplacement(spec, sp.frequency_hz, sp.acceleration_amplitude_m_per_s2);
      sp.duration_s = std::isnan(duration_s) ? 60.0 : duration_s;
      sp.fade_in_s = std::min(1.0, sp.duration_s / 4);
      sp.fade_out_s = sp.fade_in_s;
      return std::make_unique<SineExcitation>(sp);
    }
    if (kind == "stepped_sine" && p.size() == 4) {
      const double f0 = Positive(spec, p[1], "f0");
      const double f1 = Positive(spec, p[2], "f1");
      if (!(f1 > f0)) throw ConfigError("excitation", "= \"" + spec + "\" (f1 must be > f0)");
      CheckFrequency(spec, f0, "f0");
      CheckFrequency(spec, f1, "f1");
      SteppedSineParams sp;
      sp.frequencies_hz = LogSpacedFrequencies(f0, f1, 16);
      sp.acceleration_amplitude_m_per_s2 = Positive(spec, p[3], "the amplitude");
      CheckAcceleration(spec, sp.acceleration_amplitude_m_per_s2, "the amplitude");
      CheckSineDisplacement(spec, f0, sp.acceleration_amplitude_m_per_s2, sp.max_displacement_m);
      return std::make_unique<SteppedSineExcitation>(sp);
    }
    if (kind == "random" && p.size() == 2) {
      BandLimitedRandomParams rp;
      rp.rms_acceleration_m_per_s2 = Positive(spec, p[1], "the r.m.s.");
      // Peaks of a Gaussian signal reach about 3 r.m.s.
      CheckAcceleration(spec, 3.0 * rp.rms_acceleration_m_per_s2, "3 × the r.m.s.");
      rp.low_frequency_hz = 0.5;
      rp.high_frequency_hz = 10.0;
      rp.duration_s = std::isnan(duration_s) ? 60.0 : duration_s;
      return std::make_unique<BandLimitedRandomExcitation>(rp);
    }
    if (kind == "shock" && p.size() == 2) {
      HalfSineShockParams hp;
      hp.peak_acceleration_m_per_s2 = Number(spec, p[1], "the peak");
      if (hp.peak_acceleration_m_per_s2 == 0.0)
        throw ConfigError("excitation", "= \"" + spec + "\" (the peak must be != 0)");
      CheckAcceleration(spec, hp.peak_acceleration_m_per_s2, "the peak");
      if (!std::isnan(duration_s)) hp.duration_s = duration_s;
      return std::make_unique<HalfSineShockExcitation>(hp);
    }
    if (p.size() == 1 && kind.size() == 3 && kind[0] == 'E' && kind[1] == 'M' && kind[2] >= '1' &&
        kind[2] <= '9') {
      Iso7096Params ip;
      ip.em_class = static_cast<Iso7096Class>(kind[2] - '0');
      ip.duration_s = std::isnan(duration_s) ? 60.0 : duration_s;
      return std::make_unique<Iso7096Excitation>(ip);
    }
  } catch (const ConfigError& e) {
    if (e.field() == "excitation" || e.field() == "duration_s") throw;
    // A parameter the excitation itself refused (e.g. a shock that does not fit in duration_s).
    throw ConfigError("excitation", "= \"" + spec + "\" (" + e.what() + ")");
  }
  Bad(spec);
}

// ---- PlatformMix --------------------------------------------------------------------------------

PlatformMix::PlatformMix(std::unique_ptr<Excitation> base) : base_(std::move(base)) {
  if (!base_) throw ConfigError("base", "null");
}

PlatformMotion PlatformMix::Evaluate(double t) const noexcept {
  PlatformMotion m = base_->Evaluate(t);
  // Hazard pointer: publish the segment before using it, and re-check that it is still the
  // head (a segment that was replaced before the publication may be freed).
  const Segment* s = head_.load(std::memory_order_seq_cst);
  for (;;) {
    hazard_.store(s, std::memory_order_seq_cst);
    const Segment* again = head_.load(std::memory_order_seq_cst);
    if (again == s) break;
    s = again;
  }
  struct Release {
    std::atomic<const Segment*>& h;
    ~Release() { h.store(nullptr, std::memory_order_release); }
  } release{hazard_};
  if (!s || t < s->t0 || t >= s->end) return m;
  const PlatformMotion e = s->e->Evaluate(t - s->t0);
  double w = 1.0, w1 = 0.0, w2 = 0.0;
  if (t >= s->stop) {
    const double k = M_PI / s->fade;
    const double u = k * (t - s->stop);
    w = 0.5 * (1.0 + std::cos(u));
    w1 = -0.5 * k * std::sin(u);
    w2 = -0.5 * k * k * std::cos(u);
  }
  m.displacement_m += w * e.displacement_m;
  m.velocity_m_per_s += w1 * e.displacement_m + w * e.velocity_m_per_s;
  m.acceleration_m_per_s2 +=
      w2 * e.displacement_m + 2.0 * w1 * e.velocity_m_per_s + w * e.acceleration_m_per_s2;
  return m;
}

double PlatformMix::duration_s() const noexcept { return base_->duration_s(); }

std::string PlatformMix::name() const {
  std::lock_guard<std::mutex> lk(mu_);
  const Segment* s = head_.load(std::memory_order_acquire);
  return base_->name() + (s ? " + " + s->name : "");
}

void PlatformMix::Start(std::unique_ptr<Excitation> e, const std::string& name, double t0,
                        double cut_s, double fade_s) {
  std::lock_guard<std::mutex> lk(mu_);
  auto seg = std::make_unique<Segment>();
  seg->e = e.get();
  seg->name = name;
  seg->t0 = t0;
  seg->fade = fade_s;
  seg->end = t0 + e->duration_s();
  if (std::isfinite(cut_s)) {
    seg->stop = t0 + cut_s;
    seg->end = std::min(seg->end, seg->stop + fade_s);
  }
  kept_.push_back(std::move(e));
  head_.store(seg.get(), std::memory_order_seq_cst);
  segments_.push_back(std::move(seg));
  ReclaimLocked();
}

void PlatformMix::ReclaimLocked() {
  const Segment* head = head_.load(std::memory_order_seq_cst);
  const Segment* held = hazard_.load(std::memory_order_seq_cst);
  std::vector<std::unique_ptr<Segment>> keep;
  for (auto& seg : segments_)
    if (seg.get() == head || seg.get() == held) keep.push_back(std::move(seg));
  segments_ = std::move(keep);
  std::vector<std::unique_ptr<Excitation>> kept;
  for (auto& e : kept_) {
    bool used = false;
    for (const auto& seg : segments_) used = used || seg->e == e.get();
    if (used) kept.push_back(std::move(e));
  }
  kept_ = std::move(kept);
}

void PlatformMix::Stop(double t) {
  std::lock_guard<std::mutex> lk(mu_);
  const Segment* cur = head_.load(std::memory_order_acquire);
  if (!cur || t >= cur->end) return;
  auto seg = std::make_unique<Segment>(*cur);
  seg->stop = std::max(cur->t0, std::min(cur->stop, t));
  seg->end = std::min(cur->end, seg->stop + seg->fade);
  head_.store(seg.get(), std::memory_order_seq_cst);
  segments_.push_back(std::move(seg));
  ReclaimLocked();
}

std::size_t PlatformMix::held_excitations() const {
  std::lock_guard<std::mutex> lk(mu_);
  return kept_.size();
}

std::string PlatformMix::active_name(double t) const {
  std::lock_guard<std::mutex> lk(mu_);
  const Segment* s = head_.load(std::memory_order_acquire);
  return s && t < s->end ? s->name : "";
}

}  // namespace activeseat
