// Thin bindings of cpp/metrics: names as in C++ (snake_case), docs are the C++ doc comments'
// one-line summaries. Conversions only: numpy/list in via stl.h, numpy arrays out.
#include <pybind11/complex.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <complex>
#include <limits>
#include <vector>

#include "binding_util.hpp"
#include "metrics/iso2631_weighting.hpp"
#include "metrics/transmissibility.hpp"
#include "metrics/vibration_metrics.hpp"

namespace py = pybind11;

namespace activeseat::bindings {
namespace {

template <typename T>
py::array_t<T> ToArray(const std::vector<T>& v) {
  py::array_t<T> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

/// Coefficients as a scipy-style second-order-section array, rows [b0, b1, b2, 1, a1, a2].
py::array_t<double> ToSos(const WeightingFilterCoefficients& c) {
  py::array_t<double> out({static_cast<py::ssize_t>(c.num_sections), py::ssize_t{6}});
  auto m = out.mutable_unchecked<2>();
  for (int i = 0; i < c.num_sections; ++i) {
    const Biquad& q = c.sections[i];
    const double row[6] = {q.b0, q.b1, q.b2, 1.0, q.a1, q.a2};
    for (int j = 0; j < 6; ++j) m(i, j) = row[j];
  }
  return out;
}

}  // namespace

void DefineMetrics(py::module_& m) {
  // ---- iso2631_weighting.hpp
  py::enum_<Weighting>(m, "Weighting", "ISO 8041-1 Table 3 frequency weightings.")
      .value("Wk", Weighting::kWk)
      .value("Wd", Weighting::kWd)
      .value("Wc", Weighting::kWc)
      .value("We", Weighting::kWe)
      .value("Wf", Weighting::kWf)
      .value("Wj", Weighting::kWj)
      .value("Wb", Weighting::kWb);
  py::enum_<Discretization>(m, "Discretization", "Analog-to-digital mapping of each section.")
      .value("prewarped_bilinear", Discretization::kPrewarpedBilinear)
      .value("bilinear", Discretization::kBilinear);

  Struct<WeightingParameters>(m, "WeightingParameters",
                              "ISO 8041-1 cascade parameters [Hz, -]; inf = absent stage.")
      .readonly("f1_hz", &WeightingParameters::f1_hz,
                "band-limiting high-pass corner f1 [Hz] (2nd-order Butterworth, Q1 = 1/√2)")
      .readonly("f2_hz", &WeightingParameters::f2_hz,
                "band-limiting low-pass corner f2 [Hz] (2nd-order Butterworth, Q2 = 1/√2)")
      .readonly("f3_hz", &WeightingParameters::f3_hz,
                "acceleration-velocity transition numerator corner f3 [Hz]")
      .readonly("f4_hz", &WeightingParameters::f4_hz,
                "acceleration-velocity transition denominator corner f4 [Hz]")
      .readonly("q4", &WeightingParameters::q4, "transition quality factor Q4 [-]")
      .readonly("f5_hz", &WeightingParameters::f5_hz, "upward-step numerator corner f5 [Hz]")
      .readonly("q5", &WeightingParameters::q5, "upward-step numerator quality factor Q5 [-]")
      .readonly("f6_hz", &WeightingParameters::f6_hz, "upward-step denominator corner f6 [Hz]")
      .readonly("q6", &WeightingParameters::q6, "upward-step denominator quality factor Q6 [-]")
      .readonly("k", &WeightingParameters::k, "gain factor K of the transition stage [-]");

  m.def("weighting_name", &WeightingName, "Short name of a weighting ('Wk', ...).",
        py::arg("weighting"));
  m.def("get_weighting_parameters", &GetWeightingParameters,
        "ISO 8041-1 Table 3 parameters of a weighting.", py::arg("weighting"));
  m.def("weighting_response", py::vectorize(&WeightingResponse),
        "Analog H(j2*pi*f) = H_h H_l H_t H_s of the weighting at f_hz [Hz] (ISO 8041-1 (5)).",
        py::arg("weighting"), py::arg("f_hz"));

  py::class_<WeightingFilter>(m, "WeightingFilter",
                              "Discrete ISO 8041-1 weighting: biquad cascade, zero initial state.")
      .def(py::init<Weighting, double, Discretization>(), py::arg("weighting"), py::arg("fs_hz"),
           py::arg("method") = Discretization::kPrewarpedBilinear)
      .def_property_readonly(
          "sos", [](const WeightingFilter& f) { return ToSos(f.coefficients()); },
          "Coefficients as (n, 6) second-order sections [b0, b1, b2, 1, a1, a2].")
      .def_property_readonly(
          "fs_hz", [](const WeightingFilter& f) { return f.coefficients().fs_hz; }, "fs [Hz].")
      .def_property_readonly("weighting",
                             [](const WeightingFilter& f) { return f.coefficients().weighting; })
      .def_property_readonly("method",
                             [](const WeightingFilter& f) { return f.coefficients().method; })
      .def("reset", &WeightingFilter::Reset, "Set the state to zero.")
      .def("step", &WeightingFilter::Step, "Filter one sample (advances the state).", py::arg("x"))
      .def(
          "filter",
          [](const WeightingFilter& f, const std::vector<double>& x) {
            return ToArray(f.Filter(x));
          },
          "Filter a record from zero state (object state untouched).", py::arg("x"))
      .def(
          "frequency_response",
          [](const WeightingFilter& filter, const py::array_t<double>& f_hz) {
            return py::vectorize([&filter](double f) { return filter.FrequencyResponse(f); })(f_hz);
          },
          "Digital response H(exp(j2*pi*f/fs)) at f_hz [Hz].", py::arg("f_hz"));

  m.def(
      "apply_weighting",
      [](const std::vector<double>& a, double fs_hz, Weighting weighting, Discretization method) {
        return ToArray(ApplyWeighting(a, fs_hz, weighting, method));
      },
      "Weight a record a [m/s^2] sampled at fs_hz [Hz] from zero state.", py::arg("a"),
      py::arg("fs_hz"), py::arg("weighting"),
      py::arg("method") = Discretization::kPrewarpedBilinear);

  // ---- vibration_metrics.hpp
  py::enum_<RunningRmsMethod>(m, "RunningRmsMethod", "Running r.m.s. integration (ISO 2631-1).")
      .value("linear", RunningRmsMethod::kLinear)
      .value("exponential", RunningRmsMethod::kExponential);

  m.attr("BASIC_METHOD_MAX_CREST_FACTOR") = kBasicMethodMaxCrestFactor;
  m.attr("MTVV_RATIO_THRESHOLD") = kMtvvRatioThreshold;
  m.attr("VDV_RATIO_THRESHOLD") = kVdvRatioThreshold;
  m.attr("WBV_A8_ACTION_VALUE") = kWbvA8ActionValue;
  m.attr("WBV_A8_LIMIT_VALUE") = kWbvA8LimitValue;
  m.attr("WBV_VDV_ACTION_VALUE") = kWbvVdvActionValue;
  m.attr("WBV_VDV_LIMIT_VALUE") = kWbvVdvLimitValue;

  m.def("rms", &Rms, "Unweighted r.m.s. [(1/N) sum a^2]^(1/2).", py::arg("a"));
  m.def("peak", &Peak, "Peak value max |a|.", py::arg("a"));
  m.def("weighted_rms", &WeightedRms, "Weighted r.m.s. a_w (ISO 2631-1 Eq. 1) [m/s^2].",
        py::arg("a"), py::arg("fs_hz"), py::arg("weighting") = Weighting::kWk,
        py::arg("method") = Discretization::kPrewarpedBilinear);
  m.def(
      "running_rms",
      [](const std::vector<double>& a_w, double fs_hz, double tau_s, RunningRmsMethod method) {
        return ToArray(RunningRms(a_w, fs_hz, tau_s, method));
      },
      "Running r.m.s. of the weighted a_w (ISO 2631-1 Eq. 2/3) [m/s^2].", py::arg("a_w"),
      py::arg("fs_hz"), py::arg("tau_s") = 1.0, py::arg("method") = RunningRmsMethod::kLinear);
  m.def("mtvv", &Mtvv, "MTVV = max running r.m.s. of the weighted a_w (Eq. 4) [m/s^2].",
        py::arg("a_w"), py::arg("fs_hz"), py::arg("tau_s") = 1.0,
        py::arg("method") = RunningRmsMethod::kLinear);
  m.def("vdv", &Vdv, "VDV = (sum a_w^4 dt)^(1/4) of the weighted a_w (Eq. 5) [m/s^1.75].",
        py::arg("a_w"), py::arg("fs_hz"));
  m.def("crest_factor", &CrestFactor, "Crest factor max|a_w|/a_w of the weighted a_w.",
        py::arg("a_w"));
  m.def("mtvv_ratio", &MtvvRatio, "MTVV/a_w of the weighted a_w.", py::arg("a_w"), py::arg("fs_hz"),
        py::arg("tau_s") = 1.0, py::arg("method") = RunningRmsMethod::kLinear);
  m.def("vdv_ratio", &VdvRatio, "VDV/(a_w T^(1/4)) of the weighted a_w.", py::arg("a_w"),
        py::arg("fs_hz"));
  m.def("daily_exposure_a8", &DailyExposureA8, "A(8) = a sqrt(T / 8 h) [m/s^2].", py::arg("a"),
        py::arg("exposure_duration_s"));
  m.def("seat", &Seat, "SEAT = a_wS/a_wP (ISO 10326-1), same weighting on both signals.",
        py::arg("a_platform"), py::arg("a_seat"), py::arg("fs_hz"),
        py::arg("weighting") = Weighting::kWk,
        py::arg("method") = Discretization::kPrewarpedBilinear);
  m.def("seat_from_transmissibility", &SeatFromTransmissibility,
        "SEAT = [int |T|^2 G_pp W^2 df / int G_pp W^2 df]^(1/2), trapezoid on the grid.",
        py::arg("f_hz"), py::arg("transmissibility"), py::arg("floor_psd"),
        py::arg("weighting") = Weighting::kWk);

  // ---- transmissibility.hpp
  m.def("lock_in_amplitude", &LockInAmplitude,
        "Complex amplitude X of x at f_hz over whole periods in [t0_s, t1_s]: x ~ Re(X e^{jwt}).",
        py::arg("x"), py::arg("fs_hz"), py::arg("f_hz"), py::arg("t0_s") = 0.0,
        py::arg("t1_s") = std::numeric_limits<double>::infinity());

  Struct<SteppedSineResult>(m, "SteppedSineResult", "Stepped-sine ratio at one frequency.")
      .readonly("frequency_hz", &SteppedSineResult::frequency_hz, "drive frequency f [Hz]")
      .readonly("input_amplitude", &SteppedSineResult::input_amplitude,
                "lock-in complex amplitude X of x [unit of x]")
      .readonly("output_amplitude", &SteppedSineResult::output_amplitude,
                "lock-in complex amplitude Y of y [unit of y]")
      .readonly("ratio", &SteppedSineResult::ratio,
                "transmissibility T = Y/X [unit of y / unit of x]")
      .readonly("magnitude", &SteppedSineResult::magnitude,
                "|T|, the steady-state amplitude (or r.m.s.) ratio")
      .readonly("phase_rad", &SteppedSineResult::phase_rad,
                "∠T in (−π, π] [rad]; negative = output lags")
      .readonly("periods", &SteppedSineResult::periods, "number P of whole periods analysed")
      .readonly("window_start_s", &SteppedSineResult::window_start_s,
                "start of the analysed window [s]")
      .readonly("window_end_s", &SteppedSineResult::window_end_s,
                "end of the analysed window (exclusive) [s]")
      .repr([](const SteppedSineResult& r) {
        return "SteppedSineResult(frequency_hz=" + std::to_string(r.frequency_hz) +
               ", magnitude=" + std::to_string(r.magnitude) +
               ", phase_rad=" + std::to_string(r.phase_rad) +
               ", periods=" + std::to_string(r.periods) + ")";
      });
  m.def("stepped_sine_ratio", &SteppedSineRatio,
        "Stepped-sine transmissibility T = Y/X by lock-in over whole periods.", py::arg("x"),
        py::arg("y"), py::arg("fs_hz"), py::arg("f_hz"), py::arg("t0_s") = 0.0,
        py::arg("t1_s") = std::numeric_limits<double>::infinity());

  py::enum_<WelchWindow>(m, "WelchWindow", "Welch segment window (periodic).")
      .value("hann", WelchWindow::kHann)
      .value("hamming", WelchWindow::kHamming)
      .value("boxcar", WelchWindow::kBoxcar);
  py::enum_<Detrend>(m, "Detrend", "Per-segment detrending.")
      .value("none", Detrend::kNone)
      .value("constant", Detrend::kConstant)
      .value("linear", Detrend::kLinear);
  Struct<WelchOptions>(m, "WelchOptions", "Welch options (scipy.signal.csd defaults).")
      .def(py::init<>())
      .field("nperseg", &WelchOptions::nperseg,
             "segment length L [samples], 2 <= L <= record length")
      .field("noverlap", &WelchOptions::noverlap, "overlap [samples], 0 <= noverlap < L; −1 = L/2")
      .field("window", &WelchOptions::window, "segment window")
      .field("detrend", &WelchOptions::detrend, "per-segment detrending");

  Struct<H1Result>(m, "H1Result", "H1 estimate, coherence and Welch spectra per bin.")
      .property_readonly(
          "frequency_hz", [](const H1Result& r) { return ToArray(r.frequency_hz); },
          "bin frequencies f_k [Hz]")
      .property_readonly(
          "h1", [](const H1Result& r) { return ToArray(r.h1); },
          "H1 = G_xy/G_xx [unit y / unit x]; NaN if G_xx = 0")
      .property_readonly(
          "coherence", [](const H1Result& r) { return ToArray(r.coherence); },
          "γ² = |G_xy|²/(G_xx G_yy) in [0, 1]; NaN if 0/0")
      .property_readonly(
          "g_xx", [](const H1Result& r) { return ToArray(r.g_xx); },
          "input auto-spectral density [(unit x)²/Hz]")
      .property_readonly(
          "g_yy", [](const H1Result& r) { return ToArray(r.g_yy); },
          "output auto-spectral density [(unit y)²/Hz]")
      .property_readonly(
          "g_xy", [](const H1Result& r) { return ToArray(r.g_xy); },
          "cross-spectral density conj(X)·Y [x·y unit/Hz]")
      .readonly("nperseg", &H1Result::nperseg, "segment length L used [samples]")
      .readonly("noverlap", &H1Result::noverlap, "overlap used [samples]")
      .readonly("num_segments", &H1Result::num_segments, "number K of averaged segments");
  m.def("h1_transmissibility", &H1Transmissibility,
        "H1 = G_xy/G_xx with coherence, Welch-averaged like scipy.signal.csd.", py::arg("x"),
        py::arg("y"), py::arg("fs_hz"), py::arg("options") = WelchOptions{});

  m.def("reduction_ratio", py::overload_cast<double, double>(&ReductionRatio),
        "R = (T_p - T_a)/T_p * 100 [%] (math.md Eq. 47).", py::arg("t_passive"),
        py::arg("t_active"));
  m.def(
      "reduction_ratio",
      [](const std::vector<double>& t_passive, const std::vector<double>& t_active) {
        return ToArray(ReductionRatio(t_passive, t_active));
      },
      "Element-wise R = (T_p - T_a)/T_p * 100 [%].", py::arg("t_passive"), py::arg("t_active"));
}

}  // namespace activeseat::bindings
