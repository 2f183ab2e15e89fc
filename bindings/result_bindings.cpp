// Solver results as read-only Python objects.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cctype>
#include <string>

#include "bindings.hpp"
#include "orthograsp/dynamic_result.hpp"
#include "orthograsp/solve_state.hpp"
#include "orthograsp/static_result.hpp"
#include "orthograsp/solve_status.hpp"

namespace py = pybind11;
using namespace orthograsp;

namespace orthograsp_bindings {

namespace {

// The Python member name of a kernel enum value: its to_string upper-cased ("no_grasp" -> NO_GRASP).
template <class Enum>
std::string member_name(Enum s) {
  std::string name = to_string(s);
  for (char& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return name;
}

// An enum.StrEnum `name` in module m whose members are `values`, named by member_name and
// valued by to_string; held for the module's lifetime (one reference, never released), so
// properties can build members from the returned handle.
template <class Enum, size_t N>
py::handle str_enum(py::module_& m, const char* name, const Enum (&values)[N], const char* doc) {
  py::list members;
  for (Enum s : values) members.append(py::make_tuple(member_name(s), to_string(s)));
  py::object e = py::module_::import("enum").attr("StrEnum")(name, members);
  e.attr("__module__") = m.attr("__name__");
  e.attr("__doc__") = doc;
  m.attr(name) = e;
  return e.inc_ref();
}

}  // namespace

void bind_result(py::module_& m) {
  // SolveStatus in Python: an enum.StrEnum whose members are the kernel's statuses, named
  // by to_string upper-cased, valued by to_string. A member is a str, so a status compares,
  // prints and serialises (CSV, JSON) as the name the kernel gives it.
  const py::handle status_class = str_enum(m, "SolveStatus", kSolveStatuses,
                                           "How a solve ended (the kernel's statuses); str() is the name in result files.");
  const py::handle kind_class = str_enum(m, "EventKind", kEventKinds,
                                         "What happened at a dynamic run's event; str() is the name in result files.");
  const py::handle verdict_class =
      str_enum(m, "StabilityVerdict", kStabilityVerdicts,
               "The static equilibrium's second-order verdict; str() is the name in result files.");
  py::class_<ContactReport>(m, "ContactReport", "One contact pair's state (SI units, world frame).")
      .def_readonly("name", &ContactReport::name)
      .def_readonly("pair", &ContactReport::pair)
      .def_readonly("gap", &ContactReport::gap)
      .def_readonly("indentation", &ContactReport::indentation)
      .def_readonly("indentation_rate", &ContactReport::indentation_rate)
      .def_readonly("tangential_velocity", &ContactReport::tangential_velocity)
      .def_readonly("normal_force", &ContactReport::normal_force)
      .def_readonly("tangential_force", &ContactReport::tangential_force)
      .def_readonly("point", &ContactReport::point)
      .def_readonly("normal", &ContactReport::normal)
      .def_readonly("tangent", &ContactReport::tangent)
      .def_readonly("segment_case", &ContactReport::segment_case, "0: end A, 1: interior, 2: end B (Eq 6)")
      .def_readonly("along", &ContactReport::along)
      .def_property_readonly("active", &ContactReport::active)
      .def("__repr__", [](const ContactReport& r) {
        return "<ContactReport '" + r.name + "' gap=" + std::to_string(r.gap) + " F_N=" +
               std::to_string(r.normal_force) + ">";
      });
  py::class_<JointReaction>(m, "JointReaction")
      .def_readonly("joint", &JointReaction::joint)
      .def_readonly("force_moment", &JointReaction::force_moment, "(Fx, Fy, M) on body B, N and N m");
  py::class_<Event>(m, "Event")
      .def_readonly("time", &Event::time)
      .def_property_readonly(
          "kind", [kind_class](const Event& e) { return kind_class(to_string(e.kind)); }, "EventKind")
      .def_readonly("name", &Event::name)
      .def_readonly("index", &Event::index)
      .def_readonly("velocity", &Event::velocity)
      .def("__repr__", [](const Event& e) {
        return "<Event " + std::string(to_string(e.kind)) + " '" + e.name + "' t=" + std::to_string(e.time) + ">";
      });
  py::class_<History>(m, "History")
      .def_readonly("t", &History::t)
      .def_readonly("q", &History::q)
      .def_readonly("v", &History::v)
      .def_readonly("kinetic_energy", &History::kinetic_energy)
      .def_readonly("decimation", &History::decimation,
                    "1, or the factor by which the sample grid was thinned to stay within max_history_samples");
  py::class_<Degradation>(m, "Degradation", "How a dynamic run degraded from the integrator settings asked for.")
      .def_readonly("retries_used", &Degradation::retries_used, "re-initialisations after IDA failures")
      .def_readonly("order_capped", &Degradation::order_capped,
                    "the BDF order was capped below max_order for part of the run")
      .def_readonly("max_order_used", &Degradation::max_order_used, "the highest BDF order IDA used")
      .def_readonly("fallbacks", &Degradation::fallbacks, "each fallback taken, in words, in order")
      .def_readonly("degraded", &Degradation::degraded)
      .def("__repr__", [](const Degradation& d) {
        return "<Degradation degraded=" + std::string(d.degraded ? "True" : "False") +
               " retries_used=" + std::to_string(d.retries_used) +
               " order_capped=" + std::string(d.order_capped ? "True" : "False") +
               " max_order_used=" + std::to_string(d.max_order_used) + ">";
      });
  py::class_<Stability>(m, "Stability")
      .def_readonly("evaluated", &Stability::evaluated)
      .def_readonly("stable", &Stability::stable)
      .def_readonly("min_eigenvalue", &Stability::min_eigenvalue)
      .def_readonly("null_space_dimension", &Stability::null_space_dimension)
      .def_property_readonly(
          "verdict", [verdict_class](const Stability& s) { return verdict_class(to_string(s.verdict)); },
          "StabilityVerdict")
      .def_readonly("not_evaluated_because", &Stability::not_evaluated_because,
                    "why the verdict is not_evaluated ('' otherwise)")
      .def_property_readonly("text", &Stability::text, "the verdict as one phrase: 'stable', 'not evaluated: failed'");
  py::class_<Minimum>(m, "Minimum")
      .def_readonly("q", &Minimum::q)
      .def_readonly("energy", &Minimum::energy)
      .def_readonly("kkt_residual", &Minimum::kkt_residual)
      .def_readonly("stability", &Minimum::stability)
      .def_readonly("starts", &Minimum::starts)
      .def_readonly("grasp", &Minimum::grasp, "GraspEvaluation at q (holds, hold_force, ...)");
  py::enum_<WarmStartOutcome>(m, "WarmStartOutcome", "How a static solve used a neighbouring design's solution.")
      .value("NotUsed", WarmStartOutcome::NotUsed)
      .value("Continued", WarmStartOutcome::Continued)
      .value("FellBack", WarmStartOutcome::FellBack);
  // The shared state is bound once; both results derive from it in Python as in C++, so
  // a reader of q, contacts or grasp takes either.
  py::class_<SolveState>(m, "SolveState", "The state a solve ended in and how it ended (static and dynamic alike).")
      .def_property_readonly(
          "status",
          [status_class](const SolveState& r) { return status_class(to_string(r.status)); },
          "SolveStatus")
      .def_readonly("success", &SolveState::success)
      .def_readonly("reason", &SolveState::reason)
      .def_readonly("q", &SolveState::q)
      .def_readonly("v", &SolveState::v)
      .def_readonly("lam", &SolveState::lambda, "Lagrange multipliers of Phi")
      .def_readonly("contacts", &SolveState::contacts)
      .def_readonly("reactions", &SolveState::reactions)
      .def_readonly("statistics", &SolveState::statistics)
      .def_readonly("wall_time", &SolveState::wall_time)
      .def_readonly("grasp", &SolveState::grasp, "GraspEvaluation at q (verdict NoObjectDeclared without a rule)")
      .def("__repr__", [](const SolveState& r) {
        return "<SolveState " + std::string(to_string(r.status)) + ": " + r.reason + ">";
      });
  py::class_<StaticResult, SolveState>(m, "StaticResult", "What a static solve returns.")
      .def_readonly("stability", &StaticResult::stability)
      .def_readonly("minima", &StaticResult::minima, "the distinct minima of a multistart")
      .def_readonly("warm_start", &StaticResult::warm_start, "WarmStartOutcome")
      .def_readonly("multistart_q0", &StaticResult::multistart_q0, "q0 of the multistart (for a warm fallback)")
      .def_readonly("multistart_starts", &StaticResult::multistart_starts, "(k, 2) starts of the multistart, or (k, 3) with the object's angle")
      .def("__repr__", [](const StaticResult& r) {
        return "<StaticResult " + std::string(to_string(r.status)) + ": " + r.reason + ">";
      });
  py::class_<DynamicResult, SolveState>(m, "DynamicResult", "What a dynamic run returns.")
      .def_readonly("time", &DynamicResult::time, "final simulated time, s")
      .def_readonly("events", &DynamicResult::events)
      .def_readonly("history", &DynamicResult::history, "when DynamicOptions.record_history")
      .def_readonly("degradation", &DynamicResult::degradation, "retries, order cap, fallbacks")
      .def("__repr__", [](const DynamicResult& r) {
        return "<DynamicResult " + std::string(to_string(r.status)) + ": " + r.reason + ">";
      });
}

}  // namespace orthograsp_bindings
