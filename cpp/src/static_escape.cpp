// The escape force: continuation of a grasp equilibrium in a load on the object
// (orthograsp/escape.hpp). Each step predicts along the tangent dx/dF, corrects by Newton
// with the working set held (static/load_corrector.hpp) and judges the point: converged to
// a stable equilibrium whose grasp holds by the rule (the load counted in its net force).
// Steps double while the corrector needs few iterations; the first step that does not hold
// brackets the end, which bisection on F narrows to the relative tolerance, always from
// the last point that holds. A fold so located is checked by a warm static solve beyond it
// (look_beyond) before it is reported.
#include "orthograsp/escape.hpp"

#include <cmath>
#include <stdexcept>

#include "message_text.hpp"
#include "orthograsp/static_time.hpp"
#include "static/backends.hpp"
#include "static/load_corrector.hpp"
#include "static/loaded_grasp.hpp"

namespace orthograsp {

namespace {

// How a trial point of the path came out.
enum class Trial { Holds, Fold, ContactsLost };

struct Context {
  const Model& model;
  const StaticOptions& options;
  StaticProblem problem;
  StaticProblem loaded;  // the same problem with the escape load's work in it, for the warm solves
  Eigen::Vector2d direction;
  LoadCorrector corrector;

  Context(const Model& m, const StaticOptions& o, const VectorXd& q, double theta)
      : model(m),
        options(o),
        problem(m, q, o.fixed_coordinates, o.length_scale,
                o.energy_scale > 0.0 ? o.energy_scale : reference_energy(m, q, o.length_scale)),
        loaded(m, q, o.fixed_coordinates, o.length_scale, problem.energy_scale()),
        direction(std::cos(theta), std::sin(theta)),
        corrector(problem, options, direction) {}

