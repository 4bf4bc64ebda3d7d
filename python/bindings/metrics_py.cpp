#include <pybind11/pybind11.h>

namespace py = pybind11;

namespace activeseat::bindings {
void DefineMetrics(py::module_& m) {}
}  // namespace activeseat::bindings
