// The event logic of the dynamic solver alone (dynamic/events.hpp), without IDA: root
// values are the contact gaps and limit distances, a root means an onset, separation,
// limit or limit exit only where it changes the discrete state, onset velocities are set
// and reset, releases and the switching schedule.
#include "checks.hpp"
#include "dynamic/events.hpp"
#include "test_dynamic_fixtures.hpp"

using namespace orthograsp;
using namespace dyn_fixtures;
using orthograsp::dynamic::EventTracker;
using orthograsp::dynamic::SwitchSchedule;

namespace {

// A disk above the floor on a vertical prismatic joint with both limits finite, and a
// hold released at 0.2 s and a second at 0.5 s.
Model disk_on_a_slide() {
  DiskOnSegment d;
  ModelSpec s = d.spec();
  s.points.push_back(pt("ground", "S", 0.0, 0.0));
  JointSpec slide;
  slide.name = "slide";
  slide.type = JointType::Prismatic;
  slide.a = {"ground", "S"};
  slide.b = {"disk", "c"};
  slide.axis = {0.0, 1.0};
  slide.lower = 0.0;
  slide.upper = 0.05;
  slide.stop_stiffness = 1e4;
  s.joints = {slide};
  for (double release : {0.2, 0.5}) {
    ForceSpec hold;
    hold.name = "hold_" + std::to_string(static_cast<int>(release * 10));
    hold.type = ForceType::JointHold;
    hold.joint = "slide";
    hold.stiffness = 10.0;
    hold.release_time = release;
    s.forces.push_back(hold);
  }
  return Model(s);
}

}  // namespace

TEST(DynamicEventTracker, RootValuesAreGapsAndLimitDistances) {
  const Model m = disk_on_a_slide();
  const EventTracker tracker(m);
  CHECK(tracker.num_roots() == 3);  // one contact gap, two limits
  const Eigen::Vector3d q(0.0, 0.03, 0.0);
  double g[3];
  tracker.root_values(q.data(), g);
  CHECK_NEAR(g[0], 0.03 - 0.02, 1e-15);  // gap = height - radius
  CHECK_NEAR(g[1], 0.03 - 0.0, 1e-15);   // coordinate - lower
  CHECK_NEAR(g[2], 0.05 - 0.03, 1e-15);  // upper - coordinate
}

TEST(DynamicEventTracker, StepLimitGuardsAnApproachingDiskOnly) {
  const Model m = disk_on_a_slide();
  const EventTracker tracker(m);
  const Eigen::Vector3d q(0.0, 0.03, 0.0), down(0.0, -2.0, 0.0), up(0.0, 2.0, 0.0);
  CHECK_NEAR(tracker.contact_step_limit(q.data(), down.data()), (0.01 + 0.5 * 0.02) / 2.0, 1e-15);
  CHECK(std::isinf(tracker.contact_step_limit(q.data(), up.data())));
}

TEST(DynamicEventTracker, OnsetAndSeparationSetAndResetTheOnsetVelocity) {
  const Model m = disk_on_a_slide();
  EventTracker tracker(m);
  tracker.start(Eigen::Vector3d(0.0, 0.03, 0.0));
  CHECK(!tracker.in_contact(0) && !tracker.in_stop(0) && !tracker.in_stop(1));
  Eigen::VectorXd onset = Eigen::VectorXd::Zero(1);
  std::vector<Event> events;
  // The gap falls through zero while the disk moves down at 0.7 m/s: an onset.
  const Eigen::Vector3d at_contact(0.0, 0.02, 0.0), down(0.0, -0.7, 0.0), up(0.0, 0.4, 0.0);
  CHECK(tracker.apply_roots(0.1, at_contact, down, {-1, 0, 0}, onset, events));
  CHECK(tracker.in_contact(0));
  CHECK_NEAR(onset[0], 0.7, 1e-12);
  CHECK(events.size() == 1 && events[0].kind == EventKind::Onset && events[0].name == "disk_floor");
  CHECK_NEAR(events[0].velocity, 0.7, 1e-12);
  // A second falling root while in contact changes nothing: ignored, no restart.
  CHECK(!tracker.apply_roots(0.11, at_contact, down, {-1, 0, 0}, onset, events));
  CHECK(tracker.ignored_roots() == 1 && events.size() == 1);
  // Rising: a separation with the receding speed; the onset velocity goes back to 0.
  CHECK(tracker.apply_roots(0.2, at_contact, up, {+1, 0, 0}, onset, events));
  CHECK(!tracker.in_contact(0));
  CHECK(onset[0] == 0.0);
  CHECK(events.size() == 2 && events[1].kind == EventKind::Separation);
  CHECK_NEAR(events[1].velocity, 0.4, 1e-12);
  CHECK(tracker.root_events() == 2);
}

TEST(DynamicEventTracker, LimitsEngageAndRelease) {
  const Model m = disk_on_a_slide();
  EventTracker tracker(m);
  tracker.start(Eigen::Vector3d(0.0, 0.06, 0.0));  // above the upper limit: engaged from the start
  CHECK(tracker.in_stop(1) && !tracker.in_stop(0));
  Eigen::VectorXd onset = Eigen::VectorXd::Zero(1);
  std::vector<Event> events;
  const Eigen::Vector3d q(0.0, 0.05, 0.0), down(0.0, -0.3, 0.0);
  CHECK(tracker.apply_roots(0.3, q, down, {0, 0, +1}, onset, events));  // upper distance rises: exit
  CHECK(events.size() == 1 && events[0].kind == EventKind::LimitExit && events[0].name == "slide");
  CHECK_NEAR(events[0].velocity, -0.3, 1e-12);  // the coordinate rate
  CHECK(!tracker.in_stop(1));
  CHECK(!tracker.apply_roots(0.31, q, down, {0, +1, 0}, onset, events));  // lower distance rising: not engaged
  CHECK(tracker.ignored_roots() == 1);
}

TEST(DynamicEventTracker, ReleasesAndTheSwitchingSchedule) {
  const Model m = disk_on_a_slide();
  const EventTracker tracker(m);
  std::vector<Event> events;
  tracker.add_releases(0.5, events);
  CHECK(events.size() == 1 && events[0].kind == EventKind::Release && events[0].name == "hold_5" && events[0].time == 0.5);
  SwitchSchedule schedule(m, 0.0, 1.0);
  CHECK(schedule.last_switch() == 0.5);
  CHECK(schedule.next_stop() == 0.2 && !schedule.at_end());
  schedule.advance();
  CHECK(schedule.next_stop() == 0.5);
  schedule.advance();
  CHECK(schedule.next_stop() == 1.0 && schedule.at_end());
  // Switching times outside (t0, t_end) are not stops, but still delay settling.
  const SwitchSchedule late(m, 0.3, 0.4);
  CHECK(late.next_stop() == 0.4 && late.at_end() && late.last_switch() == 0.5);
}
