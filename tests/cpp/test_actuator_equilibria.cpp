// The actuator kinds against analytic equilibria of a lever on a joint spring k (no gravity):
//  - a torque T on the hinge settles at q = T / k (static within 1e-8 rad; dynamic, damped,
//    within 1e-6 rad);
//  - a force F pushing the arm's point at radius r, along the tangent at q* = T / k, with
//    F r = T: the same q* (the force's line passes at r from the hinge there);
//  - a drive holding the hinge at q*: the multiplier of its row is -k q* = -T (static within
//    1e-9 relative, dynamic after its C1 ramp from 0 within 1e-6 relative), and the dynamic
//    run follows the ramp (q(t) = position(t) within the integrator's tolerance).
#include <Eigen/Dense>
#include <cmath>

#include "checks.hpp"
#include "models.hpp"
#include "orthograsp/dynamic_solver.hpp"
#include "orthograsp/static_solver.hpp"

using namespace orthograsp;
using fixtures::pt;

namespace {

constexpr double kArm = 0.1, kR = 0.08, kK = 2.0, kT = 0.6;
const double kQ = kT / kK;  // 0.3 rad

ModelSpec lever(double damping) {
  ModelSpec s;
  s.name = "lever";
  s.bodies = {{"arm", 0.2, 2e-4, {kArm / 2, 0.0}}};
  s.points = {pt("ground", "O", 0, 0), pt("arm", "pivot", 0, 0), pt("arm", "r", kR, 0)};
  s.joints = {fixtures::revolute("hinge", "ground", "O", "arm", "pivot")};
  ForceSpec k;
  k.name = "spring";
  k.type = ForceType::JointSpringDamper;
  k.joint = "hinge";
  k.stiffness = kK;
  k.damping = damping;
  s.forces.push_back(k);
  return s;
}

ForceSpec torque(double T) {
  ForceSpec f;
  f.name = "motor";
  f.type = ForceType::JointTorque;
  f.joint = "hinge";
  f.drive.value = T;
  return f;
}

Eigen::VectorXd pose(double th) {
  return Eigen::Vector3d(0.5 * kArm * std::cos(th), 0.5 * kArm * std::sin(th), th);
}

}  // namespace

TEST(ActuatorEquilibria, TorqueOnASpringLeverSettlesAtTOverK) {
  ModelSpec s = lever(0.0);
  s.forces.push_back(torque(kT));
  const StaticResult r = StaticSolver(Model(s), StaticOptions{}).solve(pose(0.0));
  CHECK(r.success);
  CHECK_NEAR(r.q[2], kQ, 1e-8);
}

TEST(ActuatorEquilibria, ForceOnALeverArmWithFrEqualTSettlesAtTheSameAngle) {
  ModelSpec s = lever(0.0);
  // a ground point 0.05 m behind the arm's point r along the tangent at q*: the push is
  // tangent there, a moment F r about the hinge
  const Eigen::Vector2d b(kR * std::cos(kQ), kR * std::sin(kQ)), tangent(-std::sin(kQ), std::cos(kQ));
  s.points.push_back(PointSpec{"ground", "behind", b - 0.05 * tangent});
  ForceSpec f;
  f.name = "push";
  f.type = ForceType::PointForce;
  f.a = {"ground", "behind"};
  f.b = {"arm", "r"};
  f.drive.value = kT / kR;
  s.forces.push_back(f);
  const StaticResult r = StaticSolver(Model(s), StaticOptions{}).solve(pose(0.0));
  CHECK(r.success);
  CHECK_NEAR(r.q[2], kQ, 1e-8);
}

TEST(ActuatorEquilibria, StaticDriveReportsTheTorqueThatHoldsIt) {
  ModelSpec s = lever(0.0);
  s.drives = {DriveSpec{"hold", "hinge", TimeProfile{TimeProfile::Kind::Constant, 0.0, kQ, 0.0, 0.0}}};
  const Model m(s);
  const StaticResult r = StaticSolver(m, StaticOptions{}).solve(pose(0.0));
  CHECK(r.success);
  CHECK_NEAR(r.q[2], kQ, 1e-10);
  const int row = m.drives()[0].row;
  CHECK_EQ(row, 2);  // after the hinge's two rows
  CHECK_REL_NEAR(-r.lambda[row], kT, 1e-9);  // the drive applies -lambda on the coordinate
}

