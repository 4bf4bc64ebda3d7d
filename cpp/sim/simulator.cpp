#include "sim/simulator.hpp"

#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/config_error.hpp"
#include "plant/gaussian_rng.hpp"
#include "sim/cvode_integrator.hpp"
#include "sim/rk4_integrator.hpp"

namespace activeseat {

std::unique_ptr<PlantIntegrator> MakeIntegrator(const SeatPlant& plant,
                                                const Excitation& excitation,
                                                const SimulationOptions& options) {
  if (options.integrator == IntegratorKind::kCvode)
    return std::make_unique<CvodeIntegrator>(plant, excitation, options);
  return std::make_unique<Rk4Integrator>(plant, excitation,
                                         options.sample_time_s / options.substeps);
}

void Validate(const SimulationOptions& o) {
  RequirePositive("sample_time_s", o.sample_time_s);
  if (!std::isnan(o.t_end_s)) RequirePositive("t_end_s", o.t_end_s);
  if (o.substeps < 1 || o.substeps > 1000)
    throw ConfigError("substeps", "= " + std::to_string(o.substeps) + " (must be in [1, 1000])");
  RequirePositive("rtol", o.rtol);
  RequirePositive("atol", o.atol);
  if (!std::isnan(o.max_step_s)) {
    RequirePositive("max_step_s", o.max_step_s);
    if (o.max_step_s > o.sample_time_s)
      throw ConfigError("max_step_s", "= " + FormatValue(o.max_step_s) +
                                          " (must not exceed sample_time_s = " +
                                          FormatValue(o.sample_time_s) + ")");
  }
  if (o.max_num_steps < 1)
    throw ConfigError("max_num_steps", "= " + std::to_string(o.max_num_steps) + " (must be >= 1)");
  if (o.record_every < 1)
    throw ConfigError("record_every", "= " + std::to_string(o.record_every) + " (must be >= 1)");
  RequireNonNegative("sensor_noise.displacement_std_m", o.sensor_noise.displacement_std_m);
  RequireNonNegative("sensor_noise.acceleration_std_m_per_s2",
                     o.sensor_noise.acceleration_std_m_per_s2);
  const DelayProfile& d = o.delay;
  if (!std::isnan(d.tau_s)) RequireNonNegative("delay.tau_s", d.tau_s);
  RequireNonNegative("delay.tau_min_s", d.tau_min_s);
  if (d.kind != DelayKind::kConstant && !std::isnan(d.tau_s) && d.tau_min_s > d.tau_s)
    throw ConfigError("delay.tau_min_s",
                      "= " + FormatValue(d.tau_min_s) +
                          " (must not exceed delay.tau_s = " + FormatValue(d.tau_s) + ")");
  if (d.kind == DelayKind::kSine) RequirePositive("delay.frequency_hz", d.frequency_hz);
  for (int i = 0; i < kNumPlantStates; ++i)
    RequireFinite("initial_state[" + std::to_string(i) + "]", o.initial_state[i]);
}

namespace {

// Per-sample delays τ_k of a DelayProfile.
class DelaySource {
 public:
  DelaySource(const DelayProfile& d, double tau_bar)
      : d_(d), tau_(std::isnan(d.tau_s) ? tau_bar : d.tau_s), rng_(d.seed) {}
  // Every profile stays within [tau_min_s, tau_s], so tau_s bounds the commands in flight.
  double max_delay() const { return tau_; }
  double Next(double t_k) noexcept {
    switch (d_.kind) {
      case DelayKind::kConstant:
        return tau_;
      case DelayKind::kUniformRandom: {
        const double r = static_cast<double>(rng_() >> 11) * 0x1.0p-53;  // [0, 1)
        return d_.tau_min_s + r * (tau_ - d_.tau_min_s);
      }
      case DelayKind::kSine:
        return tau_ -
               (tau_ - d_.tau_min_s) * 0.5 * (1.0 + std::cos(2.0 * M_PI * d_.frequency_hz * t_k));
    }
    return tau_;
  }

