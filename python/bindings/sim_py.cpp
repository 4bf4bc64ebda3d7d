// Bindings for cpp/sim and the controller interface of cpp/runtime (the controllers themselves
// are bound in runtime_py.cpp).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "binding_util.hpp"
#include "sim/controller.hpp"
#include "sim/simulator.hpp"

namespace py = pybind11;

namespace activeseat::bindings {

namespace {

// Lets Python subclasses of Controller run in the simulator (slowly: the GIL is taken per step).
class PyController : public Controller {
 public:
  void Reset() noexcept override {
    try {
      py::gil_scoped_acquire gil;
      py::function f = py::get_override(static_cast<const Controller*>(this), "reset");
      if (f) f();
    } catch (...) {
      SaveError();
    }
  }
  ControlOutput Step(const SensorSignals& s) noexcept override {
    try {
      py::gil_scoped_acquire gil;
      py::function f = py::get_override(static_cast<const Controller*>(this), "step");
      if (!f) throw py::type_error("Controller subclass must implement step(sensors)");
      py::object r = f(s);
      if (py::isinstance<ControlOutput>(r)) return r.cast<ControlOutput>();
      ControlOutput out;
      out.command_V = r.cast<double>();
      return out;
    } catch (...) {
      SaveError();
      ControlOutput out;
      out.status = ControlStatus::kInvalidInput;
      return out;
    }
  }
  std::string name() const override {
    py::gil_scoped_acquire gil;
    py::function f = py::get_override(static_cast<const Controller*>(this), "name");
    if (f) return f().cast<std::string>();
    return "python";
  }
  // A Python sample_time_s() override, if any; NaN (any rate) without one or if it fails.
  double sample_time_s() const noexcept override {
    try {
      py::gil_scoped_acquire gil;
      py::function f = py::get_override(static_cast<const Controller*>(this), "sample_time_s");
      if (f) return f().cast<double>();
    } catch (...) {
      const_cast<PyController*>(this)->SaveError();
    }
    return NAN;
  }
  // The first exception raised by the Python code, re-raised after the simulation.
  std::exception_ptr error;

