// Newton corrector of the equilibrium under a load, working set held (static/load_corrector.hpp).
// A null-space step like the fast multistart's Newton (static_newton.cpp), without its
// shift or trust region: the continuation predicts the point, so Newton from there
// converges, with an l1-merit line search for the steps over a contact that opens or
// closes. A reduced Hessian that is not positive definite (no stable equilibrium along the
// working set), a step longer than a millimetre or a radian (scaled unit), or a line search
// that finds no decrease fail the correction, and the continuation shortens its step.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>

#include "static/load_corrector.hpp"

namespace orthograsp {

namespace {

double amax(const VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

constexpr double kMaxStep = 1.0;  // scaled: one length_scale or one radian per Newton step

}  // namespace

LoadCorrector::LoadCorrector(const StaticProblem& problem, const StaticOptions& options,
                             const Eigen::Vector2d& direction)
    : problem_(problem), options_(options), load_(VectorXd::Zero(problem.num_variables())) {
  const Model& m = problem.model();
  const int c0 = m.bodies()[m.grasp_indices().object].coordinate;
  const std::vector<int>& free = problem.free_coordinates();
  for (int v = 0; v < problem.num_variables(); ++v)
    for (int i = 0; i < 2; ++i)
      if (free[v] == c0 + i) load_[v] = direction[i] * problem.coordinate_scale()[free[v]] / problem.energy_scale();
  tolerance_ = std::min(10.0 * options.tolerance, 1e-2 * options.kkt_tolerance);
}

std::vector<int> LoadCorrector::working_set(const VectorXd& x) const {
  const int p = problem_.num_inequalities();
  std::vector<int> side(p, 0);
  if (p == 0) return side;
  const VectorXd h = problem_.inequalities(x);
  const VectorXd& lo = problem_.inequality_lower();
  const VectorXd& up = problem_.inequality_upper();
  for (int k = 0; k < p; ++k) {
    if (std::isfinite(lo[k]) && h[k] <= lo[k] + options_.active_tolerance) side[k] = -1;
    if (std::isfinite(up[k]) && h[k] >= up[k] - options_.active_tolerance) side[k] = 1;
  }
  return side;
}

Correction LoadCorrector::newton(double force, LoadPoint& pt, int max_iterations, int& iterations) const {
  const StaticProblem& pr = problem_;
  const int n = pr.num_variables(), me = pr.num_equalities(), np = pr.num_inequalities();
  const VectorXd& lo = pr.inequality_lower();
  const VectorXd& up = pr.inequality_upper();
  const double closure_tol = 1e-2 * options_.constraint_tolerance / options_.length_scale;
  for (int it = 0; it < max_iterations; ++it) {
    ++iterations;
    const VectorXd& x = pt.x;
    const VectorXd grad = pr.objective_gradient(x) - force * load_;
    std::vector<int> work;
    for (int k = 0; k < np; ++k)
      if (pt.side[k] != 0) work.push_back(k);
    const int r = me + static_cast<int>(work.size());
    MatrixXd Ct(n, r);
    VectorXd c(r);
    if (me > 0) {
      Ct.leftCols(me) = pr.equality_jacobian(x).transpose();
      c.head(me) = pr.equalities(x);
    }
    if (!work.empty()) {
      const MatrixXd Jh = pr.inequality_jacobian(x);
      const VectorXd h = pr.inequalities(x);
      for (size_t a = 0; a < work.size(); ++a) {
        const int k = work[a];
        Ct.col(me + a) = Jh.row(k).transpose();
        c[me + a] = h[k] - (pt.side[k] < 0 ? lo[k] : up[k]);
      }
    }
    if (!grad.allFinite() || !c.allFinite()) return Correction::NotConverged;
    MatrixXd H = pr.lagrangian_hessian(x, 1.0, pt.lambda, pt.mu);

    Eigen::ColPivHouseholderQR<MatrixXd> qr;
    int rank = 0;
    if (r > 0) {
      qr.compute(Ct);
      qr.setThreshold(1e-10);
      rank = static_cast<int>(qr.rank());
    }
    const MatrixXd Q = r > 0 ? MatrixXd(qr.householderQ()) : MatrixXd::Identity(n, n);
    const MatrixXd Y = Q.leftCols(rank), Z = Q.rightCols(n - rank);
    VectorXd u = VectorXd::Zero(rank);
    if (rank > 0) {
      const VectorXd pc = qr.colsPermutation().transpose() * c;
      u = -qr.matrixR().topLeftCorner(rank, rank).transpose().triangularView<Eigen::Lower>().solve(pc.head(rank));
    }
    auto reduced = [&](const MatrixXd& Hm) {
      MatrixXd Hr = Z.transpose() * Hm * Z;
      return MatrixXd(0.5 * (Hr + Hr.transpose()));
    };
    MatrixXd Hr = reduced(H);
    Eigen::LLT<MatrixXd> llt;
    if (n - rank > 0) {
      llt.compute(Hr);
      if (llt.info() != Eigen::Success) return Correction::NotPositiveDefinite;
    }
    VectorXd dx = rank > 0 ? VectorXd(Y * u) : VectorXd::Zero(n);
    if (n - rank > 0) dx += Z * llt.solve(-Z.transpose() * (grad + H * dx));
    // Multipliers of the working rows: C^T y = -(grad + H dx), least squares.
    VectorXd y = VectorXd::Zero(r);
    if (rank > 0) {
      const VectorXd rhs = Y.transpose() * (-(grad + H * dx));
      VectorXd yp = VectorXd::Zero(r);
      yp.head(rank) = qr.matrixR().topLeftCorner(rank, rank).triangularView<Eigen::Upper>().solve(rhs);
      y = qr.colsPermutation() * yp;
    }
    VectorXd lambda = y.head(me), mu = VectorXd::Zero(np);
    for (size_t a = 0; a < work.size(); ++a) mu[work[a]] = y[me + a];

    const VectorXd station = grad + Ct * y;
    if (amax(station) <= tolerance_ && amax(c) <= closure_tol) {
      // Converged at x: the curvature with the new multipliers, when they moved.
      const bool moved = amax(lambda - pt.lambda) + amax(mu - pt.mu) > 1e-10 * std::max(1.0, amax(y));
      pt.lambda = lambda;
      pt.mu = mu;
      if (moved && n - rank > 0) {
        H = pr.lagrangian_hessian(x, 1.0, pt.lambda, pt.mu);
        Hr = reduced(H);
        llt.compute(Hr);
        if (llt.info() != Eigen::Success) return Correction::NotPositiveDefinite;
      }
      pt.force = force;
      if (n - rank > 0) {
        Eigen::SelfAdjointEigenSolver<MatrixXd> eig(Hr, Eigen::EigenvaluesOnly);
        pt.min_eigenvalue = eig.eigenvalues()[0];
        pt.tangent = Z * llt.solve(Z.transpose() * load_);
      } else {
        pt.min_eigenvalue = std::numeric_limits<double>::infinity();  // the constraints pin it
        pt.tangent = VectorXd::Zero(n);
      }
      return Correction::Converged;
    }
    if (!(amax(dx) <= kMaxStep)) return Correction::NotConverged;
    // Damped: an l1 merit (energy with the load, plus the working rows' violation) must
    // fall (Armijo). A contact that opens or closes within the step has a Hessian that
    // jumps (Hertz: its stiffness ~ delta^(n-1) -> 0), where full Newton steps cycle.
    const double nu = 2.0 * amax(y) + 1e-6;
    auto merit = [&](const VectorXd& xt) {
      double v = pr.objective(xt) - force * load_.dot(xt);
      if (me > 0) v += nu * pr.equalities(xt).lpNorm<1>();
      if (!work.empty()) {
        const VectorXd h = pr.inequalities(xt);
        for (int k : work) v += nu * std::abs(h[k] - (pt.side[k] < 0 ? lo[k] : up[k]));
      }
      return v;
    };
    const double merit0 = merit(x);
    const double noise = 64.0 * std::numeric_limits<double>::epsilon() * (1.0 + std::abs(merit0));
    const double decrease = std::min(grad.dot(dx) - nu * c.lpNorm<1>(), -1e-16);
    double alpha = 1.0;
    bool accepted = false;
    for (int k = 0; k < 30 && !accepted; ++k) {
      const double m = merit(x + alpha * dx);
      accepted = std::isfinite(m) && m <= merit0 + 1e-4 * alpha * decrease + noise;
      if (!accepted) alpha *= 0.5;
    }
    if (!accepted) return Correction::NotConverged;
    pt.x += alpha * dx;
    pt.lambda = lambda;
    pt.mu = mu;
  }
  return Correction::NotConverged;
}

bool LoadCorrector::revise_working_set(LoadPoint& pt) const {
  const int np = problem_.num_inequalities();
  if (np == 0) return false;
  const VectorXd h = problem_.inequalities(pt.x);
  const VectorXd& lo = problem_.inequality_lower();
  const VectorXd& up = problem_.inequality_upper();
  const double wrong = options_.kkt_tolerance;
  bool changed = false;
  for (int k = 0; k < np; ++k) {
    const int before = pt.side[k];
    if (before == 0) {
      if (std::isfinite(lo[k]) && h[k] < lo[k] - options_.active_tolerance) pt.side[k] = -1;
      if (std::isfinite(up[k]) && h[k] > up[k] + options_.active_tolerance) pt.side[k] = 1;
    } else if ((before < 0 && pt.mu[k] > wrong) || (before > 0 && pt.mu[k] < -wrong)) {
      pt.side[k] = 0;  // a bound only pushes back: this one would pull
      pt.mu[k] = 0.0;
    }
    changed = changed || pt.side[k] != before;
  }
  return changed;
}

Correction LoadCorrector::correct(double force, LoadPoint& pt, int max_iterations, int& iterations) const {
  for (int round = 0; round < 6; ++round) {
    const Correction c = newton(force, pt, max_iterations, iterations);
    if (c != Correction::Converged) return c;
    if (!revise_working_set(pt)) return c;
  }
  return Correction::NotConverged;  // the working set does not settle
}

}  // namespace orthograsp
