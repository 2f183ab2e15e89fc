// What the dynamic solver does when IDA fails: re-initialise from the last good state with
// a smaller first step, the BDF order capped at 2 and the algebraic tolerance loosened
// 100x per retry, at most max_retries times over the run. The next event restart restores
// the order. Internal to the kernel.
#pragma once

#include <string>
#include <vector>

#include "orthograsp/dynamic_solver.hpp"
#include "orthograsp/result.hpp"

namespace orthograsp::dynamic {

class RetryPolicy {
 public:
  static constexpr int kCappedOrder = 2;
  static constexpr double kStepReduction = 1e-3;
  static constexpr double kToleranceGrowth = 100.0;

  explicit RetryPolicy(const DynamicOptions& options);

  struct Plan {
    double algebraic_tolerance;  // for lambda and mu from now on
    double initial_step;         // s
    int max_order;
  };
  // Whether one more re-initialisation is allowed. A failure inside a callback (an
  // exception, e.g. a bad model state) is not retried.
  bool can_retry(bool callback_failed) const;
  // Counts a retry at time t after `cause`, the last step having been last_step.
  Plan retry(double t, double last_step, const std::string& cause);
  int retries_used() const { return retries_; }

  // The reason of a run that fails for `what` at t after the retries allowed.
  std::string failure_reason(const std::string& what, double t, double last_step) const;

 private:
  int max_order_, max_retries_;
  double atol_algebraic_;
  int retries_ = 0;
};

}  // namespace orthograsp::dynamic
