// Conversions of Python values with errors that name the argument (see argument_checks.hpp).
#include "argument_checks.hpp"

#include <cmath>
#include <sstream>

#include "orthograsp/model.hpp"

namespace orthograsp_bindings {

namespace {

// "float 3000000000.0", shortened: a message must stay readable for a huge array.
std::string describe(py::handle h) {
  std::string type = "?", text;
  try {
    type = py::str(py::type::handle_of(h).attr("__name__"));
    text = py::repr(h);
  } catch (const py::error_already_set&) {
    text = "<unprintable>";
  }
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return type + " " + text;
}

// numpy.asarray(h), or a TypeError naming the argument (ragged lists, odd objects).
py::array as_array(py::handle h, const std::string& label, const std::string& expected) {
  if (py::isinstance<py::array>(h)) return py::reinterpret_borrow<py::array>(h);  // the common case, no call
  try {
    return py::module_::import("numpy").attr("asarray")(h);
  } catch (const py::error_already_set&) {
    raise_type(label, expected, h);
  }
}

char kind_of(const py::array& a) { return a.dtype().kind(); }
bool real_kind(char k) { return k == 'f' || k == 'i' || k == 'u'; }

std::string shape_of(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i) << (a.ndim() == 1 ? "," : "");
  s << ")";
  return s.str();
}

// A C-contiguous float64 array of the real-kinded array `a`.
py::array_t<double, py::array::c_style | py::array::forcecast> as_float64(const py::array& a) {
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
}

py::array real_array(py::handle h, const std::string& label, int ndim, const std::string& expected) {
  py::array a = as_array(h, label, expected);
  if (!real_kind(kind_of(a)) && !(a.size() == 0 && a.ndim() == ndim))
    raise_type(label, expected + " (dtype " + std::string(py::str(a.dtype())) + " is not a real number type)", h);
  if (a.ndim() != ndim) raise_value(label, "expected " + expected + ", got shape " + shape_of(a));
  return a;
}

void require_all_finite(const double* data, py::ssize_t n, const std::string& label, const py::array& a) {
  for (py::ssize_t i = 0; i < n; ++i)
    if (!std::isfinite(data[i])) {
      std::string where = std::to_string(i);
      if (a.ndim() == 2) where = std::to_string(i / a.shape(1)) + ", " + std::to_string(i % a.shape(1));
      raise_value(label, std::string("contains ") + (std::isnan(data[i]) ? "NaN" : "infinity") + " at index [" +
                             where + "]");
    }
}

}  // namespace

void raise_type(const std::string& label, const std::string& expected, py::handle got) {
  throw py::type_error(label + ": expected " + expected + ", got " + describe(got));
}

std::string class_name(py::handle type) { return py::str(type.attr("__name__")); }

void raise_value(const std::string& label, const std::string& why) { throw py::value_error(label + ": " + why); }

double to_real(py::handle h, const std::string& label) {
  PyObject* o = h.ptr();
  if (PyFloat_Check(o)) return PyFloat_AS_DOUBLE(o);
  if (PyLong_Check(o) && !PyBool_Check(o)) {
    const double d = PyLong_AsDouble(o);
    if (d == -1.0 && PyErr_Occurred()) {
      PyErr_Clear();
      raise_value(label, "integer too large for a float: " + describe(h));
    }
    return d;
  }
  const py::array a = as_array(h, label, "a real number");
  if (a.ndim() != 0 || !real_kind(kind_of(a))) raise_type(label, "a real number", h);
  return *as_float64(a).data();
}

double to_finite_real(py::handle h, const std::string& label) {
  const double x = to_real(h, label);
  if (!std::isfinite(x)) raise_value(label, "must be finite, got " + describe(h));
  return x;
}

double to_time(py::handle h, const std::string& label) {
  const double x = to_real(h, label);
  if (std::isnan(x)) raise_value(label, "must not be NaN");
  return x;
}

long long to_integer(py::handle h, const std::string& label, long long min, long long max) {
  const std::string expected = "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  PyObject* o = h.ptr();
  if (PyBool_Check(o)) raise_type(label, expected, h);
  long long value = 0;
  if (PyLong_Check(o) || (PyIndex_Check(o) && !PyFloat_Check(o))) {
    PyObject* index = PyNumber_Index(o);
    if (!index) {
      PyErr_Clear();
      raise_type(label, expected, h);
    }
    int overflow = 0;
    value = PyLong_AsLongLongAndOverflow(index, &overflow);
    Py_DECREF(index);
    if (overflow != 0 || (value == -1 && PyErr_Occurred())) {
      PyErr_Clear();
      raise_value(label, "expected " + expected + ", got " + describe(h));
    }
  } else {
    // A float is accepted when it is a whole number in range (3.0, not 2.5, 3e9 or NaN).
    double x = 0.0;
    try {
      x = to_real(h, label);
    } catch (const py::type_error&) {
      raise_type(label, expected, h);
    }
    if (!(std::isfinite(x) && x == std::floor(x) && x >= static_cast<double>(min) && x <= static_cast<double>(max)))
      raise_value(label, "expected " + expected + ", got " + describe(h));
    value = static_cast<long long>(x);
  }
  if (value < min || value > max) raise_value(label, "expected " + expected + ", got " + describe(h));
  return value;
}

