// The history of the dynamic solver alone (dynamic/history.hpp): grid samples, times
// kept increasing, nothing when disabled.
#include "check.hpp"
#include "dynamic/history.hpp"

using namespace orthograsp;
using orthograsp::dynamic::HistoryRecorder;

TEST_CASE(records_every_grid_point_below_the_limit) {
  DynamicOptions o;
  o.record_history = true;
  HistoryRecorder h(o, Eigen::Vector2d(2.0, 1.0));
  for (long k = 0; k < 10; ++k) h.add(k, 0.1 * k, Eigen::Vector2d(k, 0), Eigen::Vector2d(1.0, 0.0));
  h.add(5, 0.3, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());  // not after the last time: skipped
  const History r = h.take(2);
  CHECK(r.t.size() == 10);
  CHECK(r.q(7, 0) == 7.0);
  CHECK_NEAR(r.kinetic_energy[3], 1.0, 1e-15);  // 0.5 * 2 * 1^2
}

TEST_CASE(disabled_records_nothing) {
  DynamicOptions o;
  HistoryRecorder h(o, Eigen::Vector2d(1.0, 1.0));
  h.add(0, 0.0, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  CHECK(h.size() == 0);
}

TEST_MAIN()
