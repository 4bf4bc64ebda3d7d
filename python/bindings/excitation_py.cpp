// Bindings of the platform excitations (cpp/plant/*excitation*, iso7096_spectrum, iso8608_road).
// Thin: C++ names in snake_case, documentation lives in the C++ headers.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "binding_util.hpp"
#include "plant/excitation.hpp"
#include "plant/iso7096_spectrum.hpp"
#include "plant/iso8608_road.hpp"
#include "plant/random_excitation.hpp"
#include "plant/replay_excitation.hpp"
#include "plant/sampled_excitation.hpp"
#include "plant/shock_excitation.hpp"
#include "plant/sine_excitation.hpp"
#include "plant/stepped_sine_excitation.hpp"
#include "plant/sweep_excitation.hpp"

namespace py = pybind11;

namespace activeseat::bindings {
namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Applies `fn` to a float (returns a float) or elementwise to an array (returns an array of the
// same shape).
template <typename Fn>
py::object Elementwise(const py::object& x, Fn fn) {
  if (py::isinstance<py::float_>(x) || py::isinstance<py::int_>(x)) {
    return py::float_(fn(x.cast<double>()));
  }
  DoubleArray in = DoubleArray::ensure(x);
  if (!in) throw py::type_error("expected a float or an array of floats");
  py::array_t<double> out(std::vector<py::ssize_t>(in.shape(), in.shape() + in.ndim()));
  const double* src = in.data();
  double* dst = out.mutable_data();
  for (py::ssize_t i = 0; i < in.size(); ++i) dst[i] = fn(src[i]);
  return std::move(out);
}

// Excitation.evaluate(t): (x, v, a) as floats for a float t, as arrays shaped like t otherwise.
py::tuple Evaluate(const Excitation& e, const py::object& t) {
  if (py::isinstance<py::float_>(t) || py::isinstance<py::int_>(t)) {
    const PlatformMotion m = e.Evaluate(t.cast<double>());
    return py::make_tuple(m.displacement_m, m.velocity_m_per_s, m.acceleration_m_per_s2);
  }
  DoubleArray times = DoubleArray::ensure(t);
  if (!times) throw py::type_error("t must be a float or an array of floats");
  const std::vector<py::ssize_t> shape(times.shape(), times.shape() + times.ndim());
  py::array_t<double> x(shape);
  py::array_t<double> v(shape);
  py::array_t<double> a(shape);
  const double* src = times.data();
  double* px = x.mutable_data();
  double* pv = v.mutable_data();
  double* pa = a.mutable_data();
  const py::ssize_t n = times.size();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) {
      const PlatformMotion m = e.Evaluate(src[i]);
      px[i] = m.displacement_m;
      pv[i] = m.velocity_m_per_s;
      pa[i] = m.acceleration_m_per_s2;
    }
  }
  return py::make_tuple(x, v, a);
}

std::vector<double> ToVector(const DoubleArray& a) {
  return std::vector<double>(a.data(), a.data() + a.size());
}

py::array_t<double> ToArray(const std::vector<double>& v) {
  return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}

template <typename T>
using Holder = std::shared_ptr<T>;

}  // namespace

