// The frictionless static escape force: from a grasp equilibrium, a force F on the
// object's centre of mass along a world direction theta is raised quasi-statically, the
// equilibrium followed in F, until the grasp stops holding. What ended it is a fold of the
// equilibrium path (no stable equilibrium nearby beyond F: the reduced Hessian's smallest
// eigenvalue goes through zero) or the grasp rule's verdict (a required group loses its
// last contact above the rule's threshold: the object leaves). A fold is confirmed by a warm
// static solve (the dense Newton with its shifted Hessian) at the first load that does not
// hold, from the last state that does: a stable held state within nearby_distance resumes
// the continuation (the corrector had stopped at a contact opening or a segment's end, not
// at the end of the grasp); a state that does not hold or lies farther confirms the fold;
// neither (the solve stops near without converging) leaves the end unconfirmed, and no
// escape force is reported for it.
//
// Method (static_escape.cpp): natural-parameter continuation in F with a tangent predictor
// (dq/dF from the KKT matrix) and a Newton corrector on the equilibrium equations with the
// active inequalities held (released or added between corrections when a multiplier
// changes sign or a bound is crossed), steps doubled while the corrector converges fast,
// and bisection on F between the last holding and the first non-holding load down to
// relative_tolerance. SI units; the direction in radians, counter-clockwise from world +x.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "orthograsp/model.hpp"
#include "orthograsp/static_solver.hpp"

namespace orthograsp {

// Why the continuation in the load stopped.
enum class EscapeEnd {
  Fold,          // no stable equilibrium near the path beyond escape_force
  ContactsLost,  // a required group has no contact above the grasp rule's threshold
  ForceCap,      // still held at force_cap: the escape force is at least that
  NotHeld,       // the start does not hold the object (or is not a stable equilibrium)
  StepLimit,     // max_steps corrections used before the end was located
  Unconfirmed,   // the continuation stopped, but the warm solve beyond could not tell a fold
};

// "fold", "contacts_lost", "force_cap", "not_held", "step_limit", "unconfirmed"
const char* escape_end_name(EscapeEnd e);

struct EscapeOptions {
  double relative_tolerance = 1e-3;  // bracket of the end: (upper - escape_force) <= this x upper
  double initial_step = 0.0;         // N; <= 0: 0.05 x F_hold of the start
  double force_cap = 0.0;            // N; <= 0: 20 x F_hold of the start
  int max_steps = 400;               // corrections per direction (accepted and rejected)
  int max_newton_iterations = 12;    // per correction
  int confirm_iterations = 60;       // of the warm solve that confirms a fold
  double nearby_distance = 1e-3;     // m: a held state beyond the end within this (object's centre) resumes
};

// One accepted point of the path.
struct EscapePathPoint {
  double force = 0.0;           // N
  double min_eigenvalue = 0.0;  // smallest eigenvalue of the reduced Hessian (scaled, as Stability)
  double hold_force = 0.0;      // N, F_hold of the contacts at this load
};

struct EscapeResult {
  double direction = 0.0;     // rad
  // N: the last load that holds (StepLimit, Unconfirmed: NaN, not located; see held_force)
  double escape_force = std::numeric_limits<double>::quiet_NaN();
  double held_force = std::numeric_limits<double>::quiet_NaN();    // N: the last load that holds, always
  double upper_force = std::numeric_limits<double>::quiet_NaN();   // N: the first that does not (cap: the cap)
  EscapeEnd end = EscapeEnd::NotHeld;
  std::string reason;
  Eigen::VectorXd q;          // the state at escape_force
  std::vector<EscapePathPoint> path;
  int corrections = 0, newton_iterations = 0, rejected = 0;
  int confirmations = 0;      // warm solves beyond a candidate fold (resumed ones included)
};

// The equilibrium under a fixed load (F along direction), followed from q's load-free
// equilibrium with the continuation's predictor and corrector (no grasp verdict on the
// way): for checks of the path and its tangent.
struct LoadEquilibrium {
  bool converged = false;
  bool stable = false;
  Eigen::VectorXd q;        // SI
  Eigen::VectorXd tangent;  // dq/dF at q (m/N, rad/N), fixed coordinates 0
  double min_eigenvalue = std::numeric_limits<double>::quiet_NaN();
  int iterations = 0;
  GraspEvaluation grasp;    // the grasp rule at q with the load on the object counted
};

// Throws ModelError when the model declares no object body, std::invalid_argument on a
// q of the wrong size or not finite, a non-finite direction or bad options. The model's
// own loads and gravity stay as they are; the escape load is added to them.
EscapeResult escape_force(const Model& model, const StaticOptions& options, const Eigen::VectorXd& q,
                          double direction, const EscapeOptions& escape = {});
// One escape force per direction, each continued from q.
std::vector<EscapeResult> escape_polar(const Model& model, const StaticOptions& options, const Eigen::VectorXd& q,
                                       const std::vector<double>& directions, const EscapeOptions& escape = {});
LoadEquilibrium load_equilibrium(const Model& model, const StaticOptions& options, const Eigen::VectorXd& q,
                                 double direction, double force, int max_newton_iterations = 30);

}  // namespace orthograsp
