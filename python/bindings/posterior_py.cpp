// Bindings for cpp/synthesis/posterior_check: the a posteriori checks of a gain (stability with the
// exact delay, H∞ sweep, energy-to-peak), their building blocks, and, unless another binding file
// registered them first, DesignSpec and its parts.
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <typeinfo>

#include "binding_util.hpp"
#include "synthesis/augmented_system.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/posterior_check.hpp"
#include "synthesis/scheduled_posterior.hpp"

namespace py = pybind11;

namespace activeseat::bindings {

namespace {

#define AS_FIELD(cls, T, f) cls.def_readwrite(#f, &T::f)
#define AS_RO(cls, T, f) cls.def_readonly(#f, &T::f)

template <class T>
bool Registered() {
  return py::detail::get_type_info(typeid(T)) != nullptr;
}

// DesignSpec (math.md §2–3) and the types it needs. Skipped type by type if already bound (the
// synthesis bindings may own them later).
void DefineDesignSpec(py::module_& m) {
  if (!Registered<Interval>()) {
    py::class_<Interval> iv(m, "Interval", "Closed interval [min, max]; min == max is nominal.");
    DefKeywordInit(iv);
    iv.def(py::init([](double lo, double hi) {
             return Interval{lo, hi};
           }),
           py::arg("min"), py::arg("max"));
    AS_FIELD(iv, Interval, min);
    AS_FIELD(iv, Interval, max);
    iv.def_static("point", &Interval::Point, py::arg("value"))
        .def("is_degenerate", &Interval::IsDegenerate)
        .def("contains", &Interval::Contains, py::arg("value"))
        .def("__repr__", [](const Interval& i) {
          return "Interval(" + std::to_string(i.min) + ", " + std::to_string(i.max) + ")";
        });
  }
  if (!Registered<RhoForm>())
    py::enum_<RhoForm>(m, "RhoForm")
        .value("gaussian", RhoForm::kGaussian)
        .value("rational", RhoForm::kRational);
  if (!Registered<RhoInterval>())
    py::enum_<RhoInterval>(m, "RhoInterval")
        .value("global_", RhoInterval::kGlobal)
        .value("within_stroke", RhoInterval::kWithinStroke);
  if (!Registered<FilterVariant>())
    py::enum_<FilterVariant>(m, "FilterVariant")
        .value("A", FilterVariant::kA)
        .value("B", FilterVariant::kB);
  if (!Registered<ParameterPoint>()) {
    py::class_<ParameterPoint> pp(m, "ParameterPoint", "θ = (ρ, m, k_s, c_s, k_u) of the box.");
    DefKeywordInit(pp);
    AS_FIELD(pp, ParameterPoint, rho);
    AS_FIELD(pp, ParameterPoint, m_kg);
    AS_FIELD(pp, ParameterPoint, k_s_N_per_m);
    AS_FIELD(pp, ParameterPoint, c_s_N_s_per_m);
    AS_FIELD(pp, ParameterPoint, k_u_N_per_V);
  }
  if (!Registered<DesignSpec>()) {
    py::class_<DesignSpec> ds(m, "DesignSpec",
                              "Design data of Theorems 1–2 (math.md §2–3; defaults §5, full box).");
    DefKeywordInit(ds);
    DefCopy(ds);
    AS_FIELD(ds, DesignSpec, omega_c_rad_per_s);
    AS_FIELD(ds, DesignSpec, k1);
    AS_FIELD(ds, DesignSpec, k2);
    AS_FIELD(ds, DesignSpec, k3);
    AS_FIELD(ds, DesignSpec, k4);
    AS_FIELD(ds, DesignSpec, filter_variant);
    AS_FIELD(ds, DesignSpec, a_rho);
    AS_FIELD(ds, DesignSpec, b_rho_m);
    AS_FIELD(ds, DesignSpec, rho_form);
    AS_FIELD(ds, DesignSpec, rho_interval);
    AS_FIELD(ds, DesignSpec, tau_bar_s);
    AS_FIELD(ds, DesignSpec, w_max);
    AS_FIELD(ds, DesignSpec, epsilon_grid);
    AS_FIELD(ds, DesignSpec, x_max_m);
    AS_FIELD(ds, DesignSpec, F_max_N);
    AS_FIELD(ds, DesignSpec, k_u_envelope_N_per_V);
    AS_FIELD(ds, DesignSpec, m_s_kg);
    AS_FIELD(ds, DesignSpec, m_d_kg);
    AS_FIELD(ds, DesignSpec, k_s_N_per_m);
    AS_FIELD(ds, DesignSpec, c_s_N_s_per_m);
    AS_FIELD(ds, DesignSpec, k_u_N_per_V);
    AS_FIELD(ds, DesignSpec, r_u);
    AS_FIELD(ds, DesignSpec, state_scaling);
    AS_FIELD(ds, DesignSpec, disturbance_scaling);
    m.def("u_max", &UMax, py::arg("spec"), "u_max = F_max / k̄_u [V] (math.md §1.4).");
    m.def("design_spec_from_plant", &DesignSpecFromPlant, py::arg("plant"),
          "The default box with the plant-dependent data taken from `plant`.");
    m.def("nominal_design_spec", &NominalDesignSpec, py::arg("plant"),
          "Every plant parameter at its nominal value; only ρ uncertain (2 vertices).");
    m.def("validate_design_spec", py::overload_cast<const DesignSpec&>(&Validate), py::arg("spec"),
          "Raise ValueError naming the field unless the spec is valid.");
  }
}

}  // namespace

void DefinePosterior(py::module_& m) {
  DefineDesignSpec(m);

  // ---- building blocks ----------------------------------------------------------------------
  py::class_<DelaySystem> dsys(m, "DelaySystem",
                               "ẋ = A0 x + A1 x(t − τ) + E w, z = C0 x + C1 x(t − τ) + F w "
                               "(empty C1, F mean zero).");
  DefKeywordInit(dsys);
  AS_FIELD(dsys, DelaySystem, A0);
  AS_FIELD(dsys, DelaySystem, A1);
  AS_FIELD(dsys, DelaySystem, E);
  AS_FIELD(dsys, DelaySystem, C0);
  AS_FIELD(dsys, DelaySystem, C1);
  AS_FIELD(dsys, DelaySystem, F);

  py::class_<SpectralOptions> so(m, "SpectralOptions", "Options of delay_rightmost_root.");
  DefKeywordInit(so);
  AS_FIELD(so, SpectralOptions, n_initial);
  AS_FIELD(so, SpectralOptions, n_max);
  AS_FIELD(so, SpectralOptions, tolerance);
  AS_FIELD(so, SpectralOptions, newton_refine);

  py::class_<RightmostRoot> rr(m, "RightmostRoot",
                               "Rightmost characteristic root of a delay system.");
  AS_RO(rr, RightmostRoot, root);
  AS_RO(rr, RightmostRoot, real);
  AS_RO(rr, RightmostRoot, n_used);
  AS_RO(rr, RightmostRoot, discrepancy);
  AS_RO(rr, RightmostRoot, converged);
  AS_RO(rr, RightmostRoot, newton_refined);
  AS_RO(rr, RightmostRoot, residual);

  py::class_<FrequencySweepOptions> fo(m, "FrequencySweepOptions", "Options of delay_hinf_norm.");
  DefKeywordInit(fo);
  AS_FIELD(fo, FrequencySweepOptions, omega_min_rad_per_s);
  AS_FIELD(fo, FrequencySweepOptions, omega_max_rad_per_s);
  AS_FIELD(fo, FrequencySweepOptions, points);
  AS_FIELD(fo, FrequencySweepOptions, refine_peaks);
  AS_FIELD(fo, FrequencySweepOptions, refine_tolerance);

  py::class_<HinfPeak> hp(m, "HinfPeak", "Peak of σ_max(G(jω)) and its frequency.");
  AS_RO(hp, HinfPeak, norm);
  AS_RO(hp, HinfPeak, omega_rad_per_s);

  py::class_<EnergyToPeakOptions> eo(m, "EnergyToPeakOptions", "Options of delay_energy_to_peak.");
  DefKeywordInit(eo);
  AS_FIELD(eo, EnergyToPeakOptions, max_step_s);
  AS_FIELD(eo, EnergyToPeakOptions, horizon_s);
  AS_FIELD(eo, EnergyToPeakOptions, decay_horizon);
  AS_FIELD(eo, EnergyToPeakOptions, min_horizon_s);
  AS_FIELD(eo, EnergyToPeakOptions, max_horizon_s);
  AS_FIELD(eo, EnergyToPeakOptions, tolerance);
  AS_FIELD(eo, EnergyToPeakOptions, max_refinements);
  AS_FIELD(eo, EnergyToPeakOptions, simulate_worst_case);

  py::class_<EnergyToPeakResult> er(m, "EnergyToPeakResult", "Energy-to-peak gains per output.");
  AS_RO(er, EnergyToPeakResult, peak);
  AS_RO(er, EnergyToPeakResult, simulated_peak);
  AS_RO(er, EnergyToPeakResult, step_s);
  AS_RO(er, EnergyToPeakResult, horizon_s);
  AS_RO(er, EnergyToPeakResult, discrepancy);
  AS_RO(er, EnergyToPeakResult, tail_fraction);
  AS_RO(er, EnergyToPeakResult, converged);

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

  py::class_<PosteriorCheckOptions> po(m, "PosteriorCheckOptions", "Options of check_posterior.");
  DefKeywordInit(po);
  AS_FIELD(po, PosteriorCheckOptions, tau_grid_points);
  AS_FIELD(po, PosteriorCheckOptions, gamma);
  AS_FIELD(po, PosteriorCheckOptions, covered);
  AS_FIELD(po, PosteriorCheckOptions, certified_spec);
  AS_FIELD(po, PosteriorCheckOptions, hinf_on_tau_grid);
  AS_FIELD(po, PosteriorCheckOptions, peak_at_zero_delay);
  AS_FIELD(po, PosteriorCheckOptions, x_max_m);
  AS_FIELD(po, PosteriorCheckOptions, spectral);
  AS_FIELD(po, PosteriorCheckOptions, sweep);
  AS_FIELD(po, PosteriorCheckOptions, peak);
  m.def("validate_posterior_check_options",
        py::overload_cast<const PosteriorCheckOptions&>(&Validate), py::arg("options"),
        "Raise ValueError naming the field unless the options are valid.");

  py::class_<PosteriorPeak> pk(m, "PosteriorPeak", "Worst-case |u|, |x| at one delay.");
  AS_RO(pk, PosteriorPeak, tau_s);
  AS_RO(pk, PosteriorPeak, u_peak_V);
  AS_RO(pk, PosteriorPeak, x_peak_m);
  AS_RO(pk, PosteriorPeak, u_peak_simulated_V);
  AS_RO(pk, PosteriorPeak, x_peak_simulated_m);
  AS_RO(pk, PosteriorPeak, step_s);
  AS_RO(pk, PosteriorPeak, horizon_s);
  AS_RO(pk, PosteriorPeak, discrepancy);
  AS_RO(pk, PosteriorPeak, converged);

  py::class_<PosteriorVertexResult> pv(m, "PosteriorVertexResult", "Checks at one vertex.");
  AS_RO(pv, PosteriorVertexResult, point);
  AS_RO(pv, PosteriorVertexResult, m_d_kg);
  AS_RO(pv, PosteriorVertexResult, covered);
  AS_RO(pv, PosteriorVertexResult, roots);
  AS_RO(pv, PosteriorVertexResult, max_real);
  AS_RO(pv, PosteriorVertexResult, stable);
  AS_RO(pv, PosteriorVertexResult, hinf);
  AS_RO(pv, PosteriorVertexResult, hinf_omega_rad_per_s);
  AS_RO(pv, PosteriorVertexResult, hinf_tau_s);
  AS_RO(pv, PosteriorVertexResult, hinf_per_tau);
  AS_RO(pv, PosteriorVertexResult, peaks);
  AS_RO(pv, PosteriorVertexResult, u_peak_V);
  AS_RO(pv, PosteriorVertexResult, x_peak_m);
  AS_RO(pv, PosteriorVertexResult, within_limits);
  AS_RO(pv, PosteriorVertexResult, converged);

  py::class_<PosteriorCheckResult> pr(m, "PosteriorCheckResult", "Result of check_posterior.");
  AS_RO(pr, PosteriorCheckResult, status);
  AS_RO(pr, PosteriorCheckResult, message);
  AS_RO(pr, PosteriorCheckResult, K);
  AS_RO(pr, PosteriorCheckResult, tau_grid_s);
  AS_RO(pr, PosteriorCheckResult, gamma);
  AS_RO(pr, PosteriorCheckResult, u_max_V);
  AS_RO(pr, PosteriorCheckResult, x_max_m);
  AS_RO(pr, PosteriorCheckResult, vertices);
  AS_RO(pr, PosteriorCheckResult, covered_count);
  AS_RO(pr, PosteriorCheckResult, all_stable);
  AS_RO(pr, PosteriorCheckResult, hinf_within_gamma);
  AS_RO(pr, PosteriorCheckResult, within_limits);
  AS_RO(pr, PosteriorCheckResult, all_converged);
  AS_RO(pr, PosteriorCheckResult, max_real);
  AS_RO(pr, PosteriorCheckResult, max_hinf_covered);
  AS_RO(pr, PosteriorCheckResult, max_hinf);
  AS_RO(pr, PosteriorCheckResult, max_u_peak_V);
  AS_RO(pr, PosteriorCheckResult, max_x_peak_m);
  AS_RO(pr, PosteriorCheckResult, stability_time_s);
  AS_RO(pr, PosteriorCheckResult, hinf_time_s);
  AS_RO(pr, PosteriorCheckResult, peak_time_s);
  AS_RO(pr, PosteriorCheckResult, elapsed_s);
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
