// Stability verdicts, multistart and honest failures of the static model:
//  - an inverted pendulum held by a weak spring is "unstable", by a stiff one "stable";
//    the reduced-Hessian eigenvalue equals (k - m g l) / E / (1 + (l/L)^2) within 1e-6
//    relative (the null-space direction is normalised in scaled coordinates);
//  - a disk squeezed between two apexes (a saddle) is found from the symmetric start,
//    holds the object, and is labelled unstable: no minimum is reported as a stable grasp;
//  - a multistart on the lever-and-V case merges all starts into one stable grasp;
//  - an iteration cap gives a non-converged status with the backend's code, no throw.
#include <cmath>
#include <stdexcept>

#include "checks.hpp"
#include "models.hpp"
#include "orthograsp/kernel.hpp"
#include "orthograsp/static_solver.hpp"

using namespace orthograsp;
using fixtures::pt;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMass = 0.2, kG = 9.81, kHalfLength = 0.1;

Model inverted_pendulum(double k) {
  ModelSpec s;
  s.name = "inverted_pendulum";
  s.bodies = {{"rod", kMass, 1e-3, {kHalfLength, 0}}};
  s.points = {pt("ground", "O", 0, 0), pt("rod", "base", 0, 0), pt("rod", "com", kHalfLength, 0)};
  s.joints = {fixtures::revolute("pivot", "ground", "O", "rod", "base")};
  ForceSpec spring;
  spring.name = "spring";
  spring.type = ForceType::JointSpringDamper;
  spring.joint = "pivot";
  spring.stiffness = k;
  spring.rest = kPi / 2;
  ForceSpec weight;
  weight.name = "weight";
  weight.type = ForceType::ConstantForce;
  weight.a = {"rod", "com"};
  weight.force = {0.0, -kMass * kG};
  s.forces = {spring, weight};
  return Model(s);
}

TEST(StaticStability, InvertedPendulumVerdicts) {
  const double mgl = kMass * kG * kHalfLength;
  const Eigen::Vector3d upright(0.0, kHalfLength, kPi / 2);
  for (StaticBackend backend : {StaticBackend::Ipopt, StaticBackend::Slsqp}) {
    for (double k : {0.1 * mgl, 10.0 * mgl}) {
      StaticOptions o;
      o.backend = backend;
      const StaticSolver solver(inverted_pendulum(k), o);
      const StaticResult r = solver.solve(upright);
      CHECK(r.status == SolveStatus::Converged);
      CHECK(r.stability.evaluated);
      CHECK(r.stability.null_space_dimension == 1);
      // Reduced Hessian at the returned angle: V'' = k - m g l sin(theta), along the unit
      // null-space vector of the scaled coordinates (l/L, l/L, 1) direction.
      const double theta = r.q[2];
      const double E = r.statistics.at("energy_scale");
      const double ratio = kHalfLength / o.length_scale;
      const double expected = (k - mgl * std::sin(theta)) / E / (1.0 + ratio * ratio);
      CHECK_REL_NEAR(r.stability.min_eigenvalue, expected, 1e-6);
      CHECK(r.stability.verdict == (expected > 0 ? StabilityVerdict::Stable : StabilityVerdict::Unstable));
      CHECK(r.stability.stable == (expected > 0));
      if (backend == StaticBackend::Ipopt) {
        // Ipopt stops at the stationary start: the saddle must be called unstable there.
        CHECK_NEAR(theta, kPi / 2, 1e-9);
        CHECK(r.stability.verdict == (k < mgl ? StabilityVerdict::Unstable : StabilityVerdict::Stable));
      }
    }
  }
}

// A disk between the apex of a fixed roof (ground) and the apex of a jaw that slides
// down on a prismatic joint under a constant force: at the symmetric position a saddle.
constexpr double kDiskR = 0.02, kJawForce = 5.0, kJawStop = 0.035;

