// The activeseat._core extension: one Define<Area> function per binding file.
#include <pybind11/pybind11.h>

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
