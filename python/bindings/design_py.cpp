// Bindings for the synthesis and analysis of cpp/synthesis: Theorem 2 (synthesis), Theorem 1
// (analysis), the two-pass design procedure and its certification levels, and the design data they
// take (DesignSpec and its parts). RhoForm and FilterVariant come from runtime_py.cpp.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "binding_util.hpp"
#include "synthesis/augmented_system.hpp"
#include "synthesis/controller_design.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/synthesis_result.hpp"
#include "synthesis/theorem1.hpp"
#include "synthesis/theorem2.hpp"

namespace py = pybind11;

namespace activeseat::bindings {

namespace {

template <class R>
std::string StatusRepr(const char* cls, const R& r) {
  return std::string("<") + cls + " " + SynthesisStatusName(r.status) + ": " + r.message + ">";
}

}  // namespace

void DefineDesign(py::module_& m) {
  // ---- DesignSpec (math.md §2–3) and its parts -------------------------------------------------
  Struct<Interval> iv(m, "Interval", "Closed interval [min, max]; min == max is nominal.");
  iv.keyword_init();
  iv.def(py::init([](double lo, double hi) {
           return Interval{lo, hi};
         }),
         py::arg("min"), py::arg("max"));
  iv.field("min", &Interval::min, "lower end");
  iv.field("max", &Interval::max, "upper end");
  iv.def_static("point", &Interval::Point, py::arg("value"));
  iv.def("is_degenerate", &Interval::IsDegenerate)
      .def("contains", &Interval::Contains, py::arg("value"))
      .repr([](const Interval& i) {
        return "Interval(" + std::to_string(i.min) + ", " + std::to_string(i.max) + ")";
      });
  py::enum_<RhoInterval>(m, "RhoInterval", "Which ρ interval the box uses (math.md §2.3).")
      .value("global_", RhoInterval::kGlobal)
      .value("within_stroke", RhoInterval::kWithinStroke);
  Struct<ParameterPoint> pp(m, "ParameterPoint", "θ = (ρ, m, k_s, c_s, k_u) of the box.");
  pp.keyword_init();
  pp.field("rho", &ParameterPoint::rho, "ρ [-], >= 0 (0 gives the ρ-free part A0, B0, E0).");
  pp.field("m_kg", &ParameterPoint::m_kg, "m = m_d + m_s, integrated mass [kg], > 0.");
  pp.field("k_s_N_per_m", &ParameterPoint::k_s_N_per_m, "k_s [N/m], > 0.");
  pp.field("c_s_N_s_per_m", &ParameterPoint::c_s_N_s_per_m, "c_s [N·s/m], >= 0.");
  pp.field("k_u_N_per_V", &ParameterPoint::k_u_N_per_V, "k_u [N/V], > 0.");
  Struct<DesignSpec> ds(m, "DesignSpec",
                        "Design data of Theorems 1–2 (math.md §2–3; defaults §5, full box).");
  ds.keyword_init();
  ds.field("omega_c_rad_per_s", &DesignSpec::omega_c_rad_per_s,
           "ω_c, common cut-off of G1, G2 [rad/s], > 0.");
  ds.field("k1", &DesignSpec::k1, "k1, G1 gain factor [-], > 0.");
  ds.field("k2", &DesignSpec::k2, "k2, G1 pole factor [-], > 0.");
  ds.field("k3", &DesignSpec::k3, "k3, G2 gain factor [-], > 0.");
  ds.field("k4", &DesignSpec::k4, "k4, G2 pole factor [-], > 0.");
  ds.field("filter_variant", &DesignSpec::filter_variant, "how ρ enters G1.");
  ds.field("a_rho", &DesignSpec::a_rho, "a_ρ, lower bound of ρ [-], in (0, 1]");
  ds.field("b_rho_m", &DesignSpec::b_rho_m, "b_ρ, deformation scale of ρ [m], > 0.");
  ds.field("rho_form", &DesignSpec::rho_form, "form of ρ(x)");
  ds.field("rho_interval", &DesignSpec::rho_interval, "interval of ρ in the box");
  ds.field("tau_bar_s", &DesignSpec::tau_bar_s,
           "τ̄, bound of the time-varying loop delay 0 ≤ τ(t) ≤ τ̄ [s], >= 0 (eq. 3).");
  ds.field("w_max", &DesignSpec::w_max,
           "w_max, energy bound ‖w̃‖₂² ≤ w_max of the *scaled* disturbance w̃ = W⁻¹w [-], > 0");
  ds.field("epsilon_grid", &DesignSpec::epsilon_grid,
           "Grid of ε in the bound −X Z̄⁻¹ X ≤ ε² Z̄ − 2ε X of Theorem 2, each > 0, non-empty.");
  ds.field("x_max_m", &DesignSpec::x_max_m, "x_max, stroke limit |x| ≤ x_max of (4) [m], > 0.");
  ds.field("F_max_N", &DesignSpec::F_max_N, "F_max, force capacity |F_a| ≤ F_max of (5) [N], > 0.");
  ds.field("k_u_envelope_N_per_V", &DesignSpec::k_u_envelope_N_per_V,
           "k̄_u, gain envelope max_{|x|≤x_max} k_u = k_u(h0 + x_max) [N/V], >= k_u_N_per_V.max");
  ds.field("m_s_kg", &DesignSpec::m_s_kg,
           "m_s, suspended seat-frame mass [kg], >= 0; the integrated mass is m = m_d + m_s.");
  ds.field("m_d_kg", &DesignSpec::m_d_kg, "m_d, driver mass [kg], min > 0.");
  ds.field("k_s_N_per_m", &DesignSpec::k_s_N_per_m, "k_s, suspension stiffness [N/m], min > 0.");
  ds.field("c_s_N_s_per_m", &DesignSpec::c_s_N_s_per_m,
           "c_s, suspension damping c_eq [N·s/m], min >= 0.");
  ds.field("k_u_N_per_V", &DesignSpec::k_u_N_per_V, "k_u, command-to-force gain [N/V], min > 0.");
  ds.field("r_u", &DesignSpec::r_u,
           "r_u, optional control-effort weight [1/V], > 0 when set: appends z3 = r_u·u(t − τ)");
  ds.field("state_scaling", &DesignSpec::state_scaling,
           "Diagonal of S in x = S·x̃ [m, m/s, m/s², m], each > 0.");
  ds.field("disturbance_scaling", &DesignSpec::disturbance_scaling,
           "Diagonal of W in w = W·w̃ [m/s², N], each > 0.");
  m.def("u_max", &UMax, py::arg("spec"), "u_max = F_max / k̄_u [V] (math.md §1.4).");
  m.def("design_spec_from_plant", &DesignSpecFromPlant, py::arg("plant"),
        "The default box with the plant-dependent data taken from `plant`.");
  m.def("nominal_design_spec", &NominalDesignSpec, py::arg("plant"),
        "Every plant parameter at its nominal value; only ρ uncertain (2 vertices).");
  m.def("validate_design_spec", py::overload_cast<const DesignSpec&>(&Validate), py::arg("spec"),
        "Raise ValueError naming the field unless the spec is valid.");

  // ---- augmented system and vertices ------------------------------------------------------------
  Struct<AugmentedSystem> as(m, "AugmentedSystem",
                             "x' = A x + B u(t - tau) + E w, z = C x + D u(t - tau) + F w "
                             "(eqs. 10-11), stroke output C_x.");
  as.readonly("A", &AugmentedSystem::A, "state matrix (n × n)");
  as.readonly("B", &AugmentedSystem::B, "delayed-input matrix (n × 1)");
  as.readonly("E", &AugmentedSystem::E, "disturbance matrix (n × n_w)");
  as.readonly("C", &AugmentedSystem::C, "n_z × n: rows e3ᵀ, e4ᵀ (and 0 for the effort row).");
  as.readonly("D", &AugmentedSystem::D, "n_z × 1: 0, or [0; 0; r_u].");
  as.readonly("F", &AugmentedSystem::F, "n_z × n_w: w → z feed-through, 0 for this cost.");
  as.readonly("C_x", &AugmentedSystem::C_x,
              "Stroke output of (4)/(33): [1 0 0 0] (scaled: C_x S).");
  Struct<Vertex> vx(m, "Vertex", "One vertex of the parameter box, unscaled and scaled.");
  vx.readonly("point", &Vertex::point, "ρ, m = m_d + m_s, k_s, c_s, k_u at this vertex.");
  vx.readonly("m_d_kg", &Vertex::m_d_kg, "the driver mass of this vertex (m − m_s) [kg].");
  vx.readonly("system", &Vertex::system, "A, B, E, C, D, F, C_x.");
  vx.readonly("scaled", &Vertex::scaled, "Ã, B̃, Ẽ, C̃, D, F̃, C̃_x (ScaleSystem).");
  m.def("make_augmented_system", &MakeAugmentedSystem, py::arg("spec"), py::arg("point"),
        "Eqs. (10)-(11) at one parameter point (physical units).");
  m.def("enumerate_vertices", &EnumerateVertices, py::arg("spec"),
        "The vertices of the box of `spec` (up to 32).");

  py::enum_<SynthesisStatus>(m, "SynthesisStatus", "Outcome of a synthesis or certification.")
      .value("not_run", SynthesisStatus::kNotRun)
      .value("feasible", SynthesisStatus::kFeasible)
      .value("infeasible", SynthesisStatus::kInfeasible)
      .value("numerical_trouble", SynthesisStatus::kNumericalTrouble);

  Struct<SynthesisMargin> sm(m, "SynthesisMargin",
                             "Recomputed margin of one LMI (positive means it holds).");
  sm.readonly("name", &SynthesisMargin::name,
              "\"X\", \"Zbar\", \"phi[i]\" (vertex i), \"u_max\", \"x_max\"");
  sm.readonly("margin", &SynthesisMargin::margin, "recomputed margin; > 0: holds");
  sm.repr([](const SynthesisMargin& s) {
    return "<SynthesisMargin " + s.name + " = " + std::to_string(s.margin) + ">";
  });

  Struct<SynthesisResult> sr(m, "SynthesisResult", "Outcome of a Theorem 2 synthesis.");
  sr.readonly("status", &SynthesisResult::status, "outcome of the synthesis");
  sr.readonly("message", &SynthesisResult::message, "what happened, in words");
  sr.readonly("gamma", &SynthesisResult::gamma, "γ of the solve [-]");
  sr.readonly("epsilon", &SynthesisResult::epsilon, "ε of the bound −XZ̄⁻¹X ≤ ε²Z̄ − 2εX [-]");
  sr.readonly("tau_bar", &SynthesisResult::tau_bar, "τ̄ [s]");
  sr.readonly("K", &SynthesisResult::K,
              "K = Ỹ X̃⁻¹ S⁻¹, the physical gain u = K x [V/m, V·s/m, V·s²/m, V/-] (NaN unless "
              "feasible or a point was computed).");
  sr.readonly(
      "K_vertices", &SynthesisResult::K_vertices,
      "Scheduled synthesis only: the gain at every gain vertex, K_j = Y_j X⁻¹ (K is the first).");
  sr.readonly("X", &SynthesisResult::X, "X of Theorem 2 (scaled)");
  sr.readonly("Zbar", &SynthesisResult::Zbar, "Z̄ of Theorem 2 (scaled)");
  sr.readonly("Y", &SynthesisResult::Y, "Y of Theorem 2 (scaled)");
  sr.readonly("N1bar", &SynthesisResult::N1bar, "N̄1 of Theorem 2 (scaled)");
  sr.readonly("N2bar", &SynthesisResult::N2bar, "N̄2 of Theorem 2 (scaled)");
  sr.readonly("margins", &SynthesisResult::margins,
              "The recomputed margin of every LMI (see SynthesisMargin), in the order stated.");
  sr.readonly("iterations", &SynthesisResult::iterations,
              "interior-point iterations (summed over solves for MinimizeGamma)");
  sr.readonly("solve_time_s", &SynthesisResult::solve_time_s,
              "wall-clock time (summed over solves for MinimizeGamma) [s]");
  sr.readonly("vertex_count", &SynthesisResult::vertex_count,
              "number of vertices of the parameter box");
  sr.readonly("solve_count", &SynthesisResult::solve_count,
              "number of SDP solves behind this result");
  sr.readonly("gamma_lower_bound", &SynthesisResult::gamma_lower_bound,
              "Theorem2GammaBound only: a lower bound of γ_min(ε) from the backend's dual bound "
              "[-] (NaN elsewhere, or when the bound is not available).");
  sr.def_property_readonly("feasible", &SynthesisResult::feasible, "True if status is feasible.");
  sr.def("min_margin", &SynthesisResult::MinMargin);
  sr.repr([](const SynthesisResult& r) { return StatusRepr("SynthesisResult", r); });

  Struct<CertificationResult> cr(m, "CertificationResult",
                                 "Outcome of a Theorem 1 analysis of a fixed gain.");
  cr.readonly("status", &CertificationResult::status, "outcome of the analysis");
  cr.readonly("message", &CertificationResult::message, "what happened, in words");
  cr.readonly("gamma", &CertificationResult::gamma, "the certified (or tested) γ [-]");
  cr.readonly("tau_bar", &CertificationResult::tau_bar, "τ̄ [s]");
  cr.readonly("with_constraints", &CertificationResult::with_constraints,
              "whether (16) (|u| ≤ u_max, |x| ≤ x_max) was imposed");
  cr.readonly("K", &CertificationResult::K, "the analysed gain");
  cr.readonly(
      "K_vertices", &CertificationResult::K_vertices,
      "For a scheduled gain: every vertex gain (K is then the first); empty for a constant gain.");
  cr.readonly("P", &CertificationResult::P, "P of Theorem 1 (scaled)");
  cr.readonly("Z", &CertificationResult::Z, "Z of Theorem 1 (scaled)");
  cr.readonly("N1", &CertificationResult::N1, "N1 of Theorem 1 (scaled)");
  cr.readonly("N2", &CertificationResult::N2, "N2 of Theorem 1 (scaled)");
  cr.readonly("margins", &CertificationResult::margins,
              "Recomputed margins: \"P\", \"Z\", \"phi[i]\" per vertex, \"u_max\", \"x_max\" "
              "(LmiMargin convention).");
  cr.readonly("iterations", &CertificationResult::iterations,
              "interior-point iterations (summed over solves)");
  cr.readonly("solve_time_s", &CertificationResult::solve_time_s,
              "wall-clock time of the SDP solves (summed) [s]");
  cr.readonly("vertex_count", &CertificationResult::vertex_count,
              "vertices of the box of the spec");
  cr.readonly("solve_count", &CertificationResult::solve_count, "SDP solves behind this result");
  cr.def_property_readonly("certified", &CertificationResult::certified,
                           "True if status is feasible (Theorem 1 holds).");
  cr.def("min_margin", &CertificationResult::MinMargin);
  cr.repr([](const CertificationResult& r) { return StatusRepr("CertificationResult", r); });

  py::enum_<DesignMode>(m, "DesignMode", "What the second pass of the design optimises.")
      .value("gamma_optimal", DesignMode::kGammaOptimal)
      .value("isolation", DesignMode::kIsolation)
      .value("minimum_gain", DesignMode::kMinimumGain)
      .value("scheduled", DesignMode::kScheduled);

  Struct<DesignOptions> dopt(m, "DesignOptions", "Options of design_controller().");
  dopt.keyword_init();
  dopt.field("mode", &DesignOptions::mode, "what the second pass optimises");
  dopt.field("gamma_rel_tol", &DesignOptions::gamma_rel_tol,
             "Relative tolerance of the γ_min bisection [-], > 0.");
  dopt.field("delta", &DesignOptions::delta, "δ of the second pass, γ = (1 + δ)·γ_min [-], >= 0.");
  dopt.field("second_pass_epsilon", &DesignOptions::second_pass_epsilon,
             "ε of the second pass [-], > 0.");
  dopt.field("skyhook_N_s_per_m", &DesignOptions::skyhook_N_s_per_m,
             "c_sky, skyhook damping of the target at ρ = 1 [N·s/m], >= 0.");
  dopt.field("damping_cancellation_N_s_per_m", &DesignOptions::damping_cancellation_N_s_per_m,
             "c_cancel, passive relative damping the target cancels [N·s/m], >= 0 (< c_s).");
  dopt.field(
      "certify_full_box", &DesignOptions::certify_full_box,
      "Whether to attempt level 2 (Theorem 1 over the full box of FullBox, 32 vertices; slow).");
  dopt.field("stroke_stiffness_N_per_m", &DesignOptions::stroke_stiffness_N_per_m,
             "k_stroke, relative stiffness the σ = 0 target adds [N/m], >= 0.");
  dopt.field("stroke_damping_N_s_per_m", &DesignOptions::stroke_damping_N_s_per_m,
             "c_stroke, relative damping the σ = 0 target adds [N·s/m], >= 0.");
  dopt.field("comfort_target_weight", &DesignOptions::comfort_target_weight,
             "w_c, weight of the σ = 1 (comfort) target against the σ = 0 one in the second pass "
             "[-], > 0 (SolveTheorem2ScheduledTargetGain's w_0");
  dopt.field(
      "gain_schedule", &DesignOptions::gain_schedule,
      "The schedule the controller file gets (AdaptiveWeightedConfig fields of the same names).");
  dopt.field("schedule_width_m", &DesignOptions::schedule_width_m, "b_σ [m], > 0.");
  dopt.field("schedule_exponent", &DesignOptions::schedule_exponent, "p [-], in [1, 16].");
  dopt.field("stopping_deceleration_m_per_s2", &DesignOptions::stopping_deceleration_m_per_s2,
             "a_p [m/s²], > 0.");

  Struct<CertificationLevels> cl(m, "CertificationLevels",
                                 "Theorem 1 over the rho-robust box (1) and the full box (2).");
  cl.readonly("level1", &CertificationLevels::level1,
              "Theorem 1 over RhoRobustBox (ρ interval, k_u range, nominal)");
  cl.readonly("level2", &CertificationLevels::level2,
              "Theorem 1 over FullBox (kNotRun if not attempted)");
  cl.def("highest", &CertificationLevels::highest);

  Struct<ControllerDesign> cd(m, "ControllerDesign", "Result of design_controller().");
  cd.readonly("status", &ControllerDesign::status, "outcome of the design");
  cd.readonly("message", &ControllerDesign::message, "what happened, in words");
  cd.readonly("spec", &ControllerDesign::spec, "the spec the gain was synthesised on");
  cd.readonly("options", &ControllerDesign::options, "the options used");
  cd.readonly("gamma_min", &ControllerDesign::gamma_min, "pass 1: γ_min over spec.epsilon_grid");
  cd.readonly("second_pass", &ControllerDesign::second_pass, "pass 2 (kNotRun for kGammaOptimal)");
  cd.readonly("K", &ControllerDesign::K, "the designed gain");
  cd.readonly("target_gain", &ControllerDesign::target_gain, "K_t of pass 2");
  cd.readonly(
      "K_stroke", &ControllerDesign::K_stroke,
      "kScheduled: the gain at σ = 0 (NaN otherwise) and its target K_t + ΔK_t (zero otherwise).");
  cd.readonly("target_gain_stroke", &ControllerDesign::target_gain_stroke,
              "KScheduled: K_t + ΔK_t of σ = 0.");
  cd.def_property_readonly("scheduled", &ControllerDesign::scheduled,
                           "Whether the design is the scheduled law (K and K_stroke).");
  cd.def("gain_vertices", &ControllerDesign::gain_vertices);
  cd.readonly("certification", &ControllerDesign::certification, "levels 1 and 2 of K");
  cd.readonly("total_time_s", &ControllerDesign::total_time_s,
              "wall-clock time of the whole design [s]");
  cd.def_property_readonly("ok", &ControllerDesign::ok, "True if status is feasible.");
  cd.repr([](const ControllerDesign& d) { return StatusRepr("ControllerDesign", d); });

  const auto release = py::call_guard<py::gil_scoped_release>();
  m.def("solve_theorem2", &SolveTheorem2, py::arg("plant"), py::arg("spec"), py::arg("gamma"),
        py::arg("epsilon"), py::arg("options") = SdpOptions{}, release,
        "Theorem 2 (math.md §3.4) at fixed gamma and epsilon over every vertex of `spec`.");
  m.def("solve_theorem2_target_gain", &SolveTheorem2TargetGain, py::arg("plant"), py::arg("spec"),
        py::arg("gamma"), py::arg("epsilon"), py::arg("target_gain"),
        py::arg("options") = SdpOptions{}, release,
        "Second pass: the point of (32)-(33) with gain closest to target_gain (X-weighted).");
  m.def("solve_theorem2_scheduled_target_gain", &SolveTheorem2ScheduledTargetGain, py::arg("plant"),
        py::arg("spec"), py::arg("gamma"), py::arg("epsilon"), py::arg("target_gains"),
        py::arg("target_weights") = std::vector<double>{}, py::arg("options") = SdpOptions{},
        release, "Scheduled second pass: one Y_j per target gain, a common X (issue 13).");
  m.def("stroke_target_increment", &StrokeTargetIncrement, py::arg("plant"),
        py::arg("options") = DesignOptions{},
        "Delta K_t of the scheduled mode's sigma = 0 target [V/m, V s/m, V s^2/m, V/m].");
  py::enum_<GammaSearchMethod>(m, "GammaSearchMethod", "How minimize_gamma searches gamma.")
      .value("bound_then_verify", GammaSearchMethod::kBoundThenVerify)
      .value("scan_bisection", GammaSearchMethod::kScanBisection);
  m.def("theorem2_gamma_bound", &Theorem2GammaBound, py::arg("plant"), py::arg("spec"),
        py::arg("epsilon"), py::arg("options") = SdpOptions{}, release,
        "min gamma^2 of Theorem 2 at epsilon without the constraints (33): a lower bound.");
  m.def("minimize_gamma", &MinimizeGamma, py::arg("plant"), py::arg("spec"),
        py::arg("rel_tol") = 1e-3, py::arg("method") = GammaSearchMethod::kBoundThenVerify, release,
        "gamma_min of Theorem 2 over spec.epsilon_grid.");
  m.def("maximize_tau_bar", &MaximizeTauBar, py::arg("plant"), py::arg("spec"), py::arg("gamma"),
        py::arg("rel_tol") = 1e-2, py::arg("tau_limit_s") = 1.0, release,
        "tau_bar_max of Theorem 2 at a fixed gamma (bisection; feasible for some epsilon).");
  using K1 = const Eigen::RowVector4d&;
  using KV = const GainVertices&;
  m.def("check_theorem1",
        py::overload_cast<const DesignSpec&, K1, double, bool, const SdpOptions&>(&CheckTheorem1),
        py::arg("spec"), py::arg("K"), py::arg("gamma"), py::arg("with_constraints") = true,
        py::arg("options") = SdpOptions{}, release,
        "Theorem 1 (math.md §3.3) for the fixed gain K at the given gamma.");
  m.def("check_theorem1",
        py::overload_cast<const DesignSpec&, KV, double, bool, const SdpOptions&>(&CheckTheorem1),
        py::arg("spec"), py::arg("K"), py::arg("gamma"), py::arg("with_constraints") = true,
        py::arg("options") = SdpOptions{}, release,
        "Theorem 1 for a scheduled gain: K is the list of its vertex gains.");
  m.def("certify_gain", py::overload_cast<const DesignSpec&, K1, bool, double>(&CertifyGain),
        py::arg("spec"), py::arg("K"), py::arg("with_constraints") = true,
        py::arg("rel_tol") = 1e-3, release,
        "The smallest gamma Theorem 1 certifies for K over the box of `spec`.");
  m.def("certify_gain", py::overload_cast<const DesignSpec&, KV, bool, double>(&CertifyGain),
        py::arg("spec"), py::arg("K"), py::arg("with_constraints") = true,
        py::arg("rel_tol") = 1e-3, release,
        "CertifyGain of a scheduled gain (K: the list of its vertex gains).");
  m.def("certify_levels",
        py::overload_cast<const PlantParams&, const DesignSpec&, K1, bool>(&CertifyLevels),
        py::arg("plant"), py::arg("spec"), py::arg("K"), py::arg("certify_full_box") = true,
        release, "Certification levels 1 (rho-robust box) and 2 (full box) of K.");
  m.def("certify_levels",
        py::overload_cast<const PlantParams&, const DesignSpec&, KV, bool>(&CertifyLevels),
        py::arg("plant"), py::arg("spec"), py::arg("K"), py::arg("certify_full_box") = true,
        release, "Certification levels 1 and 2 of a scheduled gain (its vertex gains).");
  m.def(
      "design_controller",
      [](const PlantParams& plant, const DesignSpec& spec, const DesignOptions& options,
         const DesignProgress& progress) {
        py::gil_scoped_release nogil;
        return DesignController(plant, spec, options, progress);
      },
      py::arg("plant"), py::arg("spec"), py::arg("options") = DesignOptions{},
      py::arg("progress") = nullptr,
      "The offline design (math.md §3.7): gamma_min, the second pass, certification levels. "
      "progress(stage, done, total) is called after each stage.");
  m.def("isolation_design_spec", &IsolationDesignSpec, py::arg("plant"),
        "The shipped default weights of the isolation design mode (see the C++ doc comment).");
  m.def("rho_robust_box", &RhoRobustBox, py::arg("spec"), py::arg("plant"),
        "spec with the level-1 box: rho interval and k_u range on the nominal plant.");
  m.def("full_box", &FullBox, py::arg("spec"), py::arg("plant"),
        "spec with the level-2 box: rho, m_d, k_s, c_s and k_u (32 vertices).");
  m.def("isolation_target_gain", &IsolationTargetGain, py::arg("spec"), py::arg("plant"),
        py::arg("options") = DesignOptions{},
        "K_t of the isolation mode [V/m, V s/m, V s^2/m, V/m].");
}

}  // namespace activeseat::bindings
