// Force elements, written once for any scalar type. Each element has
//  - an energy V_e(t, x) (springs, contact elasticity, minus actuator work, cables, holds), and
//  - a dissipative generalized force D_e(t, x, xdot) (dampers, contact hysteresis,
//    friction) that vanishes at xdot = 0,
// so that the kernel's generalized force is f = -grad V + D and the static and dynamic
// equilibria coincide. Slot layout: x[0..2] body A (or the circle's body), x[3..5] body B.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "detail/coincidence.hpp"
#include "detail/contact_geometry.hpp"
#include "detail/convex_contact_geometry.hpp"
#include "detail/polygon_geometry.hpp"
#include "detail/joint_residuals.hpp"
#include "detail/load_force.hpp"
#include "detail/spring_curve.hpp"
#include "orthograsp/model.hpp"

namespace orthograsp::detail {

// Gradient of a joint coordinate with respect to the 6 slot coordinates (closed form).
template <class S>
void joint_coordinate_gradient(const Joint& j, const S* x, S* grad) {
  for (int k = 0; k < 6; ++k) grad[k] = S(0.0);
  if (j.type == JointType::Revolute) {
    grad[2] = S(-1.0);
    grad[5] = S(1.0);
    return;
  }
  const Pose<S> A(x), B(x + 3);
  const Vec<S> u = A.rotate(j.axis);
  const Vec<S> ra = A.rotate(j.a), rb = B.rotate(j.b);
  const Vec<S> d = B.point(j.b) - A.point(j.a);
  grad[0] = -u.x;
  grad[1] = -u.y;
  grad[2] = -dot(perp(ra), u) + dot(d, perp(u));
  grad[3] = u.x;
  grad[4] = u.y;
  grad[5] = dot(perp(rb), u);
}

// Generalized force -c * coordinate_rate * grad(coordinate).
template <class S>
void add_coordinate_damper(const Joint& j, double c, const S* x, const S* xd, S* Q) {
  if (c == 0.0) return;
  S grad[6];
  joint_coordinate_gradient(j, x, grad);
  S rate = S(0.0);
  for (int k = 0; k < 6; ++k) rate += grad[k] * xd[k];
  for (int k = 0; k < 6; ++k) Q[k] -= c * rate * grad[k];
}

// One-sided stiff stop on a joint coordinate (dynamic model's stroke and angle limits).
template <class S>
S joint_stop_energy(const Joint& j, const S* x) {
  if (j.stop_stiffness == 0.0) return S(0.0);
  const S s = joint_coordinate(j, x);
  if (s > j.upper) return 0.5 * j.stop_stiffness * (s - j.upper) * (s - j.upper);
  if (s < j.lower) return 0.5 * j.stop_stiffness * (j.lower - s) * (j.lower - s);
  return S(0.0);
}
template <class S>
void joint_stop_dissipative(const Joint& j, const S* x, const S* xd, S* Q) {
  if (j.stop_damping == 0.0) return;
  const S s = joint_coordinate(j, x);
  if (s > j.upper || s < j.lower) add_coordinate_damper(j, j.stop_damping, x, xd, Q);
}

inline bool hold_active(const ForceSpec& f, double t) { return t < f.release_time; }

// |d| of a two-point element whose force acts along d; raises rather than return a NaN
// gradient when the points coincide (a state property: the spec cannot rule it out).
template <class S>
S element_length(const Force& f, const Vec<S>& d) {
  if (!(value(dot(d, d)) > kCoincidentSquared))
    throw EvaluationError("force element '" + f.name + "': its points '" + f.spec.a.body + "/" + f.spec.a.point +
                          "' and '" + f.spec.b.body + "/" + f.spec.b.point +
                          "' coincide at this state, so the direction of its force is undefined");
  return norm(d);
}

template <class S>
S force_energy(const Force& f, const Joint* joint, double t, const S* x) {
  const ForceSpec& p = f.spec;
  switch (f.type) {
    case ForceType::JointSpringDamper: {
      if (!f.curve.empty()) return spring_curve_energy(f.curve, joint_coordinate(*joint, x));
      if (p.stiffness == 0.0) return S(0.0);
      const S e = joint_coordinate(*joint, x) - p.rest;
      return 0.5 * p.stiffness * e * e;
    }
    case ForceType::JointHold: {
      if (!hold_active(p, t)) return S(0.0);
      const S e = joint_coordinate(*joint, x) - p.rest;
      return 0.5 * p.stiffness * e * e;
    }
    case ForceType::LinearSpringDamper: {
      if (p.stiffness == 0.0) return S(0.0);
      const Pose<S> A(x), B(x + 3);
      const Vec<S> d = B.point(f.b) - A.point(f.a);
      if (p.rest == 0.0) return 0.5 * p.stiffness * dot(d, d);  // smooth at zero length
      const S e = element_length(f, d) - p.rest;
      return 0.5 * p.stiffness * e * e;
    }
    case ForceType::PointActuator: {
      const double force = p.pressure.at(t) * p.area;
      if (force == 0.0) return S(0.0);
      const Pose<S> A(x), B(x + 3);
      return -force * element_length(f, B.point(f.b) - A.point(f.a));
    }
    case ForceType::PointForce: {
      const double force = p.drive.at(t);
      if (force == 0.0) return S(0.0);
      const Pose<S> A(x), B(x + 3);
      return -force * element_length(f, B.point(f.b) - A.point(f.a));
    }
    case ForceType::JointTorque: {
      const double torque = p.drive.at(t);
      if (torque == 0.0) return S(0.0);
      return -torque * joint_coordinate(*joint, x);
    }
    case ForceType::ConstantForce: {
      const Pose<S> A(x);
      const Vec<S> pa = A.point(f.a);
      return -(p.force.x() * pa.x + p.force.y() * pa.y);
    }
    case ForceType::ConstantTorque: return -p.torque * x[2];
    case ForceType::Load: return load_energy(f, t, x);
    case ForceType::Cable: break;  // one term per segment: cable_segment_energy
    case ForceType::BodyHold: {
      if (!hold_active(p, t)) return S(0.0);
      const Pose<S> A(x);
      const Vec<S> e = A.point(f.a) - Vec<S>{S(p.target.x()), S(p.target.y())};
      const S ea = x[2] - p.target_angle;
      return 0.5 * p.stiffness * dot(e, e) + 0.5 * p.angular_stiffness * ea * ea;
    }
  }
  return S(0.0);
}

template <class S>
void force_dissipative(const Force& f, const Joint* joint, double t, const S* x, const S* xd, S* Q) {
  const ForceSpec& p = f.spec;
  switch (f.type) {
    case ForceType::JointSpringDamper:
      add_coordinate_damper(*joint, p.damping, x, xd, Q);
      break;
    case ForceType::JointHold:
      if (hold_active(p, t)) add_coordinate_damper(*joint, p.damping, x, xd, Q);
      break;
    case ForceType::LinearSpringDamper: {
      if (p.damping == 0.0) break;
      const Pose<S> A(x), B(x + 3);
      const Vec<S> pa = A.point(f.a), pb = B.point(f.b);
      const Vec<S> d = pb - pa;
      const Vec<S> vrel = point_velocity(B, xd + 3, f.b) - point_velocity(A, xd, f.a);
      Vec<S> Fb;
      if (value(dot(d, d)) > kCoincidentSquared) {
        const S len = norm(d);
        const S rate = dot(d, vrel) / len;
        Fb = scale(d, -p.damping * rate / len);
      } else {
        Fb = scale(vrel, -p.damping);
      }
      add_point_force(B, pb, Fb, Q + 3);
      add_point_force(A, pa, scale(Fb, -1.0), Q);
      break;
    }
    case ForceType::Load:
      add_follower_load(f, t, x, Q);
      break;
    case ForceType::BodyHold: {
      if (!hold_active(p, t)) break;
      const Pose<S> A(x);
      const Vec<S> va = point_velocity(A, xd, f.a);
      add_point_force(A, A.point(f.a), scale(va, -p.damping), Q);
      Q[2] -= p.angular_damping * xd[2];
      break;
    }
    default:
      break;
  }
}

// ---- cable: segment k from path point k (slot 0) to path point k + 1 (slot 1) ----------
// A segment shorter than kCoincidentDistance has no usable direction (its Hessian goes like T / length).
template <class S>
S cable_segment_length(const Force& f, int k, const S* x) {
  const Pose<S> A(x), B(x + 3);
  const Vec<S> d = B.point(f.path_points[k + 1]) - A.point(f.path_points[k]);
  if (!(value(dot(d, d)) > kCoincidentSquared)) {
    const PointRef& a = f.spec.path[k];
    const PointRef& b = f.spec.path[k + 1];
    throw EvaluationError("cable '" + f.name + "': path points " + std::to_string(k) + " ('" + a.body + "/" + a.point +
                     "') and " + std::to_string(k + 1) + " ('" + b.body + "/" + b.point +
                     "') coincide at this state: the cable direction is undefined there");
  }
  return norm(d);
}

// V = T(t) |p_{k+1} - p_k|: pulling with tension T does work -T dL.
template <class S>
S cable_segment_energy(const Force& f, int k, double t, const S* x) {
  return f.spec.tension.at(t) * cable_segment_length(f, k, x);
}

// ---- contact: a convex shape (slot 0) against a segment or a pad (slot 1) ----------
// The circle against a segment is the paper's pair, on its own code path; the other pairs
// are in convex_contact_geometry.hpp. Parameters named for the paper's pair: `circle` is the
// convex shape, `segment` the segment or pad it meets.
// A polygon's vertices in the world, and a point inside it (their mean).
template <class S>
std::vector<Vec<S>> polygon_world(const Pose<S>& A, const Shape& polygon) {
  std::vector<Vec<S>> v;
  v.reserve(polygon.vertices.size());
  for (const Eigen::Vector2d& u : polygon.vertices) v.push_back(A.point(u));
  return v;
}
template <class S>
Vec<S> polygon_inside(const std::vector<Vec<S>>& v) {
  Vec<S> c{S(0.0), S(0.0)};
  for (const Vec<S>& p : v) c = c + p;
  return scale(c, 1.0 / static_cast<double>(v.size()));
}
inline bool is_polygon_segment(const Shape& circle, const Shape& segment) {
  return circle.type == ShapeType::Polygon && segment.type == ShapeType::Segment;
}
template <class S>
PolygonSegmentGeometry<S> polygon_segment_geometry(const Shape& polygon, const Shape& segment, const S* x) {
  const Pose<S> A(x), B(x + 3);
  const std::vector<Vec<S>> v = polygon_world(A, polygon);
  return polygon_segment(v, polygon.corner_radius, polygon_inside(v), B.point(segment.a), B.point(segment.b));
}

template <class S>
CircleSegmentGeometry<S> contact_geometry(const Shape& circle, const Shape& segment, const S* x) {
  const Pose<S> A(x), B(x + 3);
  const bool pad = segment.type == ShapeType::Circle;
  if (circle.type == ShapeType::Polygon) {
    if (pad) return polygon_pad(polygon_world(A, circle), circle.corner_radius, B.point(segment.a), segment.radius);
    // The pair's summary: its smallest gap, the deepest point, the segment's frame.
    const PolygonSegmentGeometry<S> p = polygon_segment_geometry(circle, segment, x);
    CircleSegmentGeometry<S> g;
    g.gap = p.gap;
    g.normal = p.normal;
    g.tangent = p.tangent;
    g.point = B.point(segment.a);
    for (const PolygonPoint<S>& k : p.points)
      if (!(value(k.delta) < -value(p.gap))) g.point = k.point;
    const Vec<S> vh = B.point(segment.b) - B.point(segment.a);
    g.along = dot(g.point - B.point(segment.a), vh) / dot(vh, vh);
    g.which = SegmentCase::Interior;
    return g;
  }
  if (circle.type == ShapeType::Circle) {
    if (!pad) return circle_segment(A.point(circle.a), circle.radius, B.point(segment.a), B.point(segment.b));
    return circle_pad(A.point(circle.a), circle.radius, B.point(segment.a), segment.radius);
  }
  const S psi = x[2] + circle.angle;
  const double sa = circle.semi_axes.x(), sb = circle.semi_axes.y();
  if (pad) return ellipse_point(A.point(circle.a), psi, sa, sb, B.point(segment.a), segment.radius);
  return ellipse_segment(A.point(circle.a), psi, sa, sb, B.point(segment.a), B.point(segment.b));
}

// How big a convex shape is: a circle's radius, an ellipse's smaller semi-axis, a polygon's
// corner radius plus the distance from its vertices' mean to its nearest edge's line.
inline double convex_shape_size(const Shape& circle) {
  if (circle.type == ShapeType::Polygon) {
    const auto& v = circle.vertices;
    const int m = static_cast<int>(v.size());
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& p : v) c += p / m;
    double inner = 1e300;
    for (int i = 0; i < m; ++i) {
      const Eigen::Vector2d e = v[(i + 1) % m] - v[i], d = c - v[i];
      inner = std::min(inner, (e.x() * d.y() - e.y() * d.x()) / e.norm());
    }
    return circle.corner_radius + inner;
  }
  return circle.type == ShapeType::Ellipse ? std::min(circle.semi_axes.x(), circle.semi_axes.y()) : circle.radius;
}
// The smaller body's size of a contact: the convex shape's, or the counterpart's length
// (a segment) or radius (a pad).
inline double contact_size(const Shape& circle, const Shape& segment) {
  const double other = segment.type == ShapeType::Circle ? segment.radius : (segment.b - segment.a).norm();
  return std::min(convex_shape_size(circle), other);
}

