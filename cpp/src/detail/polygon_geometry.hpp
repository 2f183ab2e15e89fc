// Contact geometry of a rounded convex polygon (its vertices grown by a disc of radius r)
// against a segment or a pad. Against a segment the pair is several point contacts: the
// clipped-boundary model (docs/convex_objects.md). Which points exist is decided on values
// only; their positions and indentations are smooth functions of the coordinates, so the
// same code gives the energy's gradient and Hessian in the automatic-differentiation scalar.
#pragma once

#include <algorithm>
#include <vector>

#include "detail/contact_geometry.hpp"

namespace orthograsp::detail {

// One point of a polygon-segment pair: its indentation delta = r - (p - A).n (> 0: pressed),
// p on the polygon's boundary (a vertex, or a clip point on an edge), and its weight.
//
// A vertex weighs 1. A clip point on the edge u -> v (u beyond the end line, v within the
// span) weighs W(|p - v| / (kClipRamp |v - u|)), W the C2 ramp 0 -> 1 on [0, 1]: when v
// reaches the end line the clip point merges with it, and without the ramp the pair would
// count that vertex twice just before it leaves the span and once just after (the energy
// would jump). With it, a vertex leaving the span hands its whole load to the clip point of
// its other edge (whose |p - v'| is then that edge's full length: weight 1).
template <class S>
struct PolygonPoint {
  Vec<S> boundary;  // the vertex or the clip point on the polygon's edge
  Vec<S> point;     // its projection on the segment's line: the contact point
  S delta;          // indentation, m
  S weight;         // 1 for a vertex; the ramp for a clip point
};

// The fraction of an edge's length over which its clip point's weight ramps up.
constexpr double kClipRamp = 0.25;

// 0 at u <= 0, 1 at u >= 1, C2 in between (10u^3 - 15u^4 + 6u^5).
template <class S>
S clip_ramp(const S& u) {
  if (!(u > 0.0)) return S(0.0);
  if (!(u < 1.0)) return S(1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

template <class S>
struct PolygonSegmentGeometry {
  Vec<S> normal;   // n: the segment's unit normal on the polygon's side
  Vec<S> tangent;  // along the segment, A towards B
  // The candidates: the vertices within the span and the clip points where the span's end
  // lines cut an edge; `points` keeps those pressed (delta > 0).
  std::vector<PolygonPoint<S>> points;
  S gap;  // minus the deepest candidate's delta; without candidates a positive distance
};

// v: the polygon's vertices in the world (counter-clockwise), r: corner radius, centre: a
// point inside the polygon (picks the side of n), h1, h2: the segment's ends.
template <class S>
PolygonSegmentGeometry<S> polygon_segment(const std::vector<Vec<S>>& v, double r, const Vec<S>& centre,
                                          const Vec<S>& h1, const Vec<S>& h2) {
  PolygonSegmentGeometry<S> g;
  const Vec<S> vh = h2 - h1;
  const S len = sqrt(dot(vh, vh));
  const double side = value(cross(vh, centre - h1)) >= 0.0 ? 1.0 : -1.0;
  g.tangent = scale(vh, 1.0 / len);
  g.normal = scale(perp(g.tangent), side);
  const Vec<S>& n = g.normal;
  const Vec<S>& t = g.tangent;
  const int m = static_cast<int>(v.size());
  std::vector<S> s(m);  // position along the segment, m from A
  for (int i = 0; i < m; ++i) s[i] = dot(v[i] - h1, t);
  bool any = false;
  double deepest = -1e300;
  g.points.reserve(m + 2);
  auto candidate = [&](const Vec<S>& p, const S& weight) {
    const S h = dot(p - h1, n);
    const S delta = r - h;
    if (!any || value(delta) > deepest) g.gap = -delta;
    any = true;
    deepest = std::max(deepest, value(delta));
    if (value(delta) > 0.0 && value(weight) > 0.0) g.points.push_back({p, p - scale(n, h), delta, weight});
  };
  const double L = value(len);
  for (int i = 0; i < m; ++i)
    if (value(s[i]) >= 0.0 && value(s[i]) <= L) candidate(v[i], S(1.0));
  for (int i = 0; i < m; ++i) {
    const int j = (i + 1) % m;
    const double si = value(s[i]), sj = value(s[j]);
    const Vec<S> e = v[j] - v[i];
    // The edge's clip point on an end line: where it crosses it, unless the end inside the
    // span lies on the line (then it is that vertex, already counted).
    auto clip = [&](const S& s0, bool out_i, bool out_j, bool strictly_inside_i, bool strictly_inside_j) {
      if (out_i == out_j) return;
      if (out_i ? !strictly_inside_j : !strictly_inside_i) return;
      const S w = (s0 - s[i]) / (s[j] - s[i]);
      const S inside_part = out_i ? 1.0 - w : w;  // of the edge, from the clip point to its end in the span
      candidate(v[i] + scale(e, w), clip_ramp(inside_part / kClipRamp));
    };
    clip(S(0.0), si < 0.0, sj < 0.0, si > 0.0, sj > 0.0);
    clip(len, si > L, sj > L, si < L, sj < L);
  }
  if (!any) {  // the polygon lies beyond one end line: its distance along the segment
    double d = 1e300;
    for (int i = 0; i < m; ++i) d = std::min(d, value(s[i]) < 0.0 ? -value(s[i]) : value(s[i]) - L);
    g.gap = S(d);
  }
  return g;
}

// Signed distance of the point c to the convex polygon v (counter-clockwise), the nearest
// boundary point and the unit normal from c towards the polygon's inside (away from c when
// c is outside: the direction the polygon is pushed). Outside, the nearest edge's
// point-segment distance (C1); inside, minus the distance to the nearest edge's line.
template <class S>
struct PolygonNearest {
  S signed_distance;
  Vec<S> towards;  // unit, from c into the polygon
};

template <class S>
PolygonNearest<S> polygon_nearest(const std::vector<Vec<S>>& v, const Vec<S>& c) {
  const int m = static_cast<int>(v.size());
  bool inside = true;
  int best = 0;
  double best_d2 = 1e300, best_out = -1e300;
  int best_face = 0;
  for (int i = 0; i < m; ++i) {
    const int j = (i + 1) % m;
    const Vec<double> a{value(v[i].x), value(v[i].y)}, b{value(v[j].x), value(v[j].y)}, p{value(c.x), value(c.y)};
    const Vec<double> e = b - a;
    const double out = cross(e, a - p) / norm(e);  // > 0: c is outside this edge's line
    if (out > 0.0) inside = false;
    if (out > best_out) best_out = out, best_face = i;
    double w = dot(p - a, e) / dot(e, e);
    w = std::min(1.0, std::max(0.0, w));
    const Vec<double> d = p - (a + scale(e, w));
    if (dot(d, d) < best_d2) best_d2 = dot(d, d), best = i;
  }
  PolygonNearest<S> r;
  if (inside) {
    const Vec<S> e = v[(best_face + 1) % m] - v[best_face];
    const S le = norm(e);
    const Vec<S> outward{e.y / le, -e.x / le};
    r.signed_distance = cross(e, v[best_face] - c) / le;
    r.towards = scale(outward, -1.0);
    return r;
  }
  const auto cs = circle_segment(c, 0.0, v[best], v[(best + 1) % m]);
  r.signed_distance = cs.gap;
  r.towards = scale(cs.normal, -1.0);
  return r;
}

// A rounded polygon against a pad (centre h, radius rho): one point contact at the nearest
// point, gap = dist(h, polygon) - r - rho, the point on the pad's surface.
template <class S>
CircleSegmentGeometry<S> polygon_pad(const std::vector<Vec<S>>& v, double r, const Vec<S>& h, double rho) {
  const PolygonNearest<S> e = polygon_nearest(v, h);
  CircleSegmentGeometry<S> g;
  g.gap = e.signed_distance - r - rho;
  g.normal = e.towards;
  g.point = h + scale(g.normal, rho);
  g.tangent = perp(g.normal);
  g.along = S(0.0);
  g.which = SegmentCase::EndA;
  return g;
}

}  // namespace orthograsp::detail
