// The scaled nonlinear program of the static model (see static_problem.hpp).
#include "static/problem.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace orthograsp {

namespace {

// Whether inequality k is measured in metres (else rad or a sine).
bool inequality_is_length(const Model& m, const Inequality& in) {
  if (in.joint >= 0) return m.joints()[in.joint].type != JointType::Revolute;
  return in.type == InequalityType::PointLineDistance || in.type == InequalityType::ContactGap;
}

}  // namespace

double reference_energy(const Model& model, const VectorXd& q0, double length_scale) {
  double energy = 0.0;
  for (const Force& f : model.forces()) {
    const ForceSpec& p = f.spec;
    if (f.type == ForceType::PointActuator)
      energy = std::max(energy, std::abs(p.pressure.at(kStaticTime) * p.area) * 10.0 * length_scale);
    else if (f.type == ForceType::Cable)
      energy = std::max(energy, std::abs(p.tension.at(kStaticTime)) * 10.0 * length_scale);
    else if (f.type == ForceType::ConstantForce)
      energy = std::max(energy, p.force.norm() * 10.0 * length_scale);
    else if (f.type == ForceType::ConstantTorque)
      energy = std::max(energy, std::abs(p.torque) * 0.1);
    else if (f.type == ForceType::PointForce)
      energy = std::max(energy, std::abs(p.drive.at(kStaticTime)) * 10.0 * length_scale);
    else if (f.type == ForceType::JointTorque)
      energy = std::max(energy, std::abs(p.drive.at(kStaticTime)) * 0.1);
    else if (f.type == ForceType::Load)
      energy = std::max(energy, std::abs(p.load_factor.at(kStaticTime)) *
                                    (p.force.norm() * 10.0 * length_scale + std::abs(p.torque) * 0.1));
  }
  const double gravity = model.spec().gravity.norm();
  if (gravity > 0.0)
    for (const Body& b : model.bodies()) energy = std::max(energy, b.mass * gravity * 10.0 * length_scale);
  if (energy > 0.0) return energy;
  // No drive: the energy change of the start over one length_scale (or one radian).
  const VectorXd g = potential_gradient(model, kStaticTime, q0);
  for (const Body& b : model.bodies()) {
    if (b.coordinate < 0) continue;
    energy = std::max({energy, std::abs(g[b.coordinate]) * length_scale, std::abs(g[b.coordinate + 1]) * length_scale,
                       std::abs(g[b.coordinate + 2])});
  }
  return energy > 0.0 ? energy : 1e-3;
}

StaticProblem::StaticProblem(const Model& model, const VectorXd& q_start, const std::vector<int>& fixed_coordinates,
                             double length_scale, double energy_scale)
    : model_(model), q_start_(q_start), energy_scale_(energy_scale) {
  const int n = model.num_coordinates();
  if (q_start.size() != n)
    throw std::invalid_argument("static problem: expected " + std::to_string(n) + " coordinates, got " +
                                std::to_string(q_start.size()));
  if (!(length_scale > 0.0) || !(energy_scale > 0.0))
    throw std::invalid_argument("static problem: length and energy scales must be > 0");
  std::vector<bool> fixed(n, false);
  for (int c : fixed_coordinates) {
    if (c < 0 || c >= n) throw std::invalid_argument("fixed coordinate index " + std::to_string(c) + " out of range");
    fixed[c] = true;
  }
  std::vector<int> position(n, -1);  // coordinate -> variable
  for (int c = 0; c < n; ++c)
    if (!fixed[c]) {
      position[c] = static_cast<int>(free_.size());
      free_.push_back(c);
    }

  coordinate_scale_.resize(n);
  for (int c = 0; c < n; ++c) coordinate_scale_[c] = (c % 3 == 2) ? 1.0 : length_scale;

  equality_scale_ = VectorXd::Ones(model.num_constraints());
  for (const Joint& j : model.joints()) {
    // Rows that are relative angles: prismatic row 1, weld row 2; all others are lengths.
    for (int r = 0; r < j.rows; ++r) {
      const bool angle = (j.type == JointType::Prismatic && r == 1) || (j.type == JointType::Weld && r == 2);
      equality_scale_[j.first_row + r] = angle ? 1.0 : length_scale;
    }
  }
  for (const Drive& d : model.drives())
    equality_scale_[d.row] = model.joints()[d.joint].type == JointType::Revolute ? 1.0 : length_scale;
  const int p = num_inequalities();
  inequality_scale_.resize(p);
  lower_.resize(p);
  upper_.resize(p);
  for (int k = 0; k < p; ++k) {
    const Inequality& in = model.inequalities()[k];
    inequality_scale_[k] = inequality_is_length(model, in) ? length_scale : 1.0;
    lower_[k] = in.lower / inequality_scale_[k];
    upper_[k] = in.upper / inequality_scale_[k];
  }

  // Sparsity from body couplings: element -> set of bodies it touches.
  auto body_columns = [&](int body, std::vector<int>& cols) {
    const int c0 = model.bodies()[body].coordinate;
    if (c0 < 0) return;
    for (int i = 0; i < 3; ++i)
      if (position[c0 + i] >= 0) cols.push_back(position[c0 + i]);
  };
  std::set<std::pair<int, int>> hess;
  auto couple = [&](std::initializer_list<int> bodies) {
    std::vector<int> cols;
    for (int b : bodies) body_columns(b, cols);
    for (int a : cols)
      for (int b : cols)
        if (a >= b) hess.insert({a, b});
  };
  for (const Joint& j : model.joints()) {
    std::vector<int> cols;
    body_columns(j.body_a, cols);
    if (j.body_b != j.body_a) body_columns(j.body_b, cols);
    std::sort(cols.begin(), cols.end());
    cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
    for (int r = 0; r < j.rows; ++r)
      for (int c : cols) jacobian_structure_.push_back({j.first_row + r, c});
    couple({j.body_a, j.body_b});
  }
  for (const Drive& d : model.drives()) {
    const Joint& j = model.joints()[d.joint];
    std::vector<int> cols;
    body_columns(j.body_a, cols);
    if (j.body_b != j.body_a) body_columns(j.body_b, cols);
    for (int c : cols) jacobian_structure_.push_back({d.row, c});
  }
  for (int k = 0; k < p; ++k) {
    const Inequality& in = model.inequalities()[k];
    std::vector<int> cols;
    for (int b : in.body) body_columns(b, cols);
    std::sort(cols.begin(), cols.end());
    cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
    for (int c : cols) jacobian_structure_.push_back({num_equalities() + k, c});
    couple({in.body[0], in.body[1], in.body[2]});
  }
  for (const Force& f : model.forces())
    for (const auto& [a, b] : f.body_pairs) couple({a, b});
  for (const ContactPair& c : model.contacts()) couple({c.body_circle, c.body_segment});
  for (int v = 0; v < num_variables(); ++v) hess.insert({v, v});  // room for Ipopt's regularisation
  hessian_structure_.assign(hess.begin(), hess.end());
}