 private:
  void SaveError() {
    if (!error) error = std::current_exception();
  }
};

}  // namespace

void DefineSim(py::module_& m) {
  py::class_<SensorSignals> ss(m, "SensorSignals", "Signals a controller sees at one sample.");
  DefKeywordInit(ss);
  ss.def_readwrite("time_s", &SensorSignals::time_s)
      .def_readwrite("sample_time_s", &SensorSignals::sample_time_s)
      .def_readwrite("platform_displacement_m", &SensorSignals::platform_displacement_m)
      .def_readwrite("seat_displacement_m", &SensorSignals::seat_displacement_m)
      .def_readwrite("seat_acceleration_m_per_s2", &SensorSignals::seat_acceleration_m_per_s2)
      .def_readwrite("driver_acceleration_m_per_s2", &SensorSignals::driver_acceleration_m_per_s2);

  py::enum_<ControlStatus>(m, "ControlStatus")
      .value("ok", ControlStatus::kOk)
      .value("saturated", ControlStatus::kSaturated)
      .value("invalid_input", ControlStatus::kInvalidInput);
  py::class_<ControlOutput> co(m, "ControlOutput", "One controller step's result.");
  DefKeywordInit(co);
  co.def_readwrite("command_V", &ControlOutput::command_V)
      .def_readwrite("rho", &ControlOutput::rho)
      .def_readwrite("status", &ControlOutput::status);

  py::class_<Controller, PyController, std::shared_ptr<Controller>>(
      m, "Controller",
      "Sampled-data controller. Subclass in Python and implement step(sensors) -> float or "
      "ControlOutput (and optionally reset(), name()) to prototype; C++ controllers are RT-safe.")
      .def(py::init<>())
      .def("reset", &Controller::Reset)
      .def("step", &Controller::Step, py::arg("sensors"))
      .def("name", &Controller::name)
      .def("sample_time_s", &Controller::sample_time_s,
           "T_s the controller is discretised for [s]; NaN: any rate. simulate() raises "
           "ValueError naming controller.sample_time_s if it differs from the simulation's.");
  py::enum_<IntegratorKind>(m, "IntegratorKind")
      .value("rk4", IntegratorKind::kFixedStepRk4)
      .value("cvode", IntegratorKind::kCvode);
  py::enum_<DelayKind>(m, "DelayKind")
      .value("constant", DelayKind::kConstant)
      .value("uniform_random", DelayKind::kUniformRandom)
      .value("sine", DelayKind::kSine);
  py::class_<DelayProfile> dp(m, "DelayProfile", "Per-sample actuation delay τ_k.");
  DefKeywordInit(dp);
  dp.def_readwrite("kind", &DelayProfile::kind)
      .def_readwrite("tau_s", &DelayProfile::tau_s)
      .def_readwrite("tau_min_s", &DelayProfile::tau_min_s)
      .def_readwrite("frequency_hz", &DelayProfile::frequency_hz)
      .def_readwrite("seed", &DelayProfile::seed);

  py::class_<SensorNoise> sn(m, "SensorNoise",
                             "White Gaussian measurement noise seen by the controller (seeded).");
  DefKeywordInit(sn);
  sn.def_readwrite("displacement_std_m", &SensorNoise::displacement_std_m)
      .def_readwrite("acceleration_std_m_per_s2", &SensorNoise::acceleration_std_m_per_s2)
      .def_readwrite("seed", &SensorNoise::seed);

  py::class_<SimulationOptions> so(m, "SimulationOptions", "Options of simulate().");
  DefCopy(so);
  DefKeywordInit(so);
  so.def_readwrite("sample_time_s", &SimulationOptions::sample_time_s)
      .def_readwrite("t_end_s", &SimulationOptions::t_end_s)
      .def_readwrite("integrator", &SimulationOptions::integrator)
      .def_readwrite("substeps", &SimulationOptions::substeps)
      .def_readwrite("rtol", &SimulationOptions::rtol)
      .def_readwrite("atol", &SimulationOptions::atol)
      .def_readwrite("max_step_s", &SimulationOptions::max_step_s)
      .def_readwrite("max_num_steps", &SimulationOptions::max_num_steps)
      .def_readwrite("record_every", &SimulationOptions::record_every)
      .def_readwrite("delay", &SimulationOptions::delay)
      .def_readwrite("sensor_noise", &SimulationOptions::sensor_noise)
      .def_readwrite("initial_state", &SimulationOptions::initial_state);

  py::enum_<SimulationStatus>(m, "SimulationStatus")
      .value("not_run", SimulationStatus::kNotRun)
      .value("ok", SimulationStatus::kOk)
      .value("solver_failure", SimulationStatus::kSolverFailure)
      .value("diverged", SimulationStatus::kDiverged);
  py::class_<SimulationResult>(m, "SimulationResultData", "Raw result of simulate() (C++).")
      .def_readonly("status", &SimulationResult::status)
      .def_readonly("message", &SimulationResult::message)
      .def_readonly("time", &SimulationResult::time)
      .def_readonly("signals", &SimulationResult::signals)
      .def_readonly("wall_time_s", &SimulationResult::wall_time_s)
      .def_readonly("simulated_time_s", &SimulationResult::simulated_time_s)
      .def_readonly("num_steps", &SimulationResult::num_steps)
      .def_readonly("num_rhs_evals", &SimulationResult::num_rhs_evals)
      .def_readonly("num_mode_switches", &SimulationResult::num_mode_switches)
      .def_readonly("num_reinits", &SimulationResult::num_reinits)
      .def_readonly("integrator", &SimulationResult::integrator)
      .def_readonly("controller", &SimulationResult::controller)
      .def_readonly("excitation", &SimulationResult::excitation);
  m.def("simulation_signal_names", &SimulationSignalNames);
  m.def("validate_simulation_options", py::overload_cast<const SimulationOptions&>(&Validate),
        py::arg("options"));

  m.def(
      "simulate",
      [](const SeatPlant& plant, const Excitation& excitation,
         std::shared_ptr<Controller> controller, const SimulationOptions& options) {
        SimulationResult r;
        {
          py::gil_scoped_release release;
          r = Simulate(plant, excitation, *controller, options);
        }
        if (auto* pc = dynamic_cast<PyController*>(controller.get()); pc && pc->error) {
          std::exception_ptr e = pc->error;
          pc->error = nullptr;
          std::rethrow_exception(e);
        }
        return r;
      },
      py::arg("plant"), py::arg("excitation"), py::arg("controller"),
      py::arg("options") = SimulationOptions{},
      "Run the sampled-data simulation (the GIL is released for C++ controllers).");
}

}  // namespace activeseat::bindings
