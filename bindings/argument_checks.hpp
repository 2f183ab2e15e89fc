// Checked arguments at the Python boundary: every value a Python caller hands to the kernel
// is converted here, and a bad one raises a Python exception that names the argument
// (TypeError for the wrong kind of value, ValueError for a wrong size, NaN or infinity, an
// empty array). Bindings are declared with `def_checked` instead of `def`: each argument
// given a py::arg name arrives as a plain Python object and is converted by its C++ type,
// so no call can fail with pybind11's anonymous "incompatible function arguments".
//
// Conventions by C++ parameter type:
//   double, int, long, bool, std::string     one Python value of that kind
//   FiniteReal                                a real number that must be finite
//   Time                                      a real number, not NaN (+-inf allowed)
//   Eigen::VectorXd / Eigen::MatrixXd         a 1-D / 2-D array of real numbers, all finite
//   std::vector<double>, std::vector<int>     a sequence (spec fields: finiteness is the
//                                             model validation's job, it names element and field)
//   std::map<std::string, double>            a dict of names to real numbers
//   std::vector<std::string>, py::dict        a list of strings, a dict
//   std::optional<T>                          None or T
//   a bound class (Model, ModelSpec, ...)    an instance of it
// Sizes that depend on a model are checked by the binding with `require_size`.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace orthograsp {
class Model;
}

