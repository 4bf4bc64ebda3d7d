// Tests of the controller file (cpp/controller_files/controller_file.*): exact round trip of a file
// made from a real DesignController run (with the a posteriori checks), values traced back to the
// design itself, atomic save, one test per error class naming the key, and bit-identical commands
// of controllers built from the original and the reloaded configuration on a recorded rig log.
// An independent parse of the written text (Python's tomllib) is in
// tests/python/test_controller_file.py.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "common/config_error.hpp"
#include "common/io_error.hpp"
#include "common/version.hpp"
#include "controller_files/controller_file.hpp"
#include "plant/plant_params.hpp"
#include "runtime/adaptive_weighted_controller.hpp"
#include "synthesis/controller_design.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/posterior_check.hpp"

namespace activeseat {
namespace {

namespace fs = std::filesystem;

// The cheap design of the brief: nominal spec (2 vertices), one ε, γ-optimal, no full box.
const ControllerDesign& Design() {
  static const ControllerDesign d = [] {
    const PlantParams plant;
    DesignSpec spec = NominalDesignSpec(plant);
    spec.epsilon_grid = {1.0};
    DesignOptions opt;
    opt.mode = DesignMode::kGammaOptimal;
    opt.certify_full_box = false;
    return DesignController(plant, spec, opt);
  }();
  return d;
}

const PosteriorCheckResult& Posterior() {
  static const PosteriorCheckResult r = [] {
    PosteriorCheckOptions o;
    o.gamma = Design().certification.level1.gamma;
    o.tau_grid_points = 3;
    return CheckPosterior(Design().K, Design().spec, o);
  }();
  return r;
}

ControllerFile MadeFile() {
  ControllerFile f = MakeControllerFile(Design(), 0.002, &Posterior());
  f.provenance.params_file = "data/params/paper_nominal.toml";
  f.provenance.note = "round \"trip\" test\nsecond line, ρ ≤ 1, tab\there";
  return f;
}

// Equality that treats NaN as equal to NaN (and nothing else), bit for bit otherwise.
bool Same(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || std::memcmp(&a, &b, sizeof a) == 0;
}

#define EXPECT_SAME(a, b) EXPECT_TRUE(Same((a), (b))) << #a << " = " << (a) << " vs " << (b)

void ExpectSameInterval(const Interval& a, const Interval& b) {
  EXPECT_SAME(a.min, b.min);
  EXPECT_SAME(a.max, b.max);
}

void ExpectSameLevel(const CertificationLevelSummary& a, const CertificationLevelSummary& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_SAME(a.gamma, b.gamma);
  EXPECT_SAME(a.tau_bar_s, b.tau_bar_s);
  EXPECT_EQ(a.vertex_count, b.vertex_count);
  EXPECT_EQ(a.with_constraints, b.with_constraints);
}

void ExpectSameFile(const ControllerFile& a, const ControllerFile& b) {
  EXPECT_EQ(a.format_version, b.format_version);
  EXPECT_EQ(a.provenance.activeseat_version, b.provenance.activeseat_version);
  EXPECT_EQ(a.provenance.created_utc, b.provenance.created_utc);
  EXPECT_EQ(a.provenance.params_file, b.provenance.params_file);
  EXPECT_EQ(a.provenance.note, b.provenance.note);
  const auto &c = a.controller, &d = b.controller;
  for (int i = 0; i < 4; ++i) EXPECT_SAME(c.K[i], d.K[i]);
  EXPECT_SAME(c.sample_time_s, d.sample_time_s);
  EXPECT_SAME(c.omega_c_rad_per_s, d.omega_c_rad_per_s);
  EXPECT_SAME(c.k1, d.k1);
  EXPECT_SAME(c.k2, d.k2);
  EXPECT_SAME(c.k3, d.k3);
  EXPECT_SAME(c.k4, d.k4);
  EXPECT_EQ(c.filter_variant, d.filter_variant);
  EXPECT_EQ(c.rho_form, d.rho_form);
  EXPECT_SAME(c.a_rho, d.a_rho);
  EXPECT_SAME(c.b_rho_m, d.b_rho_m);
  EXPECT_EQ(c.adaptive_rho, d.adaptive_rho);
  EXPECT_SAME(c.fixed_rho, d.fixed_rho);
  EXPECT_SAME(c.rate_filter_hz, d.rate_filter_hz);
  EXPECT_EQ(c.acceleration_source, d.acceleration_source);
  EXPECT_SAME(c.u_max_V, d.u_max_V);
  EXPECT_SAME(c.slew_rate_V_per_s, d.slew_rate_V_per_s);
  EXPECT_SAME(c.enable_ramp_s, d.enable_ramp_s);
  EXPECT_EQ(c.start_enabled, d.start_enabled);
  const auto &s = a.design_spec, &t = b.design_spec;
  EXPECT_SAME(s.omega_c_rad_per_s, t.omega_c_rad_per_s);
  EXPECT_SAME(s.k1, t.k1);
  EXPECT_SAME(s.k2, t.k2);
  EXPECT_SAME(s.k3, t.k3);
  EXPECT_SAME(s.k4, t.k4);
  EXPECT_EQ(s.filter_variant, t.filter_variant);
  EXPECT_SAME(s.a_rho, t.a_rho);
  EXPECT_SAME(s.b_rho_m, t.b_rho_m);
  EXPECT_EQ(s.rho_form, t.rho_form);
  EXPECT_EQ(s.rho_interval, t.rho_interval);
  EXPECT_SAME(s.tau_bar_s, t.tau_bar_s);
  EXPECT_SAME(s.w_max, t.w_max);
  ASSERT_EQ(s.epsilon_grid.size(), t.epsilon_grid.size());
  for (std::size_t i = 0; i < s.epsilon_grid.size(); ++i)
    EXPECT_SAME(s.epsilon_grid[i], t.epsilon_grid[i]);
  EXPECT_SAME(s.x_max_m, t.x_max_m);
  EXPECT_SAME(s.F_max_N, t.F_max_N);
  EXPECT_SAME(s.k_u_envelope_N_per_V, t.k_u_envelope_N_per_V);
  EXPECT_SAME(s.m_s_kg, t.m_s_kg);
  ExpectSameInterval(s.m_d_kg, t.m_d_kg);
  ExpectSameInterval(s.k_s_N_per_m, t.k_s_N_per_m);
  ExpectSameInterval(s.c_s_N_s_per_m, t.c_s_N_s_per_m);
  ExpectSameInterval(s.k_u_N_per_V, t.k_u_N_per_V);
  ASSERT_EQ(s.r_u.has_value(), t.r_u.has_value());
  if (s.r_u) EXPECT_SAME(*s.r_u, *t.r_u);
  for (int i = 0; i < 4; ++i) EXPECT_SAME(s.state_scaling[i], t.state_scaling[i]);
  for (int i = 0; i < 2; ++i) EXPECT_SAME(s.disturbance_scaling[i], t.disturbance_scaling[i]);
  const auto &x = a.design, &y = b.design;
  EXPECT_EQ(x.status, y.status);
  EXPECT_EQ(x.message, y.message);
  EXPECT_EQ(x.options.mode, y.options.mode);
  EXPECT_SAME(x.options.gamma_rel_tol, y.options.gamma_rel_tol);
  EXPECT_SAME(x.options.delta, y.options.delta);
  EXPECT_SAME(x.options.second_pass_epsilon, y.options.second_pass_epsilon);
  EXPECT_SAME(x.options.skyhook_N_s_per_m, y.options.skyhook_N_s_per_m);
  EXPECT_SAME(x.options.damping_cancellation_N_s_per_m, y.options.damping_cancellation_N_s_per_m);
  EXPECT_EQ(x.options.certify_full_box, y.options.certify_full_box);
  EXPECT_SAME(x.gamma_min, y.gamma_min);
  EXPECT_SAME(x.gamma_min_epsilon, y.gamma_min_epsilon);
  EXPECT_EQ(x.second_pass_status, y.second_pass_status);
  EXPECT_SAME(x.second_pass_gamma, y.second_pass_gamma);
  EXPECT_SAME(x.second_pass_epsilon, y.second_pass_epsilon);
  for (int i = 0; i < 4; ++i) EXPECT_SAME(x.target_gain[i], y.target_gain[i]);
  EXPECT_EQ(a.certificate.highest_level, b.certificate.highest_level);
  ExpectSameLevel(a.certificate.level1, b.certificate.level1);
  ExpectSameLevel(a.certificate.level2, b.certificate.level2);
  ASSERT_EQ(a.certificate.level3.has_value(), b.certificate.level3.has_value());
  if (a.certificate.level3) {
    const auto &p = *a.certificate.level3, &q = *b.certificate.level3;
    EXPECT_EQ(p.status, q.status);
    EXPECT_EQ(p.message, q.message);
    EXPECT_EQ(p.vertex_count, q.vertex_count);
    EXPECT_EQ(p.covered_count, q.covered_count);
    EXPECT_EQ(p.tau_grid_points, q.tau_grid_points);
    EXPECT_EQ(p.all_stable, q.all_stable);
    EXPECT_EQ(p.hinf_within_gamma, q.hinf_within_gamma);
    EXPECT_EQ(p.within_limits, q.within_limits);
    EXPECT_EQ(p.all_converged, q.all_converged);
    EXPECT_SAME(p.gamma, q.gamma);
    EXPECT_SAME(p.max_real, q.max_real);
    EXPECT_SAME(p.max_hinf_covered, q.max_hinf_covered);
    EXPECT_SAME(p.max_hinf, q.max_hinf);
    EXPECT_SAME(p.max_u_peak_V, q.max_u_peak_V);
    EXPECT_SAME(p.max_x_peak_m, q.max_x_peak_m);
    EXPECT_SAME(p.u_max_V, q.u_max_V);
    EXPECT_SAME(p.x_max_m, q.x_max_m);
  }
}

TEST(ControllerFile, MadeFromTheDesignCarriesItsValues) {
  const ControllerDesign& d = Design();
  ASSERT_TRUE(d.ok()) << d.message;
  const ControllerFile f = MadeFile();
  for (int i = 0; i < 4; ++i) EXPECT_EQ(f.controller.K[i], d.K(i));
  EXPECT_EQ(f.controller.sample_time_s, 0.002);
  EXPECT_EQ(f.controller.u_max_V, d.spec.F_max_N / d.spec.k_u_envelope_N_per_V);
  EXPECT_EQ(f.controller.k2, d.spec.k2);
  EXPECT_EQ(f.design_spec.epsilon_grid, std::vector<double>{1.0});
  EXPECT_EQ(f.design_spec.m_d_kg.min, d.spec.m_d_kg.min);
  EXPECT_EQ(f.design.options.mode, DesignMode::kGammaOptimal);
  EXPECT_EQ(f.design.status, "feasible");
  EXPECT_EQ(f.design.gamma_min, d.gamma_min.gamma);
  EXPECT_EQ(f.design.gamma_min_epsilon, 1.0);
  EXPECT_EQ(f.design.second_pass_status, "not_run");
  EXPECT_EQ(f.certificate.highest_level, 1);
  EXPECT_EQ(f.certificate.level1.status, "feasible");
  EXPECT_EQ(f.certificate.level1.gamma, d.certification.level1.gamma);
  EXPECT_EQ(f.certificate.level1.vertex_count, d.certification.level1.vertex_count);
  EXPECT_EQ(f.certificate.level2.status, "not_run");
  ASSERT_TRUE(f.certificate.level3.has_value());
  EXPECT_EQ(f.certificate.level3->status, PosteriorStatusName(Posterior().status));
  EXPECT_EQ(f.certificate.level3->vertex_count, static_cast<int>(Posterior().vertices.size()));
  EXPECT_EQ(f.certificate.level3->max_hinf, Posterior().max_hinf);
  EXPECT_EQ(f.certificate.level3->tau_grid_points, 3);
  EXPECT_EQ(f.provenance.activeseat_version, std::string(Version()));
  EXPECT_EQ(f.provenance.created_utc.size(), 20u);  // YYYY-MM-DDTHH:MM:SSZ
}

TEST(ControllerFile, RoundTripIsExact) {
  ControllerFile f = MadeFile();
  // Values a writer gets wrong easily: inf, an optional field, a non-default enum, odd doubles.
  f.controller.slew_rate_V_per_s = INFINITY;
  f.controller.acceleration_source = AccelerationSource::kSeat;
  f.controller.fixed_rho = 0.1 + 0.2;  // 0.30000000000000004
  f.design_spec.r_u = 1.0 / 3.0;
  f.design_spec.epsilon_grid = {0.01, 0.0316227766016838, std::nextafter(1.0, 2.0), 1e-300};
  const std::string text = ControllerFileToToml(f);
  const ControllerFile g = ParseControllerFile(text, "mem.toml");
  ExpectSameFile(f, g);
  EXPECT_EQ(ControllerFileToToml(g), text);  // and the text is a fixed point

  // The file as made (r_u unset, level 3 present) and without level 3.
  const ControllerFile h = MadeFile();
  ExpectSameFile(h, ParseControllerFile(ControllerFileToToml(h), "mem.toml"));
  ControllerFile no3 = h;
  no3.certificate.level3.reset();
  const ControllerFile back = ParseControllerFile(ControllerFileToToml(no3), "mem.toml");
  EXPECT_FALSE(back.certificate.level3.has_value());
  ExpectSameFile(no3, back);
}

TEST(ControllerFile, HeaderCommentSummarisesTheDesign) {
  const std::string text = ControllerFileToToml(MadeFile());
  EXPECT_EQ(text.rfind("# activeseat controller file, format version 2", 0), 0u);
  EXPECT_NE(text.find("# Design: mode gamma_optimal"), std::string::npos);
  EXPECT_NE(text.find("highest level 1"), std::string::npos);
  EXPECT_NE(text.find("level 3 (a posteriori"), std::string::npos);
  // A newline in the note must not break out of the comment.
  EXPECT_NE(text.find("# Note: round \"trip\" test second line"), std::string::npos);
}

TEST(ControllerFile, ValuesAcceptUnitTablesAndIntegers) {
  std::string text = ControllerFileToToml(MadeFile());
  const std::string key = "\nsample_time_s = 0.002\n";
  const auto pos = text.find(key);
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, key.size(),
               "\nsample_time_s = { value = 0.002, unit = \"s\", source = \"[T] 500 Hz\" }\n");
  const auto pos2 = text.find("\nF_max_N = 400.0\n");
  ASSERT_NE(pos2, std::string::npos);
  text.replace(pos2, 17, "\nF_max_N = 400\n");
  const ControllerFile f = ParseControllerFile(text, "mem.toml");
  EXPECT_EQ(f.controller.sample_time_s, 0.002);
  EXPECT_EQ(f.design_spec.F_max_N, 400.0);
}

// ---- Errors -------------------------------------------------------------------------------------

// Replaces the line `key = ...` inside [section] of `text` by `line` (empty: delete it).
std::string ReplaceKey(const std::string& text, const std::string& section, const std::string& key,
                       const std::string& line) {
  std::istringstream in(text);
  std::string out, l, current;
  bool done = false;
  while (std::getline(in, l)) {
    if (!l.empty() && l[0] == '[') current = l.substr(1, l.find(']') - 1);
    if (!done && current == section && l.rfind(key + " = ", 0) == 0) {
      done = true;
      if (!line.empty()) out += line + "\n";
      continue;
    }
    out += l + "\n";
  }
  EXPECT_TRUE(done) << "no key " << key << " in [" << section << "]";
  return out;
}

std::string Appended(const std::string& text, const std::string& section, const std::string& line) {
  const std::string header = "[" + section + "]\n";
  std::string out = text;
  const auto pos = out.find(header);
  EXPECT_NE(pos, std::string::npos);
  out.insert(pos + header.size(), line + "\n");
  return out;
}

// Expects ParseControllerFile(text) to throw ConfigError whose field is "bad.toml: <path>" and
// whose message contains every `parts` entry.
void ExpectError(const std::string& text, const std::string& path,
                 const std::vector<std::string>& parts = {}) {
  try {
    ParseControllerFile(text, "bad.toml");
    ADD_FAILURE() << "no error for " << path;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), path.empty() ? std::string("bad.toml") : "bad.toml: " + path) << e.what();
    for (const auto& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

class ControllerFileErrors : public ::testing::Test {
 protected:
  const std::string text_ = ControllerFileToToml(MadeFile());
};

TEST_F(ControllerFileErrors, TomlSyntaxNamesTheFileAndLine) {
  ExpectError(text_ + "\nK = [1, \n", "", {"line"});
}

TEST_F(ControllerFileErrors, UnknownKeysAndSections) {
  ExpectError(Appended(text_, "controller", "gain = 3.0"), "controller.gain", {"unknown"});
  ExpectError(Appended(text_, "certificate.level1", "margin = 1.0"), "certificate.level1.margin");
  ExpectError(text_ + "\n[bogus]\nx = 1\n", "bogus", {"unknown"});
  ExpectError("extra = 1\n" + text_, "extra", {"unknown"});
  ExpectError(
      ReplaceKey(text_, "design_spec", "m_d_kg", "m_d_kg = { min = 52.0, max = 65.0, typ = 60.0 }"),
      "design_spec.m_d_kg.typ", {"unknown"});
  ExpectError(ReplaceKey(text_, "controller", "k1", "k1 = { value = 1.0, units = \"-\" }"),
              "controller.k1", {"units"});
}

TEST_F(ControllerFileErrors, MissingRequiredKeys) {
  ExpectError(ReplaceKey(text_, "design_spec", "a_rho", ""), "design_spec.a_rho", {"missing"});
  ExpectError(ReplaceKey(text_, "controller", "K", ""), "controller.K", {"missing"});
  ExpectError(ReplaceKey(text_, "certificate.level3", "max_hinf", ""),
              "certificate.level3.max_hinf", {"missing"});
  ExpectError(ReplaceKey(text_, "design_spec", "m_d_kg", "m_d_kg = { min = 52.0 }"),
              "design_spec.m_d_kg.max", {"missing"});
  ExpectError(ReplaceKey(text_, "", "format_version", ""), "format_version", {"missing"});
}

TEST_F(ControllerFileErrors, WrongTypes) {
  ExpectError(ReplaceKey(text_, "controller", "K", "K = [1.0, \"two\", 3.0, 4.0]"),
              "controller.K[1]", {"two", "a number"});
  ExpectError(ReplaceKey(text_, "controller", "K", "K = 1.0"), "controller.K", {"an array"});
  ExpectError(ReplaceKey(text_, "controller", "K", "K = [1.0, 2.0, 3.0]"), "controller.K",
              {"3 entries", "expected 4"});
  ExpectError(ReplaceKey(text_, "design_spec", "w_max", "w_max = \"0.05\""), "design_spec.w_max",
              {"a number"});
  ExpectError(ReplaceKey(text_, "controller", "adaptive_rho", "adaptive_rho = 1"),
              "controller.adaptive_rho", {"true or false"});
  ExpectError(ReplaceKey(text_, "certificate.level1", "vertex_count", "vertex_count = 4.5"),
              "certificate.level1.vertex_count", {"4.5", "an integer"});
  ExpectError(ReplaceKey(text_, "controller", "filter_variant", "filter_variant = \"C\""),
              "controller.filter_variant", {"'C'", "A, B"});
  ExpectError(ReplaceKey(text_, "design_spec", "k_s_N_per_m", "k_s_N_per_m = 4500.0"),
              "design_spec.k_s_N_per_m", {"a table"});
}

TEST_F(ControllerFileErrors, InvalidValues) {
  // A K with NaN, through Validate(AdaptiveWeightedConfig).
  ExpectError(ReplaceKey(text_, "controller", "K", "K = [1.0, 2.0, nan, 4.0]"), "controller.K[2]",
              {"nan"});
  ExpectError(ReplaceKey(text_, "controller", "rate_filter_hz", "rate_filter_hz = 300.0"),
              "controller.rate_filter_hz", {"300", "Nyquist"});
  // a_ρ is in both tables; [controller] is validated first.
  ExpectError(ReplaceKey(ReplaceKey(text_, "design_spec", "a_rho", "a_rho = 0.0"), "controller",
                         "a_rho", "a_rho = 0.0"),
              "controller.a_rho", {"(0, 1]"});
  ExpectError(ReplaceKey(text_, "design_spec", "tau_bar_s", "tau_bar_s = -0.001"),
              "design_spec.tau_bar_s", {"-0.001"});
  ExpectError(ReplaceKey(text_, "design_spec", "epsilon_grid", "epsilon_grid = [1.0, -2.0]"),
              "design_spec.epsilon_grid[1]", {"-2"});
  ExpectError(ReplaceKey(text_, "design_spec", "w_max", "w_max = nan"), "design_spec.w_max",
              {"nan"});
  // Through Validate(DesignOptions).
  ExpectError(ReplaceKey(text_, "design.options", "delta", "delta = -1.0"), "design.options.delta",
              {"-1"});
  // Status names and the consistency of the summary.
  ExpectError(ReplaceKey(text_, "certificate.level1", "status", "status = \"certified\""),
              "certificate.level1.status", {"'certified'", "feasible"});
  ExpectError(ReplaceKey(text_, "certificate", "highest_level", "highest_level = 2"),
              "certificate.highest_level", {"= 2", "give 1"});
  ExpectError(ReplaceKey(text_, "certificate.level3", "covered_count", "covered_count = 99"),
              "certificate.level3.covered_count", {"99"});
}

TEST_F(ControllerFileErrors, ControllerMustMatchTheCertifiedDesign) {
  ExpectError(ReplaceKey(text_, "design_spec", "b_rho_m", "b_rho_m = 0.03"), "controller.b_rho_m",
              {"design_spec.b_rho_m = 0.03"});
  ExpectError(ReplaceKey(text_, "controller", "filter_variant", "filter_variant = \"B\""),
              "controller.filter_variant", {"design_spec.filter_variant"});
  ExpectError(ReplaceKey(text_, "controller", "u_max_V", "u_max_V = 12.0"), "controller.u_max_V",
              {"12"});
  // A lower command limit than the certificate's is allowed.
  EXPECT_NO_THROW(
      ParseControllerFile(ReplaceKey(text_, "controller", "u_max_V", "u_max_V = 5.0"), "ok.toml"));
}

TEST_F(ControllerFileErrors, UnsupportedFormatVersion) {
  ExpectError(ReplaceKey(text_, "", "format_version", "format_version = 3"), "format_version",
              {"= 3", "unsupported"});
  ExpectError(ReplaceKey(text_, "", "format_version", "format_version = 0"), "format_version",
              {"= 0", "unsupported"});
  // Reported as a version problem even when the rest of the file is of another schema.
  ExpectError("format_version = 3\n[whatever]\nx = 1\n", "format_version", {"unsupported"});
  ExpectError(ReplaceKey(text_, "", "format_version", "format_version = \"1\""), "format_version",
              {"an integer"});
}

TEST(ControllerFile, MakeRefusesAMissingGainOrAForeignPosterior) {
  ControllerDesign none;  // not run: K is NaN
  try {
    MakeControllerFile(none);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "design.K[0]");
  }
  PosteriorCheckResult other = Posterior();
  other.K(1) += 1.0;
  try {
    MakeControllerFile(Design(), 0.002, &other);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "posterior.K");
  }
  // A sample time whose Nyquist frequency is below the rate filter's cut-off.
  EXPECT_THROW(MakeControllerFile(Design(), 0.02), ConfigError);
}

