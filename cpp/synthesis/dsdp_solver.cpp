#include "synthesis/dsdp_solver.hpp"

#include <dsdp5.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "synthesis/sdp_verdict.hpp"

namespace activeseat {

namespace {

// DSDP keeps global state (memory table, log files): one solve at a time per process.
std::mutex& DsdpMutex() {
  static std::mutex mutex;
  return mutex;
}

const char* StopReasonName(int reason) {
  switch (reason) {
    case DSDP_CONVERGED:
      return "CONVERGED";
    case DSDP_INFEASIBLE_START:
      return "INFEASIBLE_START";
    case DSDP_SMALL_STEPS:
      return "SMALL_STEPS";
    case DSDP_INDEFINITE_SCHUR_MATRIX:
      return "INDEFINITE_SCHUR_MATRIX";
    case DSDP_MAX_IT:
      return "MAX_IT";
    case DSDP_NUMERICAL_ERROR:
      return "NUMERICAL_ERROR";
    case DSDP_UPPERBOUND:
      return "UPPERBOUND";
    case DSDP_USER_TERMINATION:
      return "USER_TERMINATION";
    case CONTINUE_ITERATING:
      return "CONTINUE_ITERATING";
  }
  return "UNKNOWN_REASON";
}

const char* SolutionTypeName(int type) {
  switch (type) {
    case DSDP_PDUNKNOWN:
      return "PDUNKNOWN";
    case DSDP_PDFEASIBLE:
      return "PDFEASIBLE";
    case DSDP_UNBOUNDED:
      return "UNBOUNDED";
    case DSDP_INFEASIBLE:
      return "INFEASIBLE";
  }
  return "UNKNOWN_TYPE";
}

// One data matrix in DSDP's packed lower-triangular sparse format (index r(r+1)/2 + c).
struct PackedMatrix {
  std::vector<int> index;
  std::vector<double> value;
};

// Sorts by packed index, sums duplicates and drops zeros; scales by `sign`.
PackedMatrix Pack(const std::vector<SdpEntry>& entries, double sign) {
  std::vector<std::pair<int, double>> v;
  v.reserve(entries.size());
  for (const SdpEntry& e : entries) v.emplace_back(e.row * (e.row + 1) / 2 + e.col, sign * e.value);
  std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  PackedMatrix out;
  for (std::size_t k = 0; k < v.size();) {
    double sum = 0.0;
    const int idx = v[k].first;
    for (; k < v.size() && v[k].first == idx; ++k) sum += v[k].second;
    if (sum != 0.0) {
      out.index.push_back(idx);
      out.value.push_back(sum);
    }
  }
  return out;
}

// What came back from DSDP.
struct DsdpRun {
  std::string failed_call;  // empty if every DSDP call returned 0
  int info = 0;
  int reason = CONTINUE_ITERATING;
  int type = DSDP_PDUNKNOWN;
  int iterations = 0;
  double pobj = std::nan("");
  double dobj = std::nan("");
  double r = std::nan("");
  std::vector<double> y;
  std::vector<std::vector<double>> x;  // DSDP's primal X per block (packed), empty if unavailable
};

// DSDP data for one solve: must outlive the DSDP object (DSDP keeps pointers, not copies).
struct DsdpData {
  std::vector<int> block_sizes;                 // active blocks only
  std::vector<std::vector<PackedMatrix>> mats;  // [active block][0 = C, 1 + j = A_j]
  std::vector<double> b;                        // size m_used
};

DsdpRun RunDsdp(const DsdpData& data, const SdpOptions& options) {
  DsdpRun run;
  const int m = static_cast<int>(data.b.size());
  const int nblocks = static_cast<int>(data.block_sizes.size());
  std::lock_guard<std::mutex> lock(DsdpMutex());
  DSDP dsdp = nullptr;
  auto call = [&](int info, const char* what) {
    if (info != 0 && run.failed_call.empty()) {
      run.failed_call = what;
      run.info = info;
    }
    return info == 0;
  };
  struct Destroyer {
    DSDP* d;
    ~Destroyer() {
      if (*d) DSDPDestroy(*d);
    }
  } destroyer{&dsdp};
  if (!call(DSDPCreate(m, &dsdp), "DSDPCreate")) {
    dsdp = nullptr;
    return run;
  }
  SDPCone cone = nullptr;
  if (!call(DSDPCreateSDPCone(dsdp, nblocks, &cone), "DSDPCreateSDPCone")) return run;
  for (int blk = 0; blk < nblocks; ++blk) {
    const int n = data.block_sizes[static_cast<std::size_t>(blk)];
    if (!call(SDPConeSetBlockSize(cone, blk, n), "SDPConeSetBlockSize")) return run;
    const auto& mats = data.mats[static_cast<std::size_t>(blk)];
    for (int vari = 0; vari <= m; ++vari) {
      const PackedMatrix& pm = mats[static_cast<std::size_t>(vari)];
      if (pm.index.empty()) continue;
      if (!call(SDPConeSetASparseVecMat(cone, blk, vari, n, 1.0, 0, pm.index.data(),
                                        pm.value.data(), static_cast<int>(pm.index.size())),
                "SDPConeSetASparseVecMat"))
        return run;
    }
  }
  for (int i = 0; i < m; ++i)
    if (!call(DSDPSetDualObjective(dsdp, i + 1, data.b[static_cast<std::size_t>(i)]),
              "DSDPSetDualObjective"))
      return run;
  if (!call(DSDPSetYBounds(dsdp, -options.y_bound, options.y_bound), "DSDPSetYBounds") ||
      !call(DSDPSetGapTolerance(dsdp, options.gap_tolerance), "DSDPSetGapTolerance") ||
      !call(DSDPSetMaxIts(dsdp, options.max_iterations), "DSDPSetMaxIts") ||
      !call(DSDPSetStandardMonitor(dsdp, 0), "DSDPSetStandardMonitor") ||
      !call(DSDPSetup(dsdp), "DSDPSetup"))
    return run;
  const bool solved = call(DSDPSolve(dsdp), "DSDPSolve");
  DSDPTerminationReason reason = CONTINUE_ITERATING;
  if (DSDPStopReason(dsdp, &reason) == 0) run.reason = reason;
  DSDPGetIts(dsdp, &run.iterations);
  run.y.assign(static_cast<std::size_t>(m), 0.0);
  if (DSDPGetY(dsdp, run.y.data(), m) != 0) run.y.clear();
  DSDPGetPPObjective(dsdp, &run.pobj);
  DSDPGetDDObjective(dsdp, &run.dobj);
  DSDPGetR(dsdp, &run.r);
  // The solution type is only classified by DSDPComputeX; a failure there is not fatal.
  if (solved && DSDPComputeX(dsdp) == 0) {
    DSDPSolutionType type = DSDP_PDUNKNOWN;
    if (DSDPGetSolutionType(dsdp, &type) == 0) run.type = type;
    for (int blk = 0; blk < nblocks; ++blk) {
      const int n = data.block_sizes[static_cast<std::size_t>(blk)];
      double* xx = nullptr;
      int nn = 0;
      if (SDPConeGetXArray(cone, blk, &xx, &nn) != 0 || xx == nullptr || nn != n * (n + 1) / 2) {
        run.x.clear();
        break;
      }
      run.x.emplace_back(xx, xx + nn);  // copied: the array belongs to DSDP
    }
  }
  return run;
}

// Unpacks DSDP's packed lower-triangular X (index r(r+1)/2 + c) into a dense symmetric matrix.
Eigen::MatrixXd Unpack(const std::vector<double>& packed, int n) {
  Eigen::MatrixXd x(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c <= r; ++c)
      x(r, c) = x(c, r) = packed[static_cast<std::size_t>(r * (r + 1) / 2 + c)];
  return x;
}

// ⟨M, X⟩ for M in packed sparse form.
double Inner(const PackedMatrix& m, const Eigen::MatrixXd& x) {
  double sum = 0.0;
  for (std::size_t k = 0; k < m.index.size(); ++k) {
    const int idx = m.index[k];
    int r = static_cast<int>((std::sqrt(8.0 * idx + 1.0) - 1.0) / 2.0);
    while (r * (r + 1) / 2 > idx) --r;
    while ((r + 1) * (r + 2) / 2 <= idx) ++r;
    const int c = idx - r * (r + 1) / 2;
    sum += (r == c ? 1.0 : 2.0) * m.value[k] * x(r, c);
  }
  return sum;
}

// Farkas check of DSDP's primal X as an infeasibility certificate for C − Σ A_i y_i ⪰ 0: with
// X projected onto the PSD cone and scaled to Σ⟨C, X⟩ = −1, ε_i = Σ⟨A_i, X⟩, every y with
// ⟨C − Σ A_i y_i, X⟩ ≥ 0 has max|y_i| ≥ 1/Σ|ε_i|. Returns that radius (0 if X proves nothing).
double InfeasibilityRadius(const DsdpData& data, const std::vector<std::vector<double>>& x) {
  if (x.size() != data.block_sizes.size() || x.empty()) return 0.0;
  const std::size_t m = data.b.size();
  double cx = 0.0;
  std::vector<double> ax(m, 0.0);
  for (std::size_t blk = 0; blk < x.size(); ++blk) {
    const int n = data.block_sizes[blk];
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Unpack(x[blk], n));
    if (es.info() != Eigen::Success) return 0.0;
    const Eigen::MatrixXd xp = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() *
                               es.eigenvectors().transpose();
    const auto& mats = data.mats[blk];
    cx += Inner(mats[0], xp);
    for (std::size_t i = 0; i < m; ++i) ax[i] += Inner(mats[i + 1], xp);
  }
  if (!(cx < 0.0) || !std::isfinite(cx)) return 0.0;
  double sum = 0.0;
  for (double v : ax) sum += std::abs(v / -cx);
  if (!std::isfinite(sum)) return 0.0;
  return sum > 0.0 ? 1.0 / sum : std::numeric_limits<double>::infinity();
}

}  // namespace

