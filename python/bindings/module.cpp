// The activeseat._core extension: one Define<Area> function per binding file.
#include <pybind11/pybind11.h>

#include "common/io_error.hpp"
#include "common/version.hpp"

namespace py = pybind11;

namespace activeseat::bindings {
void DefinePlant(py::module_& m);
void DefineExcitation(py::module_& m);
void DefineSim(py::module_& m);
void DefineMetrics(py::module_& m);
void DefineSynthesis(py::module_& m);
void DefineRuntime(py::module_& m);
void DefinePosterior(py::module_& m);
void DefineDesign(py::module_& m);
void DefineIdent(py::module_& m);
void DefineControllerFile(py::module_& m);
void DefineBatch(py::module_& m);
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
  activeseat::bindings::DefineSim(m);
  activeseat::bindings::DefineMetrics(m);
  activeseat::bindings::DefineSynthesis(m);
  activeseat::bindings::DefineRuntime(m);  // after Sim (Controller) and Synthesis (enums)
  activeseat::bindings::DefinePosterior(m);
  activeseat::bindings::DefineDesign(m);  // after Posterior (DesignSpec)
  activeseat::bindings::DefineIdent(m);
  activeseat::bindings::DefineControllerFile(m);  // last: binds design types not bound before
  activeseat::bindings::DefineBatch(m);           // after Plant, Excitation, Sim, Runtime
}
