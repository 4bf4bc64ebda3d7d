#include "synthesis/augmented_system.hpp"

#include <algorithm>

#include "common/config_error.hpp"

namespace activeseat {
namespace {

void ValidatePoint(const ParameterPoint& p) {
  RequireNonNegative("point.rho", p.rho);
  RequirePositive("point.m_kg", p.m_kg);
  RequirePositive("point.k_s_N_per_m", p.k_s_N_per_m);
  RequireNonNegative("point.c_s_N_s_per_m", p.c_s_N_s_per_m);
  RequirePositive("point.k_u_N_per_V", p.k_u_N_per_V);
}

// The values an interval contributes to the vertex set: one if degenerate, else min and max.
std::vector<double> VertexValues(const Interval& iv) {
  if (iv.IsDegenerate()) return {iv.min};
  return {iv.min, iv.max};
}

bool SamePoint(const ParameterPoint& a, const ParameterPoint& b) {
  return a.rho == b.rho && a.m_kg == b.m_kg && a.k_s_N_per_m == b.k_s_N_per_m &&
         a.c_s_N_s_per_m == b.c_s_N_s_per_m && a.k_u_N_per_V == b.k_u_N_per_V;
}

// C, D, F and C_x: independent of θ.
void FillOutputs(const DesignSpec& spec, Eigen::MatrixXd& C, Eigen::VectorXd& D, Eigen::MatrixXd& F,
                 Eigen::RowVector4d& C_x) {
  const int nz = OutputCount(spec);
  C = Eigen::MatrixXd::Zero(nz, kAugmentedStateDim);
  C(0, 2) = 1.0;  // z1 = x3 = G1·a
  C(1, 3) = 1.0;  // z2 = x4 = G2·x
  D = Eigen::VectorXd::Zero(nz);
  if (spec.r_u.has_value()) D(2) = *spec.r_u;  // z3 = r_u·u(t − τ)
  F = Eigen::MatrixXd::Zero(nz, kDisturbanceDim);
  C_x << 1.0, 0.0, 0.0, 0.0;
}

}  // namespace

Interval RhoBounds(const DesignSpec& spec) {
  Validate(spec);
  if (spec.rho_interval == RhoInterval::kWithinStroke) return {Rho(spec.x_max_m, spec), 1.0};
  return {spec.a_rho, 1.0};
}

AffineSplit MakeAffineSplit(const DesignSpec& spec, const ParameterPoint& point) {
  Validate(spec);
  ParameterPoint p = point;
  p.rho = 0.0;  // ignored
  ValidatePoint(p);
  const double m = p.m_kg, k = p.k_s_N_per_m, c = p.c_s_N_s_per_m, ku = p.k_u_N_per_V;
  const double wc = spec.omega_c_rad_per_s;
  const double c1 = spec.k1 * wc;
  const double pole = spec.k2 * wc;
  const bool variant_a = spec.filter_variant == FilterVariant::kA;

  AffineSplit s;
  s.A0 << 0.0, 1.0, 0.0, 0.0,                  //
      -k / m, -c / m, 0.0, 0.0,                //
      0.0, 0.0, variant_a ? 0.0 : -pole, 0.0,  //
      spec.k3 * wc, 0.0, 0.0, -spec.k4 * wc;
  s.A1.setZero();
  s.A1.row(2) << -c1 * k / m, -c1 * c / m, variant_a ? -pole : 0.0, 0.0;
  s.B0 << 0.0, ku / m, 0.0, 0.0;
  s.B1 << 0.0, 0.0, c1 * ku / m, 0.0;
  s.E0.setZero();
  s.E0.row(1) << -1.0, 1.0 / m;
  s.E1.setZero();
  s.E1.row(2) << 0.0, c1 / m;
  FillOutputs(spec, s.C, s.D, s.F, s.C_x);
  return s;
}

AugmentedSystem MakeAugmentedSystem(const DesignSpec& spec, const ParameterPoint& point) {
  ValidatePoint(point);
  const AffineSplit s = MakeAffineSplit(spec, point);
  const double rho = point.rho;
  AugmentedSystem sys;
  sys.A = s.A0 + rho * s.A1;
  sys.B = s.B0 + rho * s.B1;
  sys.E = s.E0 + rho * s.E1;
  sys.C = s.C;
  sys.D = s.D;
  sys.F = s.F;
  sys.C_x = s.C_x;
  return sys;
}

Eigen::Matrix4d StateScaling(const DesignSpec& spec) {
  return Eigen::Vector4d(spec.state_scaling.data()).asDiagonal();
}

Eigen::Matrix2d DisturbanceScaling(const DesignSpec& spec) {
  return Eigen::Vector2d(spec.disturbance_scaling.data()).asDiagonal();
}

AugmentedSystem ScaleSystem(const AugmentedSystem& sys, const DesignSpec& spec) {
  Validate(spec);
  const Eigen::Vector4d s(spec.state_scaling.data());
  const Eigen::Vector4d s_inv = s.cwiseInverse();
  const Eigen::Vector2d w(spec.disturbance_scaling.data());
  AugmentedSystem out;
  out.A = s_inv.asDiagonal() * sys.A * s.asDiagonal();
  out.B = s_inv.asDiagonal() * sys.B;
  out.E = s_inv.asDiagonal() * sys.E * w.asDiagonal();
  out.C = sys.C * s.asDiagonal();
  out.D = sys.D;
  out.F = sys.F * w.asDiagonal();
  out.C_x = sys.C_x * s.asDiagonal();
  return out;
}

Eigen::RowVector4d UnscaleGain(const Eigen::RowVector4d& K_scaled, const DesignSpec& spec) {
  return K_scaled.cwiseQuotient(Eigen::RowVector4d(spec.state_scaling.data()));
}

Eigen::RowVector4d ScaleGain(const Eigen::RowVector4d& K, const DesignSpec& spec) {
  return K.cwiseProduct(Eigen::RowVector4d(spec.state_scaling.data()));
}

std::vector<Vertex> EnumerateVertices(const DesignSpec& spec) {
  const Interval rho = RhoBounds(spec);  // validates spec
  std::vector<Vertex> out;
  for (double r : VertexValues(rho)) {
    for (double m_d : VertexValues(spec.m_d_kg)) {
      for (double k : VertexValues(spec.k_s_N_per_m)) {
        for (double c : VertexValues(spec.c_s_N_s_per_m)) {
          for (double ku : VertexValues(spec.k_u_N_per_V)) {
            Vertex v;
            v.point = {r, m_d + spec.m_s_kg, k, c, ku};
            v.m_d_kg = m_d;
            const bool duplicate = std::any_of(out.begin(), out.end(), [&](const Vertex& o) {
              return SamePoint(o.point, v.point);
            });
            if (duplicate) continue;
            v.system = MakeAugmentedSystem(spec, v.point);
            v.scaled = ScaleSystem(v.system, spec);
            out.push_back(std::move(v));
          }
        }
      }
    }
  }
  return out;
}

}  // namespace activeseat
