// DynamicSolver bindings: filled in by the dynamic-model work (issue 3).
#include "bindings.hpp"

namespace orthograsp_bindings {
void bind_dynamic(pybind11::module_& m) {}
}  // namespace orthograsp_bindings
