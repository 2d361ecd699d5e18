#pragma once
// Shared helpers of the Python bindings: error translation, numpy conversion without copies.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cmath>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/path.hpp"
#include "rotsync/types.hpp"

namespace pybind11::detail {
/// PathPoint::rotary: None or a pair of floats, as std::optional<std::array<double, 2>>.
template <>
struct type_caster<rotsync::OptionalRotary> : optional_caster<rotsync::OptionalRotary> {};
}  // namespace pybind11::detail

namespace rotsync::python {

namespace py = pybind11;

/// The value of a Result, or throw rotsync::Exception (translated to rotsync.Error).
template <class T>
T unwrap(Result<T>&& r) {
  return std::move(r).value_or_throw();
}
inline void unwrap(const Result<void>& r) { r.value_or_throw(); }

/// Throw an InvalidArgument rotsync::Exception (raised as rotsync.Error).
[[noreturn]] inline void throw_invalid(std::string message) {
  throw Exception(Error{ErrorCode::InvalidArgument, std::move(message), {}});
}

/// NaN in, error out: throw (rotsync.Error) unless `v` is finite.
inline void require_finite(double v, const char* name) {
  if (!std::isfinite(v))
    throw_invalid(std::string(name) + " must be finite (got " + std::to_string(v) + ")");
}
inline void require_finite(const Axes5& a, const char* name) {
  for (double v : a.v) {
    if (!std::isfinite(v)) throw_invalid(std::string(name) + ": every axis value must be finite");
  }
}

/// A cycle in [1e-6, 0.1] s, else throw.
inline void require_cycle(double cycle_s) {
  if (!(cycle_s >= 1e-6 && cycle_s <= 0.1)) {
    throw_invalid("cycle_s must be in [1e-06, 0.1] s (got " + std::to_string(cycle_s) + ")");
  }
}

/// Hand a vector to numpy without copying: the array owns the vector through a capsule.
/// `shape` must multiply to v.size(); the layout is C-contiguous.
inline py::array_t<double> to_numpy(std::vector<double>&& v, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<double>(std::move(v));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t stride = sizeof(double);
  for (std::size_t i = shape.size(); i-- > 0;) {
    strides[i] = stride;
    stride *= shape[i];
  }
  return py::array_t<double>(shape, strides, owned->data(), owner);
}

/// A float64 array of shape (n, cols) (or (cols,) when cols_only) read from any array-like,
/// with a message naming `param` when the shape is wrong.
inline py::array_t<double, py::array::c_style | py::array::forcecast> as_matrix(
    const py::handle& obj, py::ssize_t cols, const char* param) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) throw_invalid(std::string(param) + ": expected an array of numbers");
  if (a.ndim() != 2 || a.shape(1) != cols) {
    std::string got = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) got += (i ? ", " : "") + std::to_string(a.shape(i));
    got += a.ndim() == 1 ? ",)" : ")";
    throw_invalid(std::string(param) + ": expected an array of shape (N, " + std::to_string(cols) +
                  "), got shape " + got);
  }
  return a;
}

/// Axes5 from a sequence of 5 numbers [X, Y, Z, R1, R2] (mm, rad).
inline Axes5 to_axes(const py::handle& obj, const char* param = "axes") {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a || a.ndim() != 1 || a.shape(0) != 5) {
    throw_invalid(std::string(param) + ": expected 5 numbers [X, Y, Z, R1, R2] (mm, rad)");
  }
  Axes5 out;
  for (std::size_t i = 0; i < 5; ++i) out[i] = a.at(static_cast<py::ssize_t>(i));
  require_finite(out, param);
  return out;
}

/// Axes5 as a numpy array of 5 (copy; 5 numbers).
inline py::array_t<double> from_axes(const Axes5& a) {
  py::array_t<double> out(5);
  for (py::ssize_t i = 0; i < 5; ++i) out.mutable_at(i) = a[static_cast<std::size_t>(i)];
  return out;
}

// One init function per binding file (mirrors the C++ modules).
void init_errors(py::module_& m);
void init_types(py::module_& m);
void init_path(py::module_& m);
void init_kinematics(py::module_& m, py::module_& sub);
void init_smoothing(py::module_& m, py::module_& sub);
void init_testpiece(py::module_& m, py::module_& sub);
void init_servo(py::module_& m, py::module_& sub);
void init_simulation(py::module_& m);
void init_nc(py::module_& m, py::module_& sub);
void init_linuxcnc(py::module_& m, py::module_& sub);
void init_compensate(py::module_& m);
void init_simulate_file(py::module_& m);  // simulate_file.cpp
/// Give every bound class a __new__ that never leaves an uninitialised value (seal.cpp).
void seal_classes(py::module_& m);
void init_axis_loads(py::module_& m, py::module_& sub);
void init_singularity(py::module_& m, py::module_& testpiece, py::module_& analysis,
                      py::module_& report);
