#include "device/comedi_backend.hpp"

#include <comedilib.h>
#include <time.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <exception>

#include "common/config_error.hpp"

namespace activeseat {

struct ComediBackend::Impl {
  comedi_t* dev = nullptr;
  int ao_subdevice = -1;
  unsigned ao_chanspec = 0;
  int enable_subdevice = -1;
  int estop_subdevice = -1;
  // The read instruction list: one INSN_READ per used input channel.
  std::array<comedi_insn, kNumSensorChannels> insns{};
  std::array<lsampl_t, kNumSensorChannels> raw{};
  std::array<int, kNumSensorChannels> insn_channel{};  // sensor channel of insns[i]
  comedi_insnlist list{};
};

namespace {

std::string ComediError() { return comedi_strerror(comedi_errno()); }

int Aref(AnalogReference r) {
  switch (r) {
    case AnalogReference::kCommon:
      return AREF_COMMON;
    case AnalogReference::kDifferential:
      return AREF_DIFF;
    case AnalogReference::kOther:
      return AREF_OTHER;
    default:
      return AREF_GROUND;
  }
}

unsigned ArefFlag(AnalogReference r) {
  switch (r) {
    case AnalogReference::kCommon:
      return SDF_COMMON;
    case AnalogReference::kDifferential:
      return SDF_DIFF;
    case AnalogReference::kOther:
      return SDF_OTHER;
    default:
      return SDF_GROUND;
  }
}

const char* TypeName(int type) {
  switch (type) {
    case COMEDI_SUBD_AI:
      return "analog input";
    case COMEDI_SUBD_AO:
      return "analog output";
    case COMEDI_SUBD_DI:
      return "digital input";
    case COMEDI_SUBD_DO:
      return "digital output";
    case COMEDI_SUBD_DIO:
      return "digital I/O";
    case COMEDI_SUBD_UNUSED:
      return "unused";
    default:
      return "other";
  }
}

// Resolves a subdevice index (-1 = the first of `want`) and checks its type; throws ConfigError.
int ResolveSubdevice(comedi_t* dev, const std::string& field, int subdevice,
                     std::initializer_list<int> allowed) {
  const int n = comedi_get_n_subdevices(dev);
  if (subdevice < 0) {
    for (int t : allowed) {
      const int s = comedi_find_subdevice_by_type(dev, t, 0);
      if (s >= 0) return s;
    }
    throw ConfigError(field + "subdevice", "= -1 (auto), but the card has no " +
                                               std::string(TypeName(*allowed.begin())) +
                                               " subdevice");
  }
  if (subdevice >= n)
    throw ConfigError(field + "subdevice", "= " + std::to_string(subdevice) + " (the card has " +
                                               std::to_string(n) + " subdevices)");
  const int type = comedi_get_subdevice_type(dev, static_cast<unsigned>(subdevice));
  for (int t : allowed)
    if (type == t) return subdevice;
  throw ConfigError(field + "subdevice", "= " + std::to_string(subdevice) + " is a " +
                                             TypeName(type) + " subdevice (must be " +
                                             TypeName(*allowed.begin()) + ")");
}

void CheckChannel(comedi_t* dev, const std::string& field, int subdevice, int channel) {
  const int n = comedi_get_n_channels(dev, static_cast<unsigned>(subdevice));
  if (channel >= n)
    throw ConfigError(field + "channel", "= " + std::to_string(channel) + " (subdevice " +
                                             std::to_string(subdevice) + " has " +
                                             std::to_string(n) + " channels)");
}

// Checks an analog channel and returns what the card says about it.
DaqChannelInfo Probe(comedi_t* dev, const std::string& field, int subdevice,
                     const DaqAnalogChannel& c, bool use_cal, comedi_calibration_t* softcal,
                     bool output) {
  const unsigned sd = static_cast<unsigned>(subdevice);
  const unsigned ch = static_cast<unsigned>(c.channel);
  CheckChannel(dev, field, subdevice, c.channel);
  const int nr = comedi_get_n_ranges(dev, sd, ch);
  if (c.range >= nr)
    throw ConfigError(field + "range", "= " + std::to_string(c.range) + " (subdevice " +
                                           std::to_string(subdevice) + " channel " +
                                           std::to_string(c.channel) + " has " +
                                           std::to_string(nr) + " ranges)");
  const comedi_range* r = comedi_get_range(dev, sd, ch, static_cast<unsigned>(c.range));
  if (!r || r->unit != UNIT_volt)
    throw ConfigError(field + "range", "= " + std::to_string(c.range) + " is not a voltage range");
  const int flags = comedi_get_subdevice_flags(dev, sd);
  if (flags >= 0 && !(static_cast<unsigned>(flags) & ArefFlag(c.reference)))
    throw ConfigError(field + "reference",
                      "is not supported by subdevice " + std::to_string(subdevice));
  DaqChannelInfo info;
  info.maxdata = comedi_get_maxdata(dev, sd, ch);
  info.range = {r->min, r->max};
  info.to_volts = LinearToVolts(info.range, info.maxdata);
  info.from_volts = LinearFromVolts(info.range, info.maxdata);
  if (use_cal) {
    comedi_polynomial_t p{};
    const comedi_conversion_direction dir = output ? COMEDI_FROM_PHYSICAL : COMEDI_TO_PHYSICAL;
    const unsigned rg = static_cast<unsigned>(c.range);
    int ok = -1;
    if (flags >= 0 && (static_cast<unsigned>(flags) & SDF_SOFT_CALIBRATED)) {
      if (softcal) ok = comedi_get_softcal_converter(sd, ch, rg, dir, softcal, &p);
    } else {
      ok = comedi_get_hardcal_converter(dev, sd, ch, rg, dir, &p);
    }
    if (ok == 0 && p.order < 4) {  // order is unsigned
      DaqPolynomial q;
      q.order = static_cast<int>(p.order);
      q.expansion_origin = p.expansion_origin;
      for (int i = 0; i < 4; ++i) q.coefficients[static_cast<std::size_t>(i)] = p.coefficients[i];
      (output ? info.from_volts : info.to_volts) = q;
    }
  }
  return info;
}

int ResolveLine(comedi_t* dev, const std::string& field, const DaqDigitalLine& l, bool output) {
  const int sd =
      ResolveSubdevice(dev, field, l.subdevice,
                       output ? std::initializer_list<int>{COMEDI_SUBD_DIO, COMEDI_SUBD_DO}
                              : std::initializer_list<int>{COMEDI_SUBD_DIO, COMEDI_SUBD_DI});
  CheckChannel(dev, field, sd, l.channel);
  if (comedi_get_subdevice_type(dev, static_cast<unsigned>(sd)) == COMEDI_SUBD_DIO &&
      comedi_dio_config(dev, static_cast<unsigned>(sd), static_cast<unsigned>(l.channel),
                        output ? COMEDI_OUTPUT : COMEDI_INPUT) < 0)
    throw ConfigError(field + "channel", "cannot be configured as " +
                                             std::string(output ? "output" : "input") + " (" +
                                             ComediError() + ")");
  return sd;
}

}  // namespace

ComediBackend::ComediBackend(const ComediBackendConfig& config)
    : cfg_(config), impl_(std::make_unique<Impl>()) {
  Validate(cfg_);
}

ComediBackend::~ComediBackend() {
  Shutdown();
  if (impl_->dev) comedi_close(impl_->dev);
}

BackendResult ComediBackend::OnConfigure() {
  Impl& m = *impl_;
  m.dev = comedi_open(cfg_.device.c_str());
  if (!m.dev) {
    const int err = errno;
    return {BackendStatus::kError, "device = \"" + cfg_.device + "\": cannot open (" +
                                       (err ? std::string(strerror(err)) : ComediError()) +
                                       "); is the comedi driver loaded and the board configured "
                                       "(comedi_config)?"};
  }
  comedi_calibration_t* softcal = nullptr;
  try {
    if (cfg_.use_card_calibration) {
      if (char* p = comedi_get_default_calibration_path(m.dev)) {
        softcal = comedi_parse_calibration_file(p);
        std::free(p);
      }
    }
    std::array<DaqChannelInfo, kNumSensorChannels> in{};
    int n = 0;
    for (int c = 0; c < kNumSensorChannels; ++c) {
      const DaqAnalogChannel& a = cfg_.inputs[c];
      if (!a.used) continue;
      const std::string f = std::string("inputs.") + SensorChannelName(c) + ".";
      const int sd = ResolveSubdevice(m.dev, f, a.subdevice, {COMEDI_SUBD_AI});
      in[c] = Probe(m.dev, f, sd, a, cfg_.use_card_calibration, softcal, false);
      comedi_insn& insn = m.insns[static_cast<std::size_t>(n)];
      insn = comedi_insn{};
      insn.insn = INSN_READ;
      insn.n = 1;
      insn.data = &m.raw[static_cast<std::size_t>(n)];
      insn.subdev = static_cast<unsigned>(sd);
      insn.chanspec = CR_PACK(a.channel, a.range, Aref(a.reference));
      m.insn_channel[static_cast<std::size_t>(n)] = c;
      ++n;
    }
    m.list.n_insns = static_cast<unsigned>(n);
    m.list.insns = m.insns.data();
    m.ao_subdevice = ResolveSubdevice(m.dev, "output.", cfg_.output.subdevice, {COMEDI_SUBD_AO});
    const DaqChannelInfo out = Probe(m.dev, "output.", m.ao_subdevice, cfg_.output,
                                     cfg_.use_card_calibration, softcal, true);
    m.ao_chanspec = CR_PACK(cfg_.output.channel, cfg_.output.range, Aref(cfg_.output.reference));
    m.enable_subdevice =
        cfg_.drive_enable.used ? ResolveLine(m.dev, "drive_enable.", cfg_.drive_enable, true) : -1;
    m.estop_subdevice = cfg_.estop.used ? ResolveLine(m.dev, "estop.", cfg_.estop, false) : -1;
    map_ = std::make_unique<DaqChannelMap>(cfg_, in, out);
  } catch (const std::exception& e) {
    if (softcal) comedi_cleanup_calibration(softcal);
    comedi_close(m.dev);
    m.dev = nullptr;
    map_.reset();
    return {BackendStatus::kError, std::string(cfg_.device) + ": " + e.what()};
  }
  if (softcal) comedi_cleanup_calibration(softcal);
  seq_ = 0;
  enabled_ = false;
  if (Output(map_->SafeOutputRaw(), false) != WriteStatus::kOk) {
    comedi_close(m.dev);
    m.dev = nullptr;
    map_.reset();
    return {BackendStatus::kError,
            "output.channel: the safe output could not be written (" + ComediError() + ")"};
  }
  return {BackendStatus::kOk,
          "comedi: " + cfg_.device + " (" +
              (comedi_get_board_name(m.dev) ? comedi_get_board_name(m.dev) : "?") + "), " +
              std::to_string(m.list.n_insns) + " inputs"};
}

BackendResult ComediBackend::OnActivate() { return {BackendStatus::kOk, "ok"}; }
BackendResult ComediBackend::OnDeactivate() { return {BackendStatus::kOk, "ok"}; }

BackendResult ComediBackend::OnShutdown() {
  if (impl_->dev) {
    comedi_close(impl_->dev);
    impl_->dev = nullptr;
  }
  return {BackendStatus::kOk, "ok"};
}

ReadStatus ComediBackend::read(SensorSample& sample, std::int64_t) noexcept {
  Impl& m = *impl_;
  if (!configured() || !m.dev || !map_) return ReadStatus::kNotReady;
  if (m.list.n_insns > 0 && comedi_do_insnlist(m.dev, &m.list) < static_cast<int>(m.list.n_insns)) {
    ++stats_.read_errors;
    return ReadStatus::kError;
  }
  std::uint32_t status = enabled_ ? kStatusDriveEnabled : 0u;
  if (m.estop_subdevice >= 0) {
    unsigned bit = 0;
    if (comedi_dio_read(m.dev, static_cast<unsigned>(m.estop_subdevice),
                        static_cast<unsigned>(cfg_.estop.channel), &bit) < 0) {
      ++stats_.read_errors;
      return ReadStatus::kError;
    }
    if ((bit != 0) == cfg_.estop.active_high) status |= kStatusEstop;
  }
  for (int c = 0; c < kNumSensorChannels; ++c)
    sample.raw_counts[c] = map_->InputCounts(c, 0);  // unused channels: invalid
  for (unsigned i = 0; i < m.list.n_insns; ++i) {
    const int c = m.insn_channel[i];
    sample.raw_counts[c] = map_->InputCounts(c, m.raw[i]);
  }
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  sample.seq = seq_++;
  sample.t_device_ns = static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
  sample.status = status;
  ++stats_.reads;
  return ReadStatus::kOk;
}

WriteStatus ComediBackend::Output(std::uint32_t raw, bool enable) noexcept {
  Impl& m = *impl_;
  ++stats_.writes;
  bool ok = true;
  // Releasing the enable goes first, asserting it last: the drive never sees a stale command.
  if (!enable && m.enable_subdevice >= 0)
    ok = comedi_dio_write(m.dev, static_cast<unsigned>(m.enable_subdevice),
                          static_cast<unsigned>(cfg_.drive_enable.channel),
                          cfg_.drive_enable.active_high ? 0u : 1u) >= 0;
  const unsigned ch = CR_CHAN(m.ao_chanspec), rg = CR_RANGE(m.ao_chanspec),
                 ar = CR_AREF(m.ao_chanspec);
  ok = comedi_data_write(m.dev, static_cast<unsigned>(m.ao_subdevice), ch, rg, ar, raw) >= 0 && ok;
  if (enable && m.enable_subdevice >= 0 && ok)
    ok = comedi_dio_write(m.dev, static_cast<unsigned>(m.enable_subdevice),
                          static_cast<unsigned>(cfg_.drive_enable.channel),
                          cfg_.drive_enable.active_high ? 1u : 0u) >= 0;
  enabled_ = enable && ok;
  if (!ok) {
    ++stats_.write_errors;
    return WriteStatus::kError;
  }
  return WriteStatus::kOk;
}

WriteStatus ComediBackend::write(const Command& command) noexcept {
  if (!active()) return WriteStatus::kNotActive;
  if (!impl_->dev || !map_) return WriteStatus::kNotReady;
  if (!command.drive_enable) return Output(map_->SafeOutputRaw(), false);
  return Output(map_->OutputRaw(map_->OutputVolts(command.dac_counts)), true);
}

WriteStatus ComediBackend::write_safe() noexcept {
  if (!configured() || !impl_->dev || !map_) return WriteStatus::kNotReady;
  return Output(map_->SafeOutputRaw(), false);
}

}  // namespace activeseat