SdpSolution DsdpSolver::Solve(const SdpProblem& problem, const SdpOptions& options) const {
  const auto t0 = std::chrono::steady_clock::now();
  problem.Validate();
  Validate(options);
  SdpSolution s;
  s.solver = name();
  const int m = problem.num_variables();
  const Eigen::VectorXd& c = problem.objective();

  // Pack the blocks that involve variables; note which variables DSDP sees.
  DsdpData data;
  std::vector<char> used(static_cast<std::size_t>(m), 0);
  std::vector<std::vector<PackedMatrix>> packed_blocks;
  for (int b = 0; b < problem.num_blocks(); ++b) {
    std::vector<PackedMatrix> mats(static_cast<std::size_t>(m) + 1);
    bool any = false;
    for (int i = 0; i < m; ++i) {
      mats[static_cast<std::size_t>(i) + 1] = Pack(problem.coefficient_entries(b, i), -1.0);
      if (!mats[static_cast<std::size_t>(i) + 1].index.empty()) {
        used[static_cast<std::size_t>(i)] = 1;
        any = true;
      }
    }
    if (!any) continue;  // constant block: checked by eigenvalues only
    mats[0] = Pack(problem.constant_entries(b), 1.0);
    data.block_sizes.push_back(problem.block_size(b));
    packed_blocks.push_back(std::move(mats));
  }
  // Re-index to the used variables (DSDP's Schur matrix would be singular for the others).
  std::vector<int> reduced(static_cast<std::size_t>(m), -1);
  double c_max = 0.0;
  for (int i = 0; i < m; ++i) {
    if (!used[static_cast<std::size_t>(i)]) continue;
    reduced[static_cast<std::size_t>(i)] = static_cast<int>(data.b.size());
    data.b.push_back(-c(i));
    c_max = std::max(c_max, std::abs(c(i)));
  }
  const int m_used = static_cast<int>(data.b.size());
  // Exact equilibration by powers of two, which changes neither the feasible set nor the
  // minimiser. b is divided by its largest entry (DSDP prints errors for |b| ~ 1e30 and treats a
  // tiny b as zero). Each block is divided by the largest entry of its A_i (DSDP fails on blocks
  // of magnitude 1e-10 and loops forever on entries ~ 1e160), or by that of C if C would still
  // exceed kHugeEntry; otherwise the size of C is left to DSDP's own scaling, which also scales y.
  constexpr double kHugeEntry = 1e30;
  const double b_scale = PowerOfTwoBelow(c_max);
  for (double& bi : data.b) bi /= b_scale;
  for (auto& mats : packed_blocks) {
    std::vector<PackedMatrix> r(static_cast<std::size_t>(m_used) + 1);
    r[0] = std::move(mats[0]);
    for (int i = 0; i < m; ++i)
      if (reduced[static_cast<std::size_t>(i)] >= 0)
        r[static_cast<std::size_t>(reduced[static_cast<std::size_t>(i)]) + 1] =
            std::move(mats[static_cast<std::size_t>(i) + 1]);
    double c0_max = 0.0, a_max = 0.0;
    for (double v : r[0].value) c0_max = std::max(c0_max, std::abs(v));
    for (std::size_t k = 1; k < r.size(); ++k)
      for (double v : r[k].value) a_max = std::max(a_max, std::abs(v));
    double block_scale = PowerOfTwoBelow(a_max);
    if (c0_max / block_scale > kHugeEntry) block_scale = PowerOfTwoBelow(c0_max);
    for (PackedMatrix& pm : r)
      for (double& v : pm.value) v /= block_scale;
    data.mats.push_back(std::move(r));
  }

  DsdpRun run;
  if (m_used > 0) run = RunDsdp(data, options);

  // Assemble y: unused variables sit at 0, or at the bound in their descent direction.
  s.y = Eigen::VectorXd::Zero(m);
  for (int i = 0; i < m; ++i) {
    const int r = reduced[static_cast<std::size_t>(i)];
    if (r >= 0) {
      if (static_cast<int>(run.y.size()) == m_used) s.y(i) = run.y[static_cast<std::size_t>(r)];
    } else if (c(i) != 0.0) {
      s.y(i) = c(i) > 0.0 ? -options.y_bound : options.y_bound;
    }
  }
  s.iterations = run.iterations;
  const bool have_y = m_used == 0 || static_cast<int>(run.y.size()) == m_used;
  if (have_y && std::isfinite(run.pobj) && std::isfinite(run.dobj))
    s.relative_gap =
        std::abs(run.pobj - run.dobj) / (1.0 + std::abs(run.pobj) + std::abs(run.dobj));
  if (m_used == 0) s.relative_gap = 0.0;

  if (!run.failed_call.empty())
    return WithSdpStatus(std::move(s), SdpStatus::kNumericalTrouble,
                         "DSDP: " + run.failed_call + " returned error " + std::to_string(run.info),
                         t0);
  if (!have_y || !s.y.allFinite())
    return WithSdpStatus(std::move(s), SdpStatus::kNumericalTrouble, "DSDP returned no finite y",
                         t0);
  SdpRunOutcome outcome;
  outcome.backend = "DSDP";
  outcome.ran = m_used > 0;
  outcome.converged = run.reason == DSDP_CONVERGED;
  outcome.iteration_limit = run.reason == DSDP_MAX_IT;
  outcome.says_unbounded = run.type == DSDP_UNBOUNDED;
  outcome.certificate_name = "DSDP's primal X";
  outcome.detail = m_used > 0 ? std::string("DSDP stop reason ") + StopReasonName(run.reason) +
                                    ", solution type " + SolutionTypeName(run.type) + ", " +
                                    std::to_string(run.iterations) + " iterations, relative gap " +
                                    SdpSci(s.relative_gap) + ", r " + SdpSci(run.r) + "; "
                              : "no block involves a variable, DSDP not called; ";
  return FinishSdpSolution(
      problem, options, outcome, [&] { return InfeasibilityRadius(data, run.x); }, t0,
      std::move(s));
}

}  // namespace activeseat