Model apex_squeeze() {
  ModelSpec s;
  s.name = "apex_squeeze";
  s.bodies = {{"jaw", 0.1, 1e-4, {0, 0}}, {"disk", 0.05, 1e-5, {0, 0}}};
  s.points = {pt("ground", "rail", 0, 0), pt("jaw", "slide", 0, 0)};
  JointSpec rail;
  rail.name = "rail";
  rail.type = JointType::Prismatic;
  rail.a = {"ground", "rail"};
  rail.b = {"jaw", "slide"};
  rail.axis = {0.0, 1.0};
  rail.lower = kJawStop;
  rail.upper = 0.2;
  s.joints = {rail};
  s.shapes = {ShapeSpec{"roof_left", "ground", ShapeType::Segment, {-0.03, -0.03}, {0, 0}, 0},
              ShapeSpec{"roof_right", "ground", ShapeType::Segment, {0, 0}, {0.03, -0.03}, 0},
              ShapeSpec{"jaw_left", "jaw", ShapeType::Segment, {0, 0}, {-0.03, 0.03}, 0},
              ShapeSpec{"jaw_right", "jaw", ShapeType::Segment, {0.03, 0.03}, {0, 0}, 0},
              ShapeSpec{"rim", "disk", ShapeType::Circle, {0, 0}, {0, 0}, kDiskR}};
  for (const char* seg : {"roof_left", "roof_right", "jaw_left", "jaw_right"}) {
    ContactSpec c;
    c.name = seg;
    c.circle = "rim";
    c.segment = seg;
    c.law.stiffness = 1e8;
    s.contacts.push_back(c);
  }
  ForceSpec push;
  push.name = "push";
  push.type = ForceType::ConstantForce;
  push.a = {"jaw", "slide"};
  push.force = {0.0, -kJawForce};
  s.forces = {push};
  s.grasp.object_body = "disk";  // the default rule: no required groups
  return Model(s);
}

TEST(StaticStability, SaddleIsNeverAStableGrasp) {
  for (StaticBackend backend : {StaticBackend::Ipopt, StaticBackend::Slsqp}) {
    StaticOptions o;
    o.backend = backend;
    o.fixed_coordinates = {5};  // disk spin
    o.stiffness_stages = {1e6};
    const StaticSolver solver(apex_squeeze(), o);
    Eigen::VectorXd q0(6);
    q0 << 0.0, 2 * kDiskR - 1e-5, 0.0, 0.0, kDiskR, 0.0;  // jaw apex just on the disk
    Eigen::MatrixXd starts(3, 2);
    starts << 0.0, kDiskR, 0.002, kDiskR, -0.003, kDiskR;
    const StaticResult r = solver.solve_multistart(q0, starts);
    CHECK(r.statistics.at("starts_tried") == 3.0);
    bool found_saddle = false;
    for (const Minimum& m : r.minima) {
      CHECK(!(m.grasp.holds && m.stability.stable));
      if (std::abs(m.q[3]) < 1e-9 && m.grasp.holds) {
        found_saddle = true;
        CHECK(m.stability.verdict == StabilityVerdict::Unstable);
        CHECK(m.stability.min_eigenvalue < 0.0);
      }
    }
    CHECK(found_saddle);
    CHECK(!r.stability.stable);
    // The escaped starts end with the jaw on its stop: an active inequality.
    bool escaped = false;
    for (const Minimum& m : r.minima)
      if (!m.grasp.holds && std::abs(m.q[1] - kJawStop) < 1e-9) escaped = true;
    CHECK(escaped);
  }
}

// ---- multistart on the lever pressing a disk into a V (as in test_static_analytic) ---
const Eigen::Vector2d kPivot(-0.06, 0.045);

Model lever_and_disk() {
  ModelSpec s;
  s.name = "lever_disk";
  s.bodies = {{"lever", 0.05, 4e-5, {0.05, 0}}, {"disk", 0.05, 1e-5, {0, 0}}};
  s.points = {pt("ground", "P", kPivot.x(), kPivot.y()), pt("lever", "pivot", 0, 0)};
  JointSpec hinge = fixtures::revolute("hinge", "ground", "P", "lever", "pivot");
  hinge.lower = -0.6;
  hinge.upper = 0.3;
  s.joints = {hinge};
  const double a1 = 30 * kPi / 180, a2 = 60 * kPi / 180;
  s.shapes = {ShapeSpec{"flank1", "ground", ShapeType::Segment, {-0.05 * std::cos(a1), 0.05 * std::sin(a1)}, {0, 0}, 0},
              ShapeSpec{"flank2", "ground", ShapeType::Segment, {0, 0}, {0.04 * std::cos(a2), 0.04 * std::sin(a2)}, 0},
              ShapeSpec{"pad", "lever", ShapeType::Segment, {0.11, 0.0}, {0.02, 0.0}, 0},
              ShapeSpec{"rim", "disk", ShapeType::Circle, {0, 0}, {0, 0}, 0.015}};
  for (const char* seg : {"flank1", "flank2", "pad"}) {
    ContactSpec c;
    c.name = std::string("disk_") + seg;
    c.circle = "rim";
    c.segment = seg;
    c.law.stiffness = 1e9;
    s.contacts.push_back(c);
  }
  ForceSpec t;
  t.name = "lever_torque";
  t.type = ForceType::ConstantTorque;
  t.body = "lever";
  t.torque = -0.5;
  s.forces = {t};
  s.grasp.object_body = "disk";  // the default rule: no required groups
  return Model(s);
}

