// The derivatives of the actuator kinds against central finite differences:
//  - a point force and a joint torque (both ramped): the potential's gradient and Hessian;
//  - two drives (a revolute and a prismatic joint, ramped): Phi's Jacobian, the Hessian
//    contraction, d(Phi_q v)/dq, Phi_t, and gamma against the second derivative of Phi along
//    (q + s v, t + s); the profile's rate and acceleration against differences of at(t).
//
// Tolerance: |analytic - FD| <= 1e-6 * (1 + max|analytic|) per matrix (first derivatives, step
// 1e-6 with Richardson extrapolation); gamma, a second difference with step 1e-4 (truncation
// O(h^2) ~ 1e-8 of the terms), 1e-5.
#include <random>

#include "checks.hpp"
#include "finite_differences.hpp"
#include "models.hpp"
#include "orthograsp/kernel.hpp"

using namespace orthograsp;
using fixtures::pt;

namespace {

constexpr double kRelTol = 1e-6;

TimeProfile smooth(double from, double to, double t0, double t1) {
  return TimeProfile{TimeProfile::Kind::SmoothRamp, from, to, t0, t1};
}

// An arm hinged to ground with a link hinged at its tip, and a slider on a ground rail; a
// point force from ground to the link, a torque on the arm's hinge, drives on the link's
// hinge and on the rail.
ModelSpec actuated() {
  ModelSpec s;
  s.name = "actuated";
  s.bodies = {{"arm", 0.05, 2e-5, {0.03, 0.004}}, {"link", 0.02, 5e-6, {0.02, -0.003}},
              {"slider", 0.03, 4e-6, {0.0, 0.0}}};
  s.points = {pt("ground", "O", 0, 0),       pt("ground", "S", 0.05, -0.04), pt("ground", "R", 0.0, 0.08),
              pt("arm", "base", 0, 0),        pt("arm", "tip", 0.06, 0),      pt("link", "base", 0, 0),
              pt("link", "end", 0.04, 0.01),  pt("slider", "c", 0.0, 0.0)};
  s.joints = {fixtures::revolute("hinge", "ground", "O", "arm", "base"),
              fixtures::revolute("elbow", "arm", "tip", "link", "base")};
  JointSpec rail;
  rail.name = "rail";
  rail.type = JointType::Prismatic;
  rail.a = {"ground", "R"};
  rail.b = {"slider", "c"};
  rail.axis = {0.6, 0.8};
  s.joints.push_back(rail);
  ForceSpec f;
  f.name = "push";
  f.type = ForceType::PointForce;
  f.a = {"ground", "S"};
  f.b = {"link", "end"};
  f.drive = smooth(0.5, 7.0, 0.0, 1.0);
  s.forces.push_back(f);
  f = ForceSpec{};
  f.name = "motor";
  f.type = ForceType::JointTorque;
  f.joint = "hinge";
  f.drive = smooth(-0.02, 0.3, 0.2, 0.9);
  s.forces.push_back(f);
  s.drives = {DriveSpec{"bend", "elbow", smooth(0.1, 0.9, 0.1, 0.7)},
              DriveSpec{"stroke", "rail", smooth(-0.01, 0.03, 0.0, 0.5)}};
  return s;
}

struct State {
  double t;
  VectorXd q, v;
};

std::vector<State> states(const Model& m) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<State> out;
  for (double t : {0.35, 0.65, kInf}) {
    for (int k = 0; k < 3; ++k) {
      State s{t, VectorXd(m.num_coordinates()), VectorXd(m.num_coordinates())};
      for (int i = 0; i < m.num_coordinates(); ++i) {
        s.q[i] = (i % 3 == 2 ? 0.5 : 0.03) * U(rng);
        s.v[i] = (i % 3 == 2 ? 3.0 : 0.3) * U(rng);
      }
      out.push_back(s);
    }
  }
  return out;
}

}  // namespace

TEST(ActuatorDerivatives, PointForceAndJointTorqueGradientAndHessian) {
  const Model m(actuated());
  for (const State& s : states(m)) {
    const VectorXd g = potential_gradient(m, s.t, s.q);
    const VectorXd g_fd =
        fd::jacobian([&](const VectorXd& x) { return VectorXd::Constant(1, potential_energy(m, s.t, x)); }, s.q)
            .transpose();
    CHECK(g.cwiseAbs().maxCoeff() > 1e-3) << "the elements act";
    CHECK_LE(fd::relative_error(g, g_fd), kRelTol) << "t = " << s.t;
    const MatrixXd H = potential_hessian(m, s.t, s.q);
    const MatrixXd H_fd = fd::jacobian([&](const VectorXd& x) { return potential_gradient(m, s.t, x); }, s.q);
    CHECK_LE(fd::relative_error(H, H_fd), kRelTol) << "t = " << s.t;
    // the generalized force is -grad V (no damping): the dynamic model sees the same force
    const VectorXd f = generalized_forces(m, s.t, s.q, s.v, VectorXd());
    CHECK_LE(fd::relative_error(f, -g), 1e-15);
  }
}

