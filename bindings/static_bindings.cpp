// StaticSolver bindings (issue 4): options as attributes, solves with the GIL released.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <stdexcept>

#include "bindings.hpp"
#include "orthograsp/static_solver.hpp"

namespace py = pybind11;
using namespace orthograsp;

namespace orthograsp_bindings {

namespace {

StaticBackend parse_backend(const std::string& name) {
  if (name == "ipopt") return StaticBackend::Ipopt;
  if (name == "slsqp") return StaticBackend::Slsqp;
  throw std::invalid_argument("unknown static backend '" + name + "' (ipopt, slsqp)");
}

StaticHessian parse_hessian(const std::string& name) {
  if (name == "exact") return StaticHessian::Exact;
  if (name == "lbfgs") return StaticHessian::Lbfgs;
  throw std::invalid_argument("unknown hessian '" + name + "' (exact, lbfgs)");
}

StaticLinearSolver parse_linear_solver(const std::string& name) {
  if (name == "dense") return StaticLinearSolver::Dense;
  if (name == "mumps") return StaticLinearSolver::Mumps;
  throw std::invalid_argument("unknown linear solver '" + name + "' (dense, mumps)");
}

}  // namespace

void bind_static(py::module_& m) {
  py::class_<StaticOptions>(m, "StaticOptions", "Options of the static model (see static_solver.hpp).")
      .def(py::init<>())
      .def_property(
          "backend", [](const StaticOptions& o) { return o.backend == StaticBackend::Ipopt ? "ipopt" : "slsqp"; },
          [](StaticOptions& o, const std::string& v) { o.backend = parse_backend(v); }, "'ipopt' or 'slsqp'")
      .def_property(
          "hessian", [](const StaticOptions& o) { return o.hessian == StaticHessian::Exact ? "exact" : "lbfgs"; },
          [](StaticOptions& o, const std::string& v) { o.hessian = parse_hessian(v); },
          "'exact' or 'lbfgs' (Ipopt only)")
      .def_property(
          "linear_solver",
          [](const StaticOptions& o) { return o.linear_solver == StaticLinearSolver::Dense ? "dense" : "mumps"; },
          [](StaticOptions& o, const std::string& v) { o.linear_solver = parse_linear_solver(v); },
          "Ipopt's linear solver: 'dense' (Bunch-Kaufman LDL^T, thread-safe) or 'mumps' (serialised)")
      .def_readwrite("tolerance", &StaticOptions::tolerance, "backend tolerance on the scaled problem")
      .def_readwrite("max_iterations", &StaticOptions::max_iterations)
      .def_readwrite("max_wall_time", &StaticOptions::max_wall_time, "s per backend call")
      .def_readwrite("constraint_tolerance", &StaticOptions::constraint_tolerance, "m / rad, our acceptance check")
      .def_readwrite("kkt_tolerance", &StaticOptions::kkt_tolerance, "projected gradient, scaled")
      .def_readwrite("active_tolerance", &StaticOptions::active_tolerance, "scaled distance to a bound")
      .def_readwrite("length_scale", &StaticOptions::length_scale, "m")
      .def_readwrite("energy_scale", &StaticOptions::energy_scale, "J; <= 0: automatic")
      .def_readwrite("stiffness_stages", &StaticOptions::stiffness_stages, "K_c continuation stages")
      .def_readwrite("stage_tolerance", &StaticOptions::stage_tolerance,
                     "Ipopt tolerance of intermediate continuation stages (<= 0: tolerance)")
      .def_readwrite("warm_start", &StaticOptions::warm_start,
                     "Ipopt: start each continuation stage from the previous stage's multipliers")
      .def_readwrite("fixed_coordinates", &StaticOptions::fixed_coordinates, "indices into q kept at the start")
      .def_readwrite("stability_tolerance", &StaticOptions::stability_tolerance)
      .def_readwrite("threads", &StaticOptions::threads, "multistart threads (Ipopt calls are serialised)")
      .def_readwrite("merge_tolerance", &StaticOptions::merge_tolerance, "m / rad")
      .def_readwrite("prune_starts", &StaticOptions::prune_starts)
      .def("__repr__", [](const StaticOptions& o) {
        return std::string("<StaticOptions backend=") + (o.backend == StaticBackend::Ipopt ? "ipopt" : "slsqp") +
               " hessian=" + (o.hessian == StaticHessian::Exact ? "exact" : "lbfgs") +
               " stages=" + std::to_string(o.stiffness_stages.size()) + " threads=" + std::to_string(o.threads) + ">";
      });

  py::class_<StaticSolver>(m, "StaticSolver",
                           "Static model: potential energy minimised under the joint equations and inequalities.")
      .def(py::init<Model, StaticOptions>(), py::arg("model"), py::arg("options") = StaticOptions{})
      .def_property_readonly("model", &StaticSolver::model)
      .def_property_readonly("options", &StaticSolver::options)
      .def("solve", &StaticSolver::solve, py::arg("q0"), py::call_guard<py::gil_scoped_release>(),
           "One start (assembled first). Returns a Result; never raises for a solver failure.")
      .def("solve_multistart",
           py::overload_cast<const Eigen::VectorXd&, const Eigen::MatrixXd&>(&StaticSolver::solve_multistart,
                                                                             py::const_),
           py::arg("q0"), py::arg("starts"), py::call_guard<py::gil_scoped_release>(),
           "Starts with the grasp rule's object centred at each row (x, y) of starts; every distinct minimum in "
           "Result.minima, the grasp selected by the rule in Result.q and Result.grasp.")
      .def("solve_multistart",
           py::overload_cast<const Eigen::VectorXd&, const std::string&, const Eigen::MatrixXd&>(
               &StaticSolver::solve_multistart, py::const_),
           py::arg("q0"), py::arg("object_body"), py::arg("starts"), py::call_guard<py::gil_scoped_release>(),
           "Starts with the object's centre of mass at each row (x, y) of starts; every distinct minimum in "
           "Result.minima, the selected grasp in Result.q.");
  m.def("grid_starts", &grid_starts, py::arg("x_min"), py::arg("x_max"), py::arg("y_min"), py::arg("y_max"),
        py::arg("spacing"), "A square grid of (x, y) start positions, (k, 2).");
}

}  // namespace orthograsp_bindings