template <class S>
S contact_energy(const ContactPair& c, const Shape& circle, const Shape& segment, const S* x) {
  const double n = c.law.exponent;
  if (is_polygon_segment(circle, segment)) {  // one point contact per pressed point
    S energy(0.0);
    for (const PolygonPoint<S>& k : polygon_segment_geometry(circle, segment, x).points)
      energy = energy + k.weight * (c.law.stiffness * pow(k.delta, n + 1.0) / (n + 1.0));
    return energy;
  }
  const auto g = contact_geometry(circle, segment, x);
  if (!(g.gap < 0.0)) return S(0.0);
  return c.law.stiffness * pow(-g.gap, n + 1.0) / (n + 1.0);
}

// Effective onset velocity: |approach velocity| floored (see ContactLaw).
inline double effective_onset_velocity(const ContactLaw& law, double onset) {
  return std::max(std::abs(onset), law.onset_velocity_floor);
}

// Normal and tangential components of the contact force on the circle, and the
// quantities they come from. F_N includes elasticity; it is clamped at 0 (no pull).
template <class S>
struct ContactForce {
  CircleSegmentGeometry<S> geometry;
  S indentation, indentation_rate, tangential_velocity;
  S normal_elastic, normal, tangential;
};

// The law at one point contact of the given geometry.
template <class S>
ContactForce<S> point_contact_force(const ContactPair& c, double onset, const CircleSegmentGeometry<S>& geometry,
                                    const S* x, const S* xd) {
  ContactForce<S> r;
  r.geometry = geometry;
  const auto& g = r.geometry;
  const Pose<S> A(x), B(x + 3);
  const Vec<S> vrel = material_velocity(A, xd, g.point) - material_velocity(B, xd + 3, g.point);
  r.indentation_rate = -dot(g.normal, vrel);
  r.tangential_velocity = dot(g.tangent, vrel);
  if (!(g.gap < 0.0)) {
    r.indentation = S(0.0);
    r.normal_elastic = r.normal = r.tangential = S(0.0);
    return r;
  }
  r.indentation = -g.gap;
  r.normal_elastic = c.law.stiffness * pow(r.indentation, c.law.exponent);
  const double chi = c.law.hysteresis_factor();
  r.normal = r.normal_elastic;
  if (chi != 0.0) {
    r.normal = r.normal_elastic * (1.0 + chi * r.indentation_rate / effective_onset_velocity(c.law, onset));
    if (r.normal < 0.0) r.normal = S(0.0);
  }
  r.tangential = S(0.0);
  if (c.friction.coefficient > 0.0) {
    S ratio = r.tangential_velocity / c.friction.transition_velocity;
    if (ratio > 1.0) ratio = S(1.0);
    if (ratio < -1.0) ratio = S(-1.0);
    r.tangential = -c.friction.coefficient * r.normal * ratio;  // Eq 13, opposing sliding
  }
  return r;
}

