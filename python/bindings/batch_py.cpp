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
  py::class_<BatchRun> br(m, "BatchRun", "One run of run_batch() (see cpp/sim/batch_runner.hpp).");
  DefKeywordInit(br);
  br.def_readwrite("plant", &BatchRun::plant)
      .def_property(
          "excitation",
          [](const BatchRun& r) { return std::const_pointer_cast<Excitation>(r.excitation); },
          [](BatchRun& r, std::shared_ptr<Excitation> e) { r.excitation = std::move(e); })
      .def_property(
          "controller", [](const BatchRun& r) { return r.controller; },
          [](BatchRun& r, const py::object& c) { r.controller = CppController(c); })
      .def_readwrite("options", &BatchRun::options)
      .def_readwrite("record_s", &BatchRun::record_s)
      .def_readwrite("u_max_V", &BatchRun::u_max_V)
      .def_readwrite("settle_window_s", &BatchRun::settle_window_s)
      .def_readwrite("settle_ratio", &BatchRun::settle_ratio);

  py::class_<RunMetrics>(m, "RunMetrics", "Campaign metrics of one batch run.")
      .def_readonly("status", &RunMetrics::status)
      .def_readonly("message", &RunMetrics::message)
      .def_readonly("a_w_platform_m_per_s2", &RunMetrics::a_w_platform_m_per_s2)
      .def_readonly("a_w_seat_m_per_s2", &RunMetrics::a_w_seat_m_per_s2)
      .def_readonly("seat", &RunMetrics::seat)
      .def_readonly("vdv_seat_m_per_s175", &RunMetrics::vdv_seat_m_per_s175)
      .def_readonly("max_abs_actuator_force_N", &RunMetrics::max_abs_actuator_force_N)
      .def_readonly("force_rms_N", &RunMetrics::force_rms_N)
      .def_readonly("max_abs_deformation_m", &RunMetrics::max_abs_deformation_m)
      .def_readonly("x_rms_m", &RunMetrics::x_rms_m)
      .def_readonly("end_stop_hits", &RunMetrics::end_stop_hits)
      .def_readonly("end_stop_time_percent", &RunMetrics::end_stop_time_percent)
      .def_readonly("saturation_time_percent", &RunMetrics::saturation_time_percent)
      .def_readonly("max_abs_end_stop_force_N", &RunMetrics::max_abs_end_stop_force_N)
      .def_readonly("tail_to_drive_rms_ratio", &RunMetrics::tail_to_drive_rms_ratio)
      .def_readonly("settles", &RunMetrics::settles)
      .def_readonly("wall_time_s", &RunMetrics::wall_time_s)
      .def_readonly("num_steps", &RunMetrics::num_steps)
      .def_readonly("num_rhs_evals", &RunMetrics::num_rhs_evals);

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
