#include "synthesis/ipm_kernel.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

namespace activeseat {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double Dot(const MatrixXd& a, const MatrixXd& b) { return a.cwiseProduct(b).sum(); }

// 𝒜_b(y) = Σ_k y_{vars[k]} F_{vars[k]} as a dense n × n matrix.
MatrixXd Apply(const IpmBlock& b, const VectorXd& y) {
  VectorXd local(static_cast<Eigen::Index>(b.vars.size()));
  for (std::size_t k = 0; k < b.vars.size(); ++k)
    local(static_cast<Eigen::Index>(k)) = y(b.vars[k]);
  const VectorXd v = b.a * local;
  return Eigen::Map<const MatrixXd>(v.data(), b.n, b.n);
}

// out_{vars[k]} += ⟨F_{vars[k]}, x⟩.
void AddAdjoint(const IpmBlock& b, const MatrixXd& x, VectorXd& out) {
  const Eigen::Map<const VectorXd> v(x.data(), static_cast<Eigen::Index>(b.n) * b.n);
  const VectorXd r = b.a.transpose() * v;
  for (std::size_t k = 0; k < b.vars.size(); ++k) out(b.vars[k]) += r(static_cast<Eigen::Index>(k));
}

MatrixXd Sym(const MatrixXd& a) { return 0.5 * (a + a.transpose()); }

// The iterate of one block and its Nesterov–Todd scaling.
struct BlockState {
  MatrixXd s, z;    // primal slack S = F(y) (homogenised) and dual Z
  MatrixXd ls, lz;  // lower Cholesky factors of S and Z
  VectorXd lambda;  // NT-scaled point: R⁻¹ S R⁻ᵀ = Rᵀ Z R = diag(lambda)
  MatrixXd r;       // R = Ls V Λ^{-1/2}, so that W = R Rᵀ satisfies W Z W = S
  MatrixXd gf;      // R⁻ᵀ = Ls⁻ᵀ V Λ^{1/2}
  MatrixXd g;       // W⁻¹ = Gf Gfᵀ, the Schur complement's scaling
  MatrixXd gf0g;    // W⁻¹ F0 W⁻¹
  MatrixXd rs;      // residual S − 𝒜(y) − F0 τ
};

bool Cholesky(const MatrixXd& a, MatrixXd& l) {
  Eigen::LLT<MatrixXd> llt(a);
  if (llt.info() != Eigen::Success) return false;
  l = llt.matrixL();
  return l.allFinite();
}

// NT scaling from the SVD Lzᵀ Ls = U Λ Vᵀ (Todd, Toh, Tütüncü 1998): Λ comes out directly,
// without squaring the condition number of Lsᵀ Z Ls, which matters near the optimum where S and
// Z are both nearly singular while Λ² ≈ μ I stays well conditioned.
bool NtScaling(BlockState& st) {
  if (!Cholesky(st.s, st.ls) || !Cholesky(st.z, st.lz)) return false;
  const MatrixXd mx = st.lz.transpose() * st.ls;
  Eigen::JacobiSVD<MatrixXd> svd(mx, Eigen::ComputeFullV);
  st.lambda = svd.singularValues();
  if (!(st.lambda.minCoeff() > 0.0) || !st.lambda.allFinite()) return false;
  const VectorXd root = st.lambda.cwiseSqrt();
  st.r = st.ls * svd.matrixV() * root.cwiseInverse().asDiagonal();
  st.gf = st.ls.transpose().triangularView<Eigen::Upper>().solve(svd.matrixV() * root.asDiagonal());
  st.g = st.gf * st.gf.transpose();
  return st.g.allFinite() && st.r.allFinite();
}

// Largest α with L⁻¹ (X + α dX) L⁻ᵀ ⪰ 0 for X = L Lᵀ (∞ if any α is fine).
double MaxStep(const MatrixXd& l, const MatrixXd& dx) {
  MatrixXd t = l.triangularView<Eigen::Lower>().solve(dx);
  t = l.triangularView<Eigen::Lower>().solve(MatrixXd(t.transpose()));
  double lmin;
  if (t.rows() == 1) {
    lmin = t(0, 0);
  } else {
    Eigen::SelfAdjointEigenSolver<MatrixXd> es(Sym(t), Eigen::EigenvaluesOnly);
    if (es.info() != Eigen::Success) return 0.0;
    lmin = es.eigenvalues()(0);
  }
  if (!std::isfinite(lmin)) return 0.0;
  return lmin < 0.0 ? -1.0 / lmin : std::numeric_limits<double>::infinity();
}

// A search direction of the homogeneous embedding.
struct Direction {
  VectorXd dy;
  std::vector<MatrixXd> ds, dz;
  double dtau = 0.0, dkappa = 0.0;
};

}  // namespace