// The point contacts of a polygon against a segment, each with its law (the indentation
// its point's delta) times its weight, in the segment's frame.
template <class S>
std::vector<ContactForce<S>> polygon_point_forces(const ContactPair& c, const PolygonSegmentGeometry<S>& p,
                                                  double onset, const S* x, const S* xd) {
  std::vector<ContactForce<S>> out;
  for (const PolygonPoint<S>& k : p.points) {
    CircleSegmentGeometry<S> g;
    g.gap = -k.delta;
    g.point = k.point;
    g.normal = p.normal;
    g.tangent = p.tangent;
    g.along = S(0.0);
    g.which = SegmentCase::Interior;
    ContactForce<S> f = point_contact_force(c, onset, g, x, xd);
    f.normal_elastic = k.weight * f.normal_elastic;
    f.normal = k.weight * f.normal;
    f.tangential = k.weight * f.tangential;
    out.push_back(f);
  }
  return out;
}

// The pair's resultant on the polygon: its elastic part minus the energy's gradient in the
// polygon body's translation (a clip point slides along its edge, so its force is not along
// n alone), its dissipative part the points' sum; it acts at the points' force-weighted
// centre; the indentation is the deepest. Rates are those at that centre.
inline ContactForce<double> polygon_segment_force(const ContactPair& c, const Shape& polygon, const Shape& segment,
                                                  double onset, const double* x, const double* xd) {
  const PolygonSegmentGeometry<double> p = polygon_segment_geometry(polygon, segment, x);
  const std::vector<ContactForce<double>> points = polygon_point_forces(c, p, onset, x, xd);
  CircleSegmentGeometry<double> g = contact_geometry(polygon, segment, x);
  double normal = 0.0, elastic = 0.0, friction = 0.0;
  Vec<double> moment{0.0, 0.0};
  for (const ContactForce<double>& f : points) {
    normal += f.normal;
    elastic += f.normal_elastic;
    friction += f.tangential;
    moment = moment + scale(f.geometry.point, f.normal);
  }
  if (normal > 0.0) g.point = scale(moment, 1.0 / normal);
  using D = Dual<double, 2>;
  D xs[6];
  for (int i = 0; i < 6; ++i) xs[i] = D(x[i]);
  xs[0].d[0] = 1.0;
  xs[1].d[1] = 1.0;
  const D V = contact_energy(c, polygon, segment, xs);
  const Vec<double> resultant{-V.d[0], -V.d[1]};
  ContactForce<double> r = point_contact_force(c, onset, g, x, xd);  // the rates at the centre
  r.indentation = g.gap < 0.0 ? -g.gap : 0.0;
  r.normal = dot(resultant, p.normal) + (normal - elastic);
  r.normal_elastic = dot(resultant, p.normal);
  r.tangential = dot(resultant, p.tangent) + friction;
  return r;
}

