// Kernel evaluations and assembly from Python (numpy in, numpy out).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "orthograsp/assembly.hpp"
#include "orthograsp/kernel.hpp"

namespace py = pybind11;
using namespace orthograsp;

namespace orthograsp_bindings {

namespace {

using Vec = Eigen::VectorXd;

// State inputs must be finite: a NaN would otherwise flow silently into every result.
const Vec& finite(const Vec& x, const char* what) {
  if (!x.allFinite()) throw ModelError(std::string(what) + " contains NaN or infinity");
  return x;
}

Vec onset_or_empty(const std::optional<Vec>& onset) { return onset ? finite(*onset, "onset") : Vec(); }

std::vector<Prescription> parse_prescriptions(const Model& m, const std::map<std::string, double>& joints,
                                              const std::map<std::string, double>& bodies) {
  std::vector<Prescription> p;
  for (const auto& [name, value] : joints) p.push_back(Prescription::joint(m.joint_index(name), value));
  for (const auto& [key, value] : bodies) {
    // "body.x", "body.y", "body.phi"
    const auto dot = key.rfind('.');
    if (dot == std::string::npos) throw ModelError("body prescription '" + key + "' must be 'body.x|y|phi'");
    const std::string body = key.substr(0, dot), comp = key.substr(dot + 1);
    const int c = comp == "x" ? 0 : comp == "y" ? 1 : comp == "phi" ? 2 : -1;
    if (c < 0) throw ModelError("body prescription '" + key + "': component must be x, y or phi");
    p.push_back(Prescription::body(m.body_index(body), c, value));
  }
  return p;
}

}  // namespace

void bind_kernel(py::module_& m) {
  m.def("point_position",
        [](const Model& md, const Vec& q, const std::string& point) {
          const PointRef p = parse_point(point);
          return point_position(md, finite(q, "q"), md.point_index(p.body, p.point));
        },
        py::arg("model"), py::arg("q"), py::arg("point"), "World position (m) of 'body/point'.");
  m.def("point_velocity",
        [](const Model& md, const Vec& q, const Vec& v, const std::string& point) {
          const PointRef p = parse_point(point);
          return point_velocity(md, finite(q, "q"), finite(v, "v"), md.point_index(p.body, p.point));
        },
        py::arg("model"), py::arg("q"), py::arg("v"), py::arg("point"));
  m.def("body_point_position",
        [](const Model& md, const Vec& q, const std::string& body, const Eigen::Vector2d& local) {
          return body_point_position(md, finite(q, "q"), md.body_index(body), local);
        },
        py::arg("model"), py::arg("q"), py::arg("body"), py::arg("local"),
        "World position of a point given in a body's frame.");
  m.def("joint_coordinates", [](const Model& md, const Vec& q) { return joint_coordinates(md, finite(q, "q")); },
        py::arg("model"), py::arg("q"));
  m.def("joint_rates",
        [](const Model& md, const Vec& q, const Vec& v) { return joint_rates(md, finite(q, "q"), finite(v, "v")); },
        py::arg("model"), py::arg("q"), py::arg("v"));
  m.def("cable_length",
        [](const Model& md, const Vec& q, const std::string& name) {
          return cable_length(md, finite(q, "q"), md.force_index(name));
        },
        py::arg("model"), py::arg("q"), py::arg("name"), "Length of cable `name` (m): the sum of its segment lengths.");
  m.def("constraint_residual", [](const Model& md, const Vec& q) { return constraint_residual(md, finite(q, "q")); },
        py::arg("model"), py::arg("q"), "Phi(q).");
  m.def("constraint_jacobian", [](const Model& md, const Vec& q) { return constraint_jacobian(md, finite(q, "q")); },
        py::arg("model"), py::arg("q"), "Phi_q(q), dense.");
  m.def("constraint_gamma",
        [](const Model& md, const Vec& q, const Vec& v) { return constraint_gamma(md, finite(q, "q"), finite(v, "v")); },
        py::arg("model"), py::arg("q"), py::arg("v"), "gamma with Phi_q qddot = gamma.");
  m.def("constraint_hessian_contraction",
        [](const Model& md, const Vec& q, const Vec& w) {
          return constraint_hessian_contraction(md, finite(q, "q"), finite(w, "w"));
        },
        py::arg("model"), py::arg("q"), py::arg("w"), "sum_i w_i Hess Phi_i.");
  m.def("constraint_velocity_jacobian",
        [](const Model& md, const Vec& q, const Vec& v) {
          return constraint_velocity_jacobian(md, finite(q, "q"), finite(v, "v"));
        },
        py::arg("model"), py::arg("q"), py::arg("v"), "d(Phi_q v)/dq.");
  m.def("mass_diagonal", &mass_diagonal, py::arg("model"));
  m.def("kinetic_energy", [](const Model& md, const Vec& v) { return kinetic_energy(md, finite(v, "v")); },
        py::arg("model"), py::arg("v"));
  m.def("potential_energy",
        [](const Model& md, double t, const Vec& q) { return potential_energy(md, t, finite(q, "q")); },
        py::arg("model"), py::arg("t"), py::arg("q"));
  m.def("potential_gradient",
        [](const Model& md, double t, const Vec& q) { return potential_gradient(md, t, finite(q, "q")); },
        py::arg("model"), py::arg("t"), py::arg("q"));
  m.def("potential_hessian",
        [](const Model& md, double t, const Vec& q) { return potential_hessian(md, t, finite(q, "q")); },
        py::arg("model"), py::arg("t"), py::arg("q"));
  m.def("generalized_forces",
        [](const Model& md, double t, const Vec& q, const Vec& v, const std::optional<Vec>& onset) {
          return generalized_forces(md, t, finite(q, "q"), finite(v, "v"), onset_or_empty(onset));
        },
        py::arg("model"), py::arg("t"), py::arg("q"), py::arg("v"), py::arg("onset") = py::none(),
        "f(t, q, v) = -grad V + dissipative forces.");
  m.def("generalized_force_jacobians",
        [](const Model& md, double t, const Vec& q, const Vec& v, const std::optional<Vec>& onset) {
          const ForceJacobians J = generalized_force_jacobians(md, t, finite(q, "q"), finite(v, "v"), onset_or_empty(onset));
          return py::make_tuple(J.f, J.dq, J.dv);
        },
        py::arg("model"), py::arg("t"), py::arg("q"), py::arg("v"), py::arg("onset") = py::none(),
        "(f, df/dq, df/dv).");
  m.def("inequality_values", [](const Model& md, const Vec& q) { return inequality_values(md, finite(q, "q")); },
        py::arg("model"), py::arg("q"));
  m.def("inequality_jacobian", [](const Model& md, const Vec& q) { return inequality_jacobian(md, finite(q, "q")); },
        py::arg("model"), py::arg("q"));
  m.def("inequality_hessian_contraction",
        [](const Model& md, const Vec& q, const Vec& w) {
          return inequality_hessian_contraction(md, finite(q, "q"), finite(w, "w"));
        },
        py::arg("model"), py::arg("q"), py::arg("w"));
  m.def("contact_reports",
        [](const Model& md, double t, const Vec& q, const std::optional<Vec>& v, const std::optional<Vec>& onset) {
          const Vec vv = v ? finite(*v, "v") : Vec::Zero(md.num_coordinates());
          return contact_reports(md, t, finite(q, "q"), vv, onset_or_empty(onset));
        },
        py::arg("model"), py::arg("t"), py::arg("q"), py::arg("v") = py::none(), py::arg("onset") = py::none(),
        "Per contact pair: gap, point, normal, tangent, forces, and the case of Eq 6.");
  m.def("joint_reaction",
        [](const Model& md, const Vec& q, const Vec& lambda, const std::string& joint) {
          return joint_reaction(md, finite(q, "q"), finite(lambda, "lambda"), md.joint_index(joint));
        },
        py::arg("model"), py::arg("q"), py::arg("lam"), py::arg("joint"),
        "(Fx, Fy, moment about B's joint point) exerted on the joint's body B.");
  m.def("assemble",
        [](const Model& md, const Vec& guess, const std::map<std::string, double>& joints,
           const std::map<std::string, double>& bodies, double tolerance, int max_iterations) {
          AssemblyOptions o;
          o.tolerance = tolerance;
          o.max_iterations = max_iterations;
          const auto p = parse_prescriptions(md, joints, bodies);
          AssemblyResult r;
          {
            py::gil_scoped_release release;
            r = assemble(md, guess, p, o);
          }
          return r.q;
        },
        py::arg("model"), py::arg("guess"), py::arg("joints") = std::map<std::string, double>{},
        py::arg("bodies") = std::map<std::string, double>{}, py::arg("tolerance") = 1e-12,
        py::arg("max_iterations") = 100,
        "q with Phi(q) = 0 near guess; joints: {name: coordinate}, bodies: {'body.x|y|phi': value}. "
        "Raises AssemblyError when closure cannot be reached.");
  m.def("project_velocities",
        [](const Model& md, const Vec& q, const Vec& v, const std::map<std::string, double>& joints,
           const std::map<std::string, double>& bodies) {
          return project_velocities(md, finite(q, "q"), finite(v, "v"), parse_prescriptions(md, joints, bodies));
        },
        py::arg("model"), py::arg("q"), py::arg("v"), py::arg("joints") = std::map<std::string, double>{},
        py::arg("bodies") = std::map<std::string, double>{});
}

}  // namespace orthograsp_bindings
