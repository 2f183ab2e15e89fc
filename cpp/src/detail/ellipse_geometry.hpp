// An ellipse x = a cos t, y = b sin t in its own frame: the support point in a direction
// (closed form) and the nearest boundary point to a point (a 1-D solve, then the
// implicit function theorem through the scalar type for the derivatives).
#pragma once

#include <algorithm>
#include <cmath>

#include "detail/planar.hpp"

namespace orthograsp::detail {

// The boundary point whose outward normal is along m (m need not be unit):
// (a^2 m_x, b^2 m_y) / sqrt(a^2 m_x^2 + b^2 m_y^2). Smooth in m.
template <class S>
Vec<S> ellipse_support(double a, double b, const Vec<S>& m) {
  const S ax = (a * a) * m.x, by = (b * b) * m.y;
  const S k = sqrt(ax * m.x + by * m.y);
  return {ax / k, by / k};
}

// Root of F(s) = (r0 z0 / (s + r0))^2 + (z1 / (s + 1))^2 - 1 on [s0, s1], where F is
// decreasing and convex (F(s0) >= 0 >= F(s1)): Newton from s0 climbs monotonically to the
// root; a step that leaves the bracket or stalls is replaced by bisection. Machine precision.
inline double ellipse_distance_root(double r0, double z0, double z1, double s0, double s1) {
  const double n0 = r0 * z0;
  double s = s0;
  for (int i = 0; i < 200; ++i) {
    const double p0 = n0 / (s + r0), p1 = z1 / (s + 1.0);
    const double f = p0 * p0 + p1 * p1 - 1.0;
    if (f > 0.0) s0 = s; else if (f < 0.0) s1 = s; else return s;
    const double df = -2.0 * (p0 * p0 / (s + r0) + p1 * p1 / (s + 1.0));
    double next = s - f / df;
    if (!(next > s0 && next < s1)) next = 0.5 * (s0 + s1);
    if (next == s || next == s0 || next == s1) return next;
    s = next;
  }
  return s;
}

// Parameter t of the boundary point nearest (px, py), for e0 >= e1 and px, py >= 0
// (D. Eberly, "Distance from a point to an ellipse": the first-quadrant reduction).
inline double nearest_ellipse_angle_first_quadrant(double e0, double e1, double y0, double y1) {
  double x0, x1;
  if (y1 > 0.0) {
    if (y0 > 0.0) {
      const double z0 = y0 / e0, z1 = y1 / e1, g = z0 * z0 + z1 * z1 - 1.0;
      if (g != 0.0) {
        const double r0 = (e0 / e1) * (e0 / e1);
        const double s1 = g < 0.0 ? 0.0 : std::hypot(r0 * z0, z1) - 1.0;
        const double s = ellipse_distance_root(r0, z0, z1, z1 - 1.0, s1);
        x0 = r0 * y0 / (s + r0);
        x1 = y1 / (s + 1.0);
      } else {
        x0 = y0;
        x1 = y1;
      }
    } else {
      x0 = 0.0;
      x1 = e1;
    }
  } else {
    const double numer = e0 * y0, denom = e0 * e0 - e1 * e1;
    if (numer < denom) {
      const double xde0 = numer / denom;
      x0 = e0 * xde0;
      x1 = e1 * std::sqrt(std::max(0.0, 1.0 - xde0 * xde0));
    } else {
      x0 = e0;
      x1 = 0.0;
    }
  }
  return std::atan2(x1 / e1, x0 / e0);
}

// Parameter t of the boundary point nearest (px, py), any quadrant, any a, b > 0.
inline double nearest_ellipse_angle(double a, double b, double px, double py) {
  const double sx = px < 0.0 ? -1.0 : 1.0, sy = py < 0.0 ? -1.0 : 1.0;
  double t;
  if (a >= b) {
    t = nearest_ellipse_angle_first_quadrant(a, b, std::abs(px), std::abs(py));
  } else {  // swap the axes: (b cos u, a sin u) in (y, x) is (a sin u, b cos u) in (x, y)
    t = 0.5 * M_PI - nearest_ellipse_angle_first_quadrant(b, a, std::abs(py), std::abs(px));
  }
  return std::atan2(sy * std::sin(t), sx * std::cos(t));
}

template <class S>
struct EllipseNearest {
  Vec<S> point;      // boundary point nearest p (ellipse frame)
  Vec<S> outward;    // unit outward normal there
  S signed_distance; // (p - point) . outward: negative inside
};

// Nearest boundary point to p (ellipse frame). The parameter is found in double; two Newton
// steps on the stationarity condition f(t; p) = 0 carried out in S then give t(p) with exact
// first and second derivatives (implicit function theorem), and leave its value unchanged to
// rounding. At a point of the evolute (deep inside, two nearest points) the derivative of f
// vanishes and the steps are skipped.
template <class S>
EllipseNearest<S> ellipse_nearest(double a, double b, const Vec<S>& p) {
  const double d2 = a * a - b * b;
  S t = S(nearest_ellipse_angle(a, b, value(p.x), value(p.y)));
  for (int k = 0; k < 2; ++k) {
    const S c = cos(t), s = sin(t);
    const S f = d2 * s * c - a * p.x * s + b * p.y * c;
    const S ft = d2 * (c * c - s * s) - a * p.x * c - b * p.y * s;
    if (!(std::abs(value(ft)) > 1e-12 * std::max(a, b) * std::max(a, b))) break;
    t = t - f / ft;
  }
  EllipseNearest<S> r;
  const S c = cos(t), s = sin(t);
  r.point = {a * c, b * s};
  const Vec<S> n{b * c, a * s};
  r.outward = scale(n, 1.0 / norm(n));
  r.signed_distance = dot(p - r.point, r.outward);
  return r;
}

}  // namespace orthograsp::detail
