// Bindings for cpp/sim: the Controller interface (sim/controller.hpp; the controllers themselves
// are bound in runtime_py.cpp), the simulator options and result.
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
  Struct<SensorSignals> ss(m, "SensorSignals", "Signals a controller sees at one sample.");
  ss.keyword_init();
  ss.field("time_s", &SensorSignals::time_s, "t_k [s]")
      .field("sample_time_s", &SensorSignals::sample_time_s, "T_s [s]")
      .field("platform_displacement_m", &SensorSignals::platform_displacement_m, "x_b")
      .field("seat_displacement_m", &SensorSignals::seat_displacement_m, "x_s (absolute)")
      .field("seat_acceleration_m_per_s2", &SensorSignals::seat_acceleration_m_per_s2, "ẍ_s")
      .field("driver_acceleration_m_per_s2", &SensorSignals::driver_acceleration_m_per_s2,
             "ẍ_d (accelerometer on the driver/sandbag)");

  py::enum_<ControlStatus>(m, "ControlStatus")
      .value("ok", ControlStatus::kOk)
      .value("saturated", ControlStatus::kSaturated)
      .value("invalid_input", ControlStatus::kInvalidInput);
  Struct<ControlOutput> co(m, "ControlOutput", "One controller step's result.");
  co.keyword_init();
  co.field("command_V", &ControlOutput::command_V, "u_k, the command sent to the servo drive [V]")
      .field("rho", &ControlOutput::rho,
             "ρ(x) of the deformation-weighted design, NaN if not applicable")
      .field("status", &ControlOutput::status, "outcome of the step");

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
  Struct<DelayProfile> dp(m, "DelayProfile", "Per-sample actuation delay τ_k.");
  dp.keyword_init();
  dp.field("kind", &DelayProfile::kind, "how τ_k varies")
      .field("tau_s", &DelayProfile::tau_s, "τ (constant) or the upper end of the range [s], >= 0")
      .field("tau_min_s", &DelayProfile::tau_min_s,
             "lower end of the range [s], 0 <= tau_min <= tau")
      .field("frequency_hz", &DelayProfile::frequency_hz, "kSine only [Hz], > 0")
      .field("seed", &DelayProfile::seed, "kUniformRandom only");

  Struct<SensorNoise> sn(m, "SensorNoise",
                         "White Gaussian measurement noise seen by the controller (seeded).");
  sn.keyword_init();
  sn.field("displacement_std_m", &SensorNoise::displacement_std_m,
           "σ of each laser displacement sensor (x_b and x_s, independent) [m], finite and >= 0.")
      .field("acceleration_std_m_per_s2", &SensorNoise::acceleration_std_m_per_s2,
             "σ of each accelerometer (ẍ_s and ẍ_d, independent) [m/s²], finite and >= 0.")
      .field("seed", &SensorNoise::seed, "seed of the noise stream");

  Struct<SimulationOptions> so(m, "SimulationOptions", "Options of simulate().");
  so.keyword_init();
  so.field("sample_time_s", &SimulationOptions::sample_time_s,
           "T_s, controller period [s], > 0 (500 Hz [T])")
      .field("t_end_s", &SimulationOptions::t_end_s,
             "end time [s], > 0; NaN = the excitation's duration")
      .field("integrator", &SimulationOptions::integrator, "fixed-step RK4 or CVODE")
      .field("substeps", &SimulationOptions::substeps,
             "RK4 steps per sample, 1..1000 (the step never exceeds T_s)")
      .field("rtol", &SimulationOptions::rtol, "CVODE relative tolerance, > 0")
      .field("atol", &SimulationOptions::atol,
             "CVODE absolute tolerance per unit of state scale, > 0")
      .field("max_step_s", &SimulationOptions::max_step_s,
             "CVODE largest step [s], <= T_s; NaN = T_s")
      .field("max_num_steps", &SimulationOptions::max_num_steps,
             "CVODE step limit per output interval")
      .field("record_every", &SimulationOptions::record_every, "record every n-th sample (>= 1)")
      .field("delay", &SimulationOptions::delay, "actuation delay of each command")
      .field("sensor_noise", &SimulationOptions::sensor_noise,
             "measurement noise seen by the controller (default none)")
      .field("initial_state", &SimulationOptions::initial_state,
             "state at t = 0 (relative coordinates), default at rest");

  py::enum_<SimulationStatus>(m, "SimulationStatus")
      .value("not_run", SimulationStatus::kNotRun)
      .value("ok", SimulationStatus::kOk)
      .value("solver_failure", SimulationStatus::kSolverFailure)
      .value("diverged", SimulationStatus::kDiverged);
  Struct<SimulationResult>(m, "SimulationResultData", "Raw result of simulate() (C++).")
      .readonly("status", &SimulationResult::status, "outcome of the run")
      .readonly("message", &SimulationResult::message, "what happened, in words")
      .readonly("time", &SimulationResult::time, "t_k [s]")
      .readonly("signals", &SimulationResult::signals,
                "rows: samples, columns: SimulationSignalNames()")
      .readonly("wall_time_s", &SimulationResult::wall_time_s,
                "elapsed wall-clock time of the run [s]")
      .readonly("simulated_time_s", &SimulationResult::simulated_time_s,
                "simulated time reached [s]")
      .readonly("num_steps", &SimulationResult::num_steps, "integrator steps taken")
      .readonly("num_rhs_evals", &SimulationResult::num_rhs_evals, "right-hand-side evaluations")
      .readonly("num_mode_switches", &SimulationResult::num_mode_switches,
                "friction mode changes (stick/slip)")
      .readonly("num_reinits", &SimulationResult::num_reinits,
                "CVODE re-initialisations (0 for RK4)")
      .readonly("integrator", &SimulationResult::integrator, "\"rk4\" or \"cvode\"")
      .readonly("controller", &SimulationResult::controller, "Controller::name()")
      .readonly("excitation", &SimulationResult::excitation, "Excitation::name()");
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
