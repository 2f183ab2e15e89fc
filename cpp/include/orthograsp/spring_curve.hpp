// A joint spring's measured characteristic: the resisting generalized force f(s) (N m or N)
// of the joint coordinate s (rad or m) through a table of knots, interpolated by the
// shape-preserving piecewise cubic Hermite interpolant (PCHIP: Fritsch & Carlson 1980,
// SIAM J. Numer. Anal. 17(2):238-246, with the slopes of Fritsch & Butland 1984 and the
// three-point end slopes of Moler, Numerical Computing with MATLAB, 2004, sec. 3.4).
// f is C1; it is monotone between knots where the table is. Beyond the table, f continues
// linearly with the end slope. The energy V(s) is f's exact integral (a quartic per piece,
// V = 0 at the first knot), so f = dV/ds and the stiffness df/ds = d2V/ds2 hold exactly.
#pragma once

#include <vector>

namespace orthograsp {

struct SpringCurve {
  std::vector<double> coordinate;  // knots, strictly increasing
  std::vector<double> force;       // f at the knots
  std::vector<double> slope;       // df/ds at the knots (the interpolant's)
  std::vector<double> energy;      // V at the knots (V = 0 at the first)

  // The interpolant of the table; std::invalid_argument naming the index when it has
  // fewer than 2 knots, arrays of different lengths, a non-finite value, or a coordinate
  // that does not increase strictly.
  static SpringCurve fit(const std::vector<double>& coordinate, const std::vector<double>& force);

  bool empty() const { return coordinate.empty(); }
  double force_at(double s) const;      // f(s)
  double energy_at(double s) const;     // V(s)
  double stiffness_at(double s) const;  // df/ds (one-sided from the right at a knot)
};

}  // namespace orthograsp
