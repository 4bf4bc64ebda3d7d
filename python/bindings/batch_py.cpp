// Bindings for cpp/sim/batch_runner.hpp: many runs with streamed campaign metrics, GIL released.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "binding_util.hpp"
#include "sim/batch_runner.hpp"

namespace py = pybind11;

namespace activeseat::bindings {

namespace {

// Python subclasses of Controller would take the GIL at every step and lose their exceptions
// inside a batch; the batch takes the C++ controllers only.
std::shared_ptr<Controller> CppController(const py::object& obj) {
  if (obj.is_none()) return nullptr;
  const std::string module = py::str(py::type::of(obj).attr("__module__"));
  if (module != "activeseat._core")
    throw py::value_error("controller: a batch run takes a C++ controller (got a " +
                          std::string(py::str(py::type::of(obj).attr("__name__"))) +
                          " defined in Python); use simulate() for Python controllers");
  return obj.cast<std::shared_ptr<Controller>>();
}

}  // namespace

void DefineBatch(py::module_& m) {
  Struct<BatchRun> br(m, "BatchRun", "One run of run_batch() (see cpp/sim/batch_runner.hpp).");
  br.keyword_init();
  br.field("plant", &BatchRun::plant, "validated by the runner")
      .property(
          "excitation",
          [](const BatchRun& r) { return std::const_pointer_cast<Excitation>(r.excitation); },
          [](BatchRun& r, std::shared_ptr<Excitation> e) { r.excitation = std::move(e); },
          "the platform motion, not null")
      .property(
          "controller", [](const BatchRun& r) { return r.controller; },
          [](BatchRun& r, const py::object& c) { r.controller = CppController(c); },
          "The controller (Simulate() resets it first); null means the passive seat (0 V).")
      .field("options", &BatchRun::options, "Options of the run")
      .field("record_s", &BatchRun::record_s,
             "End of the driven part [s], > 0 (the excitation's duration in a campaign).")
      .field("u_max_V", &BatchRun::u_max_V,
             "Saturation threshold: a sample saturates when |u| >= u_max_V·(1 − 1e-9) [V], > 0")
      .field("settle_window_s", &BatchRun::settle_window_s,
             "Length of the final window over which the motion must have died out [s], > 0.")
      .field("settle_ratio", &BatchRun::settle_ratio,
             "The run settles when the r.m.s. driver acceleration over the final window is at most "
             "this fraction of its r.m.s. over the driven part [-], > 0.");

  Struct<RunMetrics>(m, "RunMetrics", "Campaign metrics of one batch run.")
      .readonly("status", &RunMetrics::status, "outcome of the simulation")
      .readonly("message", &RunMetrics::message, "what happened, in words")
      .readonly("a_w_platform_m_per_s2", &RunMetrics::a_w_platform_m_per_s2,
                "Wk r.m.s. of the platform acceleration [m/s²]")
      .readonly("a_w_seat_m_per_s2", &RunMetrics::a_w_seat_m_per_s2,
                "Wk r.m.s. of the driver acceleration [m/s²]")
      .readonly("seat", &RunMetrics::seat, "SEAT = a_w_seat / a_w_platform (ISO 10326-1) [-]")
      .readonly("vdv_seat_m_per_s175", &RunMetrics::vdv_seat_m_per_s175,
                "VDV of the driver acceleration [m/s^1.75]")
      .readonly("max_abs_actuator_force_N", &RunMetrics::max_abs_actuator_force_N, "max |F_a| [N]")
      .readonly("force_rms_N", &RunMetrics::force_rms_N, "r.m.s. of F_a [N]")
      .readonly("max_abs_deformation_m", &RunMetrics::max_abs_deformation_m, "max |x| [m]")
      .readonly("x_rms_m", &RunMetrics::x_rms_m, "r.m.s. of x [m]")
      .readonly("end_stop_hits", &RunMetrics::end_stop_hits,
                "contact onsets (a first sample in contact counts as one)")
      .readonly("end_stop_time_percent", &RunMetrics::end_stop_time_percent,
                "share of samples with end-stop force ≠ 0 [%]")
      .readonly("saturation_time_percent", &RunMetrics::saturation_time_percent,
                "share of samples with |u| >= u_max [%]")
      .readonly("max_abs_end_stop_force_N", &RunMetrics::max_abs_end_stop_force_N,
                "max |F_es| over the whole run [N]")
      .readonly("tail_to_drive_rms_ratio", &RunMetrics::tail_to_drive_rms_ratio,
                "r.m.s. driver acceleration over the final window / over the driven part [-] (0 if "
                "the driven r.m.s. is 0).")
      .readonly("settles", &RunMetrics::settles, "tail r.m.s. <= settle_ratio · driven r.m.s.")
      .readonly("wall_time_s", &RunMetrics::wall_time_s, "simulation and metrics of this run [s]")
      .readonly("num_steps", &RunMetrics::num_steps, "integrator steps")
      .readonly("num_rhs_evals", &RunMetrics::num_rhs_evals, "right-hand-side evaluations");

  m.def(
      "run_batch",
      [](const std::vector<BatchRun>& runs) {
        py::gil_scoped_release release;
        return RunBatch(runs);
      },
      py::arg("runs"),
      "Simulate every run (record and rest) and stream its campaign metrics; the GIL is released "
      "for the whole batch. Raises ValueError naming runs[i].field for an invalid run.");
  m.def(
      "simulate_run_metrics",
      [](const BatchRun& run) {
        py::gil_scoped_release release;
        return SimulateRunMetrics(run);
      },
      py::arg("run"), "One batch run (see run_batch).");
}

}  // namespace activeseat::bindings
