// The static equilibrium problem as a scaled nonlinear program, independent of the
// optimiser that solves it (Drake's StaticEquilibriumProblem idea):
//   min f(x) = V(inf, q(x)) / E   s.t.  g(x) = S^-1 Phi(q(x)) = 0,
//                                      T^-1 lower <= T^-1 h(q(x)) <= T^-1 upper,
// x = D^-1 (q - q_start) on the free coordinates (centred: relative step tests see the
// displacement, not the position) (D = length_scale on x, y; 1 on phi), S and T the
// row units of Phi and h (length_scale for lengths, 1 for angles and sines). Backends
// (static_ipopt.cpp, static_nlopt.cpp) see only this class; checks and stability
// (static_verify.cpp, static_stability.cpp) work in SI on the model.
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "orthograsp/kernel.hpp"
#include "orthograsp/static_time.hpp"

namespace orthograsp {

class StaticProblem {
 public:
  StaticProblem(const Model& model, const VectorXd& q_start, const std::vector<int>& fixed_coordinates,
                double length_scale, double energy_scale);

  const Model& model() const { return model_; }
  int num_variables() const { return static_cast<int>(free_.size()); }
  int num_equalities() const { return model_.num_constraints(); }
  int num_inequalities() const { return static_cast<int>(model_.inequalities().size()); }
  double energy_scale() const { return energy_scale_; }

  VectorXd variables(const VectorXd& q) const;    // x from q (free coordinates only)
  VectorXd coordinates(const VectorXd& x) const;  // q from x, fixed ones from q_start
  const std::vector<int>& free_coordinates() const { return free_; }
  const VectorXd& coordinate_scale() const { return coordinate_scale_; }  // D on all q
  const VectorXd& equality_scale() const { return equality_scale_; }      // S
  const VectorXd& inequality_scale() const { return inequality_scale_; }  // T

  double objective(const VectorXd& x) const;
  VectorXd objective_gradient(const VectorXd& x) const;
  // A constant generalized force w on the variables (scaled, as the gradient): the
  // objective becomes f(x) - w.x, its Hessian unchanged (a load held fixed while solving).
  // Empty (the default): no such term.
  void set_load_work(const VectorXd& w) { load_work_ = w; }
  VectorXd equalities(const VectorXd& x) const;
  MatrixXd equality_jacobian(const VectorXd& x) const;  // dense, m x n_free
  VectorXd inequalities(const VectorXd& x) const;
  MatrixXd inequality_jacobian(const VectorXd& x) const;
  const VectorXd& inequality_lower() const { return lower_; }  // scaled, may be -inf
  const VectorXd& inequality_upper() const { return upper_; }
  // sigma Hess f + sum lambda_i Hess g_i + sum mu_k Hess h_k (dense, symmetric, scaled).
  MatrixXd lagrangian_hessian(const VectorXd& x, double sigma, const VectorXd& lambda, const VectorXd& mu) const;

  // Structural nonzeros from the body couplings of every element: (row, column) of the
  // stacked [equality; inequality] Jacobian, and the lower triangle of the Hessian.
  const std::vector<std::pair<int, int>>& jacobian_structure() const { return jacobian_structure_; }
  const std::vector<std::pair<int, int>>& hessian_structure() const { return hessian_structure_; }

  // Scaled multipliers (Lagrangian f + lambda.g + mu.h) to SI ones in the convention
  // grad V + Phi_q^T lambda + h_q^T mu = 0.
  VectorXd equality_multipliers_si(const VectorXd& lambda) const;
  VectorXd inequality_multipliers_si(const VectorXd& mu) const;

 private:
  const Model& model_;
  VectorXd q_start_;
  std::vector<int> free_;
  VectorXd coordinate_scale_, equality_scale_, inequality_scale_, lower_, upper_;
  double energy_scale_;
  VectorXd load_work_;
  std::vector<std::pair<int, int>> jacobian_structure_, hessian_structure_;
};

// Automatic reference energy (J): see StaticOptions::energy_scale.
double reference_energy(const Model& model, const VectorXd& q0, double length_scale);

}  // namespace orthograsp
