// What "a grasp" means, in one place: a rule that is part of the model (ModelSpec::grasp,
// its data in grasp_rule.hpp) and one evaluation of it at a state. Solvers select and report by it; Python only reads
// its verdicts.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "orthograsp/grasp_rule.hpp"

namespace orthograsp {

class Model;

enum class GraspVerdict { Holds, NoObjectDeclared, NothingTouches, MissingGroup, Unbalanced };

struct GraspEvaluation {
  GraspVerdict verdict = GraspVerdict::NoObjectDeclared;
  bool holds = false;
  double hold_force = 0.0;  // N: F_hold = sum of normal forces of the contacts on the object body
  Eigen::Vector2d net_force = Eigen::Vector2d::Zero();  // N: net contact force (normal + tangential) on the object
  // N m: for an object with a non-circular contact shape, the net moment of every force
  // element on it about its centre of mass (a circle's normal forces have none); else 0.
  double net_moment = 0.0;
  std::vector<std::string> touching;        // contacts on the object above the threshold, model order
  std::vector<std::string> missing_groups;  // required groups without a touching contact
  std::string explanation;                  // names the groups and contacts
};

const char* grasp_verdict_name(GraspVerdict v);  // "holds", "no_object_declared", ...

// The rule at (t, q), with zero velocity (contact forces are elastic only). Throws
// std::invalid_argument when q has the wrong size or is not finite.
GraspEvaluation evaluate_grasp(const Model& model, double t, const Eigen::VectorXd& q);
// The same with the contact forces at velocity v (a dynamic run's final state: its F_hold
// includes the contact damping of the residual speeds, as the contact reports do).
GraspEvaluation evaluate_grasp(const Model& model, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v);
// The same with each contact's onset velocity (a dynamic run mid-impact: the hysteresis
// laws need it; one per contact pair, or empty for the laws' floor), as contact_reports.
GraspEvaluation evaluate_grasp(const Model& model, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                               const Eigen::VectorXd& onset);

}  // namespace orthograsp
