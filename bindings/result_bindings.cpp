// Solver results as read-only Python objects.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "orthograsp/result.hpp"

namespace py = pybind11;
using namespace orthograsp;

namespace orthograsp_bindings {

void bind_result(py::module_& m) {
  py::class_<ContactReport>(m, "ContactReport", "One contact pair's state (SI units, world frame).")
      .def_readonly("name", &ContactReport::name)
      .def_readonly("pair", &ContactReport::pair)
      .def_readonly("gap", &ContactReport::gap)
      .def_readonly("indentation", &ContactReport::indentation)
      .def_readonly("indentation_rate", &ContactReport::indentation_rate)
      .def_readonly("tangential_velocity", &ContactReport::tangential_velocity)
      .def_readonly("normal_force", &ContactReport::normal_force)
      .def_readonly("tangential_force", &ContactReport::tangential_force)
      .def_readonly("point", &ContactReport::point)
      .def_readonly("normal", &ContactReport::normal)
      .def_readonly("tangent", &ContactReport::tangent)
      .def_readonly("segment_case", &ContactReport::segment_case, "0: end A, 1: interior, 2: end B (Eq 6)")
      .def_readonly("along", &ContactReport::along)
      .def_property_readonly("active", &ContactReport::active)
      .def("__repr__", [](const ContactReport& r) {
        return "<ContactReport '" + r.name + "' gap=" + std::to_string(r.gap) + " F_N=" +
               std::to_string(r.normal_force) + ">";
      });
  py::class_<JointReaction>(m, "JointReaction")
      .def_readonly("joint", &JointReaction::joint)
      .def_readonly("force_moment", &JointReaction::force_moment, "(Fx, Fy, M) on body B, N and N m");
  py::class_<Event>(m, "Event")
      .def_readonly("time", &Event::time)
      .def_readonly("kind", &Event::kind)
      .def_readonly("name", &Event::name)
      .def_readonly("index", &Event::index)
      .def_readonly("velocity", &Event::velocity)
      .def("__repr__", [](const Event& e) {
        return "<Event " + e.kind + " '" + e.name + "' t=" + std::to_string(e.time) + ">";
      });
  py::class_<History>(m, "History")
      .def_readonly("t", &History::t)
      .def_readonly("q", &History::q)
      .def_readonly("v", &History::v)
      .def_readonly("kinetic_energy", &History::kinetic_energy);
  py::class_<Stability>(m, "Stability")
      .def_readonly("evaluated", &Stability::evaluated)
      .def_readonly("stable", &Stability::stable)
      .def_readonly("min_eigenvalue", &Stability::min_eigenvalue)
      .def_readonly("null_space_dimension", &Stability::null_space_dimension)
      .def_readonly("verdict", &Stability::verdict);
  py::class_<Minimum>(m, "Minimum")
      .def_readonly("q", &Minimum::q)
      .def_readonly("energy", &Minimum::energy)
      .def_readonly("kkt_residual", &Minimum::kkt_residual)
      .def_readonly("holds_object", &Minimum::holds_object)
      .def_readonly("stability", &Minimum::stability)
      .def_readonly("starts", &Minimum::starts)
      .def_readonly("hold_force", &Minimum::hold_force)
      .def_readonly("grasp", &Minimum::grasp, "GraspEvaluation at q");
  py::class_<Result>(m, "Result", "What a solver returns (static and dynamic alike).")
      .def_readonly("status", &Result::status)
      .def_readonly("success", &Result::success)
      .def_readonly("reason", &Result::reason)
      .def_readonly("time", &Result::time)
      .def_readonly("q", &Result::q)
      .def_readonly("v", &Result::v)
      .def_readonly("lam", &Result::lambda, "Lagrange multipliers of Phi")
      .def_readonly("contacts", &Result::contacts)
      .def_readonly("reactions", &Result::reactions)
      .def_readonly("statistics", &Result::statistics)
      .def_readonly("wall_time", &Result::wall_time)
      .def_readonly("events", &Result::events)
      .def_readonly("history", &Result::history)
      .def_readonly("stability", &Result::stability)
      .def_readonly("minima", &Result::minima)
      .def_readonly("grasp", &Result::grasp, "GraspEvaluation at q (verdict NoObjectDeclared without a rule)")
      .def("__repr__", [](const Result& r) {
        return "<Result " + r.status + ": " + r.reason + ">";
      });
}

}  // namespace orthograsp_bindings
