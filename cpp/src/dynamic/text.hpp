// Numbers in the dynamic solver's messages: 6 significant digits. Internal to the kernel.
#pragma once

#include <string>

#include "message_text.hpp"

namespace orthograsp::dynamic {

inline std::string fmt(double x) { return significant(x, 6); }

}  // namespace orthograsp::dynamic
