// The escape force (orthograsp/escape.hpp): options, results and the continuation, the
// continuation run with the GIL released.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cctype>
#include <string>
#include <vector>

#include "argument_checks.hpp"
#include "bindings.hpp"
#include "orthograsp/escape.hpp"

namespace py = pybind11;
using namespace orthograsp;

namespace orthograsp_bindings {

namespace {

constexpr EscapeEnd kEscapeEnds[] = {EscapeEnd::Fold, EscapeEnd::ContactsLost, EscapeEnd::ForceCap,
                                     EscapeEnd::NotHeld, EscapeEnd::StepLimit, EscapeEnd::Unconfirmed};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

void bind_escape(py::module_& m) {
  // EscapeEnd in Python: an enum.StrEnum valued by the kernel's names ("fold", ...), so an
  // end prints and serialises as the name the kernel gives it.
  py::list members;
  for (EscapeEnd e : kEscapeEnds) members.append(py::make_tuple(upper(escape_end_name(e)), escape_end_name(e)));
  py::object end_enum = py::module_::import("enum").attr("StrEnum")("EscapeEnd", members);
  end_enum.attr("__module__") = m.attr("__name__");
  end_enum.attr("__doc__") = "What ended the continuation of a grasp in the escape load (escape.hpp).";
  m.attr("EscapeEnd") = end_enum;
  const py::handle end_class = end_enum.inc_ref();  // held for the module's lifetime

  CheckedScope(py::class_<EscapeOptions>(m, "EscapeOptions", "Options of the escape-force continuation."))
      .def_init([]() { return EscapeOptions(); })
      .def_field("EscapeOptions", "relative_tolerance", &EscapeOptions::relative_tolerance,
                 "bracket of the end relative to the load")
      .def_field("EscapeOptions", "initial_step", &EscapeOptions::initial_step, "N; <= 0: 0.05 F_hold")
      .def_field("EscapeOptions", "force_cap", &EscapeOptions::force_cap, "N; <= 0: 20 F_hold")
      .def_field("EscapeOptions", "max_steps", &EscapeOptions::max_steps, "corrections per direction")
      .def_field("EscapeOptions", "max_newton_iterations", &EscapeOptions::max_newton_iterations, "per correction")
      .def_field("EscapeOptions", "confirm_iterations", &EscapeOptions::confirm_iterations,
                 "of the warm solve that confirms a fold")
      .def_field("EscapeOptions", "nearby_distance", &EscapeOptions::nearby_distance,
                 "m: a held state beyond a candidate fold within this resumes the path");

  py::class_<EscapePathPoint>(m, "EscapePathPoint", "One accepted point of the load path.")
      .def_readonly("force", &EscapePathPoint::force, "N")
      .def_readonly("min_eigenvalue", &EscapePathPoint::min_eigenvalue, "reduced Hessian, scaled")
      .def_readonly("hold_force", &EscapePathPoint::hold_force, "N");

  py::class_<EscapeResult>(m, "EscapeResult", "The escape force in one direction (SI, direction in rad).")
      .def_readonly("direction", &EscapeResult::direction, "rad, counter-clockwise from world +x")
      .def_readonly("escape_force", &EscapeResult::escape_force, "N, the last load that holds")
      .def_readonly("upper_force", &EscapeResult::upper_force, "N, the first load that does not")
      .def_readonly("held_force", &EscapeResult::held_force, "N, the last load that holds (also when not located)")
      .def_property_readonly("end", [end_class](const EscapeResult& r) { return end_class(escape_end_name(r.end)); })
      .def_readonly("reason", &EscapeResult::reason)
      .def_readonly("q", &EscapeResult::q)
      .def_readonly("path", &EscapeResult::path)
      .def_readonly("corrections", &EscapeResult::corrections)
      .def_readonly("newton_iterations", &EscapeResult::newton_iterations)
      .def_readonly("rejected", &EscapeResult::rejected)
      .def_readonly("confirmations", &EscapeResult::confirmations);

  py::class_<LoadEquilibrium>(m, "LoadEquilibrium", "The equilibrium under a fixed escape load (one correction).")
      .def_readonly("converged", &LoadEquilibrium::converged)
      .def_readonly("stable", &LoadEquilibrium::stable)
      .def_readonly("q", &LoadEquilibrium::q)
      .def_readonly("tangent", &LoadEquilibrium::tangent, "dq/dF, m/N and rad/N")
      .def_readonly("min_eigenvalue", &LoadEquilibrium::min_eigenvalue)
      .def_readonly("iterations", &LoadEquilibrium::iterations)
      .def_readonly("grasp", &LoadEquilibrium::grasp);

  def_checked<Gil::Release>(
      m, "escape_polar",
      [](const Model& md, const StaticOptions& options, const Eigen::VectorXd& q, const std::vector<double>& directions,
         const EscapeOptions& escape) {
        return escape_polar(md, options, require_coordinates(md, q, "q"), directions, escape);
      },
      py::arg("model"), py::arg("options"), py::arg("q"), py::arg("directions"),
      py::arg("escape") = EscapeOptions{},
      "The escape force in each direction (rad), each continued from the equilibrium q.");
  def_checked<Gil::Release>(
      m, "load_equilibrium",
      [](const Model& md, const StaticOptions& options, const Eigen::VectorXd& q, double direction, double force) {
        return load_equilibrium(md, options, require_coordinates(md, q, "q"), direction, force);
      },
      py::arg("model"), py::arg("options"), py::arg("q"), py::arg("direction"), py::arg("force"),
      "Newton from q to the equilibrium under the load force (N) along direction (rad), working set held.");
}

}  // namespace orthograsp_bindings