 private:
  DelayProfile d_;
  double tau_;
  std::mt19937_64 rng_;
};

// Commands in flight, ordered by arrival time; a fixed-capacity ring (no allocation in the loop).
class PendingCommands {
 public:
  explicit PendingCommands(std::size_t capacity) : buf_(capacity) {}
  bool empty() const noexcept { return size_ == 0; }
  double front_arrival() const noexcept { return buf_[head_].arrival; }
  double front_command() const noexcept { return buf_[head_].u; }
  void pop() noexcept {
    head_ = (head_ + 1) % buf_.size();
    --size_;
  }
  // A newer command makes every pending one that would arrive later stale.
  void push(double arrival, double u) noexcept {
    while (size_ > 0 && buf_[(head_ + size_ - 1) % buf_.size()].arrival >= arrival) --size_;
    if (size_ == buf_.size()) pop();  // cannot happen with the computed capacity; never block
    buf_[(head_ + size_) % buf_.size()] = {arrival, u};
    ++size_;
  }

 private:
  struct Entry {
    double arrival = 0.0, u = 0.0;
  };
  std::vector<Entry> buf_;
  std::size_t head_ = 0, size_ = 0;
};

// Stores every sample into SimulationResult::time and ::signals (preallocated rows).
class MatrixSink final : public SampleSink {
 public:
  explicit MatrixSink(SimulationResult* r) : r_(r) {}
  void Record(double t_s, const double* values) noexcept override {
    if (row_ >= static_cast<long>(r_->time.size())) return;
    r_->time[row_] = t_s;
    for (int i = 0; i < kNumSimulationSignals; ++i) r_->signals(row_, i) = values[i];
    ++row_;
  }
  long rows() const noexcept { return row_; }

