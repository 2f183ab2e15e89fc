// SpringCurve: a joint spring's fitted characteristic, for the loader's tabulation check
// and for reading a profile spring's force, energy and stiffness at given coordinates.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <vector>

#include "bindings.hpp"
#include "orthograsp/model.hpp"
#include "orthograsp/spring_curve.hpp"

namespace py = pybind11;
using namespace orthograsp;

namespace orthograsp_bindings {

namespace {

template <class Fn>
std::vector<double> each(const std::vector<double>& s, Fn&& fn) {
  std::vector<double> out(s.size());
  for (size_t i = 0; i < s.size(); ++i) out[i] = fn(s[i]);
  return out;
}

}  // namespace

void bind_spring_curve(py::module_& m) {
  py::class_<SpringCurve>(m, "SpringCurve",
                          "A joint spring's characteristic: the resisting force f(s) through a table, PCHIP "
                          "(Fritsch-Carlson shape-preserving cubic Hermite), linear beyond the ends; energy V its "
                          "exact integral (0 at the first knot).")
      .def(py::init([](const std::vector<double>& coordinate, const std::vector<double>& force) {
             try {
               return SpringCurve::fit(coordinate, force);
             } catch (const std::invalid_argument& e) {
               throw ModelError(e.what());
             }
           }),
           py::arg("coordinate"), py::arg("force"))
      .def_readonly("coordinate", &SpringCurve::coordinate)
      .def_readonly("force_values", &SpringCurve::force)
      .def_readonly("slope", &SpringCurve::slope)
      .def_readonly("energy_values", &SpringCurve::energy)
      .def("force", [](const SpringCurve& c, double s) { return c.force_at(s); }, py::arg("s"))
      .def("force", [](const SpringCurve& c, const std::vector<double>& s) {
             return each(s, [&c](double x) { return c.force_at(x); });
           }, py::arg("s"))
      .def("energy", [](const SpringCurve& c, double s) { return c.energy_at(s); }, py::arg("s"))
      .def("energy", [](const SpringCurve& c, const std::vector<double>& s) {
             return each(s, [&c](double x) { return c.energy_at(x); });
           }, py::arg("s"))
      .def("stiffness", [](const SpringCurve& c, double s) { return c.stiffness_at(s); }, py::arg("s"))
      .def("stiffness", [](const SpringCurve& c, const std::vector<double>& s) {
             return each(s, [&c](double x) { return c.stiffness_at(x); });
           }, py::arg("s"));
}

}  // namespace orthograsp_bindings
