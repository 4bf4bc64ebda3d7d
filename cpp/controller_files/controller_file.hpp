// Controller files (issue 3, "Python"): one TOML file holds a synthesised controller, everything
// the runtime needs to run it, the design it came from and what was proven about it. The runtime
// controller, `activeseat reproduce` and the rig daemon load them.
//
// This header is the single source of the file format documentation.
//
// ## Schema, format_version = 2 (version 1 is still read: it is version 2 without the keys marked
// "v2"; a version-1 file is a constant-K law and its certificate has no digest)
//
// Every key listed is required unless marked (optional). Numbers are TOML floats (integers are
// accepted where a float is expected; `inf`, `nan` as in TOML 1.0); doubles are written in the
// shortest form that reads back to the same value, so a write/read round trip is exact. Any scalar
// may also be given as a table `{ value = ..., unit = "...", source = "...", note = "..." }` (as in
// the plant parameter files). Unknown keys or sections, missing required keys, wrong types and
// invalid values are errors (ConfigError naming the dotted key path, e.g. `controller.K[2]`, and
// the value).
//
//   format_version = 2                      integer; 1 and 2 are read, 2 is written
//
//   [provenance]
//   activeseat_version = "0.1.0"            library version that wrote the file
//   created_utc = "2026-12-13T14:00:00Z"    ISO 8601 creation time (free text when read)
//   params_file = "..."                     (optional) plant parameter file of the design
//   note = "..."                            (optional) free text
//
//   [controller]                            AdaptiveWeightedConfig (runtime/adaptive_weighted_
//                                           controller.hpp), every field, same names and units:
//   K = [K1, K2, K3, K4]                    4 finite numbers [V/m, V·s/m, V·s²/m, V/m]
//   sample_time_s, omega_c_rad_per_s, k1, k2, k3, k4, a_rho, b_rho_m, fixed_rho, rate_filter_hz,
//   u_max_V, slew_rate_V_per_s (inf = off), enable_ramp_s     numbers
//   filter_variant = "A" | "B";  rho_form = "gaussian" | "rational"
//   acceleration_source = "driver" | "seat";  adaptive_rho, start_enabled   booleans
//   v2, optional: gain_schedule = "constant" | "stopping_point" | "deformation" (default
//   constant); K_stroke = [4 finite numbers] (the gain at σ = 0); schedule_width_m,
//   schedule_exponent, stopping_deceleration_m_per_s2   numbers (AdaptiveWeightedConfig)
//   Validated by Validate(AdaptiveWeightedConfig). The design fields (omega_c_rad_per_s, k1..k4,
//   filter_variant, rho_form, a_rho, b_rho_m) must equal those of [design_spec] (the certificate
//   covers only that filter and ρ), and u_max_V must not exceed F_max_N/k_u_envelope_N_per_V.
//
//   [design_spec]                           DesignSpec (synthesis/design_spec.hpp), every field:
//   omega_c_rad_per_s, k1, k2, k3, k4, a_rho, b_rho_m, tau_bar_s, w_max, x_max_m, F_max_N,
//   k_u_envelope_N_per_V, m_s_kg            numbers
//   filter_variant = "A" | "B";  rho_form = "gaussian" | "rational"
//   rho_interval = "global" | "within_stroke"
//   epsilon_grid = [ ... ]                  non-empty array of numbers
//   m_d_kg, k_s_N_per_m, c_s_N_s_per_m, k_u_N_per_V = { min = ..., max = ... }   intervals
//   r_u                                     (optional) number; absent = no effort weight
//   state_scaling = [4 numbers];  disturbance_scaling = [2 numbers]
//   Validated by Validate(DesignSpec).
//
//   [design]                                summary of the DesignController run
//   status = "feasible" | "infeasible" | "numerical_trouble" | "not_run";  message = "..."
//   gamma_min, gamma_min_epsilon            pass 1: γ_min and the ε that attained it
//   second_pass_status (as status), second_pass_gamma, second_pass_epsilon   pass 2 (nan, not_run
//                                           for gamma_optimal)
//   target_gain = [4 finite numbers]        K_t of pass 2 (zeros unless isolation)
//   target_gain_stroke = [4 numbers]        v2, optional: the σ = 0 target of mode scheduled
//   [design.options]                        DesignOptions, every field:
//   mode = "gamma_optimal" | "isolation" | "minimum_gain" | "scheduled" (v2); gamma_rel_tol,
//   delta, second_pass_epsilon, skyhook_N_s_per_m, damping_cancellation_N_s_per_m   numbers;
//   certify_full_box                        boolean.  Validated by Validate(DesignOptions).
//   v2, optional: stroke_stiffness_N_per_m, stroke_damping_N_s_per_m, comfort_target_weight,
//   gain_schedule, schedule_width_m, schedule_exponent, stopping_deceleration_m_per_s2
//   (DesignOptions; for mode scheduled the schedule must equal the [controller]'s)
//
//   [certificate]
//   highest_level = 0 | 1 | 2               must equal what level1/level2 statuses give
//   digest = "fnv1a64:<16 hex digits>"      v2 (optional when read): CertificateDigest of the
//                                           law and the spec the levels were proven for. A file
//                                           whose digest is absent or differs is loaded as
//                                           *uncertified* (CertificateMismatch says why): a
//                                           hand-edited gain is never run as certified.
//   [certificate.level1], [certificate.level2]   Theorem 1 results (CertificationLevels):
//   status (as design.status), message, gamma (certified γ; finite > 0 when feasible),
//   tau_bar_s, vertex_count (integer >= 0), with_constraints (boolean)
//   [certificate.level3]                    (optional section) a posteriori checks, present iff
//                                           they were run (PosteriorCheckResult):
//   status = "passed" | "failed" | "not_converged" | "not_run";  message
//   vertex_count, covered_count (integers, covered <= vertex), tau_grid_points (integer)
//   all_stable, hinf_within_gamma, within_limits, all_converged   booleans
//   gamma, max_real, max_hinf_covered, max_hinf, max_u_peak_V, max_x_peak_m, u_max_V, x_max_m
//                                           numbers (nan = not computed, inf = unstable)
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "runtime/adaptive_weighted_controller.hpp"
#include "synthesis/controller_design.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/posterior_check.hpp"

