// The static model (paper Eq 14): total potential energy V(t = inf, q) minimised under the
// joint equations Phi(q) = 0 and the model's inequalities lower <= h(q) <= upper, with
// Ipopt (reference: exact derivatives, sparse) or NLopt SLSQP (dense) as the backend.
//
// Every result is verified by our own code before it is called "converged":
// ||Phi||_inf <= constraint_tolerance (SI), inequality violation <= constraint_tolerance,
// and the KKT (projected gradient) residual <= kkt_tolerance. Multipliers follow the
// dynamic equations' sign, M q'' + Phi_q^T lambda = f, so at equilibrium
// Phi_q^T lambda = -grad V on the free coordinates (paper Eq 15-17).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "orthograsp/model.hpp"
#include "orthograsp/static_result.hpp"

namespace orthograsp {

enum class StaticBackend { Ipopt, Slsqp };
enum class StaticHessian { Exact, Lbfgs };  // Ipopt only; SLSQP builds its own BFGS update
// Ipopt's linear solver: Dense, a dense Bunch-Kaufman LDL^T (LAPACK) in Ipopt's MA27 slot,
// thread-safe and far cheaper per call on problems of our size; Mumps, Ipopt's own (calls
// serialised process-wide: MUMPS is not thread-safe).
enum class StaticLinearSolver { Dense, Mumps };
// Multistart: Exhaustive runs every start through every stage with the backend (the
// reference); Fast (Ipopt backend, exact Hessian) solves each stage with the lean dense
// Newton solver first (Ipopt when it fails) to full tolerance, so that starts reaching one
// point merge after every stage, and skips what cannot change the selection (see
// static_multistart.cpp).
enum class MultistartMode { Fast, Exhaustive };

struct StaticOptions {
  StaticBackend backend = StaticBackend::Ipopt;
  StaticHessian hessian = StaticHessian::Exact;
  StaticLinearSolver linear_solver = StaticLinearSolver::Dense;  // Ipopt only

  // Backend stopping tolerance, on the scaled problem (see length_scale, energy_scale).
  double tolerance = 1e-10;
  int max_iterations = 1000;    // per solve (Ipopt iterations; SLSQP: objective evaluations / 3)
  double max_wall_time = 30.0;  // s per backend call: no solve can hang

  // Acceptance by our own check, SI: m for lengths, rad for angles.
  double constraint_tolerance = 1e-9;
  // Projected gradient residual, scaled: generalized force x length_scale / energy_scale
  // (with the automatic energy scale, 1e-7 is 1e-6 of the largest drive force).
  double kkt_tolerance = 1e-7;
  // An inequality counts as active within active_tolerance x its unit scale (m or rad
  // x length_scale/1 m for lengths: the default 1e-6 is 1e-9 m with length_scale 1 mm).
  double active_tolerance = 1e-6;

  // Scaling: translations are divided by length_scale (m), the energy by energy_scale
  // (J). energy_scale <= 0 picks it from the model: max drive force x 10 length_scale
  // (actuators, constant forces; torques x 0.1 rad), else |grad V(q0)| x length_scale.
  double length_scale = 1e-3;
  double energy_scale = 0.0;

  // Continuation in the contact stiffness: each stage sets every contact's K_c to the
  // stage value and starts from the previous stage's solution; the final solve always
  // uses the model as given (skipped when the last stage equals it). Empty: one solve.
  std::vector<double> stiffness_stages;
  // Ipopt's tolerance in the intermediate stages (scaled; <= 0: tolerance). Only the
  // final stage's point is verified, the others only have to bring it close. (SLSQP keeps
  // `tolerance`: its step test stops it short of the point on a loose tolerance.)
  double stage_tolerance = 1e-6;
  // Ipopt: each stage starts from the previous stage's multipliers (warm_start_init_point).
  bool warm_start = true;

