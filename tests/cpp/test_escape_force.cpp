// The escape force against a closed form, and its derivative against finite differences.
//
// A disk of radius R in a symmetric V of two ground flanks at beta above the horizontal,
// pressed in by a load P straight down, frictionless, its rotation fixed. The flank
// normals are n1 = (sin b, cos b) (left flank) and n2 = (-sin b, cos b). With the escape
// load F along d = (cos t, sin t), the disk's balance N1 n1 + N2 n2 + (0, -P) + F d = 0 gives
//   N1 = [(P - F sin t) / cos b - F cos t / sin b] / 2,
//   N2 = [(P - F sin t) / cos b + F cos t / sin b] / 2.
// The flat flanks keep their normals however the disk indents, so a compliant contact
// obeys the same balance: the grasp (each flank one group, threshold 0 N) ends where the
// first normal force reaches zero,
//   N1 = 0 at F = P sin b / cos(t - b),   N2 = 0 at F = -P sin b / cos(t + b),
// the smaller positive one; straight up (t = 90 deg) both at F = P. Directions into the
// V (where neither is positive) hold up to the force cap.
#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "checks.hpp"
#include "models.hpp"
#include "orthograsp/escape.hpp"
#include "orthograsp/grasp.hpp"
#include "orthograsp/static_solver.hpp"
#include "orthograsp/static_time.hpp"
#include "static/loaded_grasp.hpp"

using namespace orthograsp;
using fixtures::pt;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kR = 0.015, kP = 10.0, kBeta = 35.0 * kPi / 180.0, kK = 1e6;

Model disk_in_v(double threshold = 0.0) {
  ModelSpec s;
  s.name = "disk_in_v";
  s.bodies = {{"disk", 0.05, 1e-5, {0, 0}}};
  s.points = {pt("disk", "centre", 0, 0)};
  const Eigen::Vector2d left(-0.06 * std::cos(kBeta), 0.06 * std::sin(kBeta));
  const Eigen::Vector2d right(0.06 * std::cos(kBeta), 0.06 * std::sin(kBeta));
  // Segment directions so that each left normal points into the V.
  s.shapes = {ShapeSpec{"flank1", "ground", ShapeType::Segment, left, {0, 0}, 0},
              ShapeSpec{"flank2", "ground", ShapeType::Segment, {0, 0}, right, 0},
              ShapeSpec{"rim", "disk", ShapeType::Circle, {0, 0}, {0, 0}, kR}};
  for (const char* seg : {"flank1", "flank2"}) {
    ContactSpec c;
    c.name = seg;
    c.circle = "rim";
    c.segment = seg;
    c.law.stiffness = kK;
    s.contacts.push_back(c);
  }
  ForceSpec p;
  p.name = "press";
  p.type = ForceType::Load;
  p.a = {"disk", "centre"};
  p.force = {0.0, -kP};
  s.forces = {p};
  s.grasp.object_body = "disk";
  s.grasp.required_groups = {{"left", {"flank1"}}, {"right", {"flank2"}}};
  s.grasp.contact_force_threshold = threshold;
  return Model(s);
}

StaticOptions options() {
  StaticOptions o;
  o.fixed_coordinates = {2};  // a frictionless disk's rotation is neutral
  return o;
}

Eigen::VectorXd grasp_state(const Model& m) {
  const StaticResult r = StaticSolver(m, options()).solve(Eigen::Vector3d(0.0, kR / std::cos(kBeta) - 1e-5, 0.0));
  return r.q;
}

// The closed form above; +inf where the grasp holds for any load.
double analytic_escape(double t) {
  double f = INFINITY;
  const double c1 = std::cos(t - kBeta), c2 = std::cos(t + kBeta);
  if (c1 > 1e-12) f = std::min(f, kP * std::sin(kBeta) / c1);
  if (c2 < -1e-12) f = std::min(f, -kP * std::sin(kBeta) / c2);
  return f;
}

}  // namespace

TEST(EscapeForce, StraightUpOutOfTheVIsThePress) {
  const Model m = disk_in_v();
  const Eigen::VectorXd q = grasp_state(m);
  CHECK(q.allFinite());
  const EscapeResult r = escape_force(m, options(), q, kPi / 2);
  CHECK(r.end == EscapeEnd::ContactsLost) << escape_end_name(r.end) << ": " << r.reason;
  // Bracketed within the relative tolerance 1e-3 below the closed form.
  CHECK_LE(r.escape_force, kP * (1 + 1e-12));
  CHECK_REL_NEAR(r.escape_force, kP, 1e-3);
  CHECK_LE(r.upper_force - r.escape_force, 1e-3 * r.upper_force);
}

