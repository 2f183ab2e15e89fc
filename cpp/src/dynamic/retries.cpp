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
  if (p.max_order < max_order_) capped_ = ever_capped_ = true;
  steps_since_retry_ = 0;
  fallbacks_.push_back("retry " + std::to_string(retries_) + " at t = " + fmt(t) + " s after " + cause +
                       ": re-initialised from the last good state, first step " + fmt(p.initial_step) +
                       " s, BDF order capped at " + std::to_string(p.max_order) + ", algebraic tolerance " +
                       fmt(p.algebraic_tolerance));
  return p;
}

bool RetryPolicy::step_succeeded() {
  if (!capped_) return false;
  return ++steps_since_retry_ >= kStepsBeforeLift;
}

void RetryPolicy::cap_lifted(double t, bool at_restart) {
  if (!capped_) return;
  capped_ = false;
  fallbacks_.push_back("BDF order cap lifted at t = " + fmt(t) + " s (" +
                       (at_restart ? std::string("event restart") :
                                     std::to_string(steps_since_retry_) + " steps after the retry") +
                       ")");
}

std::string RetryPolicy::failure_reason(const std::string& what, double t, double last_step) const {
  return what + " at t = " + fmt(t) + " s (last step " + fmt(last_step) + " s); tried " + std::to_string(retries_) +
         " re-initialisation(s) from a re-projected consistent state with a 1e-3 x smaller initial step, "
         "max order 2 and the algebraic tolerance loosened 100x per retry";
}

Degradation RetryPolicy::degradation(double t_end, int max_order_used) const {
  Degradation d;
  d.retries_used = retries_;
  d.order_capped = ever_capped_;
  d.max_order_used = max_order_used;
  d.fallbacks = fallbacks_;
  if (capped_)
    d.fallbacks.push_back("BDF order still capped at " + std::to_string(std::min(max_order_, kCappedOrder)) +
                          " at the end of the run (t = " + fmt(t_end) + " s)");
  d.degraded = d.retries_used > 0 || d.order_capped || !d.fallbacks.empty();
  return d;
}

}  // namespace orthograsp::dynamic
