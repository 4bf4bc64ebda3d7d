// Many simulations with their campaign metrics computed while they run (issue 7): the record is
// streamed through the metrics and never stored.
#pragma once

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "plant/excitation.hpp"
#include "plant/plant_params.hpp"
#include "sim/controller.hpp"
#include "sim/simulation_options.hpp"
#include "sim/simulation_result.hpp"

namespace activeseat {

/// One run of a batch: a plant, a platform record followed by rest, a controller and the
/// simulation options. The metrics are taken over the driven part, the samples t_k <= record_s,
/// and the settling test over the last settle_window_s of the run.
struct BatchRun {
  PlantParams plant;                             ///< validated by the runner
  std::shared_ptr<const Excitation> excitation;  ///< the platform motion, not null
  /// The controller (Simulate() resets it first); null means the passive seat (0 V). A batch
  /// runs its runs one after the other, so runs may share a controller object.
  std::shared_ptr<Controller> controller;
  /// Options of the run; t_end_s is the end of the rest (NaN: the excitation's duration, no rest).
  /// record_every must be 1 (every sample enters the metrics).
  SimulationOptions options;
  /// End of the driven part [s], > 0 (the excitation's duration in a campaign).
  double record_s = NAN;
  /// Saturation threshold: a sample saturates when |u| >= u_max_V·(1 − 1e-9) [V], > 0; +inf for
  /// the passive seat.
  double u_max_V = std::numeric_limits<double>::infinity();
  /// Length of the final window over which the motion must have died out [s], > 0. Default 2 s.
  double settle_window_s = 2.0;
  /// The run settles when the r.m.s. driver acceleration over the final window is at most this
  /// fraction of its r.m.s. over the driven part [-], > 0. Default 0.1.
  double settle_ratio = 0.1;
};

/// Campaign metrics of one run. Over the driven part (t_k <= record_s) unless stated; the
/// ISO 2631-1 quantities use Wk at fs = 1/T_s from zero filter state, on the platform
/// acceleration and the driver (seat-surface) acceleration. Non-OK runs keep NaN metrics.
struct RunMetrics {
  SimulationStatus status = SimulationStatus::kNotRun;  ///< outcome of the simulation
  std::string message = "run not simulated";            ///< what happened, in words
  double a_w_platform_m_per_s2 = NAN;     ///< Wk r.m.s. of the platform acceleration [m/s²]
  double a_w_seat_m_per_s2 = NAN;         ///< Wk r.m.s. of the driver acceleration [m/s²]
  double seat = NAN;                      ///< SEAT = a_w_seat / a_w_platform (ISO 10326-1) [-]
  double vdv_seat_m_per_s175 = NAN;       ///< VDV of the driver acceleration [m/s^1.75]
  double max_abs_actuator_force_N = NAN;  ///< max |F_a| [N]
  double force_rms_N = NAN;               ///< r.m.s. of F_a [N]
  double max_abs_deformation_m = NAN;     ///< max |x| [m]
  double x_rms_m = NAN;                   ///< r.m.s. of x [m]
  long end_stop_hits = 0;              ///< contact onsets (a first sample in contact counts as one)
  double end_stop_time_percent = NAN;  ///< share of samples with end-stop force ≠ 0 [%]
  double saturation_time_percent = NAN;   ///< share of samples with |u| >= u_max [%]
  double max_abs_end_stop_force_N = NAN;  ///< max |F_es| over the whole run [N]
  /// r.m.s. driver acceleration over the final window / over the driven part [-] (0 if the
  /// driven r.m.s. is 0).
  double tail_to_drive_rms_ratio = NAN;
  bool settles = false;      ///< tail r.m.s. <= settle_ratio · driven r.m.s.
  double wall_time_s = 0.0;  ///< simulation and metrics of this run [s]
  long num_steps = 0;        ///< integrator steps
  long num_rhs_evals = 0;    ///< right-hand-side evaluations
};

/// Throws ConfigError naming `field` (e.g. "runs[3].record_s") and the value if `run` is invalid:
/// a null excitation, an invalid plant or options, record_every != 1, a non-positive record_s,
/// u_max_V, settle_window_s or settle_ratio.
void Validate(const BatchRun& run, const std::string& field = "run");

/// Simulates one run (record and rest) and computes its metrics while it runs: no signal is
/// stored. The samples are those Simulate() records, so the metrics equal the batch functions of
/// vibration_metrics.hpp on the recorded driven signals. Solver failure or divergence is the
/// returned status and message. @throws ConfigError as Validate().
RunMetrics SimulateRunMetrics(const BatchRun& run);

/// Every run of `runs`, one after the other (one task of a campaign executor). All runs are
/// validated before the first one starts (ConfigError names "runs[i]...."); the result has one
/// entry per run, in order.
std::vector<RunMetrics> RunBatch(const std::vector<BatchRun>& runs);

}  // namespace activeseat
