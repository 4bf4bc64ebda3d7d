// Small helpers shared by the binding files (no logic beyond conversions).
#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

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

/// The repr of one field value in a struct repr: arrays (Eigen matrices and vectors come out as
/// numpy arrays) and lists as a compact Python list, summarised beyond kMaxItems elements; any
/// other value (nested bound structs included) by its own repr.
inline std::string FieldRepr(const py::handle& value) {
  constexpr py::ssize_t kMaxItems = 16;
  py::object v = py::reinterpret_borrow<py::object>(value);
  const bool is_array = py::hasattr(v, "tolist") && py::hasattr(v, "shape");
  if (is_array) {
    if (v.attr("size").cast<py::ssize_t>() > kMaxItems)
      return "<array shape " + std::string(py::repr(v.attr("shape"))) + ">";
    return py::repr(v.attr("tolist")());
  }
  if (py::isinstance<py::list>(v) && py::len(v) > static_cast<std::size_t>(kMaxItems))
    return "<list of " + std::to_string(py::len(v)) + " items>";
  return py::repr(v);
}

/// The one binding helper for plain structs: a `py::class_<T>` whose fields are bound with a
/// docstring each (`field` read-write, `readonly`), with a `__repr__` listing every bound field in
/// declaration order, `__copy__`/`__deepcopy__` (DefCopy) and, on request, keyword construction
/// `T(**fields)` (DefKeywordInit). `repr` replaces the generated `__repr__` by a custom one.
template <class T, class... Options>
class Struct : public py::class_<T, Options...> {
 public:
  using Base = py::class_<T, Options...>;

  Struct(py::handle scope, const char* name, const char* doc) : Base(scope, name, doc) {
    if constexpr (std::is_copy_constructible_v<T>) DefCopy(static_cast<Base&>(*this));
    Base::def("__repr__", [fields = fields_](const py::object& self) {
      std::string out = std::string(py::str(py::type::of(self).attr("__name__"))) + "(";
      for (std::size_t i = 0; i < fields->size(); ++i) {
        out += (i ? ", " : "") + (*fields)[i] + "=" + FieldRepr(self.attr((*fields)[i].c_str()));
      }
      return out + ")";
    });
  }

  /// Read-write field `name` bound to `member`.
  template <class C, class D, class... Extra>
  Struct& field(const char* name, D C::*member, const char* doc, const Extra&... extra) {
    Base::def_readwrite(name, member, doc, extra...);
    fields_->push_back(name);
    return *this;
  }

  /// Read-only field `name` bound to `member`.
  template <class C, class D, class... Extra>
  Struct& readonly(const char* name, const D C::*member, const char* doc, const Extra&... extra) {
    Base::def_readonly(name, member, doc, extra...);
    fields_->push_back(name);
    return *this;
  }

  /// A field bound through a getter and a setter (a conversion the plain member cannot do); it is
  /// listed in the repr like the others.
  template <class Getter, class Setter>
  Struct& property(const char* name, Getter&& get, Setter&& set, const char* doc) {
    Base::def_property(name, std::forward<Getter>(get), std::forward<Setter>(set), doc);
    fields_->push_back(name);
    return *this;
  }

  /// A read-only field bound through a getter; listed in the repr.
  template <class Getter>
  Struct& property_readonly(const char* name, Getter&& get, const char* doc) {
    Base::def_property_readonly(name, std::forward<Getter>(get), doc);
    fields_->push_back(name);
    return *this;
  }

  /// Keyword construction `T(**fields)` (DefKeywordInit).
  Struct& keyword_init() {
    DefKeywordInit(static_cast<Base&>(*this));
    return *this;
  }

  /// Replaces the generated `__repr__` by `fn` (for structs whose repr says more than the fields).
  template <class Fn>
  Struct& repr(Fn&& fn) {
    py::setattr(*this, "__repr__",
                py::cpp_function(std::forward<Fn>(fn), py::name("__repr__"), py::is_method(*this)));
    return *this;
  }

  /// `def` that keeps the chain a Struct.
  template <class... Args>
  Struct& def(Args&&... args) {
    Base::def(std::forward<Args>(args)...);
    return *this;
  }

 private:
  std::shared_ptr<std::vector<std::string>> fields_ = std::make_shared<std::vector<std::string>>();
};

}  // namespace activeseat::bindings
