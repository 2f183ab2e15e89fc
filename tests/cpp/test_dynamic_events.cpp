// Switching times (hold releases) and joint stops: the release is hit exactly, settling
// waits for it, a stroke limit acts as the stiff one-sided stop of the kernel.
#include "checks.hpp"
#include "test_dynamic_fixtures.hpp"

using namespace orthograsp;
using namespace dyn_fixtures;

// A disk held 30 mm above the floor by a stiff fixture (BodyHold) until t = 0.15 s, as the
// study's placement protocol does: one "release" event at exactly 0.15 s, the onset after
// the free fall time, then it settles (never before the release) at the Hertz indentation.
TEST(DynamicEvents, HoldReleaseThenDropAndSettle) {
  DiskOnSegment d;
  d.restitution = 0.3;
  ModelSpec spec = d.spec();
  ForceSpec hold;
  hold.name = "fixture";
  hold.type = ForceType::BodyHold;
  hold.a = {"disk", "c"};
  hold.target = {0.0, d.radius + 0.03};
  hold.target_angle = 0.0;
  hold.stiffness = 1e4;
  hold.damping = 20.0;
  hold.angular_stiffness = 1.0;
  hold.angular_damping = 0.01;
  hold.release_time = 0.15;
  spec.forces.push_back(hold);
  const Model model(spec);
  DynamicOptions o;
  o.rtol = 1e-8;
  o.atol_q = 1e-12;
  o.atol_v = 1e-10;
  o.settle_kinetic_energy = 1e-16;
  o.settle_speed = 1e-7;
  const DynamicResult r = DynamicSolver(model, o).solve(Eigen::Vector3d(0.0, d.radius + 0.03, 0.0));
  std::printf("  %s: %s\n", to_string(r.status), r.reason.c_str());
  for (const auto& e : r.events) std::printf("    %-10s %-10s t = %.6f v = %.4f\n", to_string(e.kind), e.name.c_str(), e.time, e.velocity);
  CHECK(r.status == SolveStatus::Settled);
  CHECK(!r.events.empty());
  if (r.events.empty()) return;
  CHECK(r.events[0].kind == EventKind::Release && r.events[0].name == "fixture");
  CHECK(r.events[0].time == 0.15);
  // Held at the fixture's static sag m g / k below the target, then free fall from there.
  const double drop = 0.03 - d.mass * kG / hold.stiffness;
  CHECK(r.events.size() >= 2 && r.events[1].kind == EventKind::Onset);
  if (r.events.size() >= 2) {
    CHECK_NEAR(r.events[1].time, 0.15 + std::sqrt(2 * drop / kG), 1e-5);
    CHECK_NEAR(r.events[1].velocity, std::sqrt(2 * kG * drop), 1e-4);
  }
  CHECK(r.statistics.at("settle_time") > 0.15);
  const double expected = std::pow(d.mass * kG / d.stiffness, 1.0 / d.exponent);
  CHECK_REL_NEAR(r.contacts[0].indentation, expected, 1e-6);
}

// A slider on a prismatic joint pushed by 2 N into its upper stroke limit (stop 1e4 N/m,
// 5 N s/m): a "limit" event with the coordinate rate at the crossing, and rest at
// upper + F / k_stop within 1e-6 relative of the penetration.
TEST(DynamicEvents, StrokeLimitIsAStiffStop) {
  ModelSpec s;
  s.name = "stroke";
  s.bodies = {{"piston", 0.05, 1e-5, {0, 0}}};
  s.points = {pt("ground", "S", 0, 0), pt("piston", "p", 0, 0)};
  JointSpec slide;
  slide.name = "stroke";
  slide.type = JointType::Prismatic;
  slide.a = {"ground", "S"};
  slide.b = {"piston", "p"};
  slide.lower = -0.01;
  slide.upper = 0.02;
  slide.stop_stiffness = 1e4;
  slide.stop_damping = 5.0;
  s.joints = {slide};
  ForceSpec push;
  push.name = "push";
  push.type = ForceType::ConstantForce;
  push.a = {"piston", "p"};
  push.force = {2.0, 0.0};
  s.forces = {push};
  const Model model(s);
  DynamicOptions o;
  o.rtol = 1e-9;
  o.atol_q = 1e-13;
  o.atol_v = 1e-11;
  o.settle_kinetic_energy = 1e-20;
  o.settle_speed = 1e-9;
  for (DynamicLinearSolver solver : {DynamicLinearSolver::Dense, DynamicLinearSolver::Klu}) {
    o.linear_solver = solver;
    const DynamicResult r = DynamicSolver(model, o).solve(Eigen::Vector3d::Zero());
    std::printf("  %s: %s, %zu events, x = %.9f\n", to_string(solver), to_string(r.status), r.events.size(), r.q[0]);
    CHECK(r.status == SolveStatus::Settled);
    CHECK(!r.events.empty());
    if (r.events.empty()) continue;
    CHECK(r.events[0].kind == EventKind::Limit && r.events[0].name == "stroke");
    // Uniform acceleration F/m over 0.02 m: rate sqrt(2 F/m * 0.02) at the stop.
    CHECK_NEAR(r.events[0].velocity, std::sqrt(2 * 2.0 / 0.05 * 0.02), 1e-5);
    CHECK_REL_NEAR(r.q[0] - 0.02, 2.0 / 1e4, 1e-6);
  }
}
