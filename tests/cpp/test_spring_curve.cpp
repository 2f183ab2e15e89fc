// A joint spring with a measured characteristic (SpringCurve, PCHIP): the curve's force is
// its energy's derivative and its stiffness the force's, checked by central differences
// inside pieces, next to every knot and in both extrapolated zones; the kernel's gradient,
// Hessian and generalized force of a profile spring on a revolute and a prismatic joint
// against differences of its energy; a linear table reproduces the linear spring to
// round-off; shape preservation; bad tables rejected with the index named.
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "checks.hpp"
#include "finite_differences.hpp"
#include "models.hpp"
#include "orthograsp/kernel.hpp"
#include "orthograsp/model.hpp"
#include "orthograsp/spring_curve.hpp"
#include "orthograsp/static_time.hpp"

using namespace orthograsp;
using fixtures::pt;

namespace {

// A contracture-like characteristic: soft, then a steep rise (N m at rad), unequal spacing.
const std::vector<double> kAngle = {-0.3, 0.0, 0.4, 0.9, 1.05, 1.2, 1.5};
const std::vector<double> kTorque = {-0.06, 0.0, 0.05, 0.11, 0.25, 0.6, 1.8};

double central(const std::function<double(double)>& fn, double s, double h) {
  auto c = [&](double step) { return (fn(s + step) - fn(s - step)) / (2.0 * step); };
  return (4.0 * c(h / 2) - c(h)) / 3.0;
}

// Points inside every piece, a step either side of every knot, and in both outer zones.
std::vector<double> probe_points(const std::vector<double>& x) {
  std::vector<double> s = {x.front() - 0.5, x.front() - 1e-4, x.back() + 1e-4, x.back() + 0.7};
  for (size_t k = 0; k < x.size(); ++k) {
    s.push_back(x[k] - 1e-4);
    s.push_back(x[k] + 1e-4);
    if (k + 1 < x.size()) s.push_back(0.3 * x[k] + 0.7 * x[k + 1]);
  }
  return s;
}

// One body on a revolute joint and one on a prismatic joint, each with a profile spring.
ModelSpec profile_model(bool linear_table) {
  ModelSpec s;
  s.bodies = {{"arm", 0.05, 2e-5, {0.03, 0.004}}, {"slider", 0.03, 1e-5, {0.01, 0.0}}};
  s.points = {pt("ground", "O", 0, 0), pt("arm", "base", 0, 0), pt("ground", "S", 0.1, -0.05),
              pt("slider", "base", 0, 0)};
  JointSpec pri;
  pri.name = "slide";
  pri.type = JointType::Prismatic;
  pri.a = {"ground", "S"};
  pri.b = {"slider", "base"};
  pri.axis = {1.0, 0.2};
  pri.angle = 0.1;
  s.joints = {fixtures::revolute("hinge", "ground", "O", "arm", "base"), pri};
  ForceSpec f;
  f.name = "hinge_spring";
  f.type = ForceType::JointSpringDamper;
  f.joint = "hinge";
  f.damping = 0.01;
  if (linear_table) {
    f.profile_coordinate = {-0.4, 0.1, 0.25, 0.9};
    for (double a : f.profile_coordinate) f.profile_force.push_back(0.7 * (a + 0.3));
  } else {
    f.profile_coordinate = kAngle;
    f.profile_force = kTorque;
  }
  s.forces.push_back(f);
  f = ForceSpec{};
  f.name = "slide_spring";
  f.type = ForceType::JointSpringDamper;
  f.joint = "slide";
  f.profile_coordinate = {0.0, 0.004, 0.006, 0.012};
  f.profile_force = linear_table ? std::vector<double>{-1.2, 0.0, 0.6, 2.4} : std::vector<double>{-2.0, 0.0, 0.3, 9.0};
  s.forces.push_back(f);
  return s;
}

// The state with hinge angle a and slide coordinate d (joints closed exactly).
Eigen::VectorXd state(double a, double d) {
  Eigen::VectorXd q(6);
  const Eigen::Vector2d com_arm = Eigen::Rotation2Dd(a) * Eigen::Vector2d(0.03, 0.004);
  const double phi = 0.1;
  const Eigen::Vector2d u = Eigen::Vector2d(1.0, 0.2).normalized();
  const Eigen::Vector2d base = Eigen::Vector2d(0.1, -0.05) + d * u;
  const Eigen::Vector2d com_sl = base + Eigen::Rotation2Dd(phi) * Eigen::Vector2d(0.01, 0.0);
  q << com_arm.x(), com_arm.y(), a, com_sl.x(), com_sl.y(), phi;
  return q;
}

}  // namespace

