#include "orthograsp/assembly.hpp"

#include <Eigen/QR>
#include <cmath>
#include <sstream>

namespace orthograsp {

namespace {

void check_prescriptions(const Model& m, const std::vector<Prescription>& prescribed) {
  for (const auto& p : prescribed) {
    if (!std::isfinite(p.value)) throw ModelError("assembly: prescribed value must be finite");
    if (p.kind == Prescription::Kind::JointCoordinate) {
      if (p.index < 0 || p.index >= static_cast<int>(m.joints().size()))
        throw ModelError("assembly: joint index " + std::to_string(p.index) + " out of range");
      if (m.joints()[p.index].type == JointType::Weld)
        throw ModelError("assembly: joint '" + m.joints()[p.index].name + "' is a weld and has no coordinate");
    } else {
      if (p.index <= 0 || p.index >= m.num_bodies())
        throw ModelError("assembly: body index " + std::to_string(p.index) + " is ground or out of range");
      if (p.component < 0 || p.component > 2) throw ModelError("assembly: body component must be 0, 1 or 2");
    }
  }
}

// Residual and Jacobian of the prescriptions.
void prescription_rows(const Model& m, const VecRef& q, const std::vector<Prescription>& prescribed, VectorXd& r,
                       MatrixXd& J) {
  const int n = m.num_coordinates();
  r.resize(prescribed.size());
  J = MatrixXd::Zero(prescribed.size(), n);
  VectorXd s;
  MatrixXd Js;
  bool have_joints = false;
  for (size_t k = 0; k < prescribed.size(); ++k) {
    const auto& p = prescribed[k];
    if (p.kind == Prescription::Kind::BodyCoordinate) {
      const int c = m.bodies()[p.index].coordinate + p.component;
      r[k] = q[c] - p.value;
      J(k, c) = 1.0;
      continue;
    }
    if (!have_joints) {
      s = joint_coordinates(m, q);
      // Jacobian of joint coordinates by central differences of joint_rates (exact: linear in v).
      Js = MatrixXd::Zero(m.joints().size(), n);
      VectorXd e = VectorXd::Zero(n);
      for (int i = 0; i < n; ++i) {
        e[i] = 1.0;
        Js.col(i) = joint_rates(m, q, e);
        e[i] = 0.0;
      }
      have_joints = true;
    }
    r[k] = s[p.index] - p.value;
    J.row(k) = Js.row(p.index);
  }
}

}  // namespace

AssemblyResult assemble(const Model& m, const VecRef& guess, const std::vector<Prescription>& prescribed,
                        const AssemblyOptions& options) {
  const int n = m.num_coordinates();
  if (guess.size() != n)
    throw ModelError("assembly: guess has " + std::to_string(guess.size()) + " coordinates, model has " +
                     std::to_string(n));
  if (!guess.allFinite()) throw ModelError("assembly: guess contains NaN or infinity");
  check_prescriptions(m, prescribed);

  AssemblyResult res;
  res.q = guess;
  const int mc = m.num_constraints();
  auto residual = [&](const VectorXd& q, VectorXd& r, MatrixXd* J) {
    VectorXd rp;
    MatrixXd Jp;
    prescription_rows(m, q, prescribed, rp, Jp);
    r.resize(mc + rp.size());
    r << constraint_residual(m, q, options.time), rp;
    if (J) {
      J->resize(mc + rp.size(), n);
      *J << constraint_jacobian(m, q), Jp;
    }
  };
  VectorXd r;
  MatrixXd J;
  residual(res.q, r, &J);
  double norm = r.size() ? r.lpNorm<Eigen::Infinity>() : 0.0;
  for (res.iterations = 0; res.iterations < options.max_iterations && norm > options.tolerance; ++res.iterations) {
    const Eigen::CompleteOrthogonalDecomposition<MatrixXd> cod(J);
    const VectorXd step = -cod.solve(r);  // least-norm Gauss-Newton step
    // Backtracking on |r|^2 keeps a bad guess from flipping to another assembly branch.
    double alpha = 1.0, trial_norm = 0.0;
    VectorXd q_trial, r_trial;
    for (int ls = 0; ls < 30; ++ls) {
      q_trial = res.q + alpha * step;
      residual(q_trial, r_trial, nullptr);
      trial_norm = r_trial.lpNorm<Eigen::Infinity>();
      if (std::isfinite(trial_norm) && r_trial.squaredNorm() < (1.0 - 1e-4 * alpha) * r.squaredNorm()) break;
      alpha *= 0.5;
    }
    if (!(std::isfinite(trial_norm)) || !(r_trial.squaredNorm() < r.squaredNorm())) break;  // stalled
    res.q = q_trial;
    residual(res.q, r, &J);
    norm = r.lpNorm<Eigen::Infinity>();
  }
  res.residual = norm;
  if (!(norm <= options.tolerance)) {
    // Name the worst equation so the user knows which loop does not close.
    Eigen::Index worst = 0;
    r.cwiseAbs().maxCoeff(&worst);
    std::string culprit;
    if (worst < mc) {
      for (const Joint& j : m.joints())
        if (worst >= j.first_row && worst < j.first_row + j.rows) culprit = "joint '" + j.name + "'";
      for (const Drive& d : m.drives())
        if (worst == d.row) culprit = "drive '" + d.name + "' of joint '" + m.joints()[d.joint].name + "'";
    } else {
      const auto& p = prescribed[worst - mc];
      culprit = p.kind == Prescription::Kind::JointCoordinate
                    ? "prescribed coordinate of joint '" + m.joints()[p.index].name + "'"
                    : "prescribed coordinate of body '" + m.bodies()[p.index].name + "'";
    }
    std::ostringstream os;
    os << "assembly of model '" << m.name() << "' failed: residual " << norm << " after " << res.iterations
       << " iterations (tolerance " << options.tolerance << "); largest at " << culprit
       << ". The geometry may not close, or the prescriptions contradict each other.";
    throw AssemblyError(os.str());
  }
  return res;
}

VectorXd project_velocities(const Model& m, const VecRef& q, const VecRef& v,
                            const std::vector<Prescription>& prescribed, double t) {
  const int n = m.num_coordinates();
  if (q.size() != n || v.size() != n)
    throw ModelError("project_velocities: q has " + std::to_string(q.size()) + " and v " + std::to_string(v.size()) +
                     " entries, model '" + m.name() + "' has " + std::to_string(n) + " coordinates");
  if (!q.allFinite() || !v.allFinite()) throw ModelError("project_velocities: q or v contains NaN or infinity");
  check_prescriptions(m, prescribed);
  VectorXd rp;
  MatrixXd Jp;
  prescription_rows(m, q, prescribed, rp, Jp);
  MatrixXd A(m.num_constraints() + Jp.rows(), m.num_coordinates());
  A << constraint_jacobian(m, q), Jp;
  if (A.rows() == 0) return v;
  if (!m.drives().empty()) {
    // The drives move their joints: A v = b with b = (-Phi_t, 0); v - A^+ (A v - b).
    VectorXd b = VectorXd::Zero(A.rows());
    b.head(m.num_constraints()) = -constraint_time_derivative(m, t);
    const Eigen::CompleteOrthogonalDecomposition<MatrixXd> cod(A);
    return v - cod.solve(A * v - b);
  }
  // v - A^T (A A^T)^+ A v
  const Eigen::CompleteOrthogonalDecomposition<MatrixXd> cod(A.transpose());
  const VectorXd y = cod.solve(v);
  return v - A.transpose() * y;
}

}  // namespace orthograsp
