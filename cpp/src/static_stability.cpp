// Second-order check at a static equilibrium: the Hessian of the Lagrangian reduced to
// the null space of the active constraints (a stable grasp has it positive definite).
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>

#include "static/checks.hpp"

namespace orthograsp {

Stability evaluate_stability(const StaticProblem& problem, const VectorXd& q, const EquilibriumCheck& check,
                             const StaticOptions& options) {
  Stability s;
  const int n = problem.num_variables();
  if (n == 0) {
    s.not_evaluated_because = "no free coordinates";
    return s;
  }
  const VectorXd x = problem.variables(q);
  const int me = problem.num_equalities();
  // Strongly active inequalities only: with a zero multiplier the constraint does not
  // stop a descent direction (v or -v is feasible), so it must not hide one.
  std::vector<int> strong;
  for (int k : check.active)
    if (std::abs(check.mu_scaled[k]) > options.kkt_tolerance) strong.push_back(k);
  MatrixXd A(me + static_cast<int>(strong.size()), n);
  if (me > 0) A.topRows(me) = problem.equality_jacobian(x);
  if (!strong.empty()) {
    const MatrixXd Ji = problem.inequality_jacobian(x);
    for (size_t a = 0; a < strong.size(); ++a) A.row(me + static_cast<int>(a)) = Ji.row(strong[a]);
  }
  MatrixXd Z;
  if (A.rows() == 0) {
    Z = MatrixXd::Identity(n, n);
  } else {
    Eigen::JacobiSVD<MatrixXd> svd(A, Eigen::ComputeFullV);
    const VectorXd& sv = svd.singularValues();
    const double cutoff = 1e-10 * std::max(1.0, sv.size() ? sv[0] : 0.0);
    int rank = 0;
    for (int i = 0; i < sv.size(); ++i)
      if (sv[i] > cutoff) ++rank;
    Z = svd.matrixV().rightCols(n - rank);
  }
  s.null_space_dimension = static_cast<int>(Z.cols());
  s.evaluated = true;
  if (Z.cols() == 0) {
    s.stable = true;  // the constraints alone pin the configuration
    s.verdict = StabilityVerdict::Stable;
    return s;
  }
  const MatrixXd H = problem.lagrangian_hessian(x, 1.0, check.lambda_scaled, check.mu_scaled);
  const MatrixXd Hr = Z.transpose() * H * Z;
  Eigen::SelfAdjointEigenSolver<MatrixXd> eig(0.5 * (Hr + Hr.transpose()), Eigen::EigenvaluesOnly);
  const VectorXd& ev = eig.eigenvalues();
  s.min_eigenvalue = ev[0];
  const double scale = std::max(1.0, ev.cwiseAbs().maxCoeff());
  if (ev[0] > options.stability_tolerance * scale) {
    s.stable = true;
    s.verdict = StabilityVerdict::Stable;
  } else if (ev[0] < -options.stability_tolerance * scale) {
    s.verdict = StabilityVerdict::Unstable;
  } else {
    s.verdict = StabilityVerdict::Neutral;
  }
  return s;
}

}  // namespace orthograsp