namespace activeseat {

/// The design fields of `config` (ω_c, k1..k4, filter variant, ρ form, a_ρ, b_ρ, and
/// u_max = UMax(spec)) taken from `spec`, with gain `K` (unscaled) and sample time `sample_time_s`;
/// other fields keep their defaults. Throws ConfigError for an invalid spec or result.
AdaptiveWeightedConfig AdaptiveWeightedConfigFromSpec(const DesignSpec& spec,
                                                      const std::array<double, 4>& K,
                                                      double sample_time_s = 0.002);

/// The format version this library writes and reads.
inline constexpr int kControllerFileFormatVersion = 2;

/// Where the file came from.
struct ControllerProvenance {
  std::string activeseat_version;  ///< library version that made the file ("" if unknown)
  std::string created_utc;         ///< ISO 8601 UTC creation time, e.g. "2026-12-13T14:00:00Z"
  std::string params_file;         ///< plant parameter file of the design ("" if not given)
  std::string note;                ///< free text
};

/// Summary of the DesignController run (ControllerDesign without the certificates' matrices).
struct ControllerDesignSummary {
  std::string status = "not_run";              ///< SynthesisStatusName of ControllerDesign::status
  std::string message;                         ///< ControllerDesign::message
  DesignOptions options;                       ///< the options of the run (mode, δ, target, ...)
  double gamma_min = std::nan("");             ///< γ_min of pass 1 [-]
  double gamma_min_epsilon = std::nan("");     ///< ε at γ_min [-]
  std::string second_pass_status = "not_run";  ///< SynthesisStatusName of pass 2
  double second_pass_gamma = std::nan("");     ///< γ of pass 2, (1 + δ)·γ_min [-]
  double second_pass_epsilon = std::nan("");   ///< ε of pass 2 [-]
  std::array<double, 4> target_gain = {0.0, 0.0, 0.0, 0.0};  ///< K_t [V/m, V·s/m, V·s²/m, V/m]
  /// The σ = 0 target of mode scheduled (zeros otherwise) [V/m, V·s/m, V·s²/m, V/m].
  std::array<double, 4> target_gain_stroke = {0.0, 0.0, 0.0, 0.0};
};

/// One Theorem 1 certification level (CertificationResult without the matrices).
struct CertificationLevelSummary {
  std::string status = "not_run";   ///< SynthesisStatusName; "feasible" = certified
  std::string message;              ///< why the level has its status
  double gamma = std::nan("");      ///< certified (or tested) γ [-]
  double tau_bar_s = std::nan("");  ///< τ̄ of the certificate [s]
  int vertex_count = 0;             ///< vertices of the certified box
  bool with_constraints = true;     ///< whether (16) (|u| ≤ u_max, |x| ≤ x_max) was imposed
};

/// Level 3 of the certification: the a posteriori checks (PosteriorCheckResult summary).
struct PosteriorSummary {
  std::string status = "not_run";          ///< PosteriorStatusName
  std::string message;                     ///< PosteriorCheckResult::message
  int vertex_count = 0;                    ///< vertices checked
  int covered_count = 0;                   ///< vertices covered by the certificate
  int tau_grid_points = 0;                 ///< delays of the τ grid
  bool all_stable = false;                 ///< every vertex stable on the τ grid
  bool hinf_within_gamma = false;          ///< ‖T_zw̃‖∞ ≤ γ at every covered vertex
  bool within_limits = false;              ///< every vertex within u_max and x_max
  bool all_converged = false;              ///< every root and peak computation converged
  double gamma = std::nan("");             ///< γ compared with (nan: none)
  double max_real = std::nan("");          ///< worst rightmost root real part [1/s]
  double max_hinf_covered = std::nan("");  ///< max ‖T_zw̃‖∞ over covered vertices [-]
  double max_hinf = std::nan("");          ///< max ‖T_zw̃‖∞ over all vertices [-]
  double max_u_peak_V = std::nan("");      ///< worst-case peak |u| [V]
  double max_x_peak_m = std::nan("");      ///< worst-case peak |x| [m]
  double u_max_V = std::nan("");           ///< command bound u_max [V]
  double x_max_m = std::nan("");           ///< stroke bound x_max [m]
};

/// What was proven about the gain, never more (issue 3 certification levels).
struct CertificateSummary {
  int highest_level = 0;  ///< CertificationLevels::highest(): 0, 1 or 2
  /// CertificateDigest of the law and spec the levels were proven for ("" in version-1 files).
  std::string digest;
  CertificationLevelSummary level1;        ///< level 1: Theorem 1 over the ρ-robust box
  CertificationLevelSummary level2;        ///< level 2: Theorem 1 over the full box
  std::optional<PosteriorSummary> level3;  ///< present iff the a posteriori checks were run
};

/// The content of a controller file (schema in the file comment above).
struct ControllerFile {
  int format_version = kControllerFileFormatVersion;  ///< schema version of the file
  ControllerProvenance provenance;                    ///< where the file came from
  AdaptiveWeightedConfig controller;                  ///< the runtime configuration
  DesignSpec design_spec;                             ///< the spec the gain was synthesised on
  ControllerDesignSummary design;                     ///< summary of the design run
  CertificateSummary certificate;                     ///< what was proven about the gain
};

/// The file of `design`: controller = AdaptiveWeightedConfigFromSpec(design.spec, design.K,
/// sample_time_s), the spec, the design and certificate summaries, level 3 from `posterior` if
/// given, provenance with this library's version and the current UTC time (params_file and note
/// empty; set them on the result). Throws ConfigError if design.K is not finite ("design.K"; no
/// gain was synthesised), if `posterior` was run for another gain ("posterior.K") or for an
/// invalid sample time/spec. An uncertified gain is recorded as such, not refused.
ControllerFile MakeControllerFile(const ControllerDesign& design, double sample_time_s = 0.002,
                                  const PosteriorCheckResult* posterior = nullptr);

/// Replaces the certificate section of `f` by `levels` (and level 3 from `posterior` if given)
/// and binds it to f's current law and spec (CertificateDigest): what `activeseat certify FILE`
/// writes after re-running the certification of the law in the file.
void SetCertificate(ControllerFile& f, const CertificationLevels& levels,
                    const PosteriorCheckResult* posterior = nullptr);

/// The TOML text of `file`, with a human-readable header comment. Validates `file` first.
std::string ControllerFileToToml(const ControllerFile& file);

/// Parses and validates a controller file; `origin` (file name) prefixes error fields, e.g.
/// "ctrl.toml: controller.K[2]". Throws ConfigError.
ControllerFile ParseControllerFile(std::string_view toml, const std::string& origin);

/// Reads `path` and ParseControllerFile. Throws ConfigError (also if it cannot be opened).
ControllerFile LoadControllerFile(const std::string& path);

/// Writes ControllerFileToToml(file) to `path` through a temporary file in the same directory and
/// an atomic rename, so an existing file is never left half-written. Throws ConfigError.
void SaveControllerFile(const ControllerFile& file, const std::string& path);

/// Throws ConfigError naming the first invalid field (dotted key path as in the file).
void Validate(const ControllerFile& file);

/// "fnv1a64:" and 16 hex digits of the FNV-1a hash of the canonical TOML text (shortest
/// round-trip floats) of what a certificate covers: every [controller] field that shapes the law
/// (K, K_stroke, the schedule, the filters and ρ, u_max_V, sample_time_s) and the whole
/// [design_spec]. Not a cryptographic signature: it detects edits, not forgery.
std::string CertificateDigest(const ControllerFile& file);

/// Why `file`'s certificate does not cover its law, or "" if it does: a missing digest (a
/// version-1 file, or one written without certification) or a digest that differs from
/// CertificateDigest(file) (the law or the spec was edited after certification).
std::string CertificateMismatch(const ControllerFile& file);

/// The certification level that holds for `file`'s law: certificate.highest_level if
/// CertificateMismatch is empty, else 0.
int CertifiedLevel(const ControllerFile& file);

}  // namespace activeseat
