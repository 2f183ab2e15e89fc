// The settle test of DynamicSolver::solve: at every returned state after `settle_from`,
// kinetic energy, speeds and (optionally) accelerations below their thresholds; settled
// once they have held without a break for the settle window. Internal to the kernel.
#pragma once

#include <Eigen/Core>
#include <string>

#include "orthograsp/dynamic_solver.hpp"

namespace orthograsp::dynamic {

class SettleMonitor {
 public:
  // mass: the diagonal of M; settle_from: the earliest time a state may count.
  SettleMonitor(const DynamicOptions& options, VectorXd mass, double settle_from);

  // One returned state (t, v, v'); true once the criteria have held for the window.
  bool update(double t, const VecRef& v, const VecRef& vdot);
  // Whether the state alone meets the criteria (no window).
  bool quiet(double t, const VecRef& v, const VecRef& vdot) const;

  double settle_start() const { return settle_start_; }  // NaN while not quiet
  std::string reason(double t) const;                    // why the run counts as settled at t

 private:
  double kinetic_energy_, speed_, acceleration_, window_;
  VectorXd mass_;
  double settle_from_;
  double settle_start_;
};

}  // namespace orthograsp::dynamic
