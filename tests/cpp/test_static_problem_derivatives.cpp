// The scaled static problem's derivatives (what Ipopt and SLSQP see) against central
// finite differences of its own values, on a four-bar with a spring, an actuator, a
// contact in the interior and near the end of its segment, and inequalities of every kind.
//
// Tolerance: |analytic - FD| <= 1e-6 * (1 + max|analytic|), FD step 1e-6 in the scaled
// variables, Richardson-extrapolated (O(h^4)).
#include "checks.hpp"
#include "finite_differences.hpp"
#include "models.hpp"
#include "orthograsp/assembly.hpp"
#include "static/problem.hpp"

using namespace orthograsp;
using fixtures::pt;

namespace {

ModelSpec loaded_four_bar() {
  ModelSpec s = fixtures::four_bar();
  s.bodies.push_back({"disk", 0.05, 1e-5, {0.0, 0.0}});
  s.points.push_back(pt("disk", "c", 0.0, 0.0));
  s.points.push_back(pt("ground", "P", -0.03, 0.04));
  ForceSpec spring;
  spring.name = "spring";
  spring.type = ForceType::JointSpringDamper;
  spring.joint = "D";
  spring.stiffness = 0.5;
  spring.rest = 1.3;
  s.forces.push_back(spring);
  ForceSpec cyl;
  cyl.name = "cylinder";
  cyl.type = ForceType::PointActuator;
  cyl.a = {"ground", "P"};
  cyl.b = {"coupler", "tip"};
  cyl.area = 1e-5;
  cyl.pressure.value = 2e5;
  s.forces.push_back(cyl);
  s.shapes = {{"disk_shape", "disk", ShapeType::Circle, {0, 0}, {0, 0}, 0.01},
              {"coupler_seg", "coupler", ShapeType::Segment, {0.0, -0.002}, {0.07, -0.002}, 0.0}};
  ContactSpec c;
  c.name = "c";
  c.circle = "disk_shape";
  c.segment = "coupler_seg";
  c.law.stiffness = 1e7;
  s.contacts = {c};
  s.joints[0].lower = -3.0;
  s.joints[0].upper = 3.0;
  InequalitySpec d;
  d.name = "clearance";
  d.type = InequalityType::PointLineDistance;
  d.p1 = {"ground", "O"};
  d.p2 = {"ground", "D"};
  d.p3 = {"coupler", "tip"};
  d.lower = 0.0;
  InequalitySpec t;
  t.name = "branch";
  t.type = InequalityType::TurnSine;
  t.p1 = {"crank", "base"};
  t.p2 = {"coupler", "base"};
  t.p3 = {"rocker", "base"};
  t.upper = 1.0;
  InequalitySpec g;
  g.name = "gap";
  g.type = InequalityType::ContactGap;
  g.contact = "c";
  g.lower = -1e-3;
  s.inequalities = {d, t, g};
  return s;
}

using fd::jacobian;
double rel(const MatrixXd& a, const MatrixXd& b) { return fd::relative_error(a, b); }

}  // namespace