bool to_bool(py::handle h, const std::string& label) {
  if (PyBool_Check(h.ptr())) return h.ptr() == Py_True;
  const py::array a = as_array(h, label, "True or False");
  if (a.ndim() != 0 || kind_of(a) != 'b') raise_type(label, "True or False", h);
  return py::cast<bool>(a.attr("item")());
}

std::string to_string(py::handle h, const std::string& label) {
  if (!PyUnicode_Check(h.ptr())) raise_type(label, "a string", h);
  return py::cast<std::string>(h);
}

Eigen::VectorXd to_finite_vector(py::handle h, const std::string& label) {
  const py::array a = real_array(h, label, 1, "a 1-D array of real numbers");
  const auto f = as_float64(a);
  require_all_finite(f.data(), f.size(), label, a);
  return Eigen::Map<const Eigen::VectorXd>(f.data(), f.size());
}

Eigen::MatrixXd to_finite_matrix(py::handle h, const std::string& label) {
  const py::array a = real_array(h, label, 2, "a 2-D array of real numbers");
  const auto f = as_float64(a);
  require_all_finite(f.data(), f.size(), label, a);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return Eigen::Map<const RowMajor>(f.data(), a.shape(0), a.shape(1));
}

std::vector<double> to_real_sequence(py::handle h, const std::string& label) {
  const py::array a = real_array(h, label, 1, "a sequence of real numbers");
  const auto f = as_float64(a);
  return std::vector<double>(f.data(), f.data() + f.size());
}

std::vector<int> to_int_sequence(py::handle h, const std::string& label) {
  const py::array a = as_array(h, label, "a sequence of integers");
  const char k = kind_of(a);
  if (a.ndim() != 1) raise_value(label, "expected a sequence of integers, got shape " + shape_of(a));
  if (a.size() == 0) return {};
  if (k != 'i' && k != 'u') raise_type(label, "a sequence of integers", h);
  std::vector<int> r;
  const py::list items = a.attr("tolist")();
  for (size_t i = 0; i < items.size(); ++i)
    r.push_back(static_cast<int>(to_integer(items[i], label + ", entry " + std::to_string(i),
                                            std::numeric_limits<int>::min(), std::numeric_limits<int>::max())));
  return r;
}

std::vector<std::string> to_string_sequence(py::handle h, const std::string& label) {
  if (PyUnicode_Check(h.ptr()) || !(PyList_Check(h.ptr()) || PyTuple_Check(h.ptr())))
    raise_type(label, "a list of strings", h);
  std::vector<std::string> r;
  const auto seq = py::reinterpret_borrow<py::sequence>(h);
  for (size_t i = 0; i < seq.size(); ++i) r.push_back(to_string(seq[i], label + ", entry " + std::to_string(i)));
  return r;
}

std::map<std::string, double> to_real_dict(py::handle h, const std::string& label) {
  if (!PyDict_Check(h.ptr())) raise_type(label, "a dict of names to real numbers", h);
  std::map<std::string, double> r;
  for (const auto& [key, value] : py::reinterpret_borrow<py::dict>(h)) {
    if (!PyUnicode_Check(key.ptr())) raise_type(label + " key", "a string", key);
    const std::string name = py::cast<std::string>(key);
    r[name] = to_finite_real(value, label + ", entry '" + name + "'");
  }
  return r;
}

void require_size(Eigen::Index size, Eigen::Index expected, const char* name, const std::string& meaning) {
  if (size != expected)
    raise_value(std::string("argument '") + name + "'",
                "has " + std::to_string(size) + " entries, expected " + std::to_string(expected) + " (" + meaning + ")");
}

namespace {
std::string of_model(const orthograsp::Model& m) { return " of model '" + m.name() + "'"; }
}  // namespace

const Eigen::VectorXd& require_coordinates(const orthograsp::Model& m, const Eigen::VectorXd& x, const char* name) {
  require_size(x.size(), m.num_coordinates(), name, "one per coordinate" + of_model(m));
  return x;
}

const Eigen::VectorXd& require_constraint_rows(const orthograsp::Model& m, const Eigen::VectorXd& x,
                                               const char* name) {
  require_size(x.size(), m.num_constraints(), name, "one per constraint row" + of_model(m));
  return x;
}

Eigen::VectorXd onset_or_empty(const orthograsp::Model& m, const std::optional<Eigen::VectorXd>& onset) {
  if (!onset || onset->size() == 0) return Eigen::VectorXd();
  require_size(onset->size(), static_cast<Eigen::Index>(m.contacts().size()), "onset",
               "one onset velocity per contact pair" + of_model(m) + ", or none");
  return *onset;
}

void require_moving_bodies(const orthograsp::Model& m, const char* name) {
  if (m.num_coordinates() == 0)
    raise_value(std::string("argument '") + name + "'",
                "model '" + m.name() + "' has no bodies besides ground: there is nothing to solve for");
}

}  // namespace orthograsp_bindings
