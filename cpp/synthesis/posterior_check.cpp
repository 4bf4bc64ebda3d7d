#include "synthesis/posterior_check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "common/config_error.hpp"

namespace activeseat {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

bool InInterval(double v, const Interval& iv) {
  const double slack = 1e-12 * std::max({1.0, std::abs(iv.min), std::abs(iv.max)});
  return v >= iv.min - slack && v <= iv.max + slack;
}

std::string Fmt(double v) { return FormatValue(v); }

}  // namespace

void Validate(const PosteriorCheckOptions& o) {
  RequireAtLeast("options.tau_grid_points", o.tau_grid_points, 2);
  if (!std::isnan(o.gamma)) RequirePositive("options.gamma", o.gamma);
  if (!std::isnan(o.x_max_m)) RequirePositive("options.x_max_m", o.x_max_m);
  if (o.certified_spec) Validate(*o.certified_spec);
  Validate(o.spectral, "options.spectral");
  Validate(o.sweep, "options.sweep");
  Validate(o.peak, "options.peak");
}

const char* PosteriorStatusName(PosteriorStatus status) {
  switch (status) {
    case PosteriorStatus::kNotRun:
      return "not_run";
    case PosteriorStatus::kPassed:
      return "passed";
    case PosteriorStatus::kFailed:
      return "failed";
    case PosteriorStatus::kNotConverged:
      return "not_converged";
  }
  return "unknown";
}

// ---- the seat check -----------------------------------------------------------------------------