TEST(StaticProblemDerivatives, ScaledProblemDerivativesMatchFiniteDifferences) {
  const Model m(loaded_four_bar());
  VectorXd guess = VectorXd::Zero(m.num_coordinates());
  guess << 0.01, 0.005, 0.5, 0.045, 0.03, 0.2, 0.06, 0.025, 1.5, 0.0, 0.0, 0.0;
  const VectorXd q_closed = assemble(m, guess, {Prescription::joint(0, 0.5)}).q;
  for (double along : {0.4, 0.002, 0.998}) {
    VectorXd q = q_closed;
    // Place the disk 0.2 mm into the coupler's segment at `along` (interior and both ends).
    const Shape& seg = m.shapes()[1];
    const Eigen::Vector2d a = body_point_position(m, q, seg.body, seg.a + m.bodies()[seg.body].com);
    const Eigen::Vector2d b = body_point_position(m, q, seg.body, seg.b + m.bodies()[seg.body].com);
    const Eigen::Vector2d u = (b - a).normalized(), n(u.y(), -u.x());  // below the coupler
    const Eigen::Vector2d c = a + along * (b - a) + (0.01 - 2e-4) * n;
    const int cd = m.bodies()[m.body_index("disk")].coordinate;
    q[cd] = c.x();
    q[cd + 1] = c.y();
    CHECK(contact_reports(m, kInf, q, VectorXd::Zero(q.size()), VectorXd())[0].active());

    const StaticProblem p(m, q, {cd + 2}, 1e-3, 0.01);
    CHECK(p.num_variables() == m.num_coordinates() - 1);
    // A point off the start, off the constraint manifold.
    VectorXd x = p.variables(q) + VectorXd::LinSpaced(p.num_variables(), -0.05, 0.05);
    const std::string where = " at along = " + std::to_string(along);
    const double eg = rel(p.objective_gradient(x).transpose(),
                          jacobian([&](const VectorXd& y) { return VectorXd::Constant(1, p.objective(y)); }, x));
    CHECK(eg <= 1e-6) << "objective gradient" + where + ": " + std::to_string(eg);
    const double ej = rel(p.equality_jacobian(x), jacobian([&](const VectorXd& y) { return p.equalities(y); }, x));
    CHECK(ej <= 1e-6) << "equality Jacobian" + where + ": " + std::to_string(ej);
    const double ei = rel(p.inequality_jacobian(x), jacobian([&](const VectorXd& y) { return p.inequalities(y); }, x));
    CHECK(ei <= 1e-6) << "inequality Jacobian" + where + ": " + std::to_string(ei);
    // With a constant load's work in the objective (the escape force's warm solves).
    StaticProblem loaded(m, q, {cd + 2}, 1e-3, 0.01);
    loaded.set_load_work(VectorXd::LinSpaced(loaded.num_variables(), 0.3, -0.2));
    const double ew = rel(loaded.objective_gradient(x).transpose(),
                          jacobian([&](const VectorXd& y) { return VectorXd::Constant(1, loaded.objective(y)); }, x));
    CHECK(ew <= 1e-6) << "objective gradient with a load's work" + where + ": " + std::to_string(ew);
    CHECK(rel(loaded.objective_gradient(x) - p.objective_gradient(x),
              -VectorXd::LinSpaced(loaded.num_variables(), 0.3, -0.2)) <= 1e-12);
    // Hessian of the Lagrangian sigma f + lambda.g + mu.h against FD of its gradient.
    const double sigma = 0.7;
    const VectorXd lambda = VectorXd::LinSpaced(p.num_equalities(), -1.0, 1.5);
    const VectorXd mu = VectorXd::LinSpaced(p.num_inequalities(), 0.5, -0.8);
    auto lagrangian_gradient = [&](const VectorXd& y) -> VectorXd {
      return sigma * p.objective_gradient(y) + p.equality_jacobian(y).transpose() * lambda +
             p.inequality_jacobian(y).transpose() * mu;
    };
    const MatrixXd H = p.lagrangian_hessian(x, sigma, lambda, mu);
    const double eh = rel(H, jacobian(lagrangian_gradient, x));
    CHECK(eh <= 1e-6) << "Lagrangian Hessian" + where + ": " + std::to_string(eh);
    CHECK(rel(H, H.transpose()) <= 1e-12);
    // The declared sparsity covers every nonzero of the Hessian's lower triangle.
    MatrixXd pattern = MatrixXd::Zero(H.rows(), H.cols());
    for (const auto& [i, j] : p.hessian_structure()) pattern(i, j) = pattern(j, i) = 1.0;
    double uncovered = 0.0;
    for (int i = 0; i < H.rows(); ++i)
      for (int j = 0; j < H.cols(); ++j)
        if (pattern(i, j) == 0.0) uncovered = std::max(uncovered, std::abs(H(i, j)));
    CHECK(uncovered == 0.0);
  }
}
