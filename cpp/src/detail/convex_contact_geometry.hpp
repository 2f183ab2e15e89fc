// Contact geometry of a convex shape (circle or ellipse) against a segment or a pad (a
// circle on another body), in the same terms as the circle-segment pair: the gap (negative:
// indentation), the contact point on the counterpart's surface, the normal from the
// counterpart towards the shape (the direction of the force on the shape) and the tangent.
// The circle against a segment keeps its own code (contact_geometry.hpp).
#pragma once

#include <algorithm>

#include "detail/contact_geometry.hpp"
#include "detail/ellipse_geometry.hpp"

namespace orthograsp::detail {

// An ellipse with centre c, its a axis at world angle psi, against the point h grown by a
// disc of radius rho (rho = 0: a segment's end). The gap is the signed distance of h to the
// ellipse minus rho; the normal is the inward normal at the nearest boundary point.
template <class S>
CircleSegmentGeometry<S> ellipse_point(const Vec<S>& c, const S& psi, double a, double b, const Vec<S>& h,
                                       double rho) {
  const S cs = cos(psi), sn = sin(psi);
  const Vec<S> d = h - c;
  const Vec<S> local{cs * d.x + sn * d.y, -sn * d.x + cs * d.y};
  const EllipseNearest<S> e = ellipse_nearest(a, b, local);
  CircleSegmentGeometry<S> g;
  g.gap = e.signed_distance - rho;
  g.normal = {-(cs * e.outward.x - sn * e.outward.y), -(sn * e.outward.x + cs * e.outward.y)};
  g.point = h + scale(g.normal, rho);
  g.tangent = perp(g.normal);
  g.along = S(0.0);
  g.which = SegmentCase::EndA;
  return g;
}

// An ellipse against the segment h1-h2. Its deepest point towards the segment is the support
// point in the direction of minus the segment's normal n (n on the side of the centre, closed
// form). When that point lies over the segment the gap is its distance along n from the
// segment's line; otherwise the segment's end on that side decides (ellipse_point). At the
// switch the two agree in value and first derivative (the end lies on the support point's
// normal line), as long as the indentation is below the smallest radius of curvature b^2/a.
template <class S>
CircleSegmentGeometry<S> ellipse_segment(const Vec<S>& c, const S& psi, double a, double b, const Vec<S>& h1,
                                         const Vec<S>& h2) {
  const Vec<S> vh = h2 - h1;
  const S len2 = dot(vh, vh);
  const S len = sqrt(len2);
  const double side = value(cross(vh, c - h1)) >= 0.0 ? 1.0 : -1.0;
  const Vec<S> n = scale(perp(vh), side / len);
  const S cs = cos(psi), sn = sin(psi);
  // -n in the ellipse frame, its support point, back in the world
  const Vec<S> m{-(cs * n.x + sn * n.y), -(-sn * n.x + cs * n.y)};
  const Vec<S> sl = ellipse_support(a, b, m);
  const Vec<S> ps{c.x + cs * sl.x - sn * sl.y, c.y + sn * sl.x + cs * sl.y};
  const S along = dot(ps - h1, vh) / len2;
  CircleSegmentGeometry<S> g;
  if (along <= 0.0 || along >= 1.0) {
    const bool end_a = along <= 0.0;
    g = ellipse_point(c, psi, a, b, end_a ? h1 : h2, 0.0);
    g.which = end_a ? SegmentCase::EndA : SegmentCase::EndB;
    if (value(dot(g.tangent, vh)) < 0.0) g.tangent = scale(g.tangent, -1.0);
  } else {
    g.which = SegmentCase::Interior;
    g.gap = dot(n, ps - h1);
    g.point = h1 + scale(vh, along);
    g.normal = n;
    g.tangent = scale(vh, 1.0 / len);
  }
  g.along = along;
  return g;
}

// A circle (centre c, radius r) against a pad (centre h, radius rho).
template <class S>
CircleSegmentGeometry<S> circle_pad(const Vec<S>& c, double r, const Vec<S>& h, double rho) {
  CircleSegmentGeometry<S> g;
  const Vec<S> d = c - h;
  const S dist2 = dot(d, d);
  if (value(dist2) > 1e-30) {
    const S dist = sqrt(dist2);
    g.gap = dist - r - rho;
    g.normal = scale(d, 1.0 / dist);
  } else {  // concentric: full indentation, any direction
    g.gap = S(-r - rho);
    g.normal = {S(0.0), S(1.0)};
  }
  g.point = h + scale(g.normal, rho);
  g.tangent = perp(g.normal);
  g.along = S(0.0);
  g.which = SegmentCase::EndA;
  return g;
}

}  // namespace orthograsp::detail