TEST(ActuatorDerivatives, DriveRowsJacobianHessianAndVelocityJacobian) {
  const Model m(actuated());
  CHECK_EQ(m.num_constraints(), 2 + 2 + 2 + 2);  // two hinges, a rail, two drives
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (const State& s : states(m)) {
    const MatrixXd J = constraint_jacobian(m, s.q);
    const MatrixXd J_fd = fd::jacobian([&](const VectorXd& x) { return constraint_residual(m, x, s.t); }, s.q);
    CHECK_LE(fd::relative_error(J, J_fd), kRelTol);
    VectorXd w(m.num_constraints());
    for (int i = 0; i < w.size(); ++i) w[i] = U(rng);
    const MatrixXd H = constraint_hessian_contraction(m, s.q, w);
    const MatrixXd H_fd =
        fd::jacobian([&](const VectorXd& x) { return VectorXd(constraint_jacobian(m, x).transpose() * w); }, s.q);
    CHECK_LE(fd::relative_error(H, H_fd), kRelTol);
    const MatrixXd Jv = constraint_velocity_jacobian(m, s.q, s.v);
    const MatrixXd Jv_fd = fd::jacobian([&](const VectorXd& x) { return VectorXd(constraint_jacobian(m, x) * s.v); }, s.q);
    CHECK_LE(fd::relative_error(Jv, Jv_fd), kRelTol);
  }
}

TEST(ActuatorDerivatives, DriveTimeDerivativeAndGamma) {
  const Model m(actuated());
  for (const State& s : states(m)) {
    if (!std::isfinite(s.t)) {  // the static time: every drive at rest at its final value
      CHECK_EQ(constraint_time_derivative(m, s.t).cwiseAbs().maxCoeff(), 0.0);
      continue;
    }
    const VectorXd phit = constraint_time_derivative(m, s.t);
    const VectorXd phit_fd =
        fd::jacobian([&](const VectorXd& tt) { return constraint_residual(m, s.q, tt[0]); }, VectorXd::Constant(1, s.t));
    CHECK(phit.cwiseAbs().maxCoeff() > 0.1) << "the drives move at t = " << s.t;
    CHECK_LE(fd::relative_error(phit, phit_fd), kRelTol);
    // Phi_q a = gamma for every motion through (q, t): along x(s) = q + s v, t(s) = t + s
    // (a = 0), gamma = -d2/ds2 Phi(x(s), t(s)).
    const double h = 1e-4;
    const VectorXd d2 = (constraint_residual(m, s.q + h * s.v, s.t + h) - 2.0 * constraint_residual(m, s.q, s.t) +
                         constraint_residual(m, s.q - h * s.v, s.t - h)) /
                        (h * h);
    const VectorXd gamma = constraint_gamma(m, s.q, s.v, s.t);
    CHECK_LE(fd::relative_error(gamma, -d2), 1e-5) << "t = " << s.t;
  }
}

TEST(ActuatorDerivatives, ProfileRateAndAcceleration) {
  for (TimeProfile::Kind kind : {TimeProfile::Kind::Linear, TimeProfile::Kind::SmoothRamp}) {
    const TimeProfile p{kind, 0.2, 1.4, 0.3, 0.8};
    for (double t : {0.35, 0.5, 0.61, 0.79}) {
      const double h = 1e-6;
      CHECK_NEAR(p.rate(t), (p.at(t + h) - p.at(t - h)) / (2 * h), 1e-7);
      CHECK_NEAR(p.acceleration(t), (p.rate(t + h) - p.rate(t - h)) / (2 * h), 1e-5);
    }
    for (double t : {0.0, 0.29, 0.81, 5.0, kInf}) {  // before and after the ramp: at rest
      CHECK_EQ(p.rate(t), 0.0);
      CHECK_EQ(p.acceleration(t), 0.0);
    }
  }
  // the smoothstep is C1: its rate vanishes at both ends of the ramp
  const TimeProfile s{TimeProfile::Kind::SmoothRamp, 0.0, 1.0, 0.0, 1.0};
  CHECK_NEAR(s.rate(0.0), 0.0, 1e-15);
  CHECK_NEAR(s.rate(1.0 - 1e-12), 0.0, 1e-10);
}