void DefineExcitation(py::module_& m) {
  // ---- shared types ----
  Struct<PlatformMotion>(m, "PlatformMotion", "Platform kinematics x_b, ẋ_b, ẍ_b at one instant.")
      .def(py::init<>())
      .field("displacement_m", &PlatformMotion::displacement_m, "x_b [m]")
      .field("velocity_m_per_s", &PlatformMotion::velocity_m_per_s, "ẋ_b [m/s]")
      .field("acceleration_m_per_s2", &PlatformMotion::acceleration_m_per_s2, "ẍ_b [m/s²]");

  Struct<SineDwell>(m, "SineDwell",
                    "One stepped-sine dwell; measure from start_s + settle_s to end_s.")
      .readonly("frequency_hz", &SineDwell::frequency_hz, "dwell frequency [Hz]")
      .readonly("acceleration_amplitude_m_per_s2", &SineDwell::acceleration_amplitude_m_per_s2,
                "acceleration amplitude [m/s²]")
      .readonly("start_s", &SineDwell::start_s, "start of the dwell [s]")
      .readonly("settle_s", &SineDwell::settle_s, "settling time before measuring [s]")
      .readonly("end_s", &SineDwell::end_s, "end of the dwell [s]");

  py::class_<Excitation, Holder<Excitation>>(
      m, "Excitation", "Prescribed platform motion (immutable; see cpp/plant/excitation.hpp).")
      .def("evaluate", &Evaluate, py::arg("t"),
           "(x [m], v [m/s], a [m/s²]) at time t [s]: floats for a float, arrays for an array.")
      .def_property_readonly("duration_s", &Excitation::duration_s, "Nominal duration [s].")
      .def_property_readonly("name", &Excitation::name, "Short description.")
      .def("dwells", &Excitation::dwells, "Stepped-sine schedule (empty unless stepped sine).")
      .def("__repr__", [](const py::object& self) {
        return "<" + std::string(py::str(py::type::of(self).attr("__name__"))) + " '" +
               self.cast<const Excitation&>().name() + "'>";
      });

  // ---- sine ----
  Struct<SineParams>(m, "SineParams", "Parameters of SineExcitation (set exactly one amplitude).")
      .keyword_init()
      .field("frequency_hz", &SineParams::frequency_hz, "f [Hz], (0, ∞).")
      .field("acceleration_amplitude_m_per_s2", &SineParams::acceleration_amplitude_m_per_s2,
             "A: steady-state acceleration amplitude [m/s²], ≥ 0 (math.md §5 uses 1.5 m/s²).")
      .field("displacement_amplitude_m", &SineParams::displacement_amplitude_m,
             "X: steady-state displacement amplitude [m], ≥ 0.")
      .field("duration_s", &SineParams::duration_s, "T: duration [s], (0, ∞).")
      .field("fade_in_s", &SineParams::fade_in_s, "T_in: length of the cosine fade-in [s], ≥ 0")
      .field("fade_out_s", &SineParams::fade_out_s,
             "T_out: length of the cosine fade-out [s], ≥ 0, T_in + T_out ≤ T; 0 = stop abruptly "
             "at T.");
  py::class_<SineExcitation, Excitation, Holder<SineExcitation>>(m, "SineExcitation",
                                                                 "x = X·e(t)·sin ωt.")
      .def(py::init<const SineParams&>(), py::arg("params"))
      .def_property_readonly("params", [](const SineExcitation& e) { return e.params(); })
      .def_property_readonly("displacement_amplitude_m", &SineExcitation::displacement_amplitude_m)
      .def_property_readonly("acceleration_amplitude_m_per_s2",
                             &SineExcitation::acceleration_amplitude_m_per_s2);

  // ---- stepped sine ----
  m.def("log_spaced_frequencies", &LogSpacedFrequencies, py::arg("low_hz"), py::arg("high_hz"),
        py::arg("count"), "`count` log-spaced frequencies from low_hz to high_hz inclusive.");
  Struct<SteppedSineParams>(m, "SteppedSineParams", "Parameters of SteppedSineExcitation.")
      .keyword_init()
      .field("frequencies_hz", &SteppedSineParams::frequencies_hz,
             "Dwell frequencies f_i [Hz] in playing order, each > 0.")
      .field("acceleration_amplitude_m_per_s2", &SteppedSineParams::acceleration_amplitude_m_per_s2,
             "A: acceleration amplitude of every dwell [m/s²], (0, ∞).")
      .field("max_displacement_m", &SteppedSineParams::max_displacement_m,
             "X_max: displacement cap [m], ≥ 0")
      .field("settle_periods", &SteppedSineParams::settle_periods,
             "Settle length in periods (≥ 1), including the fade-in; raised to min_settle_s if "
             "shorter.")
      .field("min_settle_s", &SteppedSineParams::min_settle_s,
             "Minimum settle time [s], ≥ 0 (rounded up to whole periods).")
      .field("measure_periods", &SteppedSineParams::measure_periods,
             "Measurement window in periods (≥ 1); raised to min_measure_s if shorter.")
      .field("min_measure_s", &SteppedSineParams::min_measure_s,
             "Minimum measurement time [s], ≥ 0 (rounded up to whole periods).")
      .field("fade_periods", &SteppedSineParams::fade_periods,
             "Cosine fade-in and fade-out length in periods, 0 ≤ fade_periods ≤ settle_periods.");
  py::class_<SteppedSineExcitation, Excitation, Holder<SteppedSineExcitation>>(
      m, "SteppedSineExcitation", "Sine dwells, each from rest to rest.")
      .def(py::init<const SteppedSineParams&>(), py::arg("params"))
      .def_property_readonly("params", [](const SteppedSineExcitation& e) { return e.params(); });

  // ---- sweep ----
  Struct<LogSweepParams>(m, "LogSweepParams", "Parameters of LogSweepExcitation.")
      .keyword_init()
      .field("start_frequency_hz", &LogSweepParams::start_frequency_hz,
             "f0: frequency at t = 0 [Hz], (0, ∞).")
      .field("end_frequency_hz", &LogSweepParams::end_frequency_hz,
             "f1: frequency at t = T [Hz], (0, ∞), ≠ f0 (f1 < f0 sweeps downward).")
      .field("acceleration_amplitude_m_per_s2", &LogSweepParams::acceleration_amplitude_m_per_s2,
             "A: nominal acceleration amplitude [m/s²], (0, ∞).")
      .field("max_displacement_m", &LogSweepParams::max_displacement_m,
             "X_max: soft displacement limit [m], ≥ 0; 0 = none.")
      .field("duration_s", &LogSweepParams::duration_s, "T: sweep duration [s], (0, ∞).")
      .field("fade_in_s", &LogSweepParams::fade_in_s, "Cosine fade-in length [s], ≥ 0.")
      .field("fade_out_s", &LogSweepParams::fade_out_s,
             "Cosine fade-out length [s], ≥ 0, fade_in_s + fade_out_s ≤ T.");
  py::class_<LogSweepExcitation, Excitation, Holder<LogSweepExcitation>>(
      m, "LogSweepExcitation", "Exponential sweep f0·(f1/f0)^(t/T).")
      .def(py::init<const LogSweepParams&>(), py::arg("params"))
      .def_property_readonly("params", [](const LogSweepExcitation& e) { return e.params(); })
      .def(
          "frequency_at",
          [](const LogSweepExcitation& e, const py::object& t) {
            return Elementwise(t, [&e](double s) { return e.FrequencyAt(s); });
          },
          py::arg("t"), "Instantaneous frequency [Hz].")
      .def(
          "phase_at",
          [](const LogSweepExcitation& e, const py::object& t) {
            return Elementwise(t, [&e](double s) { return e.PhaseAt(s); });
          },
          py::arg("t"), "Phase φ(t) [rad].");

  // ---- shock ----
  Struct<HalfSineShockParams>(m, "HalfSineShockParams",
                              "Parameters of HalfSineShockExcitation (set exactly one peak).")
      .keyword_init()
      .field(
          "peak_acceleration_m_per_s2", &HalfSineShockParams::peak_acceleration_m_per_s2,
          "A: peak acceleration of the main half-sine [m/s²], finite; 0 = use peak_displacement_m.")
      .field(
          "peak_displacement_m", &HalfSineShockParams::peak_displacement_m,
          "x_peak: extreme platform displacement [m], finite; 0 = use peak_acceleration_m_per_s2.")
      .field("pulse_duration_s", &HalfSineShockParams::pulse_duration_s,
             "D: duration of the main half-sine [s], (0, ∞).")
      .field("compensation_ratio", &HalfSineShockParams::compensation_ratio,
             "k ≥ 1: each compensating half-sine lasts k·D at peak −A/(2k).")
      .field("start_s", &HalfSineShockParams::start_s,
             "t_0: start of the first compensating pulse [s], ≥ 0.")
      .field("duration_s", &HalfSineShockParams::duration_s,
             "T: total duration [s], ≥ t_0 + (2k + 1)·D.");
  py::class_<HalfSineShockExcitation, Excitation, Holder<HalfSineShockExcitation>>(
      m, "HalfSineShockExcitation", "Half-sine pulse with compensating pulses; rest to rest.")
      .def(py::init<const HalfSineShockParams&>(), py::arg("params"))
      .def_property_readonly("params", [](const HalfSineShockExcitation& e) { return e.params(); })
      .def_property_readonly("peak_acceleration_m_per_s2",
                             &HalfSineShockExcitation::peak_acceleration_m_per_s2)
      .def_property_readonly("peak_displacement_m", &HalfSineShockExcitation::peak_displacement_m)
      .def_property_readonly("peak_time_s", &HalfSineShockExcitation::peak_time_s);

  // ---- sampled base ----
  py::class_<SampledExcitation, Excitation, Holder<SampledExcitation>>(
      m, "SampledExcitation",
      "Piecewise-linear acceleration on a uniform grid, integrated exactly.")
      .def(py::init([](const DoubleArray& a, double h, double x0, double v0, std::string name) {
             return std::make_shared<SampledExcitation>(ToVector(a), h, x0, v0, std::move(name));
           }),
           py::arg("acceleration_m_per_s2"), py::arg("sample_period_s"),
           py::arg("initial_displacement_m") = 0.0, py::arg("initial_velocity_m_per_s") = 0.0,
           py::arg("name") = "sampled acceleration")
      .def_static(
          "from_acceleration",
          [](const DoubleArray& a, double h, double taper_s, std::string name) {
            return std::make_shared<SampledExcitation>(
                SampledExcitation::FromAcceleration(ToVector(a), h, taper_s, std::move(name)));
          },
          py::arg("acceleration_m_per_s2"), py::arg("sample_period_s"), py::arg("taper_s") = 0.5,
          py::arg("name") = "sampled acceleration", "With drift removal and taper.")
      .def_static(
          "from_displacement",
          [](const DoubleArray& x, double h, double taper_s, std::string name) {
            return std::make_shared<SampledExcitation>(
                SampledExcitation::FromDisplacement(ToVector(x), h, taper_s, std::move(name)));
          },
          py::arg("displacement_m"), py::arg("sample_period_s"), py::arg("taper_s") = 0.0,
          py::arg("name") = "sampled displacement", "Natural cubic spline through the samples.")
      .def_property_readonly("sample_period_s", &SampledExcitation::sample_period_s)
      .def_property_readonly(
          "acceleration_samples",
          [](const SampledExcitation& e) { return ToArray(e.acceleration_samples()); })
      .def_property_readonly(
          "velocity_samples",
          [](const SampledExcitation& e) { return ToArray(e.velocity_samples()); })
      .def_property_readonly(
          "displacement_samples",
          [](const SampledExcitation& e) { return ToArray(e.displacement_samples()); })
      .def("__len__", &SampledExcitation::size);

  // ---- band-limited random ----
  Struct<BandLimitedRandomParams>(m, "BandLimitedRandomParams",
                                  "Parameters of BandLimitedRandomExcitation.")
      .keyword_init()
      .field("rms_acceleration_m_per_s2", &BandLimitedRandomParams::rms_acceleration_m_per_s2,
             "Target r.m.s. acceleration of the untapered record [m/s²], (0, ∞).")
      .field("low_frequency_hz", &BandLimitedRandomParams::low_frequency_hz,
             "f_lo: lower band edge [Hz], (0, f_hi).")
      .field("high_frequency_hz", &BandLimitedRandomParams::high_frequency_hz,
             "f_hi: upper band edge [Hz], (f_lo, fs/2).")
      .field("duration_s", &BandLimitedRandomParams::duration_s,
             "Record length T [s], rounded to the sample grid; T·fs ≥ 3.")
      .field("sample_rate_hz", &BandLimitedRandomParams::sample_rate_hz,
             "fs: grid rate [Hz], (0, ∞).")
      .field("taper_s", &BandLimitedRandomParams::taper_s,
             "Cosine taper of the displacement at each end [s], [0, T/2] "
             "(SampledExcitation::FromDisplacement).")
      .field("seed", &BandLimitedRandomParams::seed,
             "Random seed; equal seeds give identical records (see SynthesizeGaussianRecord).");
  py::class_<BandLimitedRandomExcitation, SampledExcitation, Holder<BandLimitedRandomExcitation>>(
      m, "BandLimitedRandomExcitation", "Seeded Gaussian acceleration, flat PSD in [f_lo, f_hi].")
      .def(py::init<const BandLimitedRandomParams&>(), py::arg("params"))
      .def_property_readonly("params",
                             [](const BandLimitedRandomExcitation& e) { return e.params(); })
      .def(
          "target_psd",
          [](const BandLimitedRandomExcitation& e, const py::object& f) {
            return Elementwise(f, [&e](double x) { return e.TargetPsd(x); });
          },
          py::arg("f"), "Target acceleration PSD [(m/s²)²/Hz].");

  // ---- ISO 8608 ----
  py::enum_<Iso8608Class>(m, "Iso8608Class", "ISO 8608 road class")
      .value("A", Iso8608Class::kA)
      .value("B", Iso8608Class::kB)
      .value("C", Iso8608Class::kC)
      .value("D", Iso8608Class::kD)
      .value("E", Iso8608Class::kE)
      .value("F", Iso8608Class::kF)
      .value("G", Iso8608Class::kG)
      .value("H", Iso8608Class::kH);
  m.def("iso8608_reference_psd", &Iso8608ReferencePsd, py::arg("road_class"),
        "G_d(n0) [m³], class geometric mean.");
  m.def(
      "iso8608_spatial_psd",
      [](Iso8608Class c, const py::object& n) {
        return Elementwise(n, [c](double x) { return Iso8608SpatialPsd(c, x); });
      },
      py::arg("road_class"), py::arg("n_cycles_per_m"), "G_d(n) [m³].");
  Struct<Iso8608RoadParams>(m, "Iso8608RoadParams", "Parameters of Iso8608RoadExcitation.")
      .keyword_init()
      .field("road_class", &Iso8608RoadParams::road_class, "Road class.")
      .field("speed_m_per_s", &Iso8608RoadParams::speed_m_per_s, "V: vehicle speed [m/s], (0, ∞).")
      .field("duration_s", &Iso8608RoadParams::duration_s,
             "Record length T [s], rounded to the sample grid.")
      .field("sample_rate_hz", &Iso8608RoadParams::sample_rate_hz,
             "fs: grid rate [Hz], (0, ∞), ≥ 2·max_frequency_hz.")
      .field("cutoff_cycles_per_m", &Iso8608RoadParams::cutoff_cycles_per_m,
             "n_c: low-frequency cut [cycle/m], ≥ 0; f_c = n_c·V.")
      .field("max_frequency_hz", &Iso8608RoadParams::max_frequency_hz,
             "f_max: highest temporal frequency generated [Hz], (f_c, fs/2].")
      .field("taper_s", &Iso8608RoadParams::taper_s,
             "Cosine taper of the displacement at each end [s], [0, T/2].")
      .field("seed", &Iso8608RoadParams::seed,
             "Random seed; equal seeds give identical records (see SynthesizeGaussianRecord).");
  py::class_<Iso8608RoadExcitation, SampledExcitation, Holder<Iso8608RoadExcitation>>(
      m, "Iso8608RoadExcitation", "ISO 8608 road profile at constant speed.")
      .def(py::init<const Iso8608RoadParams&>(), py::arg("params"))
      .def_property_readonly("params", [](const Iso8608RoadExcitation& e) { return e.params(); })
      .def(
          "target_displacement_psd",
          [](const Iso8608RoadExcitation& e, const py::object& f) {
            return Elementwise(f, [&e](double x) { return e.TargetDisplacementPsd(x); });
          },
          py::arg("f"), "Target temporal displacement PSD G_z(f) [m²/Hz].");

  // ---- ISO 7096 ----
  py::enum_<Iso7096Class>(m, "Iso7096Class", "ISO 7096 input spectral class")
      .value("EM1", Iso7096Class::kEM1)
      .value("EM2", Iso7096Class::kEM2)
      .value("EM3", Iso7096Class::kEM3)
      .value("EM4", Iso7096Class::kEM4)
      .value("EM5", Iso7096Class::kEM5)
      .value("EM6", Iso7096Class::kEM6)
      .value("EM7", Iso7096Class::kEM7)
      .value("EM8", Iso7096Class::kEM8)
      .value("EM9", Iso7096Class::kEM9);
  Struct<Iso7096ClassSpec>(m, "Iso7096ClassSpec", "Definition of one ISO 7096 class.")
      .readonly("name", &Iso7096ClassSpec::name, "\"EM1\" … \"EM9\"")
      .readonly("highpass_hz", &Iso7096ClassSpec::highpass_hz, "high-pass corner [Hz]")
      .readonly("highpass_poles", &Iso7096ClassSpec::highpass_poles, "high-pass order (2, 4 or 8)")
      .readonly("lowpass_hz", &Iso7096ClassSpec::lowpass_hz, "low-pass corner [Hz]")
      .readonly("lowpass_poles", &Iso7096ClassSpec::lowpass_poles, "low-pass order (1, 2, 4 or 8)")
      .readonly("g_max_m2_per_s4_per_hz", &Iso7096ClassSpec::g_max_m2_per_s4_per_hz,
                "G_max [(m/s²)²/Hz]")
      .readonly("target_rms_m_per_s2", &Iso7096ClassSpec::target_rms_m_per_s2,
                "unweighted r.m.s. inside the band [m/s²]")
      .readonly("band_low_hz", &Iso7096ClassSpec::band_low_hz,
                "lower edge of the 8-pole r.m.s. band [Hz] (0.89)")
      .readonly("band_high_hz", &Iso7096ClassSpec::band_high_hz,
                "upper edge of the 8-pole r.m.s. band [Hz] (11.22 or 17.78)")
      .repr([](const Iso7096ClassSpec& s) {
        return std::string("<Iso7096ClassSpec ") + s.name + ">";
      });
  m.def("iso7096_spec", &Iso7096Spec, py::arg("em_class"), py::return_value_policy::reference,
        "Class definition (HVLab; EM7 target 2.26 m/s², see C++ docs).");
  m.def(
      "iso7096_target_psd",
      [](Iso7096Class c, const py::object& f) {
        Iso7096Spec(c);  // throws ConfigError for an invalid class
        return Elementwise(f, [c](double x) { return Iso7096TargetPsd(c, x); });
      },
      py::arg("em_class"), py::arg("f"), "Target acceleration PSD G(f) [(m/s²)²/Hz].");
  m.def(
      "iso7096_band_gain",
      [](Iso7096Class c, const py::object& f) {
        Iso7096Spec(c);  // throws ConfigError for an invalid class
        return Elementwise(f, [c](double x) { return Iso7096BandGain(c, x); });
      },
      py::arg("em_class"), py::arg("f"), "|H_band(f)| of the class's 8-pole r.m.s. band.");
  Struct<Iso7096Params>(m, "Iso7096Params", "Parameters of Iso7096Excitation.")
      .keyword_init()
      .field("em_class", &Iso7096Params::em_class, "Input spectral class.")
      .field("duration_s", &Iso7096Params::duration_s,
             "Record length T [s], rounded to the sample grid.")
      .field("sample_rate_hz", &Iso7096Params::sample_rate_hz,
             "fs: grid rate [Hz], ≥ 100 (HVLab's minimum for seat testing).")
      .field("taper_s", &Iso7096Params::taper_s, "Cosine taper at each end [s], [0, T/2].")
      .field("seed", &Iso7096Params::seed,
             "Random seed; equal seeds give identical records (see SynthesizeGaussianRecord).");
  py::class_<Iso7096Excitation, SampledExcitation, Holder<Iso7096Excitation>>(
      m, "Iso7096Excitation", "Seeded ISO 7096 EM-class input signal.")
      .def(py::init<const Iso7096Params&>(), py::arg("params"))
      .def_property_readonly("params", [](const Iso7096Excitation& e) { return e.params(); })
      .def_property_readonly("spec", &Iso7096Excitation::spec, py::return_value_policy::reference)
      .def(
          "target_psd",
          [](const Iso7096Excitation& e, const py::object& f) {
            return Elementwise(f, [&e](double x) { return e.TargetPsd(x); });
          },
          py::arg("f"), "Target acceleration PSD [(m/s²)²/Hz].");

  // ---- replay ----
  py::enum_<ReplayQuantity>(m, "ReplayQuantity", "What a replayed record measures")
      .value("acceleration", ReplayQuantity::kAcceleration)
      .value("displacement", ReplayQuantity::kDisplacement);
  Struct<ReplayParams>(m, "ReplayParams", "Parameters of ReplayExcitation.")
      .keyword_init()
      .field("quantity", &ReplayParams::quantity, "What the values are.")
      .field("sample_rate_hz", &ReplayParams::sample_rate_hz,
             "fs of the uniform replay grid [Hz], ≥ 0; 0 = the reciprocal of the median input "
             "interval.")
      .field("highpass_hz", &ReplayParams::highpass_hz,
             "Zero-phase high-pass corner [Hz], [0, fs/2); 0 = off.")
      .field("lowpass_hz", &ReplayParams::lowpass_hz,
             "Zero-phase low-pass corner [Hz], [0, fs/2); 0 = off.")
      .field("taper_s", &ReplayParams::taper_s,
             "Cosine taper of the displacement at each end [s], [0, T/2]");
  py::class_<ReplayExcitation, SampledExcitation, Holder<ReplayExcitation>>(
      m, "ReplayExcitation", "Recorded platform acceleration or displacement.")
      .def(py::init([](const DoubleArray& time_s, const DoubleArray& values,
                       const ReplayParams& params, const std::string& source) {
             return std::make_shared<ReplayExcitation>(ToVector(time_s), ToVector(values), params,
                                                       source);
           }),
           py::arg("time_s"), py::arg("values"), py::arg("params"), py::arg("source") = "arrays")
      .def_static(
          "from_csv",
          [](const std::string& path, const std::string& time_column,
             const std::string& value_column, const ReplayParams& params) {
            return std::make_shared<ReplayExcitation>(
                ReplayExcitation::FromCsv(path, time_column, value_column, params));
          },
          py::arg("path"), py::arg("time_column"), py::arg("value_column"), py::arg("params"))
      .def_property_readonly("params", [](const ReplayExcitation& e) { return e.params(); });
}

}  // namespace activeseat::bindings
