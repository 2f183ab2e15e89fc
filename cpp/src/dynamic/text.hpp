// Numbers in the dynamic solver's messages: 6 significant digits. Internal to the kernel.
#pragma once

#include <sstream>
#include <string>

namespace orthograsp::dynamic {

inline std::string fmt(double x) {
  std::ostringstream o;
  o.precision(6);
  o << x;
  return o.str();
}

}  // namespace orthograsp::dynamic
