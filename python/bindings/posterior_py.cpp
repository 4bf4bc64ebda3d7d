// Bindings for cpp/synthesis/posterior_check: the a posteriori checks of a gain (stability with the
// exact delay, H∞ sweep, energy-to-peak) and their building blocks. DesignSpec and ParameterPoint
// are bound in design_py.cpp (DefineDesign, defined before this file's).
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "binding_util.hpp"
#include "synthesis/augmented_system.hpp"
#include "synthesis/posterior_check.hpp"
#include "synthesis/scheduled_posterior.hpp"

namespace py = pybind11;

namespace activeseat::bindings {

void DefinePosterior(py::module_& m) {
  // ---- building blocks ----------------------------------------------------------------------
  Struct<DelaySystem> dsys(m, "DelaySystem",
                           "ẋ = A0 x + A1 x(t − τ) + E w, z = C0 x + C1 x(t − τ) + F w "
                           "(empty C1, F mean zero).");
  dsys.keyword_init();
  dsys.field("A0", &DelaySystem::A0, "undelayed state matrix");
  dsys.field("A1", &DelaySystem::A1, "state matrix of x(t − τ)");
  dsys.field("E", &DelaySystem::E, "disturbance matrix");
  dsys.field("C0", &DelaySystem::C0, "undelayed output matrix");
  dsys.field("C1", &DelaySystem::C1, "output matrix of x(t − τ); empty: zero");
  dsys.field("F", &DelaySystem::F, "feed-through of w; empty: zero");

  Struct<SpectralOptions> so(m, "SpectralOptions", "Options of delay_rightmost_root.");
  so.keyword_init();
  so.field("n_initial", &SpectralOptions::n_initial,
           "N of the first Chebyshev collocation (N + 1 nodes on [−τ, 0], matrix n(N+1)), >= 2.");
  so.field(
      "n_max", &SpectralOptions::n_max,
      "Largest N tried when the rightmost real part has not converged (N doubles), >= n_initial.");
  so.field("tolerance", &SpectralOptions::tolerance,
           "Convergence: |Re λ(2N) − Re λ(N)| ≤ tolerance·max(1, |Re λ(2N)|), > 0.");
  so.field("newton_refine", &SpectralOptions::newton_refine,
           "Refine the rightmost root by Newton on det(sI − A0 − A1 e^{−sτ}) = 0.");

  Struct<RightmostRoot> rr(m, "RightmostRoot", "Rightmost characteristic root of a delay system.");
  rr.readonly("root", &RightmostRoot::root,
              "The root (Im ≥ 0 of a conjugate pair); Newton-refined when newton_refined.");
  rr.readonly("real", &RightmostRoot::real, "Re root [1/s]");
  rr.readonly("n_used", &RightmostRoot::n_used, "N of the last (largest) collocation computed");
  rr.readonly(
      "discrepancy", &RightmostRoot::discrepancy,
      "|Re λ(N_last) − Re λ(N_previous)| of the spectral estimates [1/s] (0 for τ = 0: exact).");
  rr.readonly("converged", &RightmostRoot::converged,
              "discrepancy within tolerance (always true for τ = 0)");
  rr.readonly("newton_refined", &RightmostRoot::newton_refined,
              "Newton converged near the spectral estimate");
  rr.readonly("residual", &RightmostRoot::residual,
              "σ_min(sI − A0 − A1 e^{−sτ}) at the returned root (0 at an exact root).");

  Struct<FrequencySweepOptions> fo(m, "FrequencySweepOptions", "Options of delay_hinf_norm.");
  fo.keyword_init();
  fo.field("omega_min_rad_per_s", &FrequencySweepOptions::omega_min_rad_per_s,
           "Sweep range [rad/s], 0 < omega_min < omega_max.");
  fo.field("omega_max_rad_per_s", &FrequencySweepOptions::omega_max_rad_per_s,
           "upper end of the sweep [rad/s]");
  fo.field("points", &FrequencySweepOptions::points, "Log-spaced sweep points, >= 3.");
  fo.field("refine_peaks", &FrequencySweepOptions::refine_peaks,
           "Local maxima of the sweep refined by golden section (largest first), >= 1.");
  fo.field("refine_tolerance", &FrequencySweepOptions::refine_tolerance,
           "Golden-section stop: bracket width in ln ω below this, > 0.");

  Struct<HinfPeak> hp(m, "HinfPeak", "Peak of σ_max(G(jω)) and its frequency.");
  hp.readonly("norm", &HinfPeak::norm, "‖G‖∞ over the swept range [-]");
  hp.readonly("omega_rad_per_s", &HinfPeak::omega_rad_per_s, "Frequency of the peak [rad/s]");

  Struct<EnergyToPeakOptions> eo(m, "EnergyToPeakOptions", "Options of delay_energy_to_peak.");
  eo.keyword_init();
  eo.field("max_step_s", &EnergyToPeakOptions::max_step_s,
           "Upper bound of the coarse RK4 step h [s], > 0");
  eo.field("horizon_s", &EnergyToPeakOptions::horizon_s,
           "Horizon T [s]: 0 = automatic, T = clamp(decay_horizon/α, min, max) with α = −Re "
           "λ_rightmost (given by the caller), > 0 otherwise.");
  eo.field("decay_horizon", &EnergyToPeakOptions::decay_horizon,
           "α·T of the automatic horizon, > 0.");
  eo.field("min_horizon_s", &EnergyToPeakOptions::min_horizon_s,
           "lower bound of the automatic T [s], > 0.");
  eo.field("max_horizon_s", &EnergyToPeakOptions::max_horizon_s,
           "upper bound of the automatic T [s], >= min_horizon_s.");
  eo.field("tolerance", &EnergyToPeakOptions::tolerance,
           "Convergence: relative difference of the gains at h and h/2, and the energy fraction in "
           "the last 10 % of the horizon, both ≤ tolerance, > 0.");
  eo.field("max_refinements", &EnergyToPeakOptions::max_refinements,
           "Halvings of h (and doublings of an automatic T, up to max_horizon_s) while not "
           "converged, >= 0.");
  eo.field(
      "simulate_worst_case", &EnergyToPeakOptions::simulate_worst_case,
      "Simulate the worst-case inputs (time-reversed impulse responses) to confirm the peaks.");

  Struct<EnergyToPeakResult> er(m, "EnergyToPeakResult", "Energy-to-peak gains per output.");
  er.readonly(
      "peak", &EnergyToPeakResult::peak,
      "sup{|y_i(t)| : t ≥ 0, ‖w‖₂² ≤ energy, zero initial state} = sqrt(energy·∫₀^T ‖h_i(t)‖² dt), "
      "h_i the impulse responses of output i to the channels of w (one entry per output).");
  er.readonly("simulated_peak", &EnergyToPeakResult::simulated_peak,
              "max_t |y_i(t)| simulated with the worst-case input w(t) = sqrt(energy)·h_iᵀ(T − "
              "t)/‖h_i‖₂ on [0, T] (NaN if not simulated)");
  er.readonly("step_s", &EnergyToPeakResult::step_s, "h/2 of the reported values [s]");
  er.readonly("horizon_s", &EnergyToPeakResult::horizon_s, "T [s]");
  er.readonly("discrepancy", &EnergyToPeakResult::discrepancy, "max_i |g(h) − g(h/2)|/g");
  er.readonly("tail_fraction", &EnergyToPeakResult::tail_fraction, "energy in [0.9T, T]/total");
  er.readonly("converged", &EnergyToPeakResult::converged, "discrepancy within tolerance");

  m.def("delay_rightmost_root", &DelayRightmostRoot, py::arg("A0"), py::arg("A1"), py::arg("tau_s"),
        py::arg("options") = SpectralOptions{},
        "Rightmost root of ẋ = A0 x + A1 x(t − τ) (Chebyshev collocation + Newton).");
  m.def("delay_sigma_max", &DelaySigmaMax, py::arg("system"), py::arg("tau_s"),
        py::arg("omega_rad_per_s"), "σ_max(G(jω)) with the exact delay e^{−jωτ}.");
  m.def("delay_hinf_norm", &DelayHinfNorm, py::arg("system"), py::arg("tau_s"),
        py::arg("options") = FrequencySweepOptions{},
        "sup σ_max(G(jω)) over the swept range (log sweep + golden section).");
  m.def(
      "delay_energy_to_peak",
      [](const DelaySystem& s, double tau, double energy, double decay,
         const EnergyToPeakOptions& o) {
        py::gil_scoped_release release;
        return DelayEnergyToPeak(s, tau, energy, decay, o);
      },
      py::arg("system"), py::arg("tau_s"), py::arg("energy"), py::arg("decay_rate_per_s"),
      py::arg("options") = EnergyToPeakOptions{},
      "Energy-to-peak gains sqrt(energy·∫‖h_i‖²) of the outputs C0, C1 (method of steps, RK4).");

  // ---- the seat check -------------------------------------------------------------------------
  py::enum_<PosteriorStatus>(m, "PosteriorStatus", "Outcome of check_posterior.")
      .value("not_run", PosteriorStatus::kNotRun)
      .value("passed", PosteriorStatus::kPassed)
      .value("failed", PosteriorStatus::kFailed)
      .value("not_converged", PosteriorStatus::kNotConverged);

  Struct<PosteriorCheckOptions> po(m, "PosteriorCheckOptions", "Options of check_posterior.");
  po.keyword_init();
  po.field("tau_grid_points", &PosteriorCheckOptions::tau_grid_points,
           "τ grid for the stability check: τ_k = k·τ̄/(P − 1), k = 0 … P − 1 (only {0} if τ̄ = 0), "
           ">= 2.");
  po.field("gamma", &PosteriorCheckOptions::gamma, "Certified γ to compare with (L2 gain w̃ → z)");
  po.field(
      "covered", &PosteriorCheckOptions::covered,
      "Per-vertex flags (order of EnumerateVertices(spec)): the vertices the certificate covers.");
  po.field("certified_spec", &PosteriorCheckOptions::certified_spec,
           "The box of the certificate: a vertex is covered iff its (ρ, m_d, k_s, c_s, k_u) lie in "
           "RhoBounds(certified_spec) and its intervals (relative slack 1e-12).");
  po.field("hinf_on_tau_grid", &PosteriorCheckOptions::hinf_on_tau_grid,
           "Sweep the H∞ norm at every τ of the grid (max over the grid, worst τ reported)");
  po.field("peak_at_zero_delay", &PosteriorCheckOptions::peak_at_zero_delay,
           "Also compute the worst-case peaks at τ = 0 (besides τ̄).");
  po.field("x_max_m", &PosteriorCheckOptions::x_max_m,
           "x_max of the stroke check [m]; NaN = spec.x_max_m.");
  po.field("spectral", &PosteriorCheckOptions::spectral, "options of the rightmost roots");
  po.field("sweep", &PosteriorCheckOptions::sweep, "options of the H∞ sweep");
  po.field("peak", &PosteriorCheckOptions::peak, "options of the energy-to-peak bounds");
  m.def("validate_posterior_check_options",
        py::overload_cast<const PosteriorCheckOptions&>(&Validate), py::arg("options"),
        "Raise ValueError naming the field unless the options are valid.");

  Struct<PosteriorPeak> pk(m, "PosteriorPeak", "Worst-case |u|, |x| at one delay.");
  pk.readonly("tau_s", &PosteriorPeak::tau_s, "delay τ [s]");
  pk.readonly("u_peak_V", &PosteriorPeak::u_peak_V, "energy-to-peak bound of |u|");
  pk.readonly("x_peak_m", &PosteriorPeak::x_peak_m, "energy-to-peak bound of |x|");
  pk.readonly("u_peak_simulated_V", &PosteriorPeak::u_peak_simulated_V, "worst-case input sim");
  pk.readonly("x_peak_simulated_m", &PosteriorPeak::x_peak_simulated_m,
              "Worst-case input sim of |x|.");
  pk.readonly("step_s", &PosteriorPeak::step_s, "h/2 of the reported bounds [s]");
  pk.readonly("horizon_s", &PosteriorPeak::horizon_s, "T of the bounds [s]");
  pk.readonly("discrepancy", &PosteriorPeak::discrepancy,
              "max_i |g(h) − g(h/2)|/g of the energy-to-peak bounds [-].");
  pk.readonly("converged", &PosteriorPeak::converged, "the bounds converged");

  Struct<PosteriorVertexResult> pv(m, "PosteriorVertexResult", "Checks at one vertex.");
  pv.readonly("point", &PosteriorVertexResult::point, "ρ, m = m_d + m_s, k_s, c_s, k_u");
  pv.readonly("m_d_kg", &PosteriorVertexResult::m_d_kg, "driver mass of the vertex [kg]");
  pv.readonly("covered", &PosteriorVertexResult::covered,
              "covered by the certificate (H∞ ≤ γ required)");
  pv.readonly("roots", &PosteriorVertexResult::roots,
              "one per τ of PosteriorCheckResult::tau_grid_s");
  pv.readonly("max_real", &PosteriorVertexResult::max_real, "max over the grid [1/s]");
  pv.readonly("stable", &PosteriorVertexResult::stable, "every rightmost real part < 0");
  pv.readonly("hinf", &PosteriorVertexResult::hinf,
              "‖T_zw̃‖∞ with the exact delay (max over the swept delays; +inf if unstable).");
  pv.readonly("hinf_omega_rad_per_s", &PosteriorVertexResult::hinf_omega_rad_per_s,
              "Frequency of `hinf` [rad/s]");
  pv.readonly("hinf_tau_s", &PosteriorVertexResult::hinf_tau_s, "delay of `hinf` [s]");
  pv.readonly("hinf_per_tau", &PosteriorVertexResult::hinf_per_tau,
              "One per τ of the grid (NaN where not swept or unstable).");
  pv.readonly("peaks", &PosteriorVertexResult::peaks, "at τ̄ (first) and τ = 0 (if asked, τ̄ > 0)");
  pv.readonly("u_peak_V", &PosteriorVertexResult::u_peak_V, "max over `peaks` (+inf unstable)");
  pv.readonly("x_peak_m", &PosteriorVertexResult::x_peak_m, "max over `peaks` (+inf unstable)");
  pv.readonly("within_limits", &PosteriorVertexResult::within_limits,
              "u_peak ≤ u_max and x_peak ≤ x_max");
  pv.readonly("converged", &PosteriorVertexResult::converged,
              "every root and peak computation converged");

  Struct<PosteriorCheckResult> pr(m, "PosteriorCheckResult", "Result of check_posterior.");
  pr.readonly("status", &PosteriorCheckResult::status, "outcome of the checks");
  pr.readonly("message", &PosteriorCheckResult::message, "what happened, in words");
  pr.readonly("K", &PosteriorCheckResult::K, "The checked gain.");
  pr.readonly("tau_grid_s", &PosteriorCheckResult::tau_grid_s, "the τ grid [s]");
  pr.readonly("gamma", &PosteriorCheckResult::gamma, "γ compared with (NaN: none)");
  pr.readonly("u_max_V", &PosteriorCheckResult::u_max_V, "command bound u_max [V]");
  pr.readonly("x_max_m", &PosteriorCheckResult::x_max_m, "stroke bound x_max [m]");
  pr.readonly("vertices", &PosteriorCheckResult::vertices, "checks at every vertex");
  pr.readonly("covered_count", &PosteriorCheckResult::covered_count,
              "vertices covered by the certificate");
  pr.readonly("all_stable", &PosteriorCheckResult::all_stable, "every vertex stable on the τ grid");
  pr.readonly("hinf_within_gamma", &PosteriorCheckResult::hinf_within_gamma,
              "γ given and ‖T_zw̃‖∞ ≤ γ at every covered vertex (false if γ is NaN).");
  pr.readonly("within_limits", &PosteriorCheckResult::within_limits,
              "every vertex within u_max and x_max");
  pr.readonly("all_converged", &PosteriorCheckResult::all_converged, "every computation converged");
  pr.readonly("max_real", &PosteriorCheckResult::max_real, "worst rightmost real part");
  pr.readonly("max_hinf_covered", &PosteriorCheckResult::max_hinf_covered,
              "Max ‖T_zw̃‖∞ over covered vertices [-]");
  pr.readonly("max_hinf", &PosteriorCheckResult::max_hinf, "max ‖T_zw̃‖∞ [-]");
  pr.readonly("max_u_peak_V", &PosteriorCheckResult::max_u_peak_V, "worst-case peak |u| [V]");
  pr.readonly("max_x_peak_m", &PosteriorCheckResult::max_x_peak_m, "worst-case peak |x| [m]");
  pr.readonly("stability_time_s", &PosteriorCheckResult::stability_time_s,
              "wall time of the stability checks [s]");
  pr.readonly("hinf_time_s", &PosteriorCheckResult::hinf_time_s, "wall time of the H∞ sweeps [s]");
  pr.readonly("peak_time_s", &PosteriorCheckResult::peak_time_s,
              "wall time of the peak bounds [s]");
  pr.readonly("elapsed_s", &PosteriorCheckResult::elapsed_s, "wall time of the whole check [s]");
  pr.def("passed", &PosteriorCheckResult::passed);

  m.def(
      "check_posterior",
      [](const Eigen::RowVector4d& K, const DesignSpec& spec, const PosteriorCheckOptions& o) {
        py::gil_scoped_release release;
        return CheckPosterior(K, spec, o);
      },
      py::arg("K"), py::arg("spec") = DesignSpec{}, py::arg("options") = PosteriorCheckOptions{},
      "A posteriori checks of u = K x at every vertex of the box of `spec`: stability on the τ "
      "grid, ‖T_zw̃‖∞ with the exact delay vs γ, worst-case |u|, |x| vs u_max, x_max.");
  m.def("frozen_gain", &FrozenGain, py::arg("K_vertices"), py::arg("sigma"),
        "K(σ) = σ·K0 + (1 − σ)·K1 of a two-vertex schedule.");
  m.def(
      "check_posterior_scheduled",
      [](const GainVertices& K, const DesignSpec& spec, const PosteriorCheckOptions& o,
         std::vector<double> sigma_grid, const std::vector<double>& rho_grid) {
        py::gil_scoped_release release;
        return CheckPosteriorScheduled(K, spec, o, std::move(sigma_grid), rho_grid);
      },
      py::arg("K_vertices"), py::arg("spec") = DesignSpec{},
      py::arg("options") = PosteriorCheckOptions{}, py::arg("sigma_grid") = std::vector<double>{},
      py::arg("rho_grid") = std::vector<double>{},
      "check_posterior of the frozen gain K(σ) on a σ grid (default 9 points) and optionally a "
      "frozen ρ grid, merged.");
}

}  // namespace activeseat::bindings
