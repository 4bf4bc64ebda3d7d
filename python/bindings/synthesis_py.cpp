// Bindings for cpp/synthesis: the SDP problem/solver interface (DSDP backend) and the LMI builder.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "binding_util.hpp"
#include "synthesis/dsdp_solver.hpp"
#include "synthesis/ipm_solver.hpp"
#include "synthesis/lmi_builder.hpp"
#include "synthesis/sdp_problem.hpp"
#include "synthesis/sdp_solver.hpp"

namespace py = pybind11;

namespace activeseat::bindings {

namespace {

// Python numbers, including numpy scalars (numbers.Number).
bool IsNumber(const py::handle& h) {
  // Leaked on purpose: a static py::object would be released after the interpreter is gone.
  static const py::object* number = new py::object(py::module_::import("numbers").attr("Number"));
  return py::isinstance(h, *number) && !py::isinstance<py::bool_>(h);
}

// None → the empty placeholder; LmiExpr, LmiVar, numbers (1×1) and arrays → LmiExpr.
LmiExpr ToExpr(const py::handle& h) {
  if (h.is_none()) return LmiExpr();
  if (py::isinstance<LmiExpr>(h)) return h.cast<LmiExpr>();
  if (py::isinstance<LmiVar>(h)) return LmiExpr(h.cast<LmiVar>());
  if (IsNumber(h)) return LmiExpr::Scalar(h.cast<double>());
  return LmiExpr(h.cast<Eigen::MatrixXd>());
}

std::vector<std::vector<LmiExpr>> ToGrid(const py::sequence& rows) {
  std::vector<std::vector<LmiExpr>> grid;
  for (const py::handle& row : rows) {
    std::vector<LmiExpr> r;
    for (const py::handle& item : row.cast<py::sequence>()) r.push_back(ToExpr(item));
    grid.push_back(std::move(r));
  }
  return grid;
}

// `a * b` where one side is an expression: numbers scale; a matrix only multiplies a 1×1
// expression (scalar product). Matrix products use `@`.
LmiExpr Multiply(const LmiExpr& e, const py::object& other) {
  if (IsNumber(other)) return other.cast<double>() * e;
  if (e.rows() == 1 && e.cols() == 1 && !py::isinstance<LmiExpr>(other) &&
      !py::isinstance<LmiVar>(other))
    return e * other.cast<Eigen::MatrixXd>();
  throw py::type_error(
      "LmiExpr * x needs a number, or a matrix with a 1x1 expression; use @ for "
      "matrix products");
}

// Adds the arithmetic of LmiExpr to a class whose instances convert to LmiExpr.
template <class T, class Cls>
void DefArithmetic(Cls& cls) {
  auto expr = [](const T& self) { return LmiExpr(self); };
  cls.def("__add__", [expr](const T& a, const py::object& b) { return expr(a) + ToExpr(b); })
      .def("__radd__", [expr](const T& a, const py::object& b) { return ToExpr(b) + expr(a); })
      .def("__sub__", [expr](const T& a, const py::object& b) { return expr(a) - ToExpr(b); })
      .def("__rsub__", [expr](const T& a, const py::object& b) { return ToExpr(b) - expr(a); })
      .def("__neg__", [expr](const T& a) { return -expr(a); })
      .def("__mul__", [expr](const T& a, const py::object& b) { return Multiply(expr(a), b); })
      .def("__rmul__", [expr](const T& a, const py::object& b) { return Multiply(expr(a), b); })
      .def("__matmul__",
           [expr](const T& a, const Eigen::MatrixXd& m) { return expr(a).RightMultiply(m); })
      .def("__rmatmul__",
           [expr](const T& a, const Eigen::MatrixXd& m) { return expr(a).LeftMultiply(m); })
      .def_property_readonly(
          "T", [expr](const T& a) { return expr(a).Transpose(); }, "The transpose.");
  // Make numpy defer to these operators instead of broadcasting over the object.
  cls.attr("__array_ufunc__") = py::none();
}

}  // namespace

void DefineSynthesis(py::module_& m) {
  // ---- raw SDP ----------------------------------------------------------------------------------
  py::enum_<SdpStatus>(m, "SdpStatus", "Outcome of an SDP solve (kSolved only when verified).")
      .value("not_run", SdpStatus::kNotRun)
      .value("solved", SdpStatus::kSolved)
      .value("infeasible", SdpStatus::kInfeasible)
      .value("unbounded", SdpStatus::kUnbounded)
      .value("numerical_trouble", SdpStatus::kNumericalTrouble)
      .value("iteration_limit", SdpStatus::kIterationLimit);

  py::enum_<SdpBackend>(m, "SdpBackend", "SDP backend chosen by SdpOptions.backend.")
      .value("dsdp", SdpBackend::kDsdp)
      .value("ipm", SdpBackend::kIpm);

  Struct<SdpOptions> so(m, "SdpOptions", "Options of an SDP solve.");
  so.keyword_init();
  so.field("gap_tolerance", &SdpOptions::gap_tolerance,
           "Relative duality-gap tolerance at which the backend stops (> 0).")
      .field("max_iterations", &SdpOptions::max_iterations,
             "Iteration cap of the interior-point method (≥ 1).")
      .field(
          "y_bound", &SdpOptions::y_bound,
          "Safeguard box |y_i| ≤ y_bound that keeps the backend's problem bounded (in (0, 1e30]).")
      .field("feasibility_tolerance", &SdpOptions::feasibility_tolerance,
             "Tolerance on the recomputed minimum eigenvalue of every block, relative to the "
             "block's data scale (≥ 0): for the status, y counts as feasible when every block b "
             "satisfies λ_min(F_b(y)) ≥ −feasibility_tolerance·SdpProblem::BlockScale(b).")
      .field("accept_gap_tolerance", &SdpOptions::accept_gap_tolerance,
             "When the backend stops early on a numerical condition (short steps, indefinite Schur "
             "matrix), a verified-feasible y is still reported kSolved if the relative gap is at "
             "most this (≥ gap_tolerance)")
      .field("backend", &SdpOptions::backend,
             "Backend used by callers that choose the solver from the options (the synthesis "
             "functions, through SolverFor()).");
  m.def("validate_sdp_options", py::overload_cast<const SdpOptions&>(&Validate), py::arg("options"),
        "Raise ValueError naming the field unless the options are valid.");

  Struct<SdpSolution>(m, "SdpSolution",
                      "Result of an SDP solve; block_min_eigenvalues (recomputed) are the "
                      "source of truth.")
      .readonly("status", &SdpSolution::status, "outcome (see SdpStatus)")
      .readonly("message", &SdpSolution::message,
                "human-readable detail, names the backend's codes")
      .readonly("solver", &SdpSolution::solver, "backend name, e.g. \"dsdp\"")
      .readonly("y", &SdpSolution::y, "decision vector (size m; empty if never computed)")
      .readonly("objective", &SdpSolution::objective, "cᵀy at the returned y")
      .readonly("relative_gap", &SdpSolution::relative_gap,
                "backend's |primal − dual| / (1 + |primal| + |dual|)")
      .readonly(
          "block_min_eigenvalues", &SdpSolution::block_min_eigenvalues,
          "Smallest eigenvalue of each block at y, recomputed with Eigen (size num_blocks()).")
      .readonly("block_scales", &SdpSolution::block_scales,
                "Data scale of each block, SdpProblem::BlockScale() (size num_blocks()).")
      .readonly("infeasibility_radius", &SdpSolution::infeasibility_radius,
                "Set when y is infeasible: no y with max|y_i| below this radius is feasible, by a "
                "Farkas certificate (the backend's primal X, checked with Eigen).")
      .readonly("iterations", &SdpSolution::iterations, "interior-point iterations")
      .readonly("solve_time_s", &SdpSolution::solve_time_s,
                "wall-clock time of Solve(), including assembly [s]")
      .def("satisfies_blocks", &SdpSolution::SatisfiesBlocks, py::arg("tol") = 0.0,
           "True if every block is ⪰ −tol·I at y (recomputed eigenvalues).")
      .def("min_eigenvalue", &SdpSolution::MinEigenvalue);

  py::class_<SdpProblem>(m, "SdpProblem",
                         "minimise cᵀy s.t. F0_b + Σ y_i F_ib ⪰ 0 for every block b (sparse, "
                         "lower-triangular storage).")
      .def(py::init<int>(), py::arg("num_variables"))
      .def_property_readonly("num_variables", &SdpProblem::num_variables)
      .def_property_readonly("num_blocks", &SdpProblem::num_blocks)
      .def("add_block", &SdpProblem::AddBlock, py::arg("size"), py::arg("name") = "")
      .def("block_size", &SdpProblem::block_size, py::arg("block"))
      .def("block_name", &SdpProblem::block_name, py::arg("block"))
      .def("add_constant_entry", &SdpProblem::AddConstantEntry, py::arg("block"), py::arg("row"),
           py::arg("col"), py::arg("value"))
      .def("add_coefficient_entry", &SdpProblem::AddCoefficientEntry, py::arg("block"),
           py::arg("variable"), py::arg("row"), py::arg("col"), py::arg("value"))
      .def("add_constant", &SdpProblem::AddConstant, py::arg("block"), py::arg("m"))
      .def("add_coefficient", &SdpProblem::AddCoefficient, py::arg("block"), py::arg("variable"),
           py::arg("m"))
      .def("add_linear_inequality", &SdpProblem::AddLinearInequality, py::arg("a"), py::arg("a0"),
           py::arg("name") = "", "a0 + aᵀy ≥ 0 as a 1×1 block.")
      .def("set_objective", &SdpProblem::SetObjective, py::arg("c"))
      .def_property_readonly("objective", &SdpProblem::objective)
      .def("block_value", &SdpProblem::BlockValue, py::arg("block"), py::arg("y"))
      .def("block_min_eigenvalues", &SdpProblem::BlockMinEigenvalues, py::arg("y"))
      .def("block_scale", &SdpProblem::BlockScale, py::arg("block"))
      .def("validate", &SdpProblem::Validate);

  py::class_<SdpSolver>(m, "SdpSolver", "An SDP backend.")
      .def("name", &SdpSolver::name)
      .def(
          "solve",
          [](const SdpSolver& s, const SdpProblem& p, const SdpOptions& o) {
            py::gil_scoped_release release;
            return s.Solve(p, o);
          },
          py::arg("problem"), py::arg("options") = SdpOptions{});
  py::class_<DsdpSolver, SdpSolver>(m, "DsdpSolver", "DSDP 5.8 backend (quiet).").def(py::init<>());
  py::class_<IpmSolver, SdpSolver>(m, "IpmSolver", "Eigen primal-dual interior-point backend.")
      .def(py::init<>());
  m.def(
      "solve_sdp",
      [](const SdpProblem& p, const SdpOptions& o) {
        py::gil_scoped_release release;
        return DsdpSolver().Solve(p, o);
      },
      py::arg("problem"), py::arg("options") = SdpOptions{}, "Solve with DsdpSolver.");

  // ---- LMI builder ------------------------------------------------------------------------------
  py::enum_<LmiVariableKind>(m, "LmiVariableKind")
      .value("symmetric", LmiVariableKind::kSymmetric)
      .value("full", LmiVariableKind::kFull)
      .value("scalar", LmiVariableKind::kScalar);
  py::enum_<LmiRelation>(m, "LmiRelation", "Sense of M ∘ 0.")
      .value("negative_definite", LmiRelation::kNegativeDefinite)
      .value("negative_semidefinite", LmiRelation::kNegativeSemidefinite)
      .value("positive_definite", LmiRelation::kPositiveDefinite)
      .value("positive_semidefinite", LmiRelation::kPositiveSemidefinite);

  py::class_<LmiVar> var(m, "LmiVar", "A decision variable of an LmiBuilder.");
  var.def_property_readonly("rows", &LmiVar::rows)
      .def_property_readonly("cols", &LmiVar::cols)
      .def_property_readonly("kind", &LmiVar::kind)
      .def_property_readonly("name", &LmiVar::name)
      .def_property_readonly("id", &LmiVar::id)
      .def_property_readonly("offset", &LmiVar::offset)
      .def_property_readonly("num_unknowns", &LmiVar::num_unknowns);
  DefArithmetic<LmiVar>(var);

  py::class_<LmiExpr> expr(m, "LmiExpr",
                           "Affine matrix expression in LMI variables: use +, -, * (numbers), "
                           "@ (matrices), .T, trace(), block_matrix().");
  expr.def(py::init([](const py::object& o) { return ToExpr(o); }), py::arg("value"))
      .def_property_readonly("rows", &LmiExpr::rows)
      .def_property_readonly("cols", &LmiExpr::cols)
      .def_property_readonly("empty", &LmiExpr::empty)
      .def_property_readonly("constant", &LmiExpr::constant);
  DefArithmetic<LmiExpr>(expr);

  m.def(
      "trace", [](const py::object& e) { return Trace(ToExpr(e)); }, py::arg("expr"),
      "tr(expr) as a 1×1 expression.");
  m.def(
      "block_matrix", [](const py::sequence& rows) { return BlockMatrix(ToGrid(rows)); },
      py::arg("blocks"), "Block matrix; None blocks are zeros.");
  m.def(
      "symmetric_block_matrix",
      [](const py::sequence& rows) { return SymmetricBlockMatrix(ToGrid(rows)); },
      py::arg("blocks"),
      "Symmetric block matrix from one triangle; missing or None blocks are completed by "
      "symmetry.");

  Struct<LmiMargin>(m, "LmiMargin", "Recomputed eigenvalue margin of one LMI.")
      .readonly("name", &LmiMargin::name, "name given to AddLmi")
      .readonly("relation", &LmiMargin::relation, "the stated sense")
      .readonly("required", &LmiMargin::required,
                "strictness margin imposed in the SDP (0 for ⪯, ⪰)")
      .readonly("margin", &LmiMargin::margin,
                "recomputed eigenvalue margin at the solution (NaN if none)")
      .def("holds", &LmiMargin::Holds, py::arg("tol") = 0.0);

  py::class_<LmiSolution>(m, "LmiSolution", "Result of LmiBuilder.solve().")
      .def_property_readonly("status", &LmiSolution::status)
      .def_property_readonly("message", &LmiSolution::message)
      .def_property_readonly("objective", &LmiSolution::objective)
      .def_readonly("sdp", &LmiSolution::sdp,
                    "The raw SDP solution; y is in the solver's (scaled) variables.")
      .def(
          "value",
          [](const LmiSolution& s, const py::object& e) {
            if (py::isinstance<LmiVar>(e)) return s.Value(e.cast<LmiVar>());
            return s.Value(ToExpr(e));
          },
          py::arg("expr"), "Value of a variable or expression at the solution.")
      .def("margins", &LmiSolution::Margins)
      .def("min_margin", &LmiSolution::MinMargin)
      .def("all_hold", &LmiSolution::AllHold, py::arg("tol") = 0.0);

  py::class_<LmiBuilder>(m, "LmiBuilder", "Declare variables, state LMIs, set an objective, solve.")
      .def(py::init<>())
      .def("symmetric", &LmiBuilder::Symmetric, py::arg("n"), py::arg("name"))
      .def("full", &LmiBuilder::Full, py::arg("rows"), py::arg("cols"), py::arg("name"))
      .def("scalar", &LmiBuilder::Scalar, py::arg("name"))
      .def_property_readonly("num_unknowns", &LmiBuilder::num_unknowns)
      .def_property_readonly("num_lmis", &LmiBuilder::num_lmis)
      .def_property_readonly("variables", &LmiBuilder::variables)
      .def("set_scale", py::overload_cast<const LmiVar&, double>(&LmiBuilder::SetScale),
           py::arg("var"), py::arg("scale"))
      .def("set_scale",
           py::overload_cast<const LmiVar&, const Eigen::MatrixXd&>(&LmiBuilder::SetScale),
           py::arg("var"), py::arg("scale"))
      .def("set_default_strict_margin", &LmiBuilder::SetDefaultStrictMargin, py::arg("margin"))
      .def_property_readonly("default_strict_margin", &LmiBuilder::default_strict_margin)
      .def(
          "add_lmi",
          [](LmiBuilder& b, const py::object& e, LmiRelation r, const std::string& name,
             std::optional<double> margin) { return b.AddLmi(ToExpr(e), r, name, margin); },
          py::arg("expr"), py::arg("relation"), py::arg("name") = "",
          py::arg("strict_margin") = py::none())
      .def(
          "minimize", [](LmiBuilder& b, const py::object& f) { b.Minimize(ToExpr(f)); },
          py::arg("f"))
      .def(
          "maximize", [](LmiBuilder& b, const py::object& f) { b.Maximize(ToExpr(f)); },
          py::arg("f"))
      .def("clear_objective", &LmiBuilder::ClearObjective)
      .def("build_problem", &LmiBuilder::BuildProblem)
      .def(
          "solve",
          [](const LmiBuilder& b, const SdpSolver* solver, const SdpOptions& o) {
            py::gil_scoped_release release;
            if (solver) return b.Solve(*solver, o);
            return b.Solve(DsdpSolver(), o);
          },
          py::arg("solver") = nullptr, py::arg("options") = SdpOptions{},
          "Solve (with DsdpSolver unless another solver is given).");
}

}  // namespace activeseat::bindings
