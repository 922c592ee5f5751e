#pragma once
// Binds a C++ struct from its field list (T::fields(f), one call f(name, member pointer, doc)
// per field): one Python attribute per field with the C++ name (Eigen members as NumPy arrays,
// nested structs by reference, so cfg.translation.Q = ... writes into cfg), a keyword
// constructor that accepts exactly those names, __repr__ and the tuple _fields. No option list
// is written twice: the struct's own list is the only one.
#include "convert.hpp"

#include <pybind11/pybind11.h>

#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace vpflip::bindings {

template <class M>
struct is_fixed_matrix : std::false_type {};
template <class S, int R, int C, int O, int MR, int MC>
struct is_fixed_matrix<Eigen::Matrix<S, R, C, O, MR, MC>> : std::bool_constant<(R > 0 && C > 0)> {};

template <class T, class = void>
struct has_validate : std::false_type {};
template <class T>
struct has_validate<T, std::void_t<decltype(std::declval<const T&>().validate())>> : std::true_type {};

/// One attribute per field of T on `cls`; Eigen members convert with errors naming Type.field.
template <class T, class Cls, class M>
void def_field(Cls& cls, const std::string& type_name, const char* name, M T::*ptr, const char* doc) {
  if constexpr (is_fixed_matrix<M>::value) {
    const std::string qualified = type_name + "." + name;
    cls.def_property(
        name, [ptr](const T& o) { return to_numpy(o.*ptr); },
        [ptr, qualified](T& o, const py::object& v) {
          o.*ptr = to_fixed<M::RowsAtCompileTime, M::ColsAtCompileTime>(v, qualified.c_str());
        },
        doc);
  } else {
    cls.def_readwrite(name, ptr, doc);  // nested structs: a reference into the owner
  }
}

/// The names of T's fields, in order.
template <class T>
std::vector<std::string> field_names() {
  std::vector<std::string> names;
  T::fields([&](const char* n, auto, const char*) { names.emplace_back(n); });
  return names;
}

/// Sets the attributes named by `kw` on `self` (a T); an unknown name is a ValueError listing
/// the valid ones.
inline void assign_fields(py::object self, const py::kwargs& kw, const std::string& type_name,
                          const std::vector<std::string>& names) {
  for (auto item : kw) {
    const std::string key = py::str(item.first);
    bool known = false;
    for (const auto& n : names) known = known || n == key;
    if (!known) {
      std::ostringstream os;
      os << type_name << " has no field '" << key << "'; its fields are";
      for (std::size_t i = 0; i < names.size(); ++i) os << (i ? ", " : " ") << names[i];
      throw py::value_error(os.str());
    }
    self.attr(key.c_str()) = item.second;
  }
}

/// py::class_<T> with every field of T::fields, a keyword constructor (defaults, then the given
/// fields, then T::validate() when T has one), __repr__ and _fields.
template <class T>
py::class_<T> bind_fields(py::handle scope, const char* type_name, const char* doc) {
  py::class_<T> cls(scope, type_name, doc);
  const std::string tname(type_name);
  const std::vector<std::string> names = field_names<T>();
  std::ostringstream init_doc;
  init_doc << "Defaults, overridden by keyword arguments";
  if constexpr (has_validate<T>::value) init_doc << ", then validated";
  init_doc << ". Fields:";
  T::fields([&](const char* n, auto ptr, const char* d) {
    def_field<T>(cls, tname, n, ptr, d);
    init_doc << "\n  " << n << ": " << d;
  });
  cls.def(py::init([tname, names](py::kwargs kw) {
            py::object self = py::cast(T{});
            assign_fields(self, kw, tname, names);
            T out = self.cast<T>();
            if constexpr (has_validate<T>::value) out.validate();
            return out;
          }),
          init_doc.str().c_str());
  cls.def("__repr__", [tname, names](const py::object& self) {
    std::ostringstream os;
    os << tname << "(";
    for (std::size_t i = 0; i < names.size(); ++i) {
      os << (i ? ", " : "") << names[i] << "="
         << std::string(py::repr(self.attr(names[i].c_str())));
    }
    os << ")";
    return os.str();
  });
  py::list fields;
  for (const auto& n : names) fields.append(n);
  cls.attr("_fields") = py::tuple(fields);
  return cls;
}

}  // namespace vpflip::bindings