 private:
  SimulationResult* r_;
  long row_ = 0;
};

// The simulation loop; every recorded sample goes to `sink`.
void Run(const SeatPlant& plant, const Excitation& excitation, Controller& controller,
         const SimulationOptions& options, double t_end, long n_samples, SimulationResult& r,
         SampleSink& sink);

// Validates the options against the controller and excitation; sets the end time and the number
// of samples.
void CheckAndCount(const Excitation& excitation, const Controller& controller,
                   const SimulationOptions& options, double* t_end_s, long* n_samples_out) {
  Validate(options);
  const double Ts = options.sample_time_s;
  // Same tolerance as the controllers' own per-sample check (1e-9 of their T_s), so a run that
  // passes here never has its commands zeroed by a rate mismatch.
  const double Tc = controller.sample_time_s();
  if (std::isfinite(Tc) && !(std::abs(Tc - Ts) <= 1e-9 * std::abs(Tc)))
    throw ConfigError("controller.sample_time_s",
                      "= " + FormatValue(Tc) + " s (controller '" + controller.name() +
                          "' is discretised for this period; it must equal the "
                          "simulation's sample_time_s = " +
                          FormatValue(Ts) + " s)");
  const double t_end = std::isnan(options.t_end_s) ? excitation.duration_s() : options.t_end_s;
  RequirePositive("t_end_s (excitation duration)", t_end);
  const long n_samples = static_cast<long>(std::llround(t_end / Ts));
  if (n_samples < 1)
    throw ConfigError("t_end_s", "= " + FormatValue(t_end) + " (shorter than one sample period)");
  *t_end_s = t_end;
  *n_samples_out = n_samples;
}

SimulationResult Header(const Excitation& excitation, const Controller& controller,
                        const SimulationOptions& options) {
  SimulationResult r;
  r.integrator = options.integrator == IntegratorKind::kCvode ? "cvode" : "rk4";
  r.controller = controller.name();
  r.excitation = excitation.name();
  return r;
}

}  // namespace

SimulationResult Simulate(const SeatPlant& plant, const Excitation& excitation,
                          Controller& controller, const SimulationOptions& options) {
  const auto wall0 = std::chrono::steady_clock::now();
  double t_end = 0.0;
  long n_samples = 0;
  CheckAndCount(excitation, controller, options, &t_end, &n_samples);
  SimulationResult r = Header(excitation, controller, options);
  const long n_rows = n_samples / options.record_every + 1;
  r.time.assign(n_rows, NAN);
  r.signals.setConstant(n_rows, kNumSimulationSignals, NAN);
  MatrixSink sink(&r);
  Run(plant, excitation, controller, options, t_end, n_samples, r, sink);
  if (sink.rows() < n_rows) {
    r.time.resize(sink.rows());
    r.signals.conservativeResize(sink.rows(), Eigen::NoChange);
  }
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

SimulationResult Simulate(const SeatPlant& plant, const Excitation& excitation,
                          Controller& controller, const SimulationOptions& options,
                          SampleSink* sink) {
  // A programming mistake, not a configuration: a logic error (ValueError in Python).
  if (sink == nullptr) throw std::invalid_argument("sink: is null (give a SampleSink)");
  const auto wall0 = std::chrono::steady_clock::now();
  double t_end = 0.0;
  long n_samples = 0;
  CheckAndCount(excitation, controller, options, &t_end, &n_samples);
  SimulationResult r = Header(excitation, controller, options);
  Run(plant, excitation, controller, options, t_end, n_samples, r, *sink);
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

namespace {

void Run(const SeatPlant& plant, const Excitation& excitation, Controller& controller,
         const SimulationOptions& options, double t_end, long n_samples, SimulationResult& r,
         SampleSink& sink) {
  const double Ts = options.sample_time_s;

  DelaySource delays(options.delay, plant.params().actuator.tau_bar_s);
  const double tau_hi = delays.max_delay();
  PendingCommands pending(static_cast<std::size_t>(std::ceil(tau_hi / Ts)) + 4);
  std::unique_ptr<PlantIntegrator> integ = MakeIntegrator(plant, excitation, options);

  PlantState s0 = options.initial_state;
  FrictionMode mode0 = FrictionMode::kSlipPositive;
  if (plant.uses_friction_modes()) {
    if (s0[kDeformationRate] == 0.0)
      mode0 = plant.ModeAtRest(s0, 0.0, excitation.Evaluate(0.0));
    else if (s0[kDeformationRate] < 0.0)
      mode0 = FrictionMode::kSlipNegative;
  }
  integ->Reset(0.0, s0, mode0);
  controller.Reset();

  const double L = plant.params().scissor.arm_length_m;
  const double h0 = plant.params().scissor.h0_m;
  double u_active = 0.0;
  r.status = SimulationStatus::kOk;
  r.message = "ok";
  const double eps_t = 1e-12 * std::max(1.0, t_end);

  const SensorNoise& noise = options.sensor_noise;
  const bool noisy = noise.displacement_std_m > 0.0 || noise.acceleration_std_m_per_s2 > 0.0;
  GaussianRng noise_rng(noise.seed);

  for (long k = 0; k <= n_samples; ++k) {
    const double t_k = k * Ts;
    while (!pending.empty() && pending.front_arrival() <= t_k + eps_t) {
      u_active = pending.front_command();
      pending.pop();
    }
    const PlantState& s = integ->state();
    const PlatformMotion pm = excitation.Evaluate(t_k);
    PlantState ds;
    PlantOutputs out;
    plant.Derivative(s, integ->mode(), u_active, pm, &ds, &out);
    SensorSignals sensors;
    sensors.time_s = t_k;
    sensors.sample_time_s = Ts;
    sensors.platform_displacement_m = pm.displacement_m;
    sensors.seat_displacement_m = pm.displacement_m + s[kDeformation];
    sensors.seat_acceleration_m_per_s2 = out.seat_acceleration_m_per_s2;
    sensors.driver_acceleration_m_per_s2 = out.driver_acceleration_m_per_s2;
    if (noisy) {
      sensors.platform_displacement_m += noise.displacement_std_m * noise_rng.Next();
      sensors.seat_displacement_m += noise.displacement_std_m * noise_rng.Next();
      sensors.seat_acceleration_m_per_s2 += noise.acceleration_std_m_per_s2 * noise_rng.Next();
      sensors.driver_acceleration_m_per_s2 += noise.acceleration_std_m_per_s2 * noise_rng.Next();
    }
    ControlOutput cmd;
    if (k < n_samples) {
      cmd = controller.Step(sensors);
      if (!std::isfinite(cmd.command_V)) cmd.command_V = 0.0;
    }
    if (k % options.record_every == 0 || k == n_samples) {
      double rw[kNumSimulationSignals];
      rw[kSigPlatformDisplacement] = pm.displacement_m;
      rw[kSigPlatformVelocity] = pm.velocity_m_per_s;
      rw[kSigPlatformAcceleration] = pm.acceleration_m_per_s2;
      rw[kSigSeatDisplacement] = pm.displacement_m + s[kDeformation];
      rw[kSigSeatAcceleration] = out.seat_acceleration_m_per_s2;
      rw[kSigDriverAcceleration] = out.driver_acceleration_m_per_s2;
      rw[kSigDeformation] = s[kDeformation];
      rw[kSigDeformationRate] = ds[kDeformation];
      rw[kSigCushionDeflection] = s[kCushion];
      rw[kSigActuatorForce] = out.actuator_force_N;
      rw[kSigCommand] = cmd.command_V;
      rw[kSigDelayedCommand] = u_active;
      rw[kSigHysteresisState] = s[kHysteresis];
      rw[kSigFrictionForce] = out.friction_force_N;
      rw[kSigDampingForce] = out.damping_force_N;
      rw[kSigEndStopForce] = out.end_stop_force_N;
      rw[kSigElasticForce] = out.elastic_force_N;
      rw[kSigRho] = cmd.rho;
      rw[kSigFrictionMode] = static_cast<double>(static_cast<int>(integ->mode()));
      sink.Record(t_k, rw);
    }
    r.simulated_time_s = t_k;
    if (k == n_samples) break;

    const double tau = delays.Next(t_k);
    pending.push(t_k + tau, cmd.command_V);
    while (!pending.empty() && pending.front_arrival() <= t_k + eps_t) {
      u_active = pending.front_command();
      pending.pop();
    }
    const double t_next = (k + 1) * Ts;
    bool ok = true;
    while (ok && !pending.empty() && pending.front_arrival() < t_next - eps_t) {
      ok = integ->Advance(pending.front_arrival(), u_active);
      u_active = pending.front_command();
      pending.pop();
    }
    if (ok) ok = integ->Advance(t_next, u_active);
    if (!ok) {
      r.status = SimulationStatus::kSolverFailure;
      r.message = integ->message();
      break;
    }
    const PlantState& sn = integ->state();
    bool finite = true;
    for (double v : sn) finite = finite && std::isfinite(v);
    const double h = h0 + sn[kDeformation];
    if (!finite || !(h > 0.0 && h < L)) {
      r.status = SimulationStatus::kDiverged;
      r.message = "state left the physical range at t = " + FormatValue(t_next) +
                  " s (deformation = " + FormatValue(sn[kDeformation]) + " m, height " +
                  FormatValue(h) + " m, arm length " + FormatValue(L) + " m)";
      r.simulated_time_s = t_next;
      break;
    }
  }
  const IntegratorStats& st = integ->stats();
  r.num_steps = st.steps;
  r.num_rhs_evals = st.rhs_evals;
  r.num_mode_switches = st.mode_switches;
  r.num_reinits = st.reinits;
}

}  // namespace

}  // namespace activeseat
