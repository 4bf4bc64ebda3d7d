// Small helpers shared by the binding files (no logic beyond conversions).
#pragma once

#include <pybind11/pybind11.h>

#include <string>

namespace activeseat::bindings {

namespace py = pybind11;

/// Adds a keyword constructor `T(**fields)` to a bound plain struct: every keyword must name an
/// existing attribute, otherwise TypeError (as python-control does for unknown keywords).
template <class T, class... Extra>
void DefKeywordInit(py::class_<T, Extra...>& cls) {
  cls.def(py::init([](const py::kwargs& kwargs) {
            T value{};
            py::object obj = py::cast(value);
            for (const auto& item : kwargs) {
              const std::string key = py::str(item.first);
              if (!py::hasattr(obj, key.c_str()) || key.rfind("_", 0) == 0)
                throw py::type_error("unexpected keyword argument '" + key + "' for " +
                                     std::string(py::str(py::type::of(obj).attr("__name__"))));
              obj.attr(key.c_str()) = item.second;
            }
            return obj.cast<T>();
          }),
          "Construct with defaults; keywords set fields by name.");
}

/// Adds `__copy__` and `__deepcopy__` to a bound plain struct (a value copy of the C++ struct), so
/// `copy.deepcopy` works on it.
template <class T, class... Extra>
void DefCopy(py::class_<T, Extra...>& cls) {
  cls.def("__copy__", [](const T& v) { return v; });
  cls.def(
      "__deepcopy__", [](const T& v, const py::dict&) { return v; }, py::arg("memo"));
}

}  // namespace activeseat::bindings
