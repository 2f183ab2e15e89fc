// The evaluation of a SpringCurve (orthograsp/spring_curve.hpp) for any scalar type: the
// piece is chosen by the coordinate's value, and the piece's polynomial carries the
// derivatives, so the energy's gradient and Hessian are the curve's force and stiffness.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "orthograsp/dual.hpp"
#include "orthograsp/spring_curve.hpp"

namespace orthograsp::detail {

// V(s): on piece k (knots x_k, x_k+1, width h, u = s - x_k) the Hermite cubic
// f = f_k + m_k u + c2 u^2 + c3 u^3 integrates to V_k + f_k u + m_k u^2/2 + c2 u^3/3 + c3 u^4/4;
// beyond the ends, f is linear with the end slope and V its integral.
template <class S>
S spring_piece_energy(const SpringCurve& c, size_t k, const S& u) {
  const std::vector<double>& x = c.coordinate;
  const double h = x[k + 1] - x[k];
  const double delta = (c.force[k + 1] - c.force[k]) / h;
  const double c2 = (3.0 * delta - 2.0 * c.slope[k] - c.slope[k + 1]) / h;
  const double c3 = (c.slope[k] + c.slope[k + 1] - 2.0 * delta) / (h * h);
  return c.energy[k] + u * (c.force[k] + u * (0.5 * c.slope[k] + u * (c2 / 3.0 + u * (0.25 * c3))));
}

template <class S>
S spring_curve_energy(const SpringCurve& c, const S& s) {
  const std::vector<double>& x = c.coordinate;
  const double sv = value(s);
  if (sv <= x.front() || sv >= x.back()) {
    const size_t k = sv <= x.front() ? 0 : x.size() - 1;
    const S u = s - x[k];
    return c.energy[k] + u * (c.force[k] + 0.5 * c.slope[k] * u);
  }
  const size_t k = static_cast<size_t>(std::upper_bound(x.begin(), x.end(), sv) - x.begin()) - 1;
  return spring_piece_energy(c, k, s - x[k]);
}

}  // namespace orthograsp::detail