TEST(ActuatorEquilibria, DynamicTorqueLeverSettlesAtTOverK) {
  ModelSpec s = lever(0.2);
  ForceSpec f = torque(kT);
  f.drive = TimeProfile{TimeProfile::Kind::SmoothRamp, 0.0, kT, 0.0, 0.2};
  s.forces.push_back(f);
  DynamicOptions o;
  o.rtol = 1e-9;
  o.atol_q = 1e-11;
  o.atol_v = 1e-10;
  const DynamicResult d = DynamicSolver(Model(s), o).simulate(pose(0.0), Eigen::Vector3d::Zero(), 8.0);
  CHECK(d.status == SolveStatus::Completed);
  CHECK_NEAR(d.q[2], kQ, 1e-6);
}

TEST(ActuatorEquilibria, DynamicDriveFollowsItsRampAndReportsTheHoldingTorque) {
  ModelSpec s = lever(0.2);
  const TimeProfile ramp{TimeProfile::Kind::SmoothRamp, 0.0, kQ, 0.1, 0.6};
  s.drives = {DriveSpec{"stroke", "hinge", ramp}};
  const Model m(s);
  DynamicOptions o;
  o.rtol = 1e-9;
  o.atol_q = 1e-11;
  o.atol_v = 1e-10;
  o.record_history = true;
  const DynamicResult d = DynamicSolver(m, o).simulate(pose(0.0), Eigen::Vector3d::Zero(), 1.0);
  CHECK(d.status == SolveStatus::Completed);
  CHECK_NEAR(d.q[2], kQ, 1e-9);
  CHECK_REL_NEAR(-d.lambda[m.drives()[0].row], kT, 1e-6);
  CHECK(d.history.t.size() > 10);
  double worst = 0.0;
  for (int k = 0; k < static_cast<int>(d.history.t.size()); ++k)
    worst = std::max(worst, std::abs(d.history.q(k, 2) - ramp.at(d.history.t[k])));
  CHECK_LE(worst, 1e-8);
  CHECK_LE(d.statistics.at("max_constraint_residual"), 1e-8);
  CHECK_LE(d.statistics.at("max_velocity_constraint_residual"), 1e-6);
}

TEST(ActuatorEquilibria, BadDrivesAndTorquesAreModelErrors) {
  ModelSpec s = lever(0.0);
  s.drives = {DriveSpec{"d", "nowhere", {}}};
  CHECK_THROWS(Model{s}, ModelError);
  s.drives = {DriveSpec{"d", "hinge", {}}, DriveSpec{"e", "hinge", {}}};
  CHECK_THROWS(Model{s}, ModelError);  // driven twice
  s.drives = {DriveSpec{"d", "hinge", TimeProfile{TimeProfile::Kind::Constant, 0.0, std::nan(""), 0.0, 0.0}}};
  CHECK_THROWS(Model{s}, ModelError);
  s = lever(0.0);
  ForceSpec hold;
  hold.name = "h";
  hold.type = ForceType::JointHold;
  hold.joint = "hinge";
  hold.stiffness = 1.0;
  hold.release_time = 1.0;
  s.forces.push_back(hold);
  s.drives = {DriveSpec{"d", "hinge", {}}};
  CHECK_THROWS(Model{s}, ModelError);  // held as well
  s = lever(0.0);
  JointSpec rail;
  rail.name = "rail";
  rail.type = JointType::Prismatic;
  rail.a = {"ground", "O"};
  rail.b = {"arm", "r"};
  s.joints = {rail};
  s.forces = {torque(1.0)};
  s.forces[0].joint = "rail";
  CHECK_THROWS(Model{s}, ModelError);  // a torque on a prismatic joint
}