  GraspEvaluation grasp(const LoadPoint& p) const {
    return evaluate_grasp_with_object_force(model, kStaticTime, problem.coordinates(p.x), p.force * direction);
  }
};

void check_arguments(const Model& model, const StaticOptions& options, const VectorXd& q, double direction) {
  if (model.grasp_indices().object < 0)
    throw ModelError("escape force: the model declares no object body (grasp rule's object_body)");
  if (q.size() != model.num_coordinates())
    throw std::invalid_argument("escape force: expected " + std::to_string(model.num_coordinates()) +
                                " coordinates, got " + std::to_string(q.size()));
  if (!q.allFinite()) throw std::invalid_argument("escape force: q is not finite");
  if (!std::isfinite(direction)) throw std::invalid_argument("escape force: the direction is not finite");
  if (!(options.length_scale > 0.0)) throw std::invalid_argument("escape force: length_scale must be > 0");
}

void check_options(const EscapeOptions& e) {
  if (!(e.relative_tolerance > 0.0 && e.relative_tolerance < 1.0))
    throw std::invalid_argument("escape force: relative_tolerance must be in (0, 1), got " +
                                significant(e.relative_tolerance));
  if (!std::isfinite(e.initial_step) || !std::isfinite(e.force_cap))
    throw std::invalid_argument("escape force: initial_step and force_cap must be finite");
  if (e.max_steps < 1 || e.max_newton_iterations < 1)
    throw std::invalid_argument("escape force: max_steps and max_newton_iterations must be >= 1");
}

bool stable(const LoadPoint& p, const StaticOptions& o) {
  return p.min_eigenvalue > o.stability_tolerance * std::max(1.0, std::abs(p.min_eigenvalue));
}

// The first required group that keeps no contact above the rule's threshold at `force`, each
// contact's normal force extrapolated linearly from `from` along the path's tangent. Near
// its end a rigid grasp's contact forces are linear in the load, while the indentations
// are not (delta ~ N^(1/n)): the forces tell whether a contact opens before `force`.
// Empty: every group keeps one.
std::string group_lost_ahead(const Context& ctx, const LoadPoint& from, double force) {
  const Model& m = ctx.model;
  const double eps = 1e-6 * std::max(1.0, from.force);
  const VectorXd v = VectorXd::Zero(m.num_coordinates());
  const std::vector<ContactReport> a = contact_reports(m, kStaticTime, ctx.problem.coordinates(from.x), v, VectorXd());
  const std::vector<ContactReport> b =
      contact_reports(m, kStaticTime, ctx.problem.coordinates(from.x + eps * from.tangent), v, VectorXd());
  std::vector<double> ahead(m.contacts().size(), 0.0);
  for (size_t k = 0; k < a.size(); ++k)
    ahead[a[k].pair] = a[k].normal_force + (b[k].normal_force - a[k].normal_force) / eps * (force - from.force);
  const std::vector<std::vector<int>>& groups = m.grasp_indices().groups;
  for (size_t g = 0; g < groups.size(); ++g) {
    bool any = false;
    for (int c : groups[g]) any = any || ahead[c] > m.grasp().contact_force_threshold;
    if (!any) return m.grasp().required_groups[g].name;
  }
  return "";
}

// Predict from `from` to `force`, correct and judge. A correction that fails, or ends
// unstable, is a fold unless the contact forces extrapolated from `from` lose a group
// first: a contact that opens leaves a direction without stiffness, so no equilibrium is
// found beyond it either, and the grasp ended by losing the contacts. `seen`: the grasp
// rule at the point judged.
Trial attempt(const Context& ctx, const LoadPoint& from, double force, int max_iterations, LoadPoint& out,
              EscapeResult& r, GraspEvaluation& seen) {
  out = from;
  out.x = from.x + (force - from.force) * from.tangent;
  out.force = force;
  ++r.corrections;
  const Correction c = ctx.corrector.correct(force, out, max_iterations, r.newton_iterations);
  if (c != Correction::Converged || !stable(out, ctx.options)) {
    const std::string lost = group_lost_ahead(ctx, from, force);
    if (lost.empty()) return Trial::Fold;
    seen = GraspEvaluation{};
    seen.verdict = GraspVerdict::MissingGroup;
    seen.missing_groups = {lost};
    seen.explanation = "group '" + lost + "' has no contact above " +
                       significant(ctx.model.grasp().contact_force_threshold) +
                       " N (contact forces extrapolated along the path)";
    return Trial::ContactsLost;
  }
  seen = ctx.grasp(out);
  if (seen.holds) return Trial::Holds;
  if (seen.verdict == GraspVerdict::MissingGroup || seen.verdict == GraspVerdict::NothingTouches)
    return Trial::ContactsLost;
  return Trial::Fold;
}

EscapePathPoint path_point(const Context& ctx, const LoadPoint& p) {
  return {p.force, p.min_eigenvalue, ctx.grasp(p).hold_force};
}

// What a warm static solve at a load just beyond a candidate fold found.
enum class Beyond {
  GivesWay,    // no held state near: the fold is confirmed
  HeldNearby,  // a stable state that holds, within nearby_distance: the path goes on from it
  Unknown,     // the solve stopped near the last state without converging: nothing confirmed
};

// The object's centre displacement (m) between two points of the path.
double object_moved(const Context& ctx, const VectorXd& a, const VectorXd& b) {
  const int c = ctx.model.bodies()[ctx.model.grasp_indices().object].coordinate;
  return (ctx.problem.coordinates(a).segment<2>(c) - ctx.problem.coordinates(b).segment<2>(c)).norm();
}

// The dense Newton (shifted reduced Hessian, trust region: it descends the energy with the
// load where the corrector's plain Newton needs a positive definite Hessian along its
// working set) at `force` from the tangent's prediction off `held`. A converged state is
// corrected once more by the corrector, for its working set, eigenvalue and tangent.
Beyond look_beyond(Context& ctx, const LoadPoint& held, double force, const EscapeOptions& e, LoadPoint& next,
                   std::string& found, EscapeResult& r) {
  ++r.confirmations;
  ctx.loaded.set_load_work(force * ctx.corrector.load_gradient());
  BackendSettings s;
  s.tolerance = ctx.options.tolerance;
  s.constraint_tolerance = 1e-2 * ctx.options.constraint_tolerance / ctx.options.length_scale;
  s.max_iterations = e.confirm_iterations;
  s.max_wall_time = ctx.options.max_wall_time;
  const BackendOutcome o = solve_with_newton(ctx.loaded, held.x + (force - held.force) * held.tangent, s);
  r.newton_iterations += o.iterations;
  const double moved = o.x.allFinite() ? object_moved(ctx, o.x, held.x) : std::numeric_limits<double>::infinity();
  const std::string far = significant(1e3 * moved) + " mm";
  if (moved > e.nearby_distance) {
    // Converged far off: another configuration, which may itself hold (the object snaps into it).
    LoadPoint there = held;
    there.x = o.x;
    there.force = force;
    const bool holds_there = o.backend_success && ctx.grasp(there).holds;
    found = !o.backend_success ? "a warm solve at " + significant(force) + " N runs " + far + " away (" + o.message + ")"
            : holds_there      ? "a warm solve at " + significant(force) + " N snaps to a held state " + far + " away"
                               : "a warm solve at " + significant(force) + " N ends " + far +
                                " away, in a state that does not hold";
    return Beyond::GivesWay;
  }
  if (!o.backend_success) {
    found = "a warm solve at " + significant(force) + " N stopped " + far + " from the last state (" + o.message + ")";
    return Beyond::Unknown;
  }
  next = held;
  next.x = o.x;
  next.side = ctx.corrector.working_set(o.x);
  ++r.corrections;
  const Correction c = ctx.corrector.correct(force, next, e.max_newton_iterations, r.newton_iterations);
  if (c == Correction::Converged && stable(next, ctx.options) && ctx.grasp(next).holds &&
      object_moved(ctx, next.x, held.x) <= e.nearby_distance)
    return Beyond::HeldNearby;
  const GraspEvaluation g = ctx.grasp(next);
  const std::string at = "the state a warm solve at " + significant(force) + " N finds " + far + " away";
  if (c != Correction::Converged) {
    found = at + " is one the corrector does not converge at";
    return Beyond::Unknown;
  }
  found = !stable(next, ctx.options) ? at + " is not a stable equilibrium"
          : !g.holds                 ? at + " does not hold: " + g.explanation
                                     : at + " moves " + significant(1e3 * object_moved(ctx, next.x, held.x)) +
                                         " mm once corrected";
  return Beyond::GivesWay;
}

}  // namespace

const char* escape_end_name(EscapeEnd e) {
  switch (e) {
    case EscapeEnd::Fold: return "fold";
    case EscapeEnd::ContactsLost: return "contacts_lost";
    case EscapeEnd::ForceCap: return "force_cap";
    case EscapeEnd::NotHeld: return "not_held";
    case EscapeEnd::StepLimit: return "step_limit";
    case EscapeEnd::Unconfirmed: return "unconfirmed";
  }
  return "?";
}

EscapeResult escape_force(const Model& model, const StaticOptions& options, const VectorXd& q, double direction,
                          const EscapeOptions& escape) {
  check_arguments(model, options, q, direction);
  check_options(escape);
  Context ctx(model, options, q, direction);
  EscapeResult r;
  r.direction = direction;
  LoadPoint held;
  held.x = VectorXd::Zero(ctx.problem.num_variables());
  held.lambda = VectorXd::Zero(ctx.problem.num_equalities());
  held.mu = VectorXd::Zero(ctx.problem.num_inequalities());
  held.side = ctx.corrector.working_set(held.x);
  ++r.corrections;
  const Correction c0 = ctx.corrector.correct(0.0, held, escape.max_newton_iterations, r.newton_iterations);
  const GraspEvaluation g0 = c0 == Correction::Converged ? ctx.grasp(held) : GraspEvaluation{};
  if (c0 != Correction::Converged || !stable(held, options) || !g0.holds) {
    r.end = EscapeEnd::NotHeld;
    r.escape_force = r.held_force = 0.0;
    r.upper_force = 0.0;
    r.q = ctx.problem.coordinates(held.x);
    r.reason = c0 != Correction::Converged ? "the start is not an equilibrium the corrector reaches"
               : !stable(held, options)    ? "the start is not a stable equilibrium (smallest reduced-Hessian "
                                             "eigenvalue " + significant(held.min_eigenvalue) + ")"
                                           : "the start does not hold the object: " + g0.explanation;
    return r;
  }
  const double hold0 = g0.hold_force;
  const double cap = escape.force_cap > 0.0 ? escape.force_cap : 20.0 * hold0;
  double step = escape.initial_step > 0.0 ? escape.initial_step : 0.05 * hold0;
  if (!(cap > 0.0 && step > 0.0))
    throw std::invalid_argument("escape force: F_hold of the start is 0; give initial_step and force_cap");
  r.path.push_back(path_point(ctx, held));

  // March, doubling the step while the corrector converges in a few iterations, until a
  // load does not hold; then bisect between the last load that holds and the first that
  // does not. A failure counts as the end only once it is seen from a load within the
  // tolerance below it: one seen from farther away (a long step over a contact onset or a
  // segment's end) is tried again from the nearest load that holds, and the march goes on
  // when it holds after all.
  LoadPoint trial;
  GraspEvaluation seen, beyond;  // the grasp rule at the last trial, and at the first load that does not hold
  double upper = 0.0;            // the first load that does not hold (0: none yet)
  bool confirmed = false;        // ... seen from within the tolerance below it
  Trial upper_kind = Trial::Holds;
  bool beyond_checked = false;   // a fold at `upper` was looked beyond
  Beyond beyond_kind = Beyond::Unknown;
  std::string beyond_found;      // what the warm solve beyond it found
  const auto close = [&](double f) { return f - held.force <= escape.relative_tolerance * f; };
  while (r.corrections < escape.max_steps) {
    double target;
    if (upper == 0.0) {
      if (held.force >= cap) {
        r.end = EscapeEnd::ForceCap;
        r.escape_force = r.held_force = r.upper_force = cap;
        r.q = ctx.problem.coordinates(held.x);
        r.reason = "still held at the force cap " + significant(cap) + " N";
        return r;
      }
      target = std::min(held.force + step, cap);
    } else if (!close(upper)) {
      target = 0.5 * (held.force + upper);
    } else if (!confirmed) {
      target = upper;
    } else if (upper_kind == Trial::Fold && !beyond_checked) {
      // A fold located: a warm solve at the first load that does not hold tells a real one
      // from a corrector stopped at a non-smooth point of a path that goes on.
      beyond_checked = true;
      LoadPoint next;
      const Beyond b = look_beyond(ctx, held, upper, escape, next, beyond_found, r);
      if (b == Beyond::HeldNearby) {
        const double from = held.force;
        held = next;
        r.path.push_back(path_point(ctx, held));
        step = std::max(2.0 * (upper - from), escape.relative_tolerance * upper);
        upper = 0.0;
        confirmed = beyond_checked = false;
        continue;
      }
      beyond_kind = b;
      break;
    } else {
      break;
    }
    const double from = held.force;
    const int before = r.newton_iterations;
    const Trial t = attempt(ctx, held, target, escape.max_newton_iterations, trial, r, seen);
    if (t == Trial::Holds) {
      held = trial;
      r.path.push_back(path_point(ctx, held));
      if (target == upper) {  // the failure was the long step's: march on from here
        upper = 0.0;
        step = 2.0 * (target - from);
      } else if (upper == 0.0 && r.newton_iterations - before <= 4) {
        step *= 2.0;
      }
    } else {
      ++r.rejected;
      confirmed = close(target);
      upper = target;
      upper_kind = t;
      beyond = seen;
    }
  }
  r.held_force = held.force;
  r.upper_force = upper;
  r.q = ctx.problem.coordinates(held.x);
  if (upper == 0.0 || !confirmed || (upper_kind == Trial::Fold && !beyond_checked)) {
    r.end = EscapeEnd::StepLimit;
    r.reason = "the end was not located within " + std::to_string(escape.max_steps) + " corrections (held at " +
               significant(held.force) + " N)";
    return r;
  }
  const std::string where = significant(held.force) + " N";
  if (upper_kind == Trial::ContactsLost) {
    r.end = EscapeEnd::ContactsLost;
    r.reason = "contacts lost beyond " + where + ": " + beyond.explanation;
  } else if (beyond_kind == Beyond::GivesWay) {
    r.end = EscapeEnd::Fold;  // (the rule's explanation at the first load that fails is not a reason here)
    r.reason = "fold beyond " + where + ": " + beyond_found + " (smallest reduced-Hessian eigenvalue " +
               significant(held.min_eigenvalue) + " at the last load that holds)";
  } else {
    r.end = EscapeEnd::Unconfirmed;
    r.reason = "held at " + where + ", the end beyond not confirmed: " + beyond_found;
    return r;
  }
  r.escape_force = held.force;
  return r;
}

std::vector<EscapeResult> escape_polar(const Model& model, const StaticOptions& options, const VectorXd& q,
                                       const std::vector<double>& directions, const EscapeOptions& escape) {
  std::vector<EscapeResult> out;
  out.reserve(directions.size());
  for (double d : directions) out.push_back(escape_force(model, options, q, d, escape));
  return out;
}

LoadEquilibrium load_equilibrium(const Model& model, const StaticOptions& options, const VectorXd& q, double direction,
                                 double force, int max_newton_iterations) {
  check_arguments(model, options, q, direction);
  if (!std::isfinite(force)) throw std::invalid_argument("load equilibrium: the force is not finite");
  const Context ctx(model, options, q, direction);
  LoadPoint p;
  p.x = VectorXd::Zero(ctx.problem.num_variables());
  p.lambda = VectorXd::Zero(ctx.problem.num_equalities());
  p.mu = VectorXd::Zero(ctx.problem.num_inequalities());
  p.side = ctx.corrector.working_set(p.x);
  LoadEquilibrium out;
  out.converged = ctx.corrector.correct(0.0, p, max_newton_iterations, out.iterations) == Correction::Converged;
  // Along the path from q's load-free equilibrium to `force`: tangent predictions, the step
  // doubled after a correction and halved after a failure.
  double step = force / 4.0;
  for (int k = 0; out.converged && p.force != force && k < 200; ++k) {
    if (std::abs(step) < 1e-9 * std::max(1.0, std::abs(force))) {
      out.converged = false;
      break;
    }
    LoadPoint trial = p;
    const double target = std::abs(force - p.force) <= std::abs(step) ? force : p.force + step;
    trial.x = p.x + (target - p.force) * p.tangent;
    if (ctx.corrector.correct(target, trial, max_newton_iterations, out.iterations) == Correction::Converged) {
      p = trial;
      step *= 2.0;
    } else {
      step /= 2.0;
    }
  }
  out.q = ctx.problem.coordinates(p.x);
  if (!out.converged || p.force != force) {
    out.converged = false;
    return out;
  }
  out.stable = stable(p, options);
  out.min_eigenvalue = p.min_eigenvalue;
  out.tangent = VectorXd::Zero(model.num_coordinates());
  const std::vector<int>& free = ctx.problem.free_coordinates();
  for (size_t v = 0; v < free.size(); ++v)
    out.tangent[free[v]] = p.tangent[v] * ctx.problem.coordinate_scale()[free[v]];
  out.grasp = ctx.grasp(p);
  return out;
}

}  // namespace orthograsp