// ---- Files --------------------------------------------------------------------------------------

class TempDir {
 public:
  TempDir() {
    std::string t = (fs::temp_directory_path() / "activeseat_ctrl_XXXXXX").string();
    std::vector<char> buf(t.begin(), t.end());
    buf.push_back('\0');
    path_ = mkdtemp(buf.data());
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(ControllerFile, SaveLoadAndAtomicReplace) {
  TempDir dir;
  const std::string path = (dir.path() / "ctrl.toml").string();
  const ControllerFile f = MadeFile();
  SaveControllerFile(f, path);
  ExpectSameFile(f, LoadControllerFile(path));
  EXPECT_EQ(ReadAll(path), ControllerFileToToml(f));

  // An invalid file is refused before anything is written: the old file stays intact.
  ControllerFile bad = f;
  bad.controller.K[3] = NAN;
  const std::string before = ReadAll(path);
  try {
    SaveControllerFile(bad, path);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "controller.K[3]");
  }
  EXPECT_EQ(ReadAll(path), before);
  // A directory that does not exist: error, nothing created.
  try {
    SaveControllerFile(f, (dir.path() / "no" / "c.toml").string());
    ADD_FAILURE() << "saved into a missing directory";
  } catch (const IoError& e) {
    EXPECT_EQ(e.error_number(), ENOENT);
    EXPECT_NE(std::string(e.what()).find("cannot create temporary file"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(dir.path() / "no"));
  // Replacing works and leaves no temporary file behind.
  ControllerFile g = f;
  g.provenance.note = "second";
  SaveControllerFile(g, path);
  EXPECT_EQ(LoadControllerFile(path).provenance.note, "second");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1);
  try {
    LoadControllerFile((dir.path() / "missing.toml").string());
    ADD_FAILURE();
  } catch (const IoError& e) {
    EXPECT_EQ(e.error_number(), ENOENT);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

// ---- The loaded controller behaves as the original ---------------------------------------------

struct LogRow {
  double t, a, x;
};

// data/rig_logs/plant_random_500hz.csv: time, platform acceleration, deformation. A simulate()
// output (tools/make_rig_logs.py), used here only as a realistic input signal, not as measured
// data.
std::vector<LogRow> RecordedLog() {
  std::ifstream in(std::string(ACTIVESEAT_DATA_DIR) + "/rig_logs/plant_random_500hz.csv");
  std::vector<LogRow> rows;
  std::string line;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      header = true;
      continue;
    }
    LogRow r{};
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf", &r.t, &r.a, &r.x) == 3) rows.push_back(r);
  }
  return rows;
}

TEST(ControllerFile, LoadedConfigGivesBitIdenticalCommands) {
  const std::vector<LogRow> log = RecordedLog();
  ASSERT_GT(log.size(), 2000u);
  ControllerFile f = MadeFile();
  f.controller.slew_rate_V_per_s = 400.0;  // exercise the slew limit and the ramp too
  f.controller.rate_filter_hz = 30.0;
  f.controller.start_enabled = false;
  TempDir dir;
  const std::string path = (dir.path() / "ctrl.toml").string();
  SaveControllerFile(f, path);
  const ControllerFile g = LoadControllerFile(path);

  AdaptiveWeightedController original(f.controller), loaded(g.controller);
  int saturated = 0, nonzero = 0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    if (k == 100) {
      original.SetEnabled(true);
      loaded.SetEnabled(true);
    }
    SensorSignals s;
    s.time_s = log[k].t;
    s.sample_time_s = 0.002;
    s.platform_displacement_m = 0.0;
    s.seat_displacement_m = 20.0 * log[k].x;  // scaled up so that the limits are reached
    s.driver_acceleration_m_per_s2 = 5.0 * log[k].a;
    s.seat_acceleration_m_per_s2 = log[k].a;
    const ControlOutput u = original.Step(s), v = loaded.Step(s);
    ASSERT_EQ(std::memcmp(&u.command_V, &v.command_V, sizeof(double)), 0) << "sample " << k;
    ASSERT_TRUE(Same(u.rho, v.rho)) << "sample " << k;
    ASSERT_EQ(u.status, v.status) << "sample " << k;
    saturated += u.status == ControlStatus::kSaturated;
    nonzero += u.command_V != 0.0;
  }
  EXPECT_GT(nonzero, 1000);  // the comparison is not between two idle controllers
  EXPECT_GT(saturated, 0);   // and covers the limits
}

}  // namespace
}  // namespace activeseat