TEST(EscapeForce, PolarMatchesTheClosedFormAndTheCap) {
  const Model m = disk_in_v();
  const Eigen::VectorXd q = grasp_state(m);
  std::vector<double> dirs;
  for (int k = 0; k < 24; ++k) dirs.push_back(2 * kPi * k / 24);
  EscapeOptions e;
  e.force_cap = 200.0;
  const std::vector<EscapeResult> polar = escape_polar(m, options(), q, dirs, e);
  CHECK_EQ(polar.size(), dirs.size());
  for (const EscapeResult& r : polar) {
    const double f = analytic_escape(r.direction);
    if (f < e.force_cap) {
      CHECK(r.end == EscapeEnd::ContactsLost) << r.direction << ": " << r.reason;
      CHECK_REL_NEAR(r.escape_force, f, 1e-3) << "direction " << r.direction;
    } else {
      CHECK(r.end == EscapeEnd::ForceCap) << r.direction << ": " << r.reason;
      CHECK_EQ(r.escape_force, e.force_cap);
    }
  }
  // Mirror symmetry of the V about the y axis: t and pi - t escape alike (1e-3 relative).
  for (int k = 0; k < 24; ++k) {
    const int mirror = (36 - k) % 24;  // 180 deg - t on the 15 deg grid
    CHECK_REL_NEAR(polar[k].escape_force, polar[mirror].escape_force, 2e-3) << k << " vs " << mirror;
  }
}

TEST(EscapeForce, TangentMatchesFiniteDifferences) {
  const Model m = disk_in_v();
  const Eigen::VectorXd q = grasp_state(m);
  const double t = 0.3, F = 2.0, h = 1e-4;
  const LoadEquilibrium at = load_equilibrium(m, options(), q, t, F);
  const LoadEquilibrium lo = load_equilibrium(m, options(), q, t, F - h);
  const LoadEquilibrium hi = load_equilibrium(m, options(), q, t, F + h);
  CHECK(at.converged && lo.converged && hi.converged);
  CHECK(at.stable);
  const Eigen::VectorXd fd = (hi.q - lo.q) / (2 * h);
  CHECK_LE((fd - at.tangent).cwiseAbs().maxCoeff(), 1e-5 * at.tangent.cwiseAbs().maxCoeff())
      << "fd " << fd.transpose() << " tangent " << at.tangent.transpose();
  CHECK_EQ(at.tangent[2], 0.0);  // the fixed rotation
  // The load is in the grasp rule's balance: the equilibrium under it holds.
  CHECK(at.grasp.holds) << at.grasp.explanation;
  CHECK_LE(at.grasp.net_force.norm(), 1e-6 * at.grasp.hold_force);
}

TEST(EscapeForce, GraspRuleCountsTheObjectForce) {
  const Model m = disk_in_v(0.5);
  const Eigen::VectorXd q = grasp_state(m);
  const GraspEvaluation plain = evaluate_grasp(m, kStaticTime, q);
  CHECK(plain.holds) << plain.explanation;
  const GraspEvaluation pushed = evaluate_grasp_with_object_force(m, kStaticTime, q, Eigen::Vector2d(0.0, -3.0));
  CHECK(pushed.verdict == GraspVerdict::Unbalanced) << pushed.explanation;
  CHECK_NEAR((pushed.net_force - plain.net_force).y(), -3.0, 1e-12);
}

TEST(EscapeForce, BadArguments) {
  const Model m = disk_in_v();
  const Eigen::VectorXd q = grasp_state(m);
  CHECK_THROWS(escape_force(m, options(), q, NAN), std::invalid_argument);
  CHECK_THROWS(escape_force(m, options(), Eigen::VectorXd::Zero(2), 0.0), std::invalid_argument);
  EscapeOptions bad;
  bad.relative_tolerance = 0.0;
  CHECK_THROWS(escape_force(m, options(), q, 0.0, bad), std::invalid_argument);
  Model no_object = fixtures::lever_and_disk(1e5);
  CHECK_THROWS(escape_force(no_object, options(), Eigen::VectorXd::Zero(no_object.num_coordinates()), 0.0),
               ModelError);
  // A start that does not hold: not_held, no load carried.
  const EscapeResult r = escape_force(m, options(), Eigen::Vector3d(0.0, 0.1, 0.0), 0.0);
  CHECK(r.end == EscapeEnd::NotHeld) << r.reason;
  CHECK_EQ(r.escape_force, 0.0);
}