  // Coordinates kept at their start value (e.g. a frictionless object's rotation).
  std::vector<int> fixed_coordinates;

  // Stability: smallest eigenvalue of the reduced Hessian (scaled units, see above),
  // "neutral" when |lambda_min| <= stability_tolerance x max(1, max |eigenvalue|).
  double stability_tolerance = 1e-9;

  // Multistart.
  MultistartMode multistart = MultistartMode::Fast;
  int max_starts = 10000;            // more rows in `starts` is an error (std::invalid_argument)
  double max_total_wall_time = 120.0;  // s per solve, all starts and stages: status "time_limit" when hit
  // Worker threads. Exhaustive: the starts of each stage in parallel. Fast: after the nearest
  // start, the next ones run ahead on the other threads and are dropped once an earlier one
  // decides (statistic starts_speculative), so the result does not depend on `threads`.
  // NB: Ipopt calls with MUMPS are serialised (not thread-safe).
  int threads = 1;
  double merge_tolerance = 1e-6;     // m / rad: two solutions closer than this are one
  bool prune_starts = true;          // stop continuing starts whose object touches nothing
};

// A square grid of start positions (x, y) in [x_min, x_max] x [y_min, y_max], spacing
// apart, anchored at (x_min, y_min); returns a (k, 2) matrix.
Eigen::MatrixXd grid_starts(double x_min, double x_max, double y_min, double y_max, double spacing);

class StaticSolver {
 public:
  // Throws std::invalid_argument on inconsistent options (bad indices, scales, stages).
  StaticSolver(Model model, StaticOptions options = {});

  const Model& model() const { return model_; }
  const StaticOptions& options() const { return options_; }

  // One start: q0 should be close to closure; it is assembled (fixed coordinates
  // prescribed) before the solve. Never throws for a solver failure: see StaticResult.status
  // ("converged", "not_converged", "infeasible", "failed") and StaticResult.reason.
  StaticResult solve(const Eigen::VectorXd& q0) const;

  // Many starts: the grasp rule's object body (ModelSpec::grasp) is placed with its
  // centre at each row (x, y) of `starts` (a third column: also its angle, unless the
  // object's angle is a fixed coordinate), the rest assembled from q0; all distinct
  // converged points go to StaticResult.minima (each with its GraspEvaluation), the selected one
  // to StaticResult.q and StaticResult.grasp: a point that holds by the rule first, then a stable
  // one, then the lowest KKT residual. Status "converged" with a selected grasp,
  // "no_grasp" when points converged but none holds the object (StaticResult.q: the best of
  // them by the same order), "failed" when none converged. Throws ModelError when the
  // model declares no object body.
  StaticResult solve_multistart(const Eigen::VectorXd& q0, const Eigen::MatrixXd& starts) const;

  // Continuation from a neighbouring design's solution (`previous`, e.g. the last case of
  // a sweep; or q_hint when given): the point is assembled on this model and solved with
  // the Newton stage solver (at the model as given, then through the stiffness stages if
  // that fails). It is kept (warm_start Continued) when it converges, is stable, holds the
  // object by the grasp rule and the same contacts touch as in `previous`; otherwise the
  // grasp changed character and the full multistart runs (FellBack) from q0 / starts, or,
  // when these are empty, from previous.multistart_q0 (assembled here) and
  // previous.multistart_starts. Throws std::invalid_argument when neither is available.
  StaticResult solve_warm(const StaticResult& previous, const Eigen::VectorXd& q_hint = Eigen::VectorXd(),
                    const Eigen::VectorXd& q0 = Eigen::VectorXd(), const Eigen::MatrixXd& starts = Eigen::MatrixXd()) const;

 private:
  StaticResult multistart(const Eigen::VectorXd& q0, const Eigen::MatrixXd& starts) const;

  Model model_;
  StaticOptions options_;
  std::vector<Model> chain_;  // continuation stages, ending with model_ itself
};

}  // namespace orthograsp
