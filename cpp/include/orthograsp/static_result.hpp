// What a static solve returns: the end state, its second-order check, the distinct
// minima of a multistart and how a warm start was used. Plain data, SI units.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "orthograsp/grasp.hpp"
#include "orthograsp/solve_state.hpp"

namespace orthograsp {

// The second-order verdict: the reduced Hessian's smallest eigenvalue positive (Stable),
// negative (Unstable), zero within the tolerance (Neutral), or not computed.
enum class StabilityVerdict { NotEvaluated, Stable, Unstable, Neutral };

inline constexpr StabilityVerdict kStabilityVerdicts[] = {
    StabilityVerdict::NotEvaluated, StabilityVerdict::Stable, StabilityVerdict::Unstable,
    StabilityVerdict::Neutral};

// The verdict's name in result files: "not_evaluated", "stable", "unstable", "neutral".
constexpr const char* to_string(StabilityVerdict v) {
  switch (v) {
    case StabilityVerdict::NotEvaluated: return "not_evaluated";
    case StabilityVerdict::Stable: return "stable";
    case StabilityVerdict::Unstable: return "unstable";
    case StabilityVerdict::Neutral: return "neutral";
  }
  return "unknown";
}

// Second-order check at a static equilibrium: the Hessian of the Lagrangian reduced to
// the null space of the active constraints' Jacobian.
struct Stability {
  bool evaluated = false;
  bool stable = false;
  double min_eigenvalue = std::numeric_limits<double>::quiet_NaN();
  int null_space_dimension = 0;
  StabilityVerdict verdict = StabilityVerdict::NotEvaluated;
  std::string not_evaluated_because;  // NotEvaluated only: "failed", "no free coordinates", ...
  // The verdict as one phrase for messages: "stable", ..., "not evaluated: failed".
  std::string text() const {
    return verdict == StabilityVerdict::NotEvaluated ? "not evaluated: " + not_evaluated_because
                                                     : std::string(to_string(verdict));
  }
};

// One distinct local minimum found by a multistart.
struct Minimum {
  Eigen::VectorXd q;
  double energy = 0.0;
  double kkt_residual = 0.0;  // norm of the projected gradient
  Stability stability;
  int starts = 0;           // how many starts converged to it
  GraspEvaluation grasp;    // the model's grasp rule at q (holds, hold_force, ...)
};

// How a static solve used a neighbouring design's solution (StaticSolver::solve_warm).
enum class WarmStartOutcome { NotUsed, Continued, FellBack };

struct StaticResult : SolveState {
  Stability stability;
  std::vector<Minimum> minima;  // multistart
  WarmStartOutcome warm_start = WarmStartOutcome::NotUsed;
  // The inputs of a multistart (q0 and the (k, 2) starts), kept so that a warm solve can
  // fall back to the same multistart.
  Eigen::VectorXd multistart_q0;
  Eigen::MatrixXd multistart_starts;
};

}  // namespace orthograsp