const char* IpmStopName(IpmStop stop) {
  switch (stop) {
    case IpmStop::kNotRun:
      return "not_run";
    case IpmStop::kConverged:
      return "converged";
    case IpmStop::kPrimalInfeasible:
      return "primal_infeasible";
    case IpmStop::kDualInfeasible:
      return "dual_infeasible";
    case IpmStop::kIterationLimit:
      return "iteration_limit";
    case IpmStop::kStalled:
      return "stalled";
    case IpmStop::kNumerical:
      return "numerical_failure";
  }
  return "unknown";
}

void FactorBlock(IpmBlock& block, const std::vector<std::vector<SdpEntry>>& coefficients) {
  const int n = block.n;
  std::vector<Eigen::Triplet<double>> triplets;
  std::vector<MatrixXd> parts;
  block.pivots.clear();
  block.offsets.assign(1, 0);
  int total = 0;
  std::vector<int> degree(static_cast<std::size_t>(n));
  std::vector<int> slot(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < coefficients.size(); ++k) {
    const std::vector<SdpEntry>& f = coefficients[k];
    const int col = static_cast<int>(k);
    for (const SdpEntry& e : f) {
      triplets.emplace_back(e.col * n + e.row, col, e.value);
      if (e.row != e.col) triplets.emplace_back(e.row * n + e.col, col, e.value);
    }
    // Greedy vertex cover of the pattern: repeatedly take the index on most uncovered entries.
    std::vector<char> covered(f.size(), 0);
    std::vector<int> cover;
    for (;;) {
      std::fill(degree.begin(), degree.end(), 0);
      for (std::size_t q = 0; q < f.size(); ++q) {
        if (covered[q] || f[q].value == 0.0) continue;
        ++degree[static_cast<std::size_t>(f[q].row)];
        if (f[q].row != f[q].col) ++degree[static_cast<std::size_t>(f[q].col)];
      }
      const auto best = std::max_element(degree.begin(), degree.end());
      if (best == degree.end() || *best == 0) break;
      const int v = static_cast<int>(best - degree.begin());
      cover.push_back(v);
      for (std::size_t q = 0; q < f.size(); ++q)
        if (f[q].row == v || f[q].col == v) covered[q] = 1;
    }
    std::sort(cover.begin(), cover.end());
    std::fill(slot.begin(), slot.end(), -1);
    for (std::size_t j = 0; j < cover.size(); ++j)
      slot[static_cast<std::size_t>(cover[j])] = static_cast<int>(j);
    // F = E_C Gᵀ + G E_Cᵀ with G = F(:, C) − ½ E_C F(C, C), accumulated entry by entry.
    MatrixXd g = MatrixXd::Zero(n, static_cast<Eigen::Index>(cover.size()));
    for (const SdpEntry& e : f) {
      const int sr = slot[static_cast<std::size_t>(e.row)];
      const int sc = slot[static_cast<std::size_t>(e.col)];
      if (sc >= 0) g(e.row, sc) += e.value;
      if (e.row != e.col && sr >= 0) g(e.col, sr) += e.value;
      if (sr >= 0 && sc >= 0) {
        g(e.row, sc) -= 0.5 * e.value;
        if (e.row != e.col) g(e.col, sr) -= 0.5 * e.value;
      }
    }
    for (int v : cover) block.pivots.push_back(v);
    total += static_cast<int>(cover.size());
    block.offsets.push_back(total);
    parts.push_back(std::move(g));
  }
  block.factors.resize(n, total);
  for (std::size_t k = 0; k < parts.size(); ++k)
    block.factors.middleCols(block.offsets[k], parts[k].cols()) = parts[k];
  block.a.resize(n * n, static_cast<int>(coefficients.size()));
  block.a.setFromTriplets(triplets.begin(), triplets.end());
  block.a.makeCompressed();
}

