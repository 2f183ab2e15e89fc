// Declarations shared by the binding files.
#pragma once

#include <pybind11/pybind11.h>

#include <string>
#include <utility>

#include "orthograsp/model_spec.hpp"

namespace orthograsp_bindings {

void bind_model(pybind11::module_& m);
void bind_kernel(pybind11::module_& m);
void bind_grasp(pybind11::module_& m);
void bind_result(pybind11::module_& m);
void bind_dynamic(pybind11::module_& m);
void bind_static(pybind11::module_& m);
void bind_spring_curve(pybind11::module_& m);
void bind_escape(pybind11::module_& m);

// "body/point" -> PointRef; throws ModelError on a malformed reference.
orthograsp::PointRef parse_point(const std::string& ref);

}  // namespace orthograsp_bindings
