// Force elements, written once for any scalar type. Each element has
//  - an energy V_e(t, x) (springs, contact elasticity, minus actuator work, cables, holds), and
//  - a dissipative generalized force D_e(t, x, xdot) (dampers, contact hysteresis,
//    friction) that vanishes at xdot = 0,
// so that the kernel's generalized force is f = -grad V + D and the static and dynamic
// equilibria coincide. Slot layout: x[0..2] body A (or the circle's body), x[3..5] body B.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "detail/coincidence.hpp"
#include "detail/contact_geometry.hpp"
#include "detail/convex_contact_geometry.hpp"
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
template <class S>
CircleSegmentGeometry<S> contact_geometry(const Shape& circle, const Shape& segment, const S* x) {
  const Pose<S> A(x), B(x + 3);
  const bool pad = segment.type == ShapeType::Circle;
  if (circle.type == ShapeType::Circle) {
    if (!pad) return circle_segment(A.point(circle.a), circle.radius, B.point(segment.a), B.point(segment.b));
    return circle_pad(A.point(circle.a), circle.radius, B.point(segment.a), segment.radius);
  }
  const S psi = x[2] + circle.angle;
  const double sa = circle.semi_axes.x(), sb = circle.semi_axes.y();
  if (pad) return ellipse_point(A.point(circle.a), psi, sa, sb, B.point(segment.a), segment.radius);
  return ellipse_segment(A.point(circle.a), psi, sa, sb, B.point(segment.a), B.point(segment.b));
}

// How big a convex shape is: a circle's radius, an ellipse's smaller semi-axis.
inline double convex_shape_size(const Shape& circle) {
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
  const auto g = contact_geometry(circle, segment, x);
  if (!(g.gap < 0.0)) return S(0.0);
  const double n = c.law.exponent;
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

template <class S>
ContactForce<S> contact_force(const ContactPair& c, const Shape& circle, const Shape& segment, double onset,
                              const S* x, const S* xd) {
  ContactForce<S> r;
  r.geometry = contact_geometry(circle, segment, x);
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

// Generalized dissipative force of a contact: everything but the elastic normal part.
template <class S>
void contact_dissipative(const ContactPair& c, const Shape& circle, const Shape& segment, double onset, const S* x,
                         const S* xd, S* Q) {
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
