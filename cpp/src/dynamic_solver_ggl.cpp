// The GGL index-2 system: residual, iteration matrix, its sparsity pattern, consistent
// initial values, and the validation of DynamicOptions.
#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <cmath>
#include <stdexcept>

#include "orthograsp/assembly.hpp"
#include "orthograsp/dynamic_solver.hpp"

namespace orthograsp {

namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("DynamicOptions: " + message);
}

}  // namespace

void DynamicOptions::validate() const {
  require(rtol > 0.0 && rtol < 1.0, "rtol must be in (0, 1)");
  require(atol_q > 0.0 && std::isfinite(atol_q), "atol_q must be > 0");
  require(atol_v > 0.0 && std::isfinite(atol_v), "atol_v must be > 0");
  require(atol_algebraic > 0.0 && std::isfinite(atol_algebraic), "atol_algebraic must be > 0");
  require(max_order >= 1 && max_order <= 5, "max_order must be 1..5");
  require(max_step >= 0.0 && !std::isnan(max_step), "max_step must be >= 0 (0 = unlimited)");
  require(initial_step >= 0.0 && std::isfinite(initial_step), "initial_step must be >= 0 (0 = automatic)");
  require(max_steps > 0, "max_steps must be > 0");
  require(max_events > 0, "max_events must be > 0");
  require(max_retries >= 0, "max_retries must be >= 0");
  require(std::isfinite(start_time), "start_time must be finite");
  require(std::isfinite(t_end) && t_end > start_time, "t_end must be finite and > start_time");
  require(settle_kinetic_energy > 0.0 && !std::isnan(settle_kinetic_energy), "settle_kinetic_energy must be > 0");
  require(settle_speed > 0.0 && !std::isnan(settle_speed), "settle_speed must be > 0");
  require(settle_acceleration > 0.0 && !std::isnan(settle_acceleration), "settle_acceleration must be > 0");
  require(settle_window >= 0.0 && std::isfinite(settle_window), "settle_window must be >= 0");
  require(!std::isnan(settle_earliest), "settle_earliest must not be NaN");
  require(history_every >= 1, "history_every must be >= 1");
  require(history_interval >= 0.0 && std::isfinite(history_interval), "history_interval must be >= 0");
  require(max_history_samples >= 2, "max_history_samples must be >= 2");
  require(max_wall_time > 0.0 && !std::isnan(max_wall_time), "max_wall_time must be > 0 (s; inf = no limit)");
}

// ---- consistent values -----------------------------------------------------------------
ConsistentState consistent_state(const Model& model, double t, const VecRef& q, const VecRef& v, const VecRef& onset,
                                 bool project) {
  ConsistentState s;
  if (project) {
    AssemblyOptions at_t;
    at_t.time = t;
    s.q = assemble(model, q, {}, at_t).q;
    s.v = project_velocities(model, s.q, v, {}, t);
  } else {
    s.q = q;
    s.v = v;
  }
  const VectorXd minv = mass_diagonal(model).cwiseInverse();
  const VectorXd f = generalized_forces(model, t, s.q, s.v, onset);
  if (!f.allFinite()) throw std::runtime_error("generalized forces are not finite at t = " + std::to_string(t));
  const int m = model.num_constraints();
  if (m == 0) {
    s.lambda = VectorXd(0);
    s.vdot = minv.cwiseProduct(f);
    return s;
  }
  // Schur complement of M: (Phi_q M^-1 Phi_q^T) lambda = Phi_q M^-1 f - gamma.
  const MatrixXd Pq = constraint_jacobian(model, s.q);
  const VectorXd gamma = constraint_gamma(model, s.q, s.v, t);
  const MatrixXd S = Pq * minv.asDiagonal() * Pq.transpose();
  Eigen::LDLT<MatrixXd> ldlt(S);
  const double dmax = ldlt.vectorD().cwiseAbs().maxCoeff();
  const double dmin = ldlt.vectorD().cwiseAbs().minCoeff();
  if (ldlt.info() != Eigen::Success || !(dmin > 1e-13 * dmax))
    throw std::runtime_error("constraint Jacobian is rank deficient (redundant joints?): the GGL dynamic model needs "
                             "independent constraints");
  s.lambda = ldlt.solve(Pq * minv.cwiseProduct(f) - gamma);
  s.vdot = minv.cwiseProduct(f - Pq.transpose() * s.lambda);
  return s;
}