void init_identify(py::module_& m, py::module_& sub);
void init_measured(py::module_& m, py::module_& sub);
void init_analysis(py::module_& m, py::module_& sub);
void init_report(py::module_& m, py::module_& sub);

/// The C++ `to_string` of an enum value as a Python str, e.g. bound as `to_string(dialect)`.
template <class E>
std::string enum_name(E value) {
  return std::string(to_string(value));
}

/// An enum's names both ways: `to_string(value)` (argument `arg`; `names` lists them) and
/// `parse_name(text)` calling `parse`.
template <class E, class Parse>
void def_names(py::module_& m, const char* arg, const char* names, const char* parse_name,
               Parse parse, const char* parse_doc) {
  m.def("to_string", &enum_name<E>, py::arg(arg), names);
  m.def(parse_name, parse, py::arg("text"), parse_doc);
}

/// Pickling of a record as the tuple of `members`, in this order; unpickling sets each on a
/// default record: `cls.def(pickle_members(&T::a, &T::b))`.
template <class T, class... M>
auto pickle_members(M T::*... members) {
  return py::pickle([members...](const T& v) { return py::make_tuple(v.*members...); },
                    [members...](const py::tuple& t) {
                      T v;
                      std::size_t i = 0;
                      ((v.*members = t[i++].template cast<M>()), ...);
                      return v;
                    });
}

/// `f(args...)` with its Result unwrapped (rotsync.Error on failure), bound with the
/// parameter types Args: m.def("resolve_feed", unwrapped<const FilterConfig&,
/// double>(resolve_feed), ...).
template <class... Args, class F>
auto unwrapped(F f) {
  return [f](Args... args) { return unwrap(f(std::forward<Args>(args)...)); };
}

/// A report's texts as its CLI command writes them, both of `arg`: `json_name` its summary.json,
/// `table_name` the table it prints.
template <class Json, class Table>
void def_report_texts(py::module_& m, const char* arg, const char* json_name, Json json,
                      const char* json_doc, const char* table_name, Table table,
                      const char* table_doc) {
  m.def(json_name, json, py::arg(arg), json_doc);
  m.def(table_name, table, py::arg(arg), table_doc);
}

/// Make `name` of module `m` also reachable as `sub.name` (C++ namespace mirror).
inline void mirror(py::module_& m, py::module_& sub, std::initializer_list<const char*> names) {
  for (const char* n : names) sub.attr(n) = m.attr(n);
}

/// Fields of a record bound as attributes, in one call per run of them: `readwrite(cls, "a",
/// &T::a, "b", &T::b, "b's docstring", ...)`: each name and member, then optionally its
/// docstring, as `cls.def_readwrite(name, member[, doc])` each (`readonly`: def_readonly).
/// Returns `cls` (a handle of the same Python type) to chain on.
template <bool Write, class Cls, class M, class... Doc>
void bind_field(Cls& cls, const char* name, M member, const Doc&... doc) {
  static_assert(std::is_member_object_pointer_v<M>, "a field's name is followed by its member");
  if constexpr (Write) {
    cls.def_readwrite(name, member, doc...);
  } else {
    cls.def_readonly(name, member, doc...);
  }
}
template <class... T>
struct first_is_member : std::false_type {};
template <class T, class... U>
struct first_is_member<T, U...> : std::is_member_object_pointer<T> {};
template <bool Write, class Cls>
void bind_fields(Cls&) {}
template <bool Write, class Cls, class M, class Next, class... Rest>
void bind_fields(Cls& cls, const char* name, M member, const Next& next, const Rest&... rest);
template <bool Write, class Cls, class M>
void bind_fields(Cls& cls, const char* name, M member) {
  bind_field<Write>(cls, name, member);
}
/// `next` is the following field's name if a member follows it, else the docstring of `name`.
template <bool Write, class Cls, class M, class Next, class... Rest>
void bind_fields(Cls& cls, const char* name, M member, const Next& next, const Rest&... rest) {
  if constexpr (first_is_member<Rest...>::value) {
    bind_field<Write>(cls, name, member);
    bind_fields<Write>(cls, next, rest...);
  } else {
    bind_field<Write>(cls, name, member, static_cast<const char*>(next));
    bind_fields<Write>(cls, rest...);
  }
}
template <class Cls, class... Fields>
Cls readwrite(Cls cls, const Fields&... fields) {
  bind_fields<true>(cls, fields...);
  return cls;
}
template <class Cls, class... Fields>
Cls readonly(Cls cls, const Fields&... fields) {
  bind_fields<false>(cls, fields...);
  return cls;
}

/// `f(config)` after validate(config) (rotsync.Error for an invalid one), to bind:
/// m.def("taps", validated<FilterConfig>(taps), ...).
template <class Config, class F>
auto validated(F f) {
  return [f](const Config& c) {
    unwrap(validate(c));
    return f(c);
  };
}

}  // namespace rotsync::python