namespace orthograsp_bindings {

namespace py = pybind11;

// A real number that must be finite (tolerances, ranges, end times).
struct FiniteReal {
  double value = 0.0;
  operator double() const { return value; }
};
// An evaluation time: any real number but NaN (t = inf is the static model's "forever":
// every ramp at its final value, every hold released).
struct Time {
  double value = 0.0;
  operator double() const { return value; }
};

// ---- conversion of one argument ------------------------------------------------------
// `label` names the argument in messages, e.g. "argument 'q'" or "DynamicOptions.rtol".
[[noreturn]] void raise_type(const std::string& label, const std::string& expected, py::handle got);
[[noreturn]] void raise_value(const std::string& label, const std::string& why);
std::string class_name(py::handle type);  // a Python class's __name__

double to_real(py::handle h, const std::string& label);
double to_finite_real(py::handle h, const std::string& label);
double to_time(py::handle h, const std::string& label);
long long to_integer(py::handle h, const std::string& label, long long min, long long max);
bool to_bool(py::handle h, const std::string& label);
std::string to_string(py::handle h, const std::string& label);
Eigen::VectorXd to_finite_vector(py::handle h, const std::string& label);
Eigen::MatrixXd to_finite_matrix(py::handle h, const std::string& label);
std::vector<double> to_real_sequence(py::handle h, const std::string& label);
std::vector<int> to_int_sequence(py::handle h, const std::string& label);
std::map<std::string, double> to_real_dict(py::handle h, const std::string& label);

// x.size() == expected, else ValueError: "argument 'v' has 1 entries, expected 3 (one per coordinate)".
void require_size(Eigen::Index size, Eigen::Index expected, const char* name, const std::string& meaning);
// One entry per coordinate of the model (q, v, q0, ...), one per constraint row (lambda, w),
// one per contact pair or none (onset velocities).
const Eigen::VectorXd& require_coordinates(const orthograsp::Model& m, const Eigen::VectorXd& x, const char* name);
const Eigen::VectorXd& require_constraint_rows(const orthograsp::Model& m, const Eigen::VectorXd& x, const char* name);
Eigen::VectorXd onset_or_empty(const orthograsp::Model& m, const std::optional<Eigen::VectorXd>& onset);
// Solvers need something to move: a model without bodies is rejected by name.
void require_moving_bodies(const orthograsp::Model& m, const char* name);

template <class T, class = void>
struct Converter {
  // A bound class: the instance itself (a reference, valid while the Python object lives).
  static T& convert(py::handle h, const std::string& label) {
    try {
      return py::cast<T&>(h);
    } catch (const py::cast_error&) {
      raise_type(label, "an orthograsp." + class_name(py::type::of<T>()), h);
    }
  }
  using stored = T&;
};

#define ORTHOGRASP_CONVERTER(Type, expr)                                   \
  template <>                                                              \
  struct Converter<Type> {                                                 \
    static Type convert(py::handle h, const std::string& label) { return expr; } \
    using stored = Type;                                                   \
  };
ORTHOGRASP_CONVERTER(double, to_real(h, label))
ORTHOGRASP_CONVERTER(FiniteReal, FiniteReal{to_finite_real(h, label)})
ORTHOGRASP_CONVERTER(Time, Time{to_time(h, label)})
ORTHOGRASP_CONVERTER(int, static_cast<int>(to_integer(h, label, std::numeric_limits<int>::min(),
                                                      std::numeric_limits<int>::max())))
ORTHOGRASP_CONVERTER(long, static_cast<long>(to_integer(h, label, std::numeric_limits<long>::min(),
                                                        std::numeric_limits<long>::max())))
ORTHOGRASP_CONVERTER(bool, to_bool(h, label))
ORTHOGRASP_CONVERTER(std::string, to_string(h, label))
ORTHOGRASP_CONVERTER(Eigen::VectorXd, to_finite_vector(h, label))
ORTHOGRASP_CONVERTER(Eigen::MatrixXd, to_finite_matrix(h, label))
ORTHOGRASP_CONVERTER(std::vector<double>, to_real_sequence(h, label))
ORTHOGRASP_CONVERTER(std::vector<int>, to_int_sequence(h, label))
#undef ORTHOGRASP_CONVERTER

std::vector<std::string> to_string_sequence(py::handle h, const std::string& label);
template <>
struct Converter<std::vector<std::string>> {
  static std::vector<std::string> convert(py::handle h, const std::string& label) { return to_string_sequence(h, label); }
  using stored = std::vector<std::string>;
};
template <>
struct Converter<py::dict> {
  static py::dict convert(py::handle h, const std::string& label) {
    if (!PyDict_Check(h.ptr())) raise_type(label, "a dict", h);
    return py::reinterpret_borrow<py::dict>(h);
  }
  using stored = py::dict;
};

template <>
struct Converter<std::map<std::string, double>> {
  static std::map<std::string, double> convert(py::handle h, const std::string& label) { return to_real_dict(h, label); }
  using stored = std::map<std::string, double>;
};

template <class T>
struct Converter<std::optional<T>> {
  static std::optional<T> convert(py::handle h, const std::string& label) {
    if (h.is_none()) return std::nullopt;
    return Converter<T>::convert(h, label);
  }
  using stored = std::optional<T>;
};

template <class T>
struct Converter<std::vector<std::pair<std::string, T>>> {
  static std::vector<std::pair<std::string, T>> convert(py::handle h, const std::string& label) {
    if (!py::isinstance<py::sequence>(h) || py::isinstance<py::str>(h))
      raise_type(label, "a list of (name, value) pairs", h);
    std::vector<std::pair<std::string, T>> r;
    const auto seq = py::reinterpret_borrow<py::sequence>(h);
    for (size_t i = 0; i < seq.size(); ++i) {
      const std::string item = label + ", entry " + std::to_string(i);
      py::object pair = seq[i];
      if (!py::isinstance<py::sequence>(pair) || py::isinstance<py::str>(pair) || py::len(pair) != 2)
        raise_type(item, "a (name, value) pair", pair);
      r.emplace_back(to_string(pair[py::int_(0)], item + " (name)"), Converter<T>::convert(pair[py::int_(1)], item + " (value)"));
    }
    return r;
  }
  using stored = std::vector<std::pair<std::string, T>>;
};

// ---- def_checked ------------------------------------------------------------------------
namespace checked_detail {

template <class F>
struct signature : signature<decltype(&F::operator())> {};
template <class R, class C, class... A>
struct signature<R (C::*)(A...) const> {
  using result = R;
  using args = std::tuple<A...>;
};

template <class... Extra>
constexpr size_t count_named() {
  return (size_t{0} + ... + (std::is_base_of_v<py::arg, Extra> ? 1 : 0));
}

template <class... Extra>
std::vector<std::string> names_of(const Extra&... extra) {
  std::vector<std::string> names;
  auto add = [&names](const auto& e) {
    if constexpr (std::is_base_of_v<py::arg, std::decay_t<decltype(e)>>) names.emplace_back(e.name);
  };
  (add(extra), ...);
  return names;
}

// Parameters from `first_named` on are Python objects to convert; the leading ones (self)
// stay as pybind11 casts them.
template <bool Converted, class A>
using parameter_t = std::conditional_t<Converted, py::object, A>;
template <bool Converted, class A>
using stored_t = std::conditional_t<Converted, typename Converter<std::decay_t<A>>::stored, A>;

template <bool Converted, class A, class P>
decltype(auto) take(P&& p, const std::string& name) {
  if constexpr (Converted) return Converter<std::decay_t<A>>::convert(p, "argument '" + name + "'");
  else return std::forward<P>(p);
}

template <bool ReleaseGil, size_t FirstNamed, class F, class R, class... A, size_t... I>
auto wrap(F f, std::vector<std::string> names, std::tuple<A...>*, std::index_sequence<I...>) {
  return [f = std::move(f), names = std::move(names)](parameter_t<(I >= FirstNamed), A>... p) -> R {
    std::tuple<stored_t<(I >= FirstNamed), A>...> args{
        take<(I >= FirstNamed), A>(p, I >= FirstNamed ? names[I - FirstNamed] : std::string())...};
    if constexpr (ReleaseGil) {
      py::gil_scoped_release release;
      return std::apply(f, std::move(args));
    } else {
      return std::apply(f, std::move(args));
    }
  };
}

}  // namespace checked_detail

enum class Gil { Keep, Release };

// f wrapped so that its named arguments are converted with errors naming them.
template <Gil gil = Gil::Keep, class F, class... Extra>
auto checked(F f, const Extra&... extra) {
  using sig = checked_detail::signature<F>;
  using args = typename sig::args;
  constexpr size_t n = std::tuple_size_v<args>;
  constexpr size_t named = checked_detail::count_named<Extra...>();
  static_assert(named <= n, "more py::arg names than parameters");
  return checked_detail::wrap<gil == Gil::Release, n - named, F, typename sig::result>(
      std::move(f), checked_detail::names_of(extra...), static_cast<args*>(nullptr), std::make_index_sequence<n>{});
}

// scope.def(name, f, extra...) with checked arguments (scope: a module or a class).
template <Gil gil = Gil::Keep, class Scope, class F, class... Extra>
Scope& def_checked(Scope& scope, const char* name, F f, const Extra&... extra) {
  scope.def(name, checked<gil>(std::move(f), extra...), extra...);
  return scope;
}

// cls.def(py::init(factory), extra...) with checked arguments.
template <class Class, class F, class... Extra>
Class& def_checked_init(Class& cls, F factory, const Extra&... extra) {
  cls.def(py::init(checked(std::move(factory), extra...)), extra...);
  return cls;
}

// A read-write attribute whose setter converts like an argument, labelled "Owner.field".
template <class Class, class Owner, class T>
Class& def_checked_field(Class& cls, const char* owner, const char* name, T Owner::*field, const char* doc) {
  const std::string label = std::string(owner) + "." + name;
  cls.def_property(
      name, [field](const Owner& o) { return o.*field; },
      [field, label](Owner& o, const py::object& value) { o.*field = Converter<T>::convert(value, label); }, doc);
  return cls;
}

// A module or class whose .def() checks its arguments; chains like pybind11's own.
template <class Scope>
class CheckedScope {
 public:
  explicit CheckedScope(Scope scope) : scope_(std::move(scope)) {}
  template <Gil gil = Gil::Keep, class F, class... Extra>
  CheckedScope& def(const char* name, F f, const Extra&... extra) {
    def_checked<gil>(scope_, name, std::move(f), extra...);
    return *this;
  }
  template <class F, class... Extra>
  CheckedScope& def_init(F factory, const Extra&... extra) {
    def_checked_init(scope_, std::move(factory), extra...);
    return *this;
  }
  template <class Owner, class T>
  CheckedScope& def_field(const char* owner, const char* name, T Owner::*field, const char* doc = "") {
    def_checked_field(scope_, owner, name, field, doc);
    return *this;
  }
  template <class... A>
  CheckedScope& def_property_readonly(A&&... a) {
    scope_.def_property_readonly(std::forward<A>(a)...);
    return *this;
  }
  template <class... A>
  CheckedScope& def_property(A&&... a) {
    scope_.def_property(std::forward<A>(a)...);
    return *this;
  }
  Scope& scope() { return scope_; }

 private:
  Scope scope_;
};

}  // namespace orthograsp_bindings
