// Bindings for cpp/synthesis: the LMI builder and the SDP solver interface.
#include <pybind11/pybind11.h>

namespace py = pybind11;

namespace activeseat::bindings {
void DefineSynthesis(py::module_& m) {}
}  // namespace activeseat::bindings