IpmResult RunIpm(const IpmProblem& problem, const IpmSettings& settings) {
  const auto t_start = Clock::now();
  IpmResult out;
  const VectorXd& c = problem.c;
  const Eigen::Index m = c.size();
  const std::size_t nb = problem.blocks.size();
  std::vector<BlockState> st(nb);
  double degree = 1.0, norm_f0 = 0.0;
  for (std::size_t b = 0; b < nb; ++b) {
    const int n = problem.blocks[b].n;
    st[b].s = MatrixXd::Identity(n, n);
    st[b].z = MatrixXd::Identity(n, n);
    degree += n;
    norm_f0 += problem.blocks[b].f0.squaredNorm();
  }
  norm_f0 = std::sqrt(norm_f0);
  const double norm_c = c.norm();
  VectorXd y = VectorXd::Zero(m);
  double tau = 1.0, kappa = 1.0;
  IpmProfile& prof = out.profile;

  // The iterate with the smallest max(gap, residuals) so far: an early stop (stall, failed
  // factorisation, iteration limit) returns it rather than a last iterate that lost accuracy.
  struct Best {
    double score = std::numeric_limits<double>::infinity();
    int iteration = 0;
    VectorXd y;
    std::vector<MatrixXd> z;
    double tau = 1.0, kappa = 1.0, pobj = 0.0, dobj = 0.0, gap = 0.0, pres = 0.0, dres = 0.0;
  } best;
  auto score = [&] { return std::max({out.relative_gap, out.primal_residual, out.dual_residual}); };

  auto finish = [&](IpmStop stop, bool divide, std::string detail = "") {
    out.stop = stop;
    out.detail = std::move(detail);
    const double d = divide ? tau : 1.0;
    out.y = y / d;
    out.z.clear();
    for (const BlockState& s : st) out.z.push_back(s.z / d);
    out.tau = tau;
    out.kappa = kappa;
    if (divide && stop != IpmStop::kConverged && best.y.size() == m && !(score() <= best.score)) {
      out.y = best.y / best.tau;
      for (std::size_t b = 0; b < nb; ++b) out.z[b] = best.z[b] / best.tau;
      out.tau = best.tau;
      out.kappa = best.kappa;
      out.primal_objective = best.pobj;
      out.dual_objective = best.dobj;
      out.relative_gap = best.gap;
      out.primal_residual = best.pres;
      out.dual_residual = best.dres;
      out.detail += (out.detail.empty() ? "" : "; ") + std::string("best iterate ") +
                    std::to_string(best.iteration) + " returned";
    }
    prof.total_s = Since(t_start);
    return out;
  };

  VectorXd ry(m), g0(m), p(m);
  for (int iter = 0;; ++iter) {
    // Residuals of the embedding at the current iterate.
    auto t0 = Clock::now();
    ry = -tau * c;
    double f0z = 0.0, rs_norm2 = 0.0, mu_sum = tau * kappa;
    for (std::size_t b = 0; b < nb; ++b) {
      const IpmBlock& blk = problem.blocks[b];
      AddAdjoint(blk, st[b].z, ry);
      st[b].rs = st[b].s - Apply(blk, y) - tau * blk.f0;
      rs_norm2 += st[b].rs.squaredNorm();
      f0z += Dot(blk.f0, st[b].z);
      mu_sum += Dot(st[b].s, st[b].z);
    }
    const double cy = c.dot(y);
    const double rk = kappa + cy + f0z;
    const double mu = mu_sum / degree;
    out.iterations = iter;
    out.primal_objective = cy / tau;
    out.dual_objective = -f0z / tau;
    out.relative_gap = std::abs(out.primal_objective - out.dual_objective) /
                       (1.0 + std::abs(out.primal_objective) + std::abs(out.dual_objective));
    out.primal_residual = std::sqrt(rs_norm2) / tau / (1.0 + norm_f0);
    out.dual_residual = ry.norm() / tau / (1.0 + norm_c);
    if (score() < best.score) {
      best.score = score();
      best.iteration = iter;
      best.y = y;
      best.z.resize(nb);
      for (std::size_t b = 0; b < nb; ++b) best.z[b] = st[b].z;
      best.tau = tau;
      best.kappa = kappa;
      best.pobj = out.primal_objective;
      best.dobj = out.dual_objective;
      best.gap = out.relative_gap;
      best.pres = out.primal_residual;
      best.dres = out.dual_residual;
    }
    prof.solve_s += Since(t0);
    if (out.primal_residual <= settings.residual_tolerance &&
        out.dual_residual <= settings.residual_tolerance &&
        out.relative_gap <= settings.gap_tolerance)
      return finish(IpmStop::kConverged, true);
    // Farkas certificate: ⟨F0, Z⟩ < 0 with 𝒜ᵀZ = ry + τc small.
    if (f0z < 0.0 && (ry + tau * c).lpNorm<1>() * 2.0 * settings.y_bound <= -f0z)
      return finish(IpmStop::kPrimalInfeasible, false);
    // Ray: cᵀy < 0 with 𝒜(y) = S − rs − τ F0 ⪰ 0 up to a small residual.
    if (cy < 0.0) {
      double ray2 = 0.0;
      for (std::size_t b = 0; b < nb; ++b)
        ray2 += (st[b].rs + tau * problem.blocks[b].f0).squaredNorm();
      if (std::sqrt(ray2) <= settings.residual_tolerance * -cy && tau < 1e-6 * kappa)
        return finish(IpmStop::kDualInfeasible, false);
    }
    if (iter >= settings.max_iterations) return finish(IpmStop::kIterationLimit, true);

    // NT scaling of every block.
    t0 = Clock::now();
    for (std::size_t b = 0; b < nb; ++b)
      if (!NtScaling(st[b]))
        return finish(IpmStop::kNumerical, true,
                      "block " + std::to_string(b) + " lost positive definiteness");
    prof.scaling_s += Since(t0);

    // Schur matrix M_ij = ⟨F_i, W⁻¹ F_j W⁻¹⟩, block by block: W⁻¹ F_j W⁻¹ = K Hᵀ + H Kᵀ from the
    // low-rank splitting (H = W⁻¹ G_j, K = W⁻¹(:, C_j)), then M = Aᵀ T with the sparse vec(F).
    t0 = Clock::now();
    MatrixXd schur = MatrixXd::Zero(m, m);
    for (std::size_t b = 0; b < nb; ++b) {
      const IpmBlock& blk = problem.blocks[b];
      const MatrixXd& g = st[b].g;
      const int n = blk.n;
      const Eigen::Index nv = static_cast<Eigen::Index>(blk.vars.size());
      const MatrixXd h = g * blk.factors;
      MatrixXd k(n, h.cols());
      for (Eigen::Index j = 0; j < h.cols(); ++j)
        k.col(j) = g.col(blk.pivots[static_cast<std::size_t>(j)]);
      MatrixXd t(static_cast<Eigen::Index>(n) * n, nv);
      for (Eigen::Index v = 0; v < nv; ++v) {
        const int o = blk.offsets[static_cast<std::size_t>(v)];
        const int r = blk.offsets[static_cast<std::size_t>(v) + 1] - o;
        Eigen::Map<MatrixXd> tv(t.col(v).data(), n, n);
        tv.noalias() = k.middleCols(o, r) * h.middleCols(o, r).transpose();
        tv += tv.transpose().eval();
      }
      const MatrixXd local = blk.a.transpose() * t;
      for (Eigen::Index i = 0; i < nv; ++i)
        for (Eigen::Index j = 0; j < nv; ++j)
          schur(blk.vars[static_cast<std::size_t>(i)], blk.vars[static_cast<std::size_t>(j)]) +=
              local(i, j);
    }
    schur = Sym(schur);
    prof.schur_s += Since(t0);
    t0 = Clock::now();
    Eigen::LLT<MatrixXd> llt(schur);
    if (llt.info() != Eigen::Success) {
      // A tiny diagonal shift keeps a numerically semidefinite Schur matrix usable.
      const double shift = 1e-14 * std::max(1.0, schur.diagonal().maxCoeff());
      llt.compute(schur + shift * MatrixXd::Identity(m, m));
      if (llt.info() != Eigen::Success)
        return finish(IpmStop::kNumerical, true, "the Schur matrix is not positive definite");
    }
    prof.factor_s += Since(t0);

    t0 = Clock::now();
    g0.setZero();
    double b0 = 0.0;
    for (std::size_t b = 0; b < nb; ++b) {
      st[b].gf0g = st[b].g * problem.blocks[b].f0 * st[b].g;
      AddAdjoint(problem.blocks[b], st[b].gf0g, g0);
      b0 += Dot(problem.blocks[b].f0, st[b].gf0g);
    }
    p = llt.solve(g0 + c);
    const double den = -kappa / tau - b0 - c.dot(p) + g0.dot(p);

    // Newton direction for complementarity term D_s (dS = D_s − W dZ W), residual weight η and
    // τκ right-hand side dk_rhs (τ dκ + κ dτ = dk_rhs).
    auto direction = [&](double eta, const std::vector<MatrixXd>& d_s, double dk_rhs) {
      Direction d;
      VectorXd rhs = eta * ry;
      double a0 = 0.0;
      for (std::size_t b = 0; b < nb; ++b) {
        const MatrixXd x = d_s[b] + eta * st[b].rs;
        AddAdjoint(problem.blocks[b], st[b].g * x * st[b].g, rhs);
        a0 += Dot(st[b].gf0g, x);
      }
      const VectorXd q = llt.solve(rhs);
      d.dtau = (-eta * rk - dk_rhs / tau - c.dot(q) - a0 + g0.dot(q)) / den;
      d.dy = q - d.dtau * p;
      d.ds.resize(nb);
      d.dz.resize(nb);
      for (std::size_t b = 0; b < nb; ++b) {
        const IpmBlock& blk = problem.blocks[b];
        d.ds[b] = Apply(blk, d.dy) + d.dtau * blk.f0 - eta * st[b].rs;
        d.dz[b] = Sym(st[b].g * (d_s[b] - d.ds[b]) * st[b].g);
      }
      d.dkappa = (dk_rhs - kappa * d.dtau) / tau;
      return d;
    };
    auto max_step = [&](const Direction& d) {
      double alpha = std::numeric_limits<double>::infinity();
      if (d.dtau < 0.0) alpha = std::min(alpha, -tau / d.dtau);
      if (d.dkappa < 0.0) alpha = std::min(alpha, -kappa / d.dkappa);
      for (std::size_t b = 0; b < nb; ++b) {
        alpha = std::min(alpha, MaxStep(st[b].ls, d.ds[b]));
        alpha = std::min(alpha, MaxStep(st[b].lz, d.dz[b]));
      }
      return alpha;
    };

    // Predictor (affine scaling): D_s = −S.
    std::vector<MatrixXd> d_s(nb);
    for (std::size_t b = 0; b < nb; ++b) d_s[b] = -st[b].s;
    const Direction aff = direction(1.0, d_s, -tau * kappa);
    if (!aff.dy.allFinite() || !std::isfinite(aff.dtau))
      return finish(IpmStop::kNumerical, true, "non-finite predictor direction");
    prof.solve_s += Since(t0);
    t0 = Clock::now();
    const double alpha_aff = std::min(1.0, max_step(aff));
    const double sigma = std::pow(1.0 - alpha_aff, 3);

    // Corrector: Λ ∘ U = σμI − Λ² − (R⁻¹dS_a R⁻ᵀ) ∘ (Rᵀ dZ_a R), D_s = R U Rᵀ.
    for (std::size_t b = 0; b < nb; ++b) {
      const BlockState& s = st[b];
      const MatrixXd ds_t = s.gf.transpose() * aff.ds[b] * s.gf;
      const MatrixXd dz_t = s.r.transpose() * aff.dz[b] * s.r;
      MatrixXd u = -Sym(ds_t * dz_t);
      const Eigen::Index n = u.rows();
      for (Eigen::Index i = 0; i < n; ++i) u(i, i) += sigma * mu - s.lambda(i) * s.lambda(i);
      for (Eigen::Index j = 0; j < n; ++j)
        for (Eigen::Index i = 0; i < n; ++i) u(i, j) *= 2.0 / (s.lambda(i) + s.lambda(j));
      d_s[b] = Sym(s.r * u * s.r.transpose());
    }
    prof.step_s += Since(t0);
    t0 = Clock::now();
    const Direction dir =
        direction(1.0 - sigma, d_s, -tau * kappa + sigma * mu - aff.dtau * aff.dkappa);
    if (!dir.dy.allFinite() || !std::isfinite(dir.dtau))
      return finish(IpmStop::kNumerical, true, "non-finite corrector direction");
    prof.solve_s += Since(t0);
    t0 = Clock::now();
    const double alpha = std::min(1.0, 0.99 * max_step(dir));
    prof.step_s += Since(t0);
    if (!(alpha > 1e-10))
      return finish(IpmStop::kStalled, true, "step length " + std::to_string(alpha));
    y += alpha * dir.dy;
    for (std::size_t b = 0; b < nb; ++b) {
      st[b].s = Sym(st[b].s + alpha * dir.ds[b]);
      st[b].z = Sym(st[b].z + alpha * dir.dz[b]);
    }
    tau += alpha * dir.dtau;
    kappa += alpha * dir.dkappa;
    if (!y.allFinite() || !(tau > 0.0) || !(kappa > 0.0))
      return finish(IpmStop::kNumerical, true, "non-finite iterate");
  }
}

}  // namespace activeseat