template <class S>
ContactForce<S> contact_force(const ContactPair& c, const Shape& circle, const Shape& segment, double onset,
                              const S* x, const S* xd) {
  if (is_polygon_segment(circle, segment)) {
    // The resultant of several points: values only (reports, events); derivatives go
    // through contact_energy and contact_dissipative, point by point.
    if constexpr (std::is_same_v<S, double>) return polygon_segment_force(c, circle, segment, onset, x, xd);
    else throw std::logic_error("contact_force: a polygon-segment pair's resultant is evaluated in values only");
  }
  return point_contact_force(c, onset, contact_geometry(circle, segment, x), x, xd);
}

// Generalized dissipative force of a contact: everything but the elastic normal part.
template <class S>
void contact_dissipative(const ContactPair& c, const Shape& circle, const Shape& segment, double onset, const S* x,
                         const S* xd, S* Q) {
  if (is_polygon_segment(circle, segment)) {
    const Pose<S> A(x), B(x + 3);
    for (const ContactForce<S>& r : polygon_point_forces(c, polygon_segment_geometry(circle, segment, x), onset, x, xd)) {
      const Vec<S> F = scale(r.geometry.normal, r.normal - r.normal_elastic) + scale(r.geometry.tangent, r.tangential);
      add_point_force(A, r.geometry.point, F, Q);
      add_point_force(B, r.geometry.point, scale(F, -1.0), Q + 3);
    }
    return;
  }
  const ContactForce<S> r = contact_force(c, circle, segment, onset, x, xd);
  if (!(r.geometry.gap < 0.0)) return;
  const Pose<S> A(x), B(x + 3);
  const S fn = r.normal - r.normal_elastic;
  const Vec<S> F = scale(r.geometry.normal, fn) + scale(r.geometry.tangent, r.tangential);  // on the circle
  add_point_force(A, r.geometry.point, F, Q);
  add_point_force(B, r.geometry.point, scale(F, -1.0), Q + 3);
}