TEST(SpringCurve, ForceIsEnergyDerivativeAndStiffnessIsForceDerivative) {
  const SpringCurve c = SpringCurve::fit(kAngle, kTorque);
  for (double s : probe_points(kAngle)) {
    const double f = c.force_at(s), k = c.stiffness_at(s);
    CHECK_NEAR(central([&](double x) { return c.energy_at(x); }, s, 1e-6), f, 1e-8 * (1.0 + std::abs(f))) << "s " << s;
    CHECK_NEAR(central([&](double x) { return c.force_at(x); }, s, 1e-6), k, 1e-6 * (1.0 + std::abs(k))) << "s " << s;
  }
}

TEST(SpringCurve, InterpolatesC1AndExtrapolatesWithTheEndSlope) {
  const SpringCurve c = SpringCurve::fit(kAngle, kTorque);
  for (size_t k = 0; k < kAngle.size(); ++k) {
    CHECK_DOUBLE_EQ(c.force_at(kAngle[k]), kTorque[k]) << "knot " << k;
    const double e = 1e-9;  // force and stiffness continuous across the knot
    CHECK_NEAR(c.force_at(kAngle[k] - e), c.force_at(kAngle[k] + e), 1e-7) << "knot " << k;
    CHECK_NEAR(c.stiffness_at(kAngle[k] - e), c.stiffness_at(kAngle[k] + e), 1e-6) << "knot " << k;
  }
  // beyond the table: force linear with the end slope, energy its integral
  for (double d : {0.1, 0.8}) {
    const double lo = kAngle.front(), hi = kAngle.back();
    CHECK_NEAR(c.force_at(hi + d), kTorque.back() + c.slope.back() * d, 1e-12);
    CHECK_NEAR(c.force_at(lo - d), kTorque.front() - c.slope.front() * d, 1e-12);
    CHECK_NEAR(c.energy_at(hi + d), c.energy.back() + kTorque.back() * d + 0.5 * c.slope.back() * d * d, 1e-12);
    CHECK_NEAR(c.stiffness_at(hi + d), c.slope.back(), 1e-12);
  }
  CHECK_EQ(c.energy.front(), 0.0);
}

TEST(SpringCurve, MonotoneDataGiveAMonotoneCurveWithoutOvershoot) {
  const SpringCurve c = SpringCurve::fit(kAngle, kTorque);
  for (size_t k = 0; k + 1 < kAngle.size(); ++k) {
    double last = c.force_at(kAngle[k]);
    for (int i = 1; i <= 200; ++i) {
      const double s = kAngle[k] + (kAngle[k + 1] - kAngle[k]) * i / 200.0;
      const double f = c.force_at(s);
      CHECK(f >= last - 1e-15 && f <= kTorque[k + 1] + 1e-15) << "piece " << k << " at " << s;
      last = f;
    }
  }
  // a plateau stays flat: no wiggle between equal values
  const SpringCurve p = SpringCurve::fit({0.0, 1.0, 2.0, 3.0}, {0.0, 1.0, 1.0, 2.0});
  for (int i = 0; i <= 50; ++i) CHECK_NEAR(p.force_at(1.0 + i / 50.0), 1.0, 1e-15);
}

TEST(SpringCurve, KernelDerivativesOfAProfileSpringOnRevoluteAndPrismaticJoints) {
  const Model m(profile_model(false));
  const std::vector<std::pair<double, double>> states = {
      {-0.9, -0.01},  {-0.3001, 0.0039}, {-0.2999, 0.0041}, {0.2, 0.005},   {0.9001, 0.0061},
      {1.0499, 0.0119}, {1.2, 0.008},    {1.5001, 0.0121},  {2.3, 0.03},    {0.95, 0.0005}};
  for (const auto& [a, d] : states) {
    const Eigen::VectorXd q = state(a, d);
    const Eigen::VectorXd g = potential_gradient(m, kStaticTime, q);
    const Eigen::MatrixXd gfd = fd::jacobian(
        [&](const Eigen::VectorXd& x) { return Eigen::VectorXd::Constant(1, potential_energy(m, kStaticTime, x)); }, q);
    CHECK_LE(fd::relative_error(g.transpose(), gfd), 1e-6) << "grad V at " << a << ", " << d;
    const Eigen::MatrixXd H = potential_hessian(m, kStaticTime, q);
    const Eigen::MatrixXd Hfd =
        fd::jacobian([&](const Eigen::VectorXd& x) { return potential_gradient(m, kStaticTime, x); }, q);
    CHECK_LE(fd::relative_error(H, Hfd), 1e-6) << "Hess V at " << a << ", " << d;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(q.size());
    const Eigen::VectorXd f0 = generalized_forces(m, kStaticTime, q, zero, Eigen::VectorXd::Zero(0));
    CHECK_LE(fd::relative_error(f0, -g), 1e-14) << "f(q, 0) = -grad V at " << a << ", " << d;
    // on the hinge's coordinate the generalized force is minus the curve's resisting torque
    const Eigen::VectorXd jc = joint_coordinates(m, q);
    CHECK_NEAR(jc[0], a, 1e-12);
    CHECK_NEAR(g[2], m.forces()[0].curve.force_at(a), 1e-12) << "dV/dphi at " << a;
    CHECK_NEAR(H(2, 2), m.forces()[0].curve.stiffness_at(a), 1e-9) << "d2V/dphi2 at " << a;
  }
}

