// The sampled-data simulator: plant + excitation + controller at a fixed sample rate.
#pragma once

#include "plant/excitation.hpp"
#include "plant/seat_plant.hpp"
#include "sim/controller.hpp"
#include "sim/sample_sink.hpp"
#include "sim/simulation_options.hpp"
#include "sim/simulation_result.hpp"

namespace activeseat {

/// Throws ConfigError naming the first invalid option (sample_time_s <= 0, substeps < 1, a CVODE
/// max step larger than the sample period, a negative delay, ...).
void Validate(const SimulationOptions& options);

/// Simulates `plant` under platform motion `excitation` with `controller` sampled every T_s and
/// held by a zero-order hold. Each sample instant t_k = k·T_s:
///   1. sensors are formed from the state (x_b, x_s = x_b + x, ẍ_s, ẍ_d) and recorded;
///   2. controller.Step() returns u_k, which reaches the actuator at t_k + τ_k (DelayProfile);
///   3. the plant is integrated to t_{k+1}, with every delayed-input switch a breakpoint.
/// The controller is Reset() first. Configuration errors throw ConfigError before anything runs,
/// among them "controller.sample_time_s" when the controller reports a finite sample time
/// (Controller::sample_time_s) that differs from options.sample_time_s by more than 1e-9 of it;
/// solver failure and divergence are reported in the result's status and message, with the
/// signals recorded up to that point. All working memory is allocated before the loop.
SimulationResult Simulate(const SeatPlant& plant, const Excitation& excitation,
                          Controller& controller, const SimulationOptions& options = {});

/// The same simulation, with every recorded sample handed to `sink` (not null) instead of being
/// stored: the result's `time` and `signals` stay empty, its status, message, timings and
/// statistics are filled as above. The samples are bit-for-bit those Simulate() would record.
SimulationResult Simulate(const SeatPlant& plant, const Excitation& excitation,
                          Controller& controller, const SimulationOptions& options,
                          SampleSink* sink);

}  // namespace activeseat