// ---- the GGL system ------------------------------------------------------------------------
GglSystem::GglSystem(const Model& model)
    : model_(model), n_(model.num_coordinates()), m_(model.num_constraints()), mass_(mass_diagonal(model)) {
  // Coordinates coupled by some element: 3x3 blocks of every body pair an element touches.
  const int N = size();
  const int nb = model.num_bodies();
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> coupled = Eigen::Matrix<bool, -1, -1>::Constant(nb, nb, false);
  auto couple = [&](int a, int b) {
    coupled(a, a) = coupled(b, b) = coupled(a, b) = coupled(b, a) = true;
  };
  for (int b = 0; b < nb; ++b) coupled(b, b) = true;
  for (const Joint& j : model.joints()) couple(j.body_a, j.body_b);
  for (const Force& f : model.forces())
    for (const auto& [a, b] : f.body_pairs) couple(a, b);
  for (const ContactPair& c : model.contacts()) couple(c.body_circle, c.body_segment);

  Eigen::Matrix<bool, -1, -1> nz = Eigen::Matrix<bool, -1, -1>::Constant(N, N, false);
  const auto& bodies = model.bodies();
  // Coordinate blocks: F1 and F2 against q, F2 against v.
  for (int a = 1; a < nb; ++a)
    for (int b = 1; b < nb; ++b) {
      if (!coupled(a, b)) continue;
      const int ca = bodies[a].coordinate, cb = bodies[b].coordinate;
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) {
          nz(ca + i, cb + k) = true;            // F1/q: H(mu)
          nz(n_ + ca + i, cb + k) = true;       // F2/q: H(lambda) - df/dq
          nz(n_ + ca + i, n_ + cb + k) = true;  // F2/v: cj M - df/dv
        }
    }
  for (int i = 0; i < n_; ++i) {
    nz(i, i) = true;       // cj I
    nz(i, n_ + i) = true;  // -I
  }
  // Constraint rows: Phi_q in F3/q, F4/q, F4/v and transposed in F1/mu, F2/lambda.
  for (const Joint& j : model.joints()) {
    for (int body : {j.body_a, j.body_b}) {
      const int c = bodies[body].coordinate;
      if (c < 0) continue;
      for (int r = 0; r < j.rows; ++r)
        for (int i = 0; i < 3; ++i) {
          const int row = j.first_row + r, col = c + i;
          nz(2 * n_ + row, col) = true;
          nz(2 * n_ + m_ + row, col) = true;
          nz(2 * n_ + m_ + row, n_ + col) = true;
          nz(col, 2 * n_ + m_ + row) = true;
          nz(n_ + col, 2 * n_ + row) = true;
        }
    }
  }
  for (const Drive& d : model.drives()) {
    const Joint& j = model.joints()[d.joint];
    for (int body : {j.body_a, j.body_b}) {
      const int c = bodies[body].coordinate;
      if (c < 0) continue;
      for (int i = 0; i < 3; ++i) {
        const int row = d.row, col = c + i;
        nz(2 * n_ + row, col) = true;
        nz(2 * n_ + m_ + row, col) = true;
        nz(2 * n_ + m_ + row, n_ + col) = true;
        nz(col, 2 * n_ + m_ + row) = true;
        nz(n_ + col, 2 * n_ + row) = true;
      }
    }
  }
  col_ptr_.assign(N + 1, 0);
  for (int c = 0; c < N; ++c) {
    for (int r = 0; r < N; ++r)
      if (nz(r, c)) row_idx_.push_back(r);
    col_ptr_[c + 1] = static_cast<long>(row_idx_.size());
  }
}

void GglSystem::residual(double t, const VecRef& y, const VecRef& yp, const VecRef& onset,
                         Eigen::Ref<VectorXd> F) const {
  const auto q = y.segment(0, n_), v = y.segment(n_, n_);
  const auto lambda = y.segment(2 * n_, m_), mu = y.segment(2 * n_ + m_, m_);
  const VectorXd qv = q, vv = v;  // contiguous copies for the kernel's Ref<const VectorXd>
  const MatrixXd Pq = constraint_jacobian(model_, qv);
  const VectorXd f = generalized_forces(model_, t, qv, vv, onset);
  F.segment(0, n_) = yp.segment(0, n_) - v - Pq.transpose() * mu;
  F.segment(n_, n_) = mass_.cwiseProduct(yp.segment(n_, n_)) + Pq.transpose() * lambda - f;
  F.segment(2 * n_, m_) = constraint_residual(model_, qv, t);
  F.segment(2 * n_ + m_, m_) = Pq * v;
  if (!model_.drives().empty()) F.segment(2 * n_ + m_, m_) += constraint_time_derivative(model_, t);
}

void GglSystem::jacobian(double t, const VecRef& y, double cj, const VecRef& onset, Eigen::Ref<MatrixXd> J) const {
  const int n = n_, m = m_;
  const VectorXd q = y.segment(0, n), v = y.segment(n, n);
  const VectorXd lambda = y.segment(2 * n, m), mu = y.segment(2 * n + m, m);
  const MatrixXd Pq = constraint_jacobian(model_, q);
  const ForceJacobians fj = generalized_force_jacobians(model_, t, q, v, onset);
  J.setZero();
  // F1 = q' - v - Phi_q^T mu
  J.block(0, 0, n, n) = -constraint_hessian_contraction(model_, q, mu);
  J.block(0, 0, n, n).diagonal().array() += cj;
  J.block(0, n, n, n).diagonal().setConstant(-1.0);
  J.block(0, 2 * n + m, n, m) = -Pq.transpose();
  // F2 = M v' + Phi_q^T lambda - f
  J.block(n, 0, n, n) = constraint_hessian_contraction(model_, q, lambda) - fj.dq;
  J.block(n, n, n, n) = -fj.dv;
  J.block(n, n, n, n).diagonal() += cj * mass_;
  J.block(n, 2 * n, n, m) = Pq.transpose();
  // F3 = Phi, F4 = Phi_q v
  J.block(2 * n, 0, m, n) = Pq;
  J.block(2 * n + m, 0, m, n) = constraint_velocity_jacobian(model_, q, v);
  J.block(2 * n + m, n, m, n) = Pq;
}

}  // namespace orthograsp