TEST(StaticStability, MultistartMergesIntoOneStableGrasp) {
  for (int threads : {1, 2}) {
    StaticOptions o;
    o.fixed_coordinates = {5};
    o.stiffness_stages = {1e5, 1e7};
    o.threads = threads;
    o.multistart = MultistartMode::Exhaustive;
    const StaticSolver solver(lever_and_disk(), o);
    Eigen::VectorXd q0(6);
    const double phi = -0.15;
    q0 << kPivot.x() + 0.05 * std::cos(phi), kPivot.y() + 0.05 * std::sin(phi), phi, -0.004, 0.022, 0.0;
    Eigen::MatrixXd starts(4, 2);
    // Starts with the disk touching the pad (see test_static_analytic: a start out of
    // contact can swing the pad through the disk).
    starts << -0.004, 0.022, -0.005, 0.0222, -0.0045, 0.0221, -0.0035, 0.0222;
    const StaticResult r = solver.solve_multistart(q0, starts);
    CHECK(r.status == SolveStatus::Converged);
    // Every start is accounted for; the grasp is one merged minimum. (A start may also
    // end with the lever on its stop and the disk pushed out: a lower, non-holding minimum.)
    int holding = 0, grasp_starts = 0, all_starts = 0;
    for (const Minimum& m : r.minima) {
      all_starts += m.starts;
      if (m.grasp.holds) {
        ++holding;
        grasp_starts = m.starts;
        CHECK(m.stability.stable);
        CHECK(m.grasp.hold_force > 1.0);
      }
    }
    CHECK(holding == 1);
    CHECK(grasp_starts >= 2);
    CHECK(all_starts == 4);
    CHECK(r.statistics.at("starts_converged") == 4.0);
    CHECK(r.statistics.at("starts_kept") == grasp_starts);
    // The selected grasp is the single-start solution.
    const StaticResult single = solver.solve(q0);
    CHECK(single.success);
    CHECK((single.q - r.q).cwiseAbs().maxCoeff() <= 1e-9);
    // The fast multistart (Newton stages, stops at the first stable grasp) selects the
    // same point and says how many starts it did not need.
    o.multistart = MultistartMode::Fast;
    const StaticResult fast = StaticSolver(lever_and_disk(), o).solve_multistart(q0, starts);
    CHECK(fast.status == SolveStatus::Converged);
    CHECK(fast.grasp.holds);
    CHECK((fast.q - r.q).cwiseAbs().maxCoeff() <= 1e-9);
    CHECK_REL_NEAR(fast.grasp.hold_force, r.grasp.hold_force, 1e-9);
    CHECK(fast.statistics.at("starts_tried") + fast.statistics.at("starts_skipped") == 4.0);
    CHECK(fast.statistics.at("newton_calls") >= 1.0);
  }
}

TEST(StaticStability, IterationCapIsReportedNotThrown) {
  for (StaticBackend backend : {StaticBackend::Ipopt, StaticBackend::Slsqp}) {
    StaticOptions o;
    o.backend = backend;
    o.max_iterations = 1;
    o.fixed_coordinates = {5};
    const StaticSolver solver(lever_and_disk(), o);
    Eigen::VectorXd q0(6);
    q0 << kPivot.x() + 0.05, kPivot.y(), 0.0, -0.004, 0.022, 0.0;
    const StaticResult r = solver.solve(q0);
    CHECK(!r.success);
    CHECK(r.status == SolveStatus::NotConverged || r.status == SolveStatus::Failed);
    CHECK(r.reason.find("code") != std::string::npos);
    CHECK(r.stability.verdict == StabilityVerdict::NotEvaluated && r.stability.text().find("not evaluated: ") == 0);
  }
}

TEST(StaticStability, BadOptionsAreRejected) {
  StaticOptions o;
  o.fixed_coordinates = {6};
  CHECK_THROWS(StaticSolver(lever_and_disk(), o), std::invalid_argument);
  o.fixed_coordinates = {};
  o.length_scale = 0.0;
  CHECK_THROWS(StaticSolver(lever_and_disk(), o), std::invalid_argument);
  o.length_scale = 1e-3;
  o.stiffness_stages = {-1.0};
  CHECK_THROWS(StaticSolver(lever_and_disk(), o), std::invalid_argument);
  const StaticSolver ok(lever_and_disk(), StaticOptions{});
  CHECK_THROWS(ok.solve(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  // A multistart needs the grasp rule's object body to place at the starts.
  ModelSpec no_rule = lever_and_disk().spec();
  no_rule.grasp = GraspRule{};
  const StaticSolver no_object(Model(no_rule), StaticOptions{});
  CHECK_THROWS(no_object.solve_multistart(Eigen::VectorXd::Zero(6), Eigen::MatrixXd::Zero(1, 2)), ModelError);
}

}  // namespace
