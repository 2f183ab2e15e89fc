// Kernel evaluations: pure functions of (model, time, q, v, contact onset velocities).
// They hold no state; the caller owns the output buffers (the "data" of Pinocchio and
// MuJoCo), so one Model can be evaluated from many threads at once.
//
// Conventions (SI): q = (x, y, phi) of each non-ground body's centre of mass, stacked;
// v = dq/dt. Phi(q) = 0 are the joint equations, Phi_q their Jacobian,
// Phi_q qddot = gamma. M qddot + Phi_q^T lambda = f(t, q, v) is the motion equation, with
// f = -grad V(t, q) + D(t, q, v): V the potential energy (springs, contact elasticity, cables T L,
// minus actuator work F l, holds, joint stops) and D the dissipative forces (dampers,
// contact hysteresis, friction), D(t, q, 0) = 0.
//
// `onset` holds one approach velocity per contact pair (m/s, see ContactLaw); pass an
// empty vector to use each law's floor.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "orthograsp/model.hpp"
#include "orthograsp/static_time.hpp"

namespace orthograsp {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using VecRef = Eigen::Ref<const VectorXd>;

// ---- kinematics --------------------------------------------------------------
Eigen::Vector2d point_position(const Model& m, const VecRef& q, int point);
Eigen::Vector2d point_velocity(const Model& m, const VecRef& q, const VecRef& v, int point);
// World position of a point given in a body's user frame (e.g. for drawing).
Eigen::Vector2d body_point_position(const Model& m, const VecRef& q, int body, const Eigen::Vector2d& user_local);
// Joint coordinates (revolute: phi_B - phi_A; prismatic, pin-in-slot: slide; weld: NaN).
VectorXd joint_coordinates(const Model& m, const VecRef& q);
VectorXd joint_rates(const Model& m, const VecRef& q, const VecRef& v);
// Length of cable `force` (m): the sum of its segment lengths. Throws ModelError if the
// element is not a cable, EvaluationError if two consecutive path points coincide at q.
double cable_length(const Model& m, const VecRef& q, int force);
// Force (N) with which point actuator `force` pushes its two points apart at time t: its
// pressure profile at t times its area (t = inf: the final value). ModelError if the
// element is not a point actuator.
double actuator_force(const Model& m, int force, double t);
// Torque (N m) of joint torque `force` on its joint's coordinate at time t (t = inf: the
// final value). ModelError if the element is not a joint torque.
double actuator_torque(const Model& m, int force, double t);

// ---- constraints ---------------------------------------------------------------
// Phi stacks the joints' rows, then one row per drive: q_joint - position(t). Only the
// drive rows depend on t; t = kStaticTime (the default) holds each drive at its final value.
VectorXd constraint_residual(const Model& m, const VecRef& q, double t = kStaticTime);  // Phi, size m
MatrixXd constraint_jacobian(const Model& m, const VecRef& q);              // Phi_q, m x n
// gamma with Phi_q qddot = gamma: -(Phi_q v)_q v - Phi_tt (Phi_qt = 0: the drives' rows are
// q_joint - position(t))
VectorXd constraint_gamma(const Model& m, const VecRef& q, const VecRef& v, double t = kStaticTime);
// Phi_t, size m: -d position/dt on the drive rows, 0 on the joints' (Phi_q v + Phi_t = 0)
VectorXd constraint_time_derivative(const Model& m, double t);
// sum_i w_i Hess(Phi_i), n x n: the q-derivative of Phi_q^T w
MatrixXd constraint_hessian_contraction(const Model& m, const VecRef& q, const VecRef& w);
// d(Phi_q v)/dq, m x n
MatrixXd constraint_velocity_jacobian(const Model& m, const VecRef& q, const VecRef& v);

// ---- inertia -------------------------------------------------------------------
VectorXd mass_diagonal(const Model& m);  // (m, m, I) per body: M is constant and diagonal
double kinetic_energy(const Model& m, const VecRef& v);

// ---- energy and forces -----------------------------------------------------------
double potential_energy(const Model& m, double t, const VecRef& q);
VectorXd potential_gradient(const Model& m, double t, const VecRef& q);
MatrixXd potential_hessian(const Model& m, double t, const VecRef& q);
VectorXd generalized_forces(const Model& m, double t, const VecRef& q, const VecRef& v, const VecRef& onset);
struct ForceJacobians {
  VectorXd f;
  MatrixXd dq, dv;  // df/dq, df/dv
};
ForceJacobians generalized_force_jacobians(const Model& m, double t, const VecRef& q, const VecRef& v,
                                           const VecRef& onset);

// ---- inequalities (static model): lower <= h(q) <= upper ---------------------------
VectorXd inequality_values(const Model& m, const VecRef& q);
MatrixXd inequality_jacobian(const Model& m, const VecRef& q);
MatrixXd inequality_hessian_contraction(const Model& m, const VecRef& q, const VecRef& w);

// ---- contacts ----------------------------------------------------------------------
struct ContactReport {
  std::string name;
  int pair = -1;
  double gap = 0.0;               // m, negative when indenting
  double indentation = 0.0;       // m, max(-gap, 0)
  double indentation_rate = 0.0;  // m/s
  double tangential_velocity = 0.0;  // m/s, circle relative to segment along the tangent
  double normal_force = 0.0;      // N, on the circle along `normal` (>= 0)
  double tangential_force = 0.0;  // N, on the circle along `tangent`
  Eigen::Vector2d point = Eigen::Vector2d::Zero();    // x_C, world
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();   // n_C, from the segment to the centre
  Eigen::Vector2d tangent = Eigen::Vector2d::Zero();  // t_C
  int segment_case = 1;  // 0: end A, 1: interior, 2: end B (Eq 6)
  double along = 0.0;    // projection parameter of the centre, 0..1 inside the segment
  bool active() const { return indentation > 0.0; }
};
std::vector<ContactReport> contact_reports(const Model& m, double t, const VecRef& q, const VecRef& v,
                                           const VecRef& onset);

// Force and moment that joint j's multipliers exert on its body B: (Fx, Fy) in world and
// the moment about B's joint point. The reaction on body A is the negative.
Eigen::Vector3d joint_reaction(const Model& m, const VecRef& q, const VecRef& lambda, int joint);

}  // namespace orthograsp
