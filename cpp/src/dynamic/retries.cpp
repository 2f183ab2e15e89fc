#include "dynamic/retries.hpp"

#include <algorithm>
#include <cmath>

#include "dynamic/text.hpp"

namespace orthograsp::dynamic {

RetryPolicy::RetryPolicy(const DynamicOptions& o)
    : max_order_(o.max_order), max_retries_(o.max_retries), atol_algebraic_(o.atol_algebraic) {}

bool RetryPolicy::can_retry(bool callback_failed) const { return retries_ < max_retries_ && !callback_failed; }

RetryPolicy::Plan RetryPolicy::retry(double t, double last_step, const std::string& cause) {
  ++retries_;
  // Round-off in the multipliers grows like 1/h: a corrector failure at a tiny step is
  // usually an algebraic tolerance below that noise, so loosen it (for the rest of the
  // run: the reported multipliers are recomputed from the final state).
  Plan p;
  p.algebraic_tolerance = atol_algebraic_ * std::pow(kToleranceGrowth, retries_);
  p.initial_step = std::max(std::abs(last_step) * kStepReduction, 1e-12);
  p.max_order = std::min(max_order_, kCappedOrder);
  return p;
}

std::string RetryPolicy::failure_reason(const std::string& what, double t, double last_step) const {
  return what + " at t = " + fmt(t) + " s (last step " + fmt(last_step) + " s); tried " + std::to_string(retries_) +
         " re-initialisation(s) from a re-projected consistent state with a 1e-3 x smaller initial step, "
         "max order 2 and the algebraic tolerance loosened 100x per retry";
}

}  // namespace orthograsp::dynamic
