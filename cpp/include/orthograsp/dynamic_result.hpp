// What a dynamic run returns: the end state and its time, the discrete events, the
// sampled history and how the integration degraded. Plain data, SI units.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "orthograsp/solve_state.hpp"

namespace orthograsp {

// What happened at an event: a contact closed (Onset) or opened (Separation), a joint
// reached a limit's stop (Limit) or left it (LimitExit), a hold let go (Release).
enum class EventKind { Onset, Separation, Limit, LimitExit, Release };

inline constexpr EventKind kEventKinds[] = {EventKind::Onset, EventKind::Separation, EventKind::Limit,
                                            EventKind::LimitExit, EventKind::Release};

// The kind's name in result files: "onset", "separation", "limit", "limit_exit", "release".
constexpr const char* to_string(EventKind k) {
  switch (k) {
    case EventKind::Onset: return "onset";
    case EventKind::Separation: return "separation";
    case EventKind::Limit: return "limit";
    case EventKind::LimitExit: return "limit_exit";
    case EventKind::Release: return "release";
  }
  return "unknown";
}

// A discrete event of a dynamic run.
struct Event {
  double time = 0.0;
  EventKind kind = EventKind::Onset;
  std::string name;   // contact pair, joint or force element
  int index = -1;     // its index in the model
  double velocity = 0.0;  // onset: approach velocity (m/s, > 0 closing); limit: coordinate rate
};

// Sampled time history (rows = samples).
struct History {
  Eigen::VectorXd t;
  Eigen::MatrixXd q, v;
  Eigen::VectorXd kinetic_energy;
  // 1, or the factor by which the requested sample grid was thinned to stay within
  // DynamicOptions::max_history_samples.
  int decimation = 1;
};

// How a dynamic run degraded from the integrator settings asked for (all zero / empty
// for a clean run).
struct Degradation {
  int retries_used = 0;       // re-initialisations after IDA failures
  bool order_capped = false;  // the BDF order was capped below max_order for part of the run
  int max_order_used = 0;     // the highest BDF order IDA used
  std::vector<std::string> fallbacks;  // each fallback taken, in words, in order
  bool degraded = false;      // any of the above
};

struct DynamicResult : SolveState {
  double time = std::numeric_limits<double>::quiet_NaN();  // final simulated time
  std::vector<Event> events;
  History history;  // when requested
  Degradation degradation;
};

}  // namespace orthograsp
