// The grasp rule (grasp.hpp): declared on a ModelSpec, evaluated at a state.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "argument_checks.hpp"
#include "bindings.hpp"
#include "orthograsp/grasp.hpp"
#include "orthograsp/model.hpp"

namespace py = pybind11;
using namespace orthograsp;

namespace orthograsp_bindings {

namespace {

py::dict groups_dict(const GraspRule& r) {
  py::dict d;  // insertion-ordered, as declared
  for (const GraspGroup& g : r.required_groups) d[py::str(g.name)] = g.contacts;
  return d;
}

}  // namespace

void bind_grasp(py::module_& m) {
  py::enum_<GraspVerdict>(m, "GraspVerdict", "Why a state holds the object or not (grasp.hpp).")
      .value("Holds", GraspVerdict::Holds)
      .value("NoObjectDeclared", GraspVerdict::NoObjectDeclared)
      .value("NothingTouches", GraspVerdict::NothingTouches)
      .value("MissingGroup", GraspVerdict::MissingGroup)
      .value("Unbalanced", GraspVerdict::Unbalanced);

  py::class_<GraspRule>(m, "GraspRule", "What holding the object means; set with ModelSpec.set_grasp_rule.")
      .def_readonly("object_body", &GraspRule::object_body)
      .def_property_readonly("groups", &groups_dict, "group name -> contact names (each group needs a touching one)")
      .def_readonly("contact_force_threshold", &GraspRule::contact_force_threshold, "N")
      .def_readonly("net_force_ratio", &GraspRule::net_force_ratio);

  py::class_<GraspEvaluation>(m, "GraspEvaluation", "The grasp rule at one state.")
      .def_readonly("verdict", &GraspEvaluation::verdict)
      .def_readonly("holds", &GraspEvaluation::holds)
      .def_readonly("hold_force", &GraspEvaluation::hold_force, "N, sum of normal forces on the object")
      .def_readonly("net_force", &GraspEvaluation::net_force, "N, net contact force on the object (world)")
      .def_readonly("net_moment", &GraspEvaluation::net_moment,
                    "N m, a non-circular object's net moment about its centre of mass (0 for circles)")
      .def_readonly("touching", &GraspEvaluation::touching, "contacts on the object above the threshold")
      .def_readonly("missing_groups", &GraspEvaluation::missing_groups)
      .def_readonly("explanation", &GraspEvaluation::explanation)
      .def("to_dict",
           [](const GraspEvaluation& e) {
             py::dict d;
             d["verdict"] = grasp_verdict_name(e.verdict);
             d["holds"] = e.holds;
             d["hold_force_N"] = e.hold_force;
             d["net_force_N"] = std::vector<double>{e.net_force.x(), e.net_force.y()};
             d["touching"] = e.touching;
             d["missing_groups"] = e.missing_groups;
             d["explanation"] = e.explanation;
             return d;
           },
           "Plain-data form (verdict as its snake_case name) for JSON.")
      .def("__repr__", [](const GraspEvaluation& e) {
        return std::string("<GraspEvaluation ") + grasp_verdict_name(e.verdict) + ": " + e.explanation + ">";
      });

  CheckedScope(py::reinterpret_borrow<py::class_<ModelSpec>>(m.attr("ModelSpec")))
      .def(
          "set_grasp_rule",
          [](ModelSpec& s, const std::string& object_body, const py::dict& groups, double threshold, double ratio) {
            GraspRule r;
            r.object_body = object_body;
            for (const auto& item : groups) {
              GraspGroup g;
              g.name = to_string(item.first, "argument 'groups' key");
              g.contacts = to_string_sequence(item.second, "argument 'groups', entry '" + g.name + "'");
              r.required_groups.push_back(std::move(g));
            }
            r.contact_force_threshold = threshold;
            r.net_force_ratio = ratio;
            s.grasp = std::move(r);  // validated when the Model is built
          },
          py::arg("object_body"), py::arg("groups"), py::arg("contact_force_threshold") = 0.5,
          py::arg("net_force_ratio") = 0.01,
          "The grasp rule: the object body; groups {name: [contact, ...]}, each needing a contact above "
          "contact_force_threshold (N); |net contact force| <= net_force_ratio x F_hold. Checked by Model(spec).")
      .def_property_readonly("grasp", [](const ModelSpec& s) { return s.grasp; });
  auto model = py::reinterpret_borrow<py::class_<Model>>(m.attr("Model"));
  model.def_property_readonly("grasp", &Model::grasp, "the grasp rule (GraspRule)");

  CheckedScope(m).def(
      "evaluate_grasp",
      [](const Model& md, Time t, const Eigen::VectorXd& q, const std::optional<Eigen::VectorXd>& v,
         const std::optional<Eigen::VectorXd>& onset) {
        require_coordinates(md, q, "q");
        if (v) require_coordinates(md, *v, "v");
        const Eigen::VectorXd vv = v ? *v : Eigen::VectorXd::Zero(q.size());
        return evaluate_grasp(md, t, q, vv, onset_or_empty(md, onset));
      },
      py::arg("model"), py::arg("t"), py::arg("q"), py::arg("v") = py::none(), py::arg("onset") = py::none(),
      "The model's grasp rule at (t, q), at velocity v (default zero) and with the contacts' onset velocities "
      "(one per contact pair; default none: the laws' floor): verdict, F_hold, net force, touching contacts.");
}

}  // namespace orthograsp_bindings
