// Numbers in the kernel's messages (reasons, explanations, errors). Internal to the kernel.
#pragma once

#include <sstream>
#include <string>

namespace orthograsp {

// x with `digits` significant digits, as a stream prints it (1e+09, 0.0123, 47.1).
inline std::string significant(double x, int digits = 3) {
  std::ostringstream o;
  o.precision(digits);
  o << x;
  return o.str();
}

}  // namespace orthograsp