PosteriorCheckResult CheckPosterior(const Eigen::RowVector4d& K, const DesignSpec& spec,
                                    const PosteriorCheckOptions& options) {
  const auto t_start = Clock::now();
  for (int i = 0; i < 4; ++i) RequireFinite("K[" + std::to_string(i) + "]", K(i));
  Validate(spec);
  Validate(options);
  const std::vector<Vertex> vertices = EnumerateVertices(spec);
  const int nv = static_cast<int>(vertices.size());
  if (!options.covered.empty() && static_cast<int>(options.covered.size()) != nv)
    throw ConfigError("options.covered",
                      "has " + std::to_string(options.covered.size()) +
                          " flags (expected one per vertex: " + std::to_string(nv) + ")");

  PosteriorCheckResult res;
  res.K = K;
  res.gamma = options.gamma;
  res.u_max_V = UMax(spec);
  res.x_max_m = std::isnan(options.x_max_m) ? spec.x_max_m : options.x_max_m;
  const double tau_bar = spec.tau_bar_s;
  if (tau_bar == 0.0) {
    res.tau_grid_s = {0.0};
  } else {
    const int P = options.tau_grid_points;
    for (int k = 0; k < P; ++k)
      res.tau_grid_s.push_back(k == P - 1 ? tau_bar : tau_bar * k / (P - 1));
  }
  const int nt = static_cast<int>(res.tau_grid_s.size());
  std::vector<double> peak_taus = {tau_bar};
  if (options.peak_at_zero_delay && tau_bar > 0.0) peak_taus.push_back(0.0);

  std::optional<Interval> cert_rho;
  if (options.certified_spec) cert_rho = RhoBounds(*options.certified_spec);

  const Eigen::RowVector4d Ks = ScaleGain(K, spec);
  const bool have_gamma = !std::isnan(options.gamma);
  res.all_stable = true;
  res.within_limits = true;
  res.all_converged = true;
  res.hinf_within_gamma = have_gamma;
  res.max_real = -kInf;
  res.max_hinf = 0.0;
  res.max_hinf_covered = have_gamma ? 0.0 : kNaN;
  res.max_u_peak_V = 0.0;
  res.max_x_peak_m = 0.0;
  std::vector<std::string> issues;
  auto note = [&](const std::string& s) {
    if (issues.size() < 6) issues.push_back(s);
  };

  for (int iv = 0; iv < nv; ++iv) {
    const Vertex& v = vertices[iv];
    PosteriorVertexResult vr;
    vr.point = v.point;
    vr.m_d_kg = v.m_d_kg;
    if (!options.covered.empty()) {
      vr.covered = options.covered[iv];
    } else if (options.certified_spec) {
      const DesignSpec& c = *options.certified_spec;
      vr.covered = InInterval(v.point.rho, *cert_rho) && InInterval(v.m_d_kg, c.m_d_kg) &&
                   InInterval(v.point.k_s_N_per_m, c.k_s_N_per_m) &&
                   InInterval(v.point.c_s_N_s_per_m, c.c_s_N_s_per_m) &&
                   InInterval(v.point.k_u_N_per_V, c.k_u_N_per_V);
    } else {
      vr.covered = true;
    }
    if (vr.covered) ++res.covered_count;
    const AugmentedSystem& s = v.scaled;
    const Eigen::MatrixXd A1 = s.B * Ks;
    const std::string tag = "vertex " + std::to_string(iv);

    // (1) stability on the τ grid.
    auto t0 = Clock::now();
    vr.converged = true;
    vr.max_real = -kInf;
    for (double tau : res.tau_grid_s) {
      RightmostRoot r = DelayRightmostRoot(s.A, A1, tau, options.spectral);
      vr.max_real = std::max(vr.max_real, r.real);
      vr.converged = vr.converged && r.converged;
      if (!r.converged) note(tag + ": spectral method not converged at tau = " + Fmt(tau));
      vr.roots.push_back(r);
    }
    vr.stable = vr.max_real < 0.0;
    if (!vr.stable) {
      double tau_worst = res.tau_grid_s[0];
      for (int k = 0; k < nt; ++k)
        if (vr.roots[k].real >= 0.0) {
          tau_worst = res.tau_grid_s[k];
          break;
        }
      note(tag + " unstable: Re(lambda) = " + Fmt(vr.max_real) +
           " 1/s (first at tau = " + Fmt(tau_worst) + " s)");
    }
    res.stability_time_s += Seconds(t0);

    // (2) H∞ with the exact delay.
    t0 = Clock::now();
    vr.hinf_per_tau.assign(nt, kNaN);
    if (vr.stable) {
      DelaySystem hs;
      hs.A0 = s.A;
      hs.A1 = A1;
      hs.E = s.E;
      hs.C0 = s.C;
      hs.C1 = s.D * Ks;
      hs.F = s.F;
      vr.hinf = -1.0;
      for (int k = 0; k < nt; ++k) {
        if (!options.hinf_on_tau_grid && k != nt - 1) continue;
        const HinfPeak hp = DelayHinfNorm(hs, res.tau_grid_s[k], options.sweep);
        vr.hinf_per_tau[k] = hp.norm;
        if (hp.norm > vr.hinf) {
          vr.hinf = hp.norm;
          vr.hinf_omega_rad_per_s = hp.omega_rad_per_s;
          vr.hinf_tau_s = res.tau_grid_s[k];
        }
      }
    } else {
      vr.hinf = kInf;
    }
    res.max_hinf = std::max(res.max_hinf, vr.hinf);
    if (vr.covered && have_gamma) {
      res.max_hinf_covered = std::max(res.max_hinf_covered, vr.hinf);
      if (!(vr.hinf <= options.gamma)) {
        res.hinf_within_gamma = false;
        if (vr.stable)
          note(tag + " (covered): ||T||inf = " + Fmt(vr.hinf) + " > gamma = " + Fmt(options.gamma) +
               " at omega = " + Fmt(vr.hinf_omega_rad_per_s) +
               " rad/s, tau = " + Fmt(vr.hinf_tau_s) + " s");
      }
    }
    res.hinf_time_s += Seconds(t0);

    // (3) worst-case peaks.
    t0 = Clock::now();
    if (vr.stable) {
      DelaySystem ps;
      ps.A0 = s.A;
      ps.A1 = A1;
      ps.E = s.E;
      ps.C0.resize(2, 4);
      ps.C0.row(0) = Ks;
      ps.C0.row(1) = s.C_x;
      vr.u_peak_V = 0.0;
      vr.x_peak_m = 0.0;
      for (double tau : peak_taus) {
        const int k = tau == 0.0 ? 0 : nt - 1;  // τ = 0 and τ̄ are the ends of the grid
        const double alpha = -vr.roots[k].real;
        const EnergyToPeakResult e = DelayEnergyToPeak(ps, tau, spec.w_max, alpha, options.peak);
        PosteriorPeak pk;
        pk.tau_s = tau;
        pk.u_peak_V = e.peak(0);
        pk.x_peak_m = e.peak(1);
        pk.u_peak_simulated_V = e.simulated_peak(0);
        pk.x_peak_simulated_m = e.simulated_peak(1);
        pk.step_s = e.step_s;
        pk.horizon_s = e.horizon_s;
        pk.discrepancy = e.discrepancy;
        pk.converged = e.converged;
        if (!e.converged)
          note(tag + ": energy-to-peak not converged at tau = " + Fmt(tau) + " s (discrepancy " +
               Fmt(e.discrepancy) + ", tail " + Fmt(e.tail_fraction) + ")");
        vr.converged = vr.converged && e.converged;
        vr.u_peak_V = std::max(vr.u_peak_V, pk.u_peak_V);
        vr.x_peak_m = std::max(vr.x_peak_m, pk.x_peak_m);
        vr.peaks.push_back(pk);
      }
    } else {
      vr.u_peak_V = kInf;
      vr.x_peak_m = kInf;
    }
    vr.within_limits = vr.u_peak_V <= res.u_max_V && vr.x_peak_m <= res.x_max_m;
    if (!vr.within_limits && vr.stable)
      note(tag + ": worst-case |u| = " + Fmt(vr.u_peak_V) + " V (u_max " + Fmt(res.u_max_V) +
           "), |x| = " + Fmt(vr.x_peak_m) + " m (x_max " + Fmt(res.x_max_m) + ")");
    res.peak_time_s += Seconds(t0);

    res.all_stable = res.all_stable && vr.stable;
    res.within_limits = res.within_limits && vr.within_limits;
    res.all_converged = res.all_converged && vr.converged;
    res.max_real = std::max(res.max_real, vr.max_real);
    res.max_u_peak_V = std::max(res.max_u_peak_V, vr.u_peak_V);
    res.max_x_peak_m = std::max(res.max_x_peak_m, vr.x_peak_m);
    res.vertices.push_back(std::move(vr));
  }

  const bool failed =
      !res.all_stable || !res.within_limits || (have_gamma && !res.hinf_within_gamma);
  res.status = failed               ? PosteriorStatus::kFailed
               : !res.all_converged ? PosteriorStatus::kNotConverged
                                    : PosteriorStatus::kPassed;
  std::ostringstream msg;
  msg << PosteriorStatusName(res.status) << ": " << nv << " vertices, " << nt << " delays in [0, "
      << Fmt(tau_bar) << "] s; max Re(lambda) = " << Fmt(res.max_real)
      << " 1/s; max ||T||inf = " << Fmt(res.max_hinf);
  if (have_gamma)
    msg << " (covered " << res.covered_count << ": " << Fmt(res.max_hinf_covered) << " vs gamma "
        << Fmt(options.gamma) << ")";
  else
    msg << " (no gamma given)";
  msg << "; worst-case |u| " << Fmt(res.max_u_peak_V) << " V (u_max " << Fmt(res.u_max_V)
      << "), |x| " << Fmt(res.max_x_peak_m) << " m (x_max " << Fmt(res.x_max_m) << ")";
  for (const auto& s : issues) msg << "; " << s;
  res.message = msg.str();
  res.elapsed_s = Seconds(t_start);
  return res;
}

}  // namespace activeseat
