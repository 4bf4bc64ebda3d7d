// The activeseat._core extension: one Define<Area> function per binding file.
#include <pybind11/pybind11.h>

#include "common/io_error.hpp"
#include "common/version.hpp"

namespace py = pybind11;

namespace activeseat::bindings {
// One per binding file, in layer order (common → plant → metrics → sim → runtime → synthesis →
// controller_files → ident): each binds its own types once and only uses types bound before it.
void DefinePlant(py::module_& m);           // plant
void DefineExcitation(py::module_& m);      // plant
void DefineMetrics(py::module_& m);         // metrics
void DefineSim(py::module_& m);             // sim (Controller, SimulationOptions)
void DefineBatch(py::module_& m);           // sim (batch runner)
void DefineRuntime(py::module_& m);         // runtime (RhoForm, FilterVariant, GainSchedule)
void DefineSynthesis(py::module_& m);       // synthesis: SDP and LMI builder
void DefineDesign(py::module_& m);          // synthesis: DesignSpec, theorems, design
void DefinePosterior(py::module_& m);       // synthesis: a posteriori checks
void DefineControllerFile(py::module_& m);  // controller_files
void DefineIdent(py::module_& m);           // ident
}  // namespace activeseat::bindings

PYBIND11_MODULE(_core, m) {
  m.doc() = "activeseat C++ core (plant, excitation, simulator, metrics, synthesis, runtime)";
  m.attr("__version__") = activeseat::Version();
  // IoError -> OSError(errno, message, path), which Python turns into FileNotFoundError,
  // PermissionError, IsADirectoryError, FileExistsError, ... by the errno (plain OSError without
  // one). ConfigError derives from std::invalid_argument: ValueError by pybind11's default.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const activeseat::IoError& e) {
      if (e.error_number() == 0) {
        PyErr_SetString(PyExc_OSError, e.what());
        return;
      }
      py::tuple args = py::make_tuple(e.error_number(), e.what(), e.path());
      PyErr_SetObject(PyExc_OSError, args.ptr());
    }
  });
  activeseat::bindings::DefinePlant(m);
  activeseat::bindings::DefineExcitation(m);
  activeseat::bindings::DefineMetrics(m);
  activeseat::bindings::DefineSim(m);
  activeseat::bindings::DefineBatch(m);
  activeseat::bindings::DefineRuntime(m);
  activeseat::bindings::DefineSynthesis(m);
  activeseat::bindings::DefineDesign(m);
  activeseat::bindings::DefinePosterior(m);
  activeseat::bindings::DefineControllerFile(m);
  activeseat::bindings::DefineIdent(m);
}
