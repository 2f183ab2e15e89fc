// StaticSolver bindings: options as attributes, solves with the GIL released.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <optional>
#include <stdexcept>

#include "argument_checks.hpp"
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

// q0 one per coordinate, starts (k >= 1, 2 or 3).
void require_starts(const Model& model, const Eigen::VectorXd& q0, const Eigen::MatrixXd& starts) {
  require_coordinates(model, q0, "q0");
  if (starts.cols() != 3) require_size(starts.cols(), 2, "starts", "columns: x, y of the object's centre (and its angle)");
  if (starts.rows() == 0) raise_value("argument 'starts'", "has no rows: at least one start is needed");
}

}  // namespace

void bind_static(py::module_& m) {
  py::enum_<MultistartMode>(m, "MultistartMode", "Static multistart: Fast (default) or Exhaustive (the reference).")
      .value("Fast", MultistartMode::Fast)
      .value("Exhaustive", MultistartMode::Exhaustive);
  CheckedScope(py::class_<StaticOptions>(m, "StaticOptions", "Options of the static model (see static_solver.hpp)."))
      .def_init([]() { return StaticOptions(); })
      .def_property(
          "backend", [](const StaticOptions& o) { return o.backend == StaticBackend::Ipopt ? "ipopt" : "slsqp"; },
          [](StaticOptions& o, const py::object& v) { o.backend = parse_backend(to_string(v, "StaticOptions.backend")); }, "'ipopt' or 'slsqp'")
      .def_property(
          "hessian", [](const StaticOptions& o) { return o.hessian == StaticHessian::Exact ? "exact" : "lbfgs"; },
          [](StaticOptions& o, const py::object& v) { o.hessian = parse_hessian(to_string(v, "StaticOptions.hessian")); },
          "'exact' or 'lbfgs' (Ipopt only)")
      .def_property(
          "linear_solver",
          [](const StaticOptions& o) { return o.linear_solver == StaticLinearSolver::Dense ? "dense" : "mumps"; },
          [](StaticOptions& o, const py::object& v) { o.linear_solver = parse_linear_solver(to_string(v, "StaticOptions.linear_solver")); },
          "Ipopt's linear solver: 'dense' (Bunch-Kaufman LDL^T, thread-safe) or 'mumps' (serialised)")
      .def_field("StaticOptions", "tolerance", &StaticOptions::tolerance, "backend tolerance on the scaled problem")
      .def_field("StaticOptions", "max_iterations", &StaticOptions::max_iterations)
      .def_field("StaticOptions", "max_wall_time", &StaticOptions::max_wall_time, "s per backend call")
      .def_field("StaticOptions", "constraint_tolerance", &StaticOptions::constraint_tolerance, "m / rad, our acceptance check")
      .def_field("StaticOptions", "kkt_tolerance", &StaticOptions::kkt_tolerance, "projected gradient, scaled")
      .def_field("StaticOptions", "active_tolerance", &StaticOptions::active_tolerance, "scaled distance to a bound")
      .def_field("StaticOptions", "length_scale", &StaticOptions::length_scale, "m")
      .def_field("StaticOptions", "energy_scale", &StaticOptions::energy_scale, "J; <= 0: automatic")
      .def_field("StaticOptions", "stiffness_stages", &StaticOptions::stiffness_stages, "K_c continuation stages")
      .def_field("StaticOptions", "stage_tolerance", &StaticOptions::stage_tolerance,
                     "Ipopt tolerance of intermediate continuation stages (<= 0: tolerance)")
      .def_field("StaticOptions", "warm_start", &StaticOptions::warm_start,
                     "Ipopt: start each continuation stage from the previous stage's multipliers")
      .def_field("StaticOptions", "fixed_coordinates", &StaticOptions::fixed_coordinates, "indices into q kept at the start")
      .def_field("StaticOptions", "stability_tolerance", &StaticOptions::stability_tolerance)
      // An enum: checked here, since the checked-field converter takes registered classes only.
      .def_property(
          "multistart", [](const StaticOptions& o) { return o.multistart; },
          [](StaticOptions& o, const py::object& value) {
            if (!py::isinstance<MultistartMode>(value))
              throw py::type_error("StaticOptions.multistart: expected an orthograsp.MultistartMode (Fast or "
                                   "Exhaustive), got " + std::string(py::str(py::type::of(value).attr("__name__"))));
            o.multistart = value.cast<MultistartMode>();
          },
          "MultistartMode.Fast or MultistartMode.Exhaustive")
      .def_field("StaticOptions", "max_starts", &StaticOptions::max_starts, "more starts raise ValueError")
      .def_field("StaticOptions", "max_total_wall_time", &StaticOptions::max_total_wall_time,
                 "s per solve (all starts and stages); status 'time_limit' when reached")
      .def_field("StaticOptions", "threads", &StaticOptions::threads, "multistart threads; the fast path runs later starts ahead and its answer does not depend on them (Ipopt with MUMPS is serialised)")
      .def_field("StaticOptions", "merge_tolerance", &StaticOptions::merge_tolerance, "m / rad")
      .def_field("StaticOptions", "prune_starts", &StaticOptions::prune_starts, "stop continuing starts whose object touches nothing")
      .def("__repr__", [](const StaticOptions& o) -> std::string {
        return std::string("<StaticOptions backend=") + (o.backend == StaticBackend::Ipopt ? "ipopt" : "slsqp") +
               " hessian=" + (o.hessian == StaticHessian::Exact ? "exact" : "lbfgs") +
               " stages=" + std::to_string(o.stiffness_stages.size()) + " threads=" + std::to_string(o.threads) + ">";
      });

  CheckedScope(py::class_<StaticSolver>(m, "StaticSolver",
                           "Static model: potential energy minimised under the joint equations and inequalities."))
      .def_init(
          [](const Model& model, const StaticOptions& options) {
            require_moving_bodies(model, "model");
            return StaticSolver(model, options);
          },
          py::arg("model"), py::arg("options") = StaticOptions{})
      .def_property_readonly("model", &StaticSolver::model)
      .def_property_readonly("options", &StaticSolver::options)
      .def<Gil::Release>(
          "solve",
          [](const StaticSolver& s, const Eigen::VectorXd& q0) {
            return s.solve(require_coordinates(s.model(), q0, "q0"));
          },
          py::arg("q0"), "One start (assembled first). Returns a StaticResult; never raises for a solver failure.")
      .def<Gil::Release>(
          "solve_multistart",
          [](const StaticSolver& s, const Eigen::VectorXd& q0, const Eigen::MatrixXd& starts) {
            require_starts(s.model(), q0, starts);
            return s.solve_multistart(q0, starts);
          },
          py::arg("q0"), py::arg("starts"),
          "Starts with the grasp rule's object centred at each row (x, y) of starts; every distinct minimum in "
          "StaticResult.minima, the grasp selected by the rule in StaticResult.q and StaticResult.grasp.");
  m.attr("StaticSolver").cast<py::class_<StaticSolver>>().def(
      "solve_warm",
      [](const StaticSolver& s, const StaticResult& previous, std::optional<Eigen::VectorXd> q_hint,
         std::optional<Eigen::VectorXd> q0, std::optional<Eigen::MatrixXd> starts) {
        if (q_hint) require_coordinates(s.model(), *q_hint, "q_hint");
        if (q0) require_coordinates(s.model(), *q0, "q0");
        if (q0 && starts) require_starts(s.model(), *q0, *starts);
        py::gil_scoped_release release;
        return s.solve_warm(previous, q_hint.value_or(Eigen::VectorXd()), q0.value_or(Eigen::VectorXd()),
                            starts.value_or(Eigen::MatrixXd()));
      },
      py::arg("previous"), py::arg("q_hint") = py::none(), py::arg("q0") = py::none(), py::arg("starts") = py::none(),
      "Continuation from a neighbouring design's StaticResult (or q_hint); StaticResult.warm_start says whether it was "
      "Continued or FellBack to the full multistart (from q0/starts, else previous.multistart_q0/_starts).");
  CheckedScope(m).def(
      "grid_starts",
      [](FiniteReal x_min, FiniteReal x_max, FiniteReal y_min, FiniteReal y_max, FiniteReal spacing) {
        return grid_starts(x_min, x_max, y_min, y_max, spacing);
      },
      py::arg("x_min"), py::arg("x_max"), py::arg("y_min"), py::arg("y_max"), py::arg("spacing"),
      "A square grid of (x, y) start positions, (k, 2).");
}

}  // namespace orthograsp_bindings
