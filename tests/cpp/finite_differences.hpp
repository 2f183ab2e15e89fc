// Central finite differences shared by the derivative tests.
#pragma once

#include <Eigen/Core>

namespace fd {

// Jacobian of a vector function by central differences with step h, Richardson-
// extrapolated (truncation error O(h^4)): the contact fixtures indent by ~1e-4 m, where
// plain O(h^2) differences are not accurate enough for a 1e-6 tolerance.
template <class Fn>
Eigen::MatrixXd jacobian(const Fn& fn, const Eigen::VectorXd& x, double h = 1e-6) {
  const Eigen::VectorXd f0 = fn(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  auto central = [&](int i, double step) {
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += step;
    xm[i] -= step;
    return Eigen::VectorXd((fn(xp) - fn(xm)) / (2 * step));
  };
  for (int i = 0; i < x.size(); ++i) J.col(i) = (4.0 * central(i, h / 2) - central(i, h)) / 3.0;
  return J;
}

// max |a - b| relative to 1 + max |a|.
inline double relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / (1.0 + a.cwiseAbs().maxCoeff());
}

}  // namespace fd