// ---- inequalities (static model), slots 0..2 ------------------------------------
template <class S>
S inequality_value(const Inequality& in, const Model& model, const S* x) {
  if (in.joint >= 0) return joint_coordinate(model.joints()[in.joint], x);
  switch (in.type) {
    case InequalityType::ContactGap: {
      const ContactPair& c = model.contacts()[in.contact];
      return contact_geometry(model.shapes()[c.circle], model.shapes()[c.segment], x).gap;
    }
    case InequalityType::PointLineDistance: {
      const Vec<S> p1 = Pose<S>(x).point(in.p[0]);
      const Vec<S> p2 = Pose<S>(x + 3).point(in.p[1]);
      const Vec<S> p3 = Pose<S>(x + 6).point(in.p[2]);
      const Vec<S> d = p2 - p1;
      return cross(d, p3 - p1) / norm(d);
    }
    case InequalityType::TurnSine: {
      const Vec<S> p1 = Pose<S>(x).point(in.p[0]);
      const Vec<S> p2 = Pose<S>(x + 3).point(in.p[1]);
      const Vec<S> p3 = Pose<S>(x + 6).point(in.p[2]);
      const Vec<S> a = p2 - p1, b = p3 - p2;
      return cross(a, b) / (norm(a) * norm(b));
    }
  }
  return S(0.0);
}

}  // namespace orthograsp::detail