VectorXd StaticProblem::variables(const VectorXd& q) const {
  VectorXd x(num_variables());
  for (int v = 0; v < num_variables(); ++v) x[v] = (q[free_[v]] - q_start_[free_[v]]) / coordinate_scale_[free_[v]];
  return x;
}

VectorXd StaticProblem::coordinates(const VectorXd& x) const {
  VectorXd q = q_start_;
  for (int v = 0; v < num_variables(); ++v) q[free_[v]] += x[v] * coordinate_scale_[free_[v]];
  return q;
}

double StaticProblem::objective(const VectorXd& x) const {
  const double f = potential_energy(model_, kStaticTime, coordinates(x)) / energy_scale_;
  return load_work_.size() ? f - load_work_.dot(x) : f;
}

VectorXd StaticProblem::objective_gradient(const VectorXd& x) const {
  const VectorXd g = potential_gradient(model_, kStaticTime, coordinates(x));
  VectorXd r(num_variables());
  for (int v = 0; v < num_variables(); ++v) r[v] = g[free_[v]] * coordinate_scale_[free_[v]] / energy_scale_;
  if (load_work_.size()) r -= load_work_;
  return r;
}

VectorXd StaticProblem::equalities(const VectorXd& x) const {
  return constraint_residual(model_, coordinates(x)).cwiseQuotient(equality_scale_);
}

MatrixXd StaticProblem::equality_jacobian(const VectorXd& x) const {
  const MatrixXd J = constraint_jacobian(model_, coordinates(x));
  MatrixXd r(J.rows(), num_variables());
  for (int v = 0; v < num_variables(); ++v)
    r.col(v) = J.col(free_[v]).cwiseQuotient(equality_scale_) * coordinate_scale_[free_[v]];
  return r;
}

VectorXd StaticProblem::inequalities(const VectorXd& x) const {
  return inequality_values(model_, coordinates(x)).cwiseQuotient(inequality_scale_);
}

MatrixXd StaticProblem::inequality_jacobian(const VectorXd& x) const {
  const MatrixXd J = orthograsp::inequality_jacobian(model_, coordinates(x));
  MatrixXd r(J.rows(), num_variables());
  for (int v = 0; v < num_variables(); ++v)
    r.col(v) = J.col(free_[v]).cwiseQuotient(inequality_scale_) * coordinate_scale_[free_[v]];
  return r;
}

MatrixXd StaticProblem::lagrangian_hessian(const VectorXd& x, double sigma, const VectorXd& lambda,
                                           const VectorXd& mu) const {
  const VectorXd q = coordinates(x);
  MatrixXd H = MatrixXd::Zero(model_.num_coordinates(), model_.num_coordinates());
  if (sigma != 0.0) H += (sigma / energy_scale_) * potential_hessian(model_, kStaticTime, q);
  if (lambda.size() > 0 && num_equalities() > 0)
    H += constraint_hessian_contraction(model_, q, lambda.cwiseQuotient(equality_scale_));
  if (mu.size() > 0 && num_inequalities() > 0)
    H += inequality_hessian_contraction(model_, q, mu.cwiseQuotient(inequality_scale_));
  MatrixXd r(num_variables(), num_variables());
  for (int a = 0; a < num_variables(); ++a)
    for (int b = 0; b < num_variables(); ++b)
      r(a, b) = H(free_[a], free_[b]) * coordinate_scale_[free_[a]] * coordinate_scale_[free_[b]];
  return r;
}

VectorXd StaticProblem::equality_multipliers_si(const VectorXd& lambda) const {
  return energy_scale_ * lambda.cwiseQuotient(equality_scale_);
}

VectorXd StaticProblem::inequality_multipliers_si(const VectorXd& mu) const {
  return energy_scale_ * mu.cwiseQuotient(inequality_scale_);
}

}  // namespace orthograsp