TEST(SpringCurve, ALinearTableIsTheLinearSpringToRoundOff) {
  const Model profile(profile_model(true));
  ModelSpec spec = profile_model(true);
  spec.forces[0].profile_coordinate.clear();
  spec.forces[0].profile_force.clear();
  spec.forces[0].stiffness = 0.7;
  spec.forces[0].rest = -0.3;
  spec.forces[1].profile_coordinate.clear();
  spec.forces[1].profile_force.clear();
  spec.forces[1].stiffness = 300.0;
  spec.forces[1].rest = 0.004;
  const Model linear(spec);
  const Eigen::VectorXd q_ref = state(0.1, 0.004);
  for (const auto& [a, d] : std::vector<std::pair<double, double>>{{-1.0, -0.02}, {-0.35, 0.001}, {0.1, 0.005},
                                                                   {0.25, 0.006}, {0.6, 0.0099}, {2.0, 0.05}}) {
    const Eigen::VectorXd q = state(a, d);
    const Eigen::VectorXd gp = potential_gradient(profile, kStaticTime, q), gl = potential_gradient(linear, kStaticTime, q);
    CHECK_LE((gp - gl).cwiseAbs().maxCoeff(), 1e-13 * (1.0 + gl.cwiseAbs().maxCoeff())) << a << ", " << d;
    const Eigen::MatrixXd Hp = potential_hessian(profile, kStaticTime, q), Hl = potential_hessian(linear, kStaticTime, q);
    CHECK_LE((Hp - Hl).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + Hl.cwiseAbs().maxCoeff())) << a << ", " << d;
    // energies agree up to the constant of the profile's zero (its first knot)
    const double dp = potential_energy(profile, kStaticTime, q) - potential_energy(profile, kStaticTime, q_ref);
    const double dl = potential_energy(linear, kStaticTime, q) - potential_energy(linear, kStaticTime, q_ref);
    CHECK_NEAR(dp, dl, 1e-14 * (1.0 + std::abs(dl))) << a << ", " << d;
  }
}

TEST(SpringCurve, BadTablesAreRejectedNamingTheIndex) {
  auto message = [](const std::vector<double>& x, const std::vector<double>& y) -> std::string {
    try {
      SpringCurve::fit(x, y);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  CHECK(message({0.0}, {1.0}).find("at least 2 points") != std::string::npos);
  CHECK(message({0.0, 1.0}, {1.0}).find("2 coordinates but 1 forces") != std::string::npos);
  CHECK(message({0.0, 1.0, 1.0}, {0, 1, 2}).find("coordinate 2 does not increase") != std::string::npos);
  CHECK(message({0.0, NAN}, {0, 1}).find("coordinate 1 is not finite") != std::string::npos);
  CHECK(message({0.0, 1.0}, {0, INFINITY}).find("force 1 is not finite") != std::string::npos);
  ModelSpec spec = profile_model(false);
  spec.forces[0].stiffness = 1.0;  // both a stiffness and a profile
  CHECK_THROWS(Model{spec}, ModelError);
  spec = profile_model(false);
  spec.forces[1].profile_force.pop_back();
  try {
    Model bad(spec);
    CHECK(false) << "a profile of unequal lengths was accepted";
  } catch (const ModelError& e) {
    CHECK(std::string(e.what()).find("force element 'slide_spring': profile: spring curve: 4 coordinates but 3") !=
          std::string::npos)
        << e.what();
  }
}
