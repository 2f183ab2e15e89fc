// The PCHIP fit of a spring characteristic and its plain evaluation (orthograsp/spring_curve.hpp).
#include "orthograsp/spring_curve.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "detail/spring_curve.hpp"

namespace orthograsp {

namespace {

[[noreturn]] void reject(const std::string& why) { throw std::invalid_argument("spring curve: " + why); }

double sign_of(double x) { return x > 0.0 ? 1.0 : x < 0.0 ? -1.0 : 0.0; }

// The three-point end slope, kept shape-preserving: zero where it would turn against the
// first secant, at most three times it where the data turn (Moler 2004, pchip).
double end_slope(double h0, double h1, double d0, double d1) {
  double m = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
  if (sign_of(m) != sign_of(d0)) return 0.0;
  if (sign_of(d0) != sign_of(d1) && std::abs(m) > std::abs(3.0 * d0)) return 3.0 * d0;
  return m;
}

}  // namespace

SpringCurve SpringCurve::fit(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size())
    reject(std::to_string(x.size()) + " coordinates but " + std::to_string(y.size()) + " forces");
  if (x.size() < 2) reject("needs at least 2 points, got " + std::to_string(x.size()));
  const size_t n = x.size();
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i])) reject("coordinate " + std::to_string(i) + " is not finite");
    if (!std::isfinite(y[i])) reject("force " + std::to_string(i) + " is not finite");
    if (i > 0 && !(x[i] > x[i - 1]))
      reject("coordinate " + std::to_string(i) + " does not increase strictly (" + std::to_string(x[i]) +
             " after " + std::to_string(x[i - 1]) + ")");
  }
  std::vector<double> h(n - 1), d(n - 1);
  for (size_t k = 0; k + 1 < n; ++k) {
    h[k] = x[k + 1] - x[k];
    d[k] = (y[k + 1] - y[k]) / h[k];
  }
  SpringCurve c;
  c.coordinate = x;
  c.force = y;
  c.slope.assign(n, 0.0);
  if (n == 2) {
    c.slope[0] = c.slope[1] = d[0];
  } else {
    // Interior: the weighted harmonic mean of the secants (Fritsch & Butland 1984); zero
    // at a local extremum of the data, so the interpolant adds none.
    for (size_t k = 1; k + 1 < n; ++k) {
      if (d[k - 1] * d[k] <= 0.0) continue;
      const double w1 = 2.0 * h[k] + h[k - 1], w2 = h[k] + 2.0 * h[k - 1];
      c.slope[k] = (w1 + w2) / (w1 / d[k - 1] + w2 / d[k]);
    }
    c.slope[0] = end_slope(h[0], h[1], d[0], d[1]);
    c.slope[n - 1] = end_slope(h[n - 2], h[n - 3], d[n - 2], d[n - 3]);
  }
  c.energy.assign(n, 0.0);
  for (size_t k = 0; k + 1 < n; ++k) c.energy[k + 1] = detail::spring_piece_energy(c, k, h[k]);
  return c;
}

double SpringCurve::energy_at(double s) const { return detail::spring_curve_energy(*this, s); }

double SpringCurve::force_at(double s) const {
  return detail::spring_curve_energy(*this, Dual<double, 1>::variable(s, 0)).d[0];
}

double SpringCurve::stiffness_at(double s) const {
  using D2 = Dual<Dual<double, 1>, 1>;
  D2 x;
  x.v = Dual<double, 1>::variable(s, 0);
  x.d[0] = Dual<double, 1>(1.0);
  return detail::spring_curve_energy(*this, x).d[0].d[0];
}

}  // namespace orthograsp
