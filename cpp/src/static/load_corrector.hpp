// The equilibrium under a load F on the object's centre of mass along a fixed direction,
// as the escape-force continuation needs it: a Newton (SQP) corrector on the scaled static
// problem with the working set of inequalities held, the reduced Hessian's smallest
// eigenvalue at the converged point, and the tangent dx/dF from the same factorisation.
//   stationarity: grad f(x) - F g + Je^T lambda + Jw^T mu = 0, g(x) = 0, h_w(x) = bound_w,
// g = D e / E: the unit load's generalized force on the object's x, y (scaled).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "orthograsp/static_solver.hpp"
#include "static/problem.hpp"

namespace orthograsp {

// A point of the path: scaled variables, multipliers and the working set.
struct LoadPoint {
  VectorXd x;
  VectorXd lambda;        // scaled, one per equality
  VectorXd mu;            // scaled, one per inequality (0 when not working)
  std::vector<int> side;  // per inequality: -1 at its lower bound, +1 upper, 0 free
  double force = 0.0;     // N
  double min_eigenvalue = 0.0;
  VectorXd tangent;       // dx/dF (scaled per N) at x
};

enum class Correction { Converged, NotConverged, NotPositiveDefinite };

class LoadCorrector {
 public:
  LoadCorrector(const StaticProblem& problem, const StaticOptions& options, const Eigen::Vector2d& direction);

  const StaticProblem& problem() const { return problem_; }
  const VectorXd& load_gradient() const { return load_; }

  // Newton from `p` (x, multipliers, working set) at load F; on Converged, p is the
  // equilibrium with its eigenvalue and tangent. The working set is revised after
  // convergence (a bound crossed joins it, a multiplier of the wrong sign leaves it) and
  // the point solved again, a few times at most.
  Correction correct(double force, LoadPoint& p, int max_iterations, int& iterations) const;

  // The working set of a state at rest: the inequalities at a bound (active tolerance).
  std::vector<int> working_set(const VectorXd& x) const;

 private:
  Correction newton(double force, LoadPoint& p, int max_iterations, int& iterations) const;
  bool revise_working_set(LoadPoint& p) const;

  const StaticProblem& problem_;
  const StaticOptions& options_;
  VectorXd load_;     // g above
  double tolerance_;  // scaled stationarity the corrector converges to
};

}  // namespace orthograsp
