// StaticSolver bindings: filled in by the static-model work (issue 4).
#include "bindings.hpp"

namespace orthograsp_bindings {
void bind_static(pybind11::module_& m) {}
}  // namespace orthograsp_bindings
