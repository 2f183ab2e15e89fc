// What a solver returns: the same shape for the static and the dynamic model, so that
// metrics, reports and comparisons treat them alike. Plain data, SI units.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "orthograsp/kernel.hpp"

namespace orthograsp {

// Reaction of one joint: force (world, N) and moment (N m, about B's joint point)
// exerted on its body B by its body A; from the Lagrange multipliers.
struct JointReaction {
  std::string joint;
  Eigen::Vector3d force_moment = Eigen::Vector3d::Zero();
};

// A discrete event of a dynamic run.
struct Event {
  double time = 0.0;
  std::string kind;   // "onset", "separation", "limit", "release"
  std::string name;   // contact pair, joint or force element
  int index = -1;     // its index in the model
  double velocity = 0.0;  // onset: approach velocity (m/s, > 0 closing); limit: coordinate rate
};

// Sampled time history (rows = samples).
struct History {
  Eigen::VectorXd t;
  Eigen::MatrixXd q, v;
  Eigen::VectorXd kinetic_energy;
};

// Second-order check at a static equilibrium: the Hessian of the Lagrangian reduced to
// the null space of the active constraints' Jacobian.
struct Stability {
  bool evaluated = false;
  bool stable = false;
  double min_eigenvalue = std::numeric_limits<double>::quiet_NaN();
  int null_space_dimension = 0;
  std::string verdict;  // "stable", "unstable", "neutral" or why it was not evaluated
};

// One distinct local minimum found by a multistart (static model).
struct Minimum {
  Eigen::VectorXd q;
  double energy = 0.0;
  double kkt_residual = 0.0;  // norm of the projected gradient
  bool holds_object = false;  // grasp.holds
  Stability stability;
  int starts = 0;  // how many starts converged to it
  double hold_force = 0.0;  // grasp.hold_force: sum of normal contact forces on the object, N
  GraspEvaluation grasp;    // the model's grasp rule at q
};

struct Result {
  std::string status;  // "converged", "settled", "not_settled", "failed", ...
  bool success = false;
  std::string reason;  // human-readable, always set
  double time = std::numeric_limits<double>::quiet_NaN();  // final simulated time (dynamic)
  Eigen::VectorXd q, v, lambda;
  std::vector<ContactReport> contacts;
  std::vector<JointReaction> reactions;
  std::map<std::string, double> statistics;  // steps, evaluations, iterations, starts, ...
  double wall_time = 0.0;  // s
  std::vector<Event> events;        // dynamic
  History history;                  // dynamic, when requested
  Stability stability;              // static
  std::vector<Minimum> minima;      // static multistart
  GraspEvaluation grasp;            // the model's grasp rule at q (NoObjectDeclared without one)
};

// Joint reactions for all joints from multipliers lambda (kernel's joint_reaction).
inline std::vector<JointReaction> joint_reactions(const Model& m, const VecRef& q, const VecRef& lambda) {
  std::vector<JointReaction> r;
  for (int j = 0; j < static_cast<int>(m.joints().size()); ++j)
    r.push_back(JointReaction{m.joints()[j].name, joint_reaction(m, q, lambda, j)});
  return r;
}

}  // namespace orthograsp
