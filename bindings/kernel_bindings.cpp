// Kernel evaluations and assembly from Python (numpy in, numpy out). Every argument is
// checked at this boundary (argument_checks.hpp): kind, size, finiteness.
#include "argument_checks.hpp"
#include "bindings.hpp"
#include "orthograsp/assembly.hpp"
#include "orthograsp/kernel.hpp"

namespace py = pybind11;
using namespace orthograsp;

namespace orthograsp_bindings {

namespace {

using Vec = Eigen::VectorXd;
using OptVec = std::optional<Vec>;
using Names = std::map<std::string, double>;

std::vector<Prescription> parse_prescriptions(const Model& m, const Names& joints, const Names& bodies) {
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

int point_of(const Model& md, const std::string& ref) {
  const PointRef p = parse_point(ref);
  return md.point_index(p.body, p.point);
}

}  // namespace

void bind_kernel(py::module_& m) {
  def_checked(m, "point_position",
              [](const Model& md, const Vec& q, const std::string& point) {
                return point_position(md, require_coordinates(md, q, "q"), point_of(md, point));
              },
              py::arg("model"), py::arg("q"), py::arg("point"), "World position (m) of 'body/point'.");
  def_checked(m, "point_velocity",
              [](const Model& md, const Vec& q, const Vec& v, const std::string& point) {
                return point_velocity(md, require_coordinates(md, q, "q"), require_coordinates(md, v, "v"),
                                      point_of(md, point));
              },
              py::arg("model"), py::arg("q"), py::arg("v"), py::arg("point"));
  def_checked(m, "body_point_position",
              [](const Model& md, const Vec& q, const std::string& body, const Vec& local) {
                require_size(local.size(), 2, "local", "x, y in the body's frame");
                return body_point_position(md, require_coordinates(md, q, "q"), md.body_index(body),
                                           Eigen::Vector2d(local));
              },
              py::arg("model"), py::arg("q"), py::arg("body"), py::arg("local"),
              "World position of a point given in a body's frame.");
  def_checked(m, "joint_coordinates",
              [](const Model& md, const Vec& q) { return joint_coordinates(md, require_coordinates(md, q, "q")); },
              py::arg("model"), py::arg("q"));
  def_checked(m, "joint_rates",
              [](const Model& md, const Vec& q, const Vec& v) {
                return joint_rates(md, require_coordinates(md, q, "q"), require_coordinates(md, v, "v"));
              },
              py::arg("model"), py::arg("q"), py::arg("v"));
  def_checked(m, "cable_length",
              [](const Model& md, const Vec& q, const std::string& name) {
                return cable_length(md, require_coordinates(md, q, "q"), md.force_index(name));
              },
              py::arg("model"), py::arg("q"), py::arg("name"),
              "Length of cable `name` (m): the sum of its segment lengths.");
  def_checked(m, "actuator_force",
              [](const Model& md, const std::string& name, Time t) {
                return actuator_force(md, md.force_index(name), t);
              },
              py::arg("model"), py::arg("name"), py::arg("t"),
              "Force (N) with which point actuator or point force `name` pushes its points apart at time t (a "
              "point actuator's pressure profile at t times its area; t = inf: the final value).");
  def_checked(m, "actuator_torque",
              [](const Model& md, const std::string& name, Time t) {
                return actuator_torque(md, md.force_index(name), t);
              },
              py::arg("model"), py::arg("name"), py::arg("t"),
              "Torque (N m) of joint torque `name` on its joint's kernel coordinate at time t (t = inf: final).");
  def_checked(m, "constraint_time_derivative",
              [](const Model& md, Time t) { return constraint_time_derivative(md, t); }, py::arg("model"),
              py::arg("t"), "Phi_t at time t: -d position/dt on the drives' rows, 0 on the joints'.");
  def_checked(m, "constraint_residual",
              [](const Model& md, const Vec& q, Time t) {
                return constraint_residual(md, require_coordinates(md, q, "q"), t);
              },
              py::arg("model"), py::arg("q"), py::arg("t") = kStaticTime,
              "Phi(q, t): the joints' rows, then the drives' (t = inf, the default: each drive's final value).");
  def_checked(m, "constraint_jacobian",
              [](const Model& md, const Vec& q) { return constraint_jacobian(md, require_coordinates(md, q, "q")); },
              py::arg("model"), py::arg("q"), "Phi_q(q), dense.");
  def_checked(m, "constraint_gamma",
              [](const Model& md, const Vec& q, const Vec& v, Time t) {
                return constraint_gamma(md, require_coordinates(md, q, "q"), require_coordinates(md, v, "v"), t);
              },
              py::arg("model"), py::arg("q"), py::arg("v"), py::arg("t") = kStaticTime,
              "gamma with Phi_q qddot = gamma (at time t for the drives' rows).");
  def_checked(m, "constraint_hessian_contraction",
              [](const Model& md, const Vec& q, const Vec& w) {
                return constraint_hessian_contraction(md, require_coordinates(md, q, "q"),
                                                      require_constraint_rows(md, w, "w"));
              },
              py::arg("model"), py::arg("q"), py::arg("w"), "sum_i w_i Hess Phi_i.");
  def_checked(m, "constraint_velocity_jacobian",
              [](const Model& md, const Vec& q, const Vec& v) {
                return constraint_velocity_jacobian(md, require_coordinates(md, q, "q"),
                                                    require_coordinates(md, v, "v"));
              },
              py::arg("model"), py::arg("q"), py::arg("v"), "d(Phi_q v)/dq.");
  def_checked(m, "mass_diagonal", [](const Model& md) { return mass_diagonal(md); }, py::arg("model"));
  def_checked(m, "kinetic_energy",
              [](const Model& md, const Vec& v) { return kinetic_energy(md, require_coordinates(md, v, "v")); },
              py::arg("model"), py::arg("v"));
  def_checked(m, "potential_energy",
              [](const Model& md, Time t, const Vec& q) {
                return potential_energy(md, t, require_coordinates(md, q, "q"));
              },
              py::arg("model"), py::arg("t"), py::arg("q"));
  def_checked(m, "potential_gradient",
              [](const Model& md, Time t, const Vec& q) {
                return potential_gradient(md, t, require_coordinates(md, q, "q"));
              },
              py::arg("model"), py::arg("t"), py::arg("q"));
  def_checked(m, "potential_hessian",
              [](const Model& md, Time t, const Vec& q) {
                return potential_hessian(md, t, require_coordinates(md, q, "q"));
              },
              py::arg("model"), py::arg("t"), py::arg("q"));
  def_checked(m, "generalized_forces",
              [](const Model& md, Time t, const Vec& q, const Vec& v, const OptVec& onset) {
                return generalized_forces(md, t, require_coordinates(md, q, "q"), require_coordinates(md, v, "v"),
                                          onset_or_empty(md, onset));
              },
              py::arg("model"), py::arg("t"), py::arg("q"), py::arg("v"), py::arg("onset") = py::none(),
              "f(t, q, v) = -grad V + dissipative forces.");
  def_checked(m, "generalized_force_jacobians",
              [](const Model& md, Time t, const Vec& q, const Vec& v, const OptVec& onset) {
                const ForceJacobians J =
                    generalized_force_jacobians(md, t, require_coordinates(md, q, "q"),
                                                require_coordinates(md, v, "v"), onset_or_empty(md, onset));
                return py::make_tuple(J.f, J.dq, J.dv);
              },
              py::arg("model"), py::arg("t"), py::arg("q"), py::arg("v"), py::arg("onset") = py::none(),
              "(f, df/dq, df/dv).");
  def_checked(m, "inequality_values",
              [](const Model& md, const Vec& q) { return inequality_values(md, require_coordinates(md, q, "q")); },
              py::arg("model"), py::arg("q"));
  def_checked(m, "inequality_jacobian",
              [](const Model& md, const Vec& q) { return inequality_jacobian(md, require_coordinates(md, q, "q")); },
              py::arg("model"), py::arg("q"));
  def_checked(m, "inequality_hessian_contraction",
              [](const Model& md, const Vec& q, const Vec& w) {
                require_size(w.size(), static_cast<Eigen::Index>(md.inequalities().size()), "w",
                             "one per inequality of model '" + md.name() + "'");
                return inequality_hessian_contraction(md, require_coordinates(md, q, "q"), w);
              },
              py::arg("model"), py::arg("q"), py::arg("w"));
  def_checked(m, "contact_reports",
              [](const Model& md, Time t, const Vec& q, const OptVec& v, const OptVec& onset) {
                const Vec vv = v ? require_coordinates(md, *v, "v") : Vec::Zero(md.num_coordinates());
                return contact_reports(md, t, require_coordinates(md, q, "q"), vv, onset_or_empty(md, onset));
              },
              py::arg("model"), py::arg("t"), py::arg("q"), py::arg("v") = py::none(), py::arg("onset") = py::none(),
              "Per contact pair: gap, point, normal, tangent, forces, and the case of Eq 6.");
  def_checked(m, "joint_reaction",
              [](const Model& md, const Vec& q, const Vec& lambda, const std::string& joint) {
                return joint_reaction(md, require_coordinates(md, q, "q"), require_constraint_rows(md, lambda, "lam"),
                                      md.joint_index(joint));
              },
              py::arg("model"), py::arg("q"), py::arg("lam"), py::arg("joint"),
              "(Fx, Fy, moment about B's joint point) exerted on the joint's body B.");
  def_checked<Gil::Release>(
      m, "assemble",
      [](const Model& md, const Vec& guess, const Names& joints, const Names& bodies, FiniteReal tolerance,
         int max_iterations, Time t) {
        require_coordinates(md, guess, "guess");
        if (!(tolerance > 0.0)) raise_value("argument 'tolerance'", "must be > 0");
        if (max_iterations < 0) raise_value("argument 'max_iterations'", "must be >= 0");
        AssemblyOptions o;
        o.tolerance = tolerance;
        o.max_iterations = max_iterations;
        o.time = t;
        return assemble(md, guess, parse_prescriptions(md, joints, bodies), o).q;
      },
      py::arg("model"), py::arg("guess"), py::arg("joints") = Names{}, py::arg("bodies") = Names{},
      py::arg("tolerance") = 1e-12, py::arg("max_iterations") = 100, py::arg("t") = kStaticTime,
      "q with Phi(q) = 0 near guess; joints: {name: coordinate}, bodies: {'body.x|y|phi': value}. "
      "Raises AssemblyError when closure cannot be reached.");
  def_checked(m, "project_velocities",
              [](const Model& md, const Vec& q, const Vec& v, const Names& joints, const Names& bodies, Time t) {
                return project_velocities(md, require_coordinates(md, q, "q"), require_coordinates(md, v, "v"),
                                          parse_prescriptions(md, joints, bodies), t);
              },
              py::arg("model"), py::arg("q"), py::arg("v"), py::arg("joints") = Names{}, py::arg("bodies") = Names{},
              py::arg("t") = kStaticTime);
}

}  // namespace orthograsp_bindings
