// orthograsp._core: the pybind11 module. Each part of the API binds itself in its own file.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "orthograsp/assembly.hpp"
#include "orthograsp/model.hpp"
#include "orthograsp/static_time.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() = "orthograsp C++ kernel: planar constrained multibody model, static and dynamic solvers";
  // ModelError is a ValueError, AssemblyError a RuntimeError: the messages name the culprit.
  py::register_exception<orthograsp::ModelError>(m, "ModelError", PyExc_ValueError);
  py::register_exception<orthograsp::AssemblyError>(m, "AssemblyError", PyExc_RuntimeError);
  // A state where the model's laws are undefined (coincident actuator points): the state
  // argument is at fault, hence a ValueError.
  py::register_exception<orthograsp::EvaluationError>(m, "EvaluationError", PyExc_ValueError);
  // The time at which the static model is evaluated (inf: after every switching time).
  m.attr("STATIC_TIME") = orthograsp::kStaticTime;
  orthograsp_bindings::bind_model(m);
  orthograsp_bindings::bind_kernel(m);
  orthograsp_bindings::bind_grasp(m);
  orthograsp_bindings::bind_result(m);
  orthograsp_bindings::bind_dynamic(m);
  orthograsp_bindings::bind_static(m);
  orthograsp_bindings::bind_spring_curve(m);
  orthograsp_bindings::bind_escape(m);
}
