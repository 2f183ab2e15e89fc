// The retry policy of the dynamic solver alone (dynamic/retries.hpp): how many retries,
// with which first step, order cap and algebraic tolerance, and what the failure reason says.
#include <cmath>

#include "check.hpp"
#include "dynamic/retries.hpp"

using namespace orthograsp;
using orthograsp::dynamic::RetryPolicy;

TEST_CASE(retries_are_counted_and_bounded) {
  DynamicOptions o;
  o.max_retries = 2;
  o.atol_algebraic = 1e-4;
  RetryPolicy p(o);
  CHECK(p.can_retry(false));
  CHECK(!p.can_retry(true));  // a callback exception is not retried
  const auto first = p.retry(0.0, 1e-6, "IDA_CONV_FAIL");
  CHECK_NEAR(first.algebraic_tolerance, 1e-2, 1e-15);
  CHECK_NEAR(first.initial_step, 1e-9, 1e-20);
  CHECK(first.max_order == 2);
  const auto second = p.retry(0.1, 1e-15, "IDA_ERR_FAIL");
  CHECK_NEAR(second.algebraic_tolerance, 1.0, 1e-12);
  CHECK(second.initial_step == 1e-12);  // floored
  CHECK(!p.can_retry(false));
  CHECK(p.retries_used() == 2);
  const std::string why = p.failure_reason("IDA_CONV_FAIL", 0.1, 1e-15);
  CHECK(why.find("tried 2 re-initialisation(s)") != std::string::npos);
  CHECK(why.find("at t = 0.1 s") != std::string::npos);
}

TEST_MAIN()
