#include "orthograsp/model.hpp"

#include "detail/coincidence.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

namespace orthograsp {

namespace {

[[noreturn]] void fail(const std::string& what, const std::string& why) {
  throw ModelError(what + ": " + why);
}

void require_finite(const std::string& what, const std::string& field, double x) {
  if (!std::isfinite(x)) fail(what, field + " must be finite (got " + std::to_string(x) + ")");
}
void require_finite(const std::string& what, const std::string& field, const Eigen::Vector2d& x) {
  if (!x.allFinite()) fail(what, field + " must be finite");
}
void require_positive(const std::string& what, const std::string& field, double x) {
  require_finite(what, field, x);
  if (!(x > 0.0)) fail(what, field + " must be > 0 (got " + std::to_string(x) + ")");
}
void require_nonnegative(const std::string& what, const std::string& field, double x) {
  require_finite(what, field, x);
  if (!(x >= 0.0)) fail(what, field + " must be >= 0 (got " + std::to_string(x) + ")");
}
// The range alone, for a value already checked finite.
void require_above_zero(const std::string& what, const std::string& field, double x) {
  if (!(x > 0.0)) fail(what, field + " must be > 0 (got " + std::to_string(x) + ")");
}
void require_at_least_zero(const std::string& what, const std::string& field, double x) {
  if (!(x >= 0.0)) fail(what, field + " must be >= 0 (got " + std::to_string(x) + ")");
}
// Bounds may be infinite but not NaN.
void require_bounds(const std::string& what, double lower, double upper) {
  if (std::isnan(lower) || std::isnan(upper)) fail(what, "limits must not be NaN");
  if (lower > upper)
    fail(what, "lower limit " + std::to_string(lower) + " exceeds upper limit " + std::to_string(upper));
}

// A ramp's interval of positive length (its values and times are checked finite with
// the force element's other fields).
void require_ramp_interval(const std::string& what, const TimeProfile& p) {
  if (p.kind != TimeProfile::Kind::Constant && !(p.end_time > p.start_time))
    fail(what, "ramp end time must exceed its start time");
}

template <class T>
void require_unique_names(const std::vector<T>& items, const std::string& kind) {
  std::set<std::string> seen;
  for (const auto& item : items) {
    if (item.name.empty()) fail(kind, "an element has an empty name");
    if (!seen.insert(item.name).second) fail(kind + " '" + item.name + "'", "name used twice");
  }
}

// ---- the steps of Model::Model, in the order it runs them ---------------------

int body_of(const std::vector<Body>& bodies, const std::string& what, const std::string& name) {
  for (int i = 0; i < static_cast<int>(bodies.size()); ++i)
    if (bodies[i].name == name) return i;
  fail(what, "unknown body '" + name + "'");
}

// The body of a named point and the point's position from that body's centre of mass.
void point_of(const std::vector<Body>& bodies, const std::vector<Point>& points, const std::string& what,
              const PointRef& ref, int& body, Eigen::Vector2d& local) {
  body = body_of(bodies, what, ref.body);
  const std::string full = ref.body + "/" + ref.point;
  for (const auto& q : points)
    if (q.name == full) {
      local = q.local;
      return;
    }
  fail(what, "unknown point '" + ref.point + "' on body '" + ref.body + "'");
}

int joint_of(const std::vector<Joint>& joints, const std::string& what, const std::string& name) {
  for (int i = 0; i < static_cast<int>(joints.size()); ++i)
    if (joints[i].name == name) return i;
  fail(what, "unknown joint '" + name + "'");
}

int shape_of(const std::vector<Shape>& shapes, const std::string& what, const std::string& name) {
  for (int i = 0; i < static_cast<int>(shapes.size()); ++i)
    if (shapes[i].name == name) return i;
  fail(what, "unknown shape '" + name + "'");
}

// Ground first, then the moving bodies, each owning three coordinates (x, y, angle).
std::vector<Body> build_bodies(const std::vector<BodySpec>& specs) {
  std::vector<Body> bodies;
  bodies.push_back(Body{"ground", 0.0, 0.0, Eigen::Vector2d::Zero(), -1});
  for (const auto& b : specs) {
    const std::string what = "body '" + b.name + "'";
    if (b.name.empty()) fail("body", "empty name");
    if (b.name == "ground") fail(what, "the name 'ground' is reserved for the fixed body");
    for (const auto& other : bodies)
      if (other.name == b.name) fail(what, "name used twice");
    require_positive(what, "mass", b.mass);
    require_positive(what, "inertia", b.inertia);
    require_finite(what, "centre of mass", b.com);
    bodies.push_back(Body{b.name, b.mass, b.inertia, b.com, 3 * (static_cast<int>(bodies.size()) - 1)});
  }
  return bodies;
}

// Named points, stored relative to their body's centre of mass.
std::vector<Point> build_points(const std::vector<PointSpec>& specs, const std::vector<Body>& bodies) {
  std::vector<Point> points;
  for (const auto& p : specs) {
    const std::string what = "point '" + p.body + "/" + p.name + "'";
    if (p.name.empty()) fail(what, "empty name");
    const int b = body_of(bodies, what, p.body);
    require_finite(what, "coordinates", p.local);
    const std::string full = p.body + "/" + p.name;
    for (const auto& q : points)
      if (q.name == full) fail(what, "name used twice on this body");
    points.push_back(Point{full, b, p.local - bodies[b].com});
  }
  return points;
}

// Joints, each given its rows of the constraint vector (counted in num_constraints).
std::vector<Joint> build_joints(const std::vector<JointSpec>& specs, const std::vector<Body>& bodies,
                                const std::vector<Point>& points, int& num_constraints) {
  require_unique_names(specs, "joint");
  std::vector<Joint> joints;
  for (const auto& j : specs) {
    const std::string what = "joint '" + j.name + "'";
    Joint r;
    r.name = j.name;
    r.type = j.type;
    point_of(bodies, points, what, j.a, r.body_a, r.a);
    point_of(bodies, points, what, j.b, r.body_b, r.b);
    if (r.body_a == r.body_b) fail(what, "joins body '" + j.a.body + "' to itself");
    require_finite(what, "angle", j.angle);
    require_finite(what, "axis", j.axis);
    if (j.type == JointType::Prismatic || j.type == JointType::PinInSlot) {
      if (!(j.axis.norm() > 1e-12)) fail(what, "axis must be non-zero");
    }
    r.axis = j.axis.norm() > 0 ? Eigen::Vector2d(j.axis.normalized()) : Eigen::Vector2d::UnitX();
    r.angle = j.angle;
    require_bounds(what, j.lower, j.upper);
    if ((std::isfinite(j.lower) || std::isfinite(j.upper)) &&
        (j.type == JointType::Weld))
      fail(what, "a weld has no coordinate to limit");
    r.lower = j.lower;
    r.upper = j.upper;
    require_nonnegative(what, "stop stiffness", j.stop_stiffness);
    require_nonnegative(what, "stop damping", j.stop_damping);
    r.stop_stiffness = j.stop_stiffness;
    r.stop_damping = j.stop_damping;
    switch (j.type) {
      case JointType::Revolute: r.rows = 2; break;
      case JointType::Prismatic: r.rows = 2; break;
      case JointType::PinInSlot: r.rows = 1; break;
      case JointType::Weld: r.rows = 3; break;
    }
    r.first_row = num_constraints;
    num_constraints += r.rows;
    joints.push_back(r);
  }
  return joints;
}

// Every numeric field of a force element finite, also those its type does not read: a NaN
// anywhere in a spec is an error in the spec.
void require_force_fields_finite(const ForceSpec& f, const std::string& what) {
  require_nonnegative(what, "stiffness", f.stiffness);
  require_nonnegative(what, "damping", f.damping);
  require_finite(what, "rest value", f.rest);
  if (std::isnan(f.release_time)) fail(what, "release time must not be NaN");
  const std::string who = f.type == ForceType::Cable ? "cable '" + f.name + "'" : what;
  require_finite(who, "area", f.area);
  require_finite(who, "pressure", f.pressure.value);
  require_finite(who, "pressure start value", f.pressure.start_value);
  require_finite(who, "ramp start time", f.pressure.start_time);
  require_finite(who, "ramp end time", f.pressure.end_time);
  require_finite(who, "tension", f.tension.value);
  require_finite(who, "tension start value", f.tension.start_value);
  require_finite(who, "tension ramp start time", f.tension.start_time);
  require_finite(who, "tension ramp end time", f.tension.end_time);
  require_finite(who, "force", f.force);
  require_finite(who, "torque", f.torque);
  require_finite(who, "target", f.target);
  require_finite(who, "target angle", f.target_angle);
  require_finite(who, "angular stiffness", f.angular_stiffness);
  require_finite(who, "angular damping", f.angular_damping);
  require_finite(what, "drive", f.drive.value);
  require_finite(what, "drive start value", f.drive.start_value);
  require_finite(what, "drive ramp start time", f.drive.start_time);
  require_finite(what, "drive ramp end time", f.drive.end_time);
}

// A joint spring-damper or joint hold acts between its joint's two bodies.
void attach_to_joint(const ForceSpec& f, const std::string& what, const std::vector<Joint>& joints, Force& r) {
  r.joint = joint_of(joints, what, f.joint);
  const Joint& j = joints[r.joint];
  if (j.type == JointType::Weld) fail(what, "joint '" + j.name + "' is a weld and has no coordinate");
  r.body_a = j.body_a;
  r.body_b = j.body_b;
}

// A joint spring's measured characteristic, fitted once here; it replaces stiffness and rest.
void attach_profile(const ForceSpec& f, const std::string& what, Force& r) {
  if (f.profile_coordinate.empty() && f.profile_force.empty()) return;
  if (f.stiffness != 0.0 || f.rest != 0.0)
    fail(what, "a profile replaces stiffness and rest: give one or the other");
  try {
    r.curve = SpringCurve::fit(f.profile_coordinate, f.profile_force);
  } catch (const std::invalid_argument& e) {
    fail(what, std::string("profile: ") + e.what());
  }
}

// A linear spring-damper or point actuator acts between two points of different bodies.
void attach_between_points(const ForceSpec& f, const std::string& what, const std::vector<Body>& bodies,
                           const std::vector<Point>& points, Force& r) {
  point_of(bodies, points, what, f.a, r.body_a, r.a);
  point_of(bodies, points, what, f.b, r.body_b, r.b);
  // Two points of one body keep their distance: the element could only ever push
  // along a fixed length, and along no direction at all if the points coincide.
  if (r.body_a == r.body_b)
    fail(what, "both its points are on body '" + bodies[r.body_a].name + "', so its length never changes");
  if (f.type == ForceType::PointActuator) {
    require_above_zero(what, "area", f.area);
    require_ramp_interval(what, f.pressure);
  } else if (f.type == ForceType::PointForce) {
    require_ramp_interval(what, f.drive);
  } else if (f.rest < 0.0) {
    fail(what, "rest length must be >= 0");
  }
}

// A constant force or a body hold acts at one point, against ground.
void attach_at_point(const ForceSpec& f, const std::string& what, const std::vector<Body>& bodies,
                     const std::vector<Point>& points, Force& r) {
  point_of(bodies, points, what, f.a, r.body_a, r.a);
  r.body_b = 0;
  if (f.type == ForceType::BodyHold) {
    require_at_least_zero(what, "angular stiffness", f.angular_stiffness);
    require_at_least_zero(what, "angular damping", f.angular_damping);
  }
}

// A cable runs along its path points; its tension only pulls.
void attach_cable_path(const ForceSpec& f, const std::vector<Body>& bodies, const std::vector<Point>& points,
                       Force& r) {
  const std::string cable = "cable '" + f.name + "'";
  if (f.path.size() < 2)
    fail(cable, "needs at least 2 path points (got " + std::to_string(f.path.size()) + ")");
  for (size_t k = 0; k < f.path.size(); ++k) {
    int body = 0;
    Eigen::Vector2d local;
    point_of(bodies, points, cable + " path point " + std::to_string(k), f.path[k], body, local);
    r.path_bodies.push_back(body);
    r.path_points.push_back(local);
  }
  // A segment of zero length has no direction: the cable's force there is undefined.
  // Points on one body keep their distance, so check those here; points on different
  // bodies are checked where the kernel evaluates the cable.
  for (size_t k = 0; k + 1 < f.path.size(); ++k)
    if (r.path_bodies[k] == r.path_bodies[k + 1] && (r.path_points[k] - r.path_points[k + 1]).norm() <= kCoincidentDistance)
      fail(cable, "path points " + std::to_string(k) + " ('" + f.path[k].body + "/" + f.path[k].point +
                      "') and " + std::to_string(k + 1) + " ('" + f.path[k + 1].body + "/" +
                      f.path[k + 1].point + "') coincide: the cable direction is undefined there");
  require_ramp_interval(cable, f.tension);
  if (f.tension.value < 0.0 || f.tension.start_value < 0.0) fail(cable, "tension must be >= 0 (a cable only pulls)");
  if (f.damping != 0.0 || f.stiffness != 0.0) fail(cable, "a cable has no stiffness or damping");
  r.body_a = r.path_bodies.front();
  r.body_b = r.path_bodies.back();
}

Force build_force(const ForceSpec& f, const std::vector<Body>& bodies, const std::vector<Point>& points,
                  const std::vector<Joint>& joints) {
  const std::string what = "force element '" + f.name + "'";
  Force r;
  r.name = f.name;
  r.type = f.type;
  r.spec = f;
  require_force_fields_finite(f, what);
  switch (f.type) {
    case ForceType::JointSpringDamper:
      attach_to_joint(f, what, joints, r);
      attach_profile(f, what, r);
      break;
    case ForceType::JointHold:
      attach_to_joint(f, what, joints, r);
      break;
    case ForceType::LinearSpringDamper:
    case ForceType::PointActuator:
    case ForceType::PointForce:
      attach_between_points(f, what, bodies, points, r);
      break;
    case ForceType::JointTorque:
      attach_to_joint(f, what, joints, r);
      if (joints[r.joint].type != JointType::Revolute)
        fail(what, "joint '" + joints[r.joint].name + "' is not revolute: a torque acts on an angle");
      require_ramp_interval(what, f.drive);
      break;
    case ForceType::ConstantForce:
    case ForceType::BodyHold:
      attach_at_point(f, what, bodies, points, r);
      break;
    case ForceType::Load:
      attach_at_point(f, what, bodies, points, r);
      require_finite(what, "load factor", f.load_factor.value);
      require_finite(what, "load factor start value", f.load_factor.start_value);
      require_finite(what, "load factor ramp start time", f.load_factor.start_time);
      require_finite(what, "load factor ramp end time", f.load_factor.end_time);
      require_ramp_interval(what, f.load_factor);
      break;
    case ForceType::ConstantTorque:
      r.body_a = body_of(bodies, what, f.body);
      r.body_b = 0;
      break;
    case ForceType::Cable:
      attach_cable_path(f, bodies, points, r);
      break;
  }
  if (f.type == ForceType::Cable) {
    for (size_t k = 0; k + 1 < r.path_bodies.size(); ++k) r.body_pairs.emplace_back(r.path_bodies[k], r.path_bodies[k + 1]);
  } else {
    r.body_pairs.emplace_back(r.body_a, r.body_b);
  }
  // A load or a body hold on ground would do nothing; a joint hold acts on both of the
  // joint's bodies, one of which may be ground.
  if ((f.type == ForceType::BodyHold || f.type == ForceType::ConstantForce || f.type == ForceType::ConstantTorque ||
       f.type == ForceType::Load) &&
      r.body_a == 0)
    fail(what, "acts on ground");
  return r;
}

std::vector<Force> build_forces(const std::vector<ForceSpec>& specs, const std::vector<Body>& bodies,
                                const std::vector<Point>& points, const std::vector<Joint>& joints) {
  require_unique_names(specs, "force element");
  std::vector<Force> forces;
  for (const auto& f : specs) forces.push_back(build_force(f, bodies, points, joints));
  return forces;
}

// Drives: one more row of Phi each, after the joints' rows; one per joint, on a revolute or
// prismatic joint without a joint hold (the hold would fight the prescribed motion).
std::vector<Drive> build_drives(const std::vector<DriveSpec>& specs, const std::vector<Joint>& joints,
                                const std::vector<Force>& forces, int& num_constraints) {
  require_unique_names(specs, "drive");
  std::vector<Drive> drives;
  std::set<int> driven;
  for (const DriveSpec& d : specs) {
    const std::string what = "drive '" + d.name + "'";
    Drive r;
    r.name = d.name;
    r.joint = joint_of(joints, what, d.joint);
    const Joint& j = joints[r.joint];
    if (j.type != JointType::Revolute && j.type != JointType::Prismatic)
      fail(what, "joint '" + j.name + "' is neither revolute nor prismatic");
    if (!driven.insert(r.joint).second) fail(what, "joint '" + j.name + "' is driven twice");
    for (const Force& f : forces)
      if (f.type == ForceType::JointHold && f.joint == r.joint)
        fail(what, "joint '" + j.name + "' is also held by joint hold '" + f.name + "'");
    require_finite(what, "position", d.position.value);
    require_finite(what, "position start value", d.position.start_value);
    require_finite(what, "ramp start time", d.position.start_time);
    require_finite(what, "ramp end time", d.position.end_time);
    require_ramp_interval(what, d.position);
    r.position = d.position;
    r.row = num_constraints++;
    drives.push_back(r);
  }
  return drives;
}

// A polygon's vertices: >= 3, finite, and every corner a strict left turn (convex and
// counter-clockwise; a straight corner is refused too), the first offending one named.
void require_convex_polygon(const std::string& what, const std::vector<Eigen::Vector2d>& v) {
  const int m = static_cast<int>(v.size());
  if (m < 3) fail(what, "a polygon needs at least 3 vertices (got " + std::to_string(m) + ")");
  for (int i = 0; i < m; ++i) require_finite(what, "vertex " + std::to_string(i), v[i]);
  double perimeter = 0.0;
  for (int i = 0; i < m; ++i) perimeter += (v[(i + 1) % m] - v[i]).norm();
  double turned = 0.0;
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector2d a = v[i] - v[(i + m - 1) % m], b = v[(i + 1) % m] - v[i];
    const double turn = a.x() * b.y() - a.y() * b.x();
    if (!(turn > 1e-12 * perimeter * perimeter))
      fail(what, "vertex " + std::to_string(i) + " is not a left turn: the vertices must form a convex polygon, "
                 "counter-clockwise");
    turned += std::atan2(turn, a.dot(b));
  }
  // Left turns only but wound more than once round (a star): not simple.
  if (turned > 2.0 * 3.14159265358979323846 + 1e-9) fail(what, "vertex 0: the vertices wind round more than once (not a convex polygon)");
}

// Shapes, stored relative to their body's centre of mass.
std::vector<Shape> build_shapes(const std::vector<ShapeSpec>& specs, const std::vector<Body>& bodies) {
  require_unique_names(specs, "shape");
  std::vector<Shape> shapes;
  for (const auto& s : specs) {
    const std::string what = "shape '" + s.name + "'";
    Shape r;
    r.name = s.name;
    r.type = s.type;
    r.body = body_of(bodies, what, s.body);
    require_finite(what, "point a", s.a);
    require_finite(what, "point b", s.b);
    const Eigen::Vector2d com = bodies[r.body].com;
    r.a = s.a - com;
    r.b = s.b - com;
    r.radius = s.radius;
    require_finite(what, "radius", s.radius);
    if (s.type == ShapeType::Circle) require_above_zero(what, "radius", s.radius);
    r.semi_axes = s.semi_axes;
    r.angle = s.angle;
    if (s.type == ShapeType::Ellipse) {
      require_finite(what, "semi-axes", s.semi_axes);
      require_finite(what, "angle", s.angle);
      require_above_zero(what, "semi-axis a", s.semi_axes.x());
      require_above_zero(what, "semi-axis b", s.semi_axes.y());
    }
    if (s.type == ShapeType::Segment && !((s.b - s.a).norm() > 1e-12)) fail(what, "segment has zero length");
    if (s.type == ShapeType::Polygon) {
      require_convex_polygon(what, s.vertices);
      require_nonnegative(what, "corner radius", s.corner_radius);
      for (const Eigen::Vector2d& v : s.vertices) r.vertices.push_back(v - com);
      r.corner_radius = s.corner_radius;
      // its centre, where a circle's would be (the tunnelling check's crossing test): the vertices' mean
      r.a = Eigen::Vector2d::Zero();
      for (const Eigen::Vector2d& v : r.vertices) r.a += v / static_cast<double>(r.vertices.size());
    }
    shapes.push_back(r);
  }
  return shapes;
}

void require_contact_law(const ContactSpec& c, const std::string& what) {
  require_positive(what, "contact stiffness", c.law.stiffness);
  require_positive(what, "contact exponent", c.law.exponent);
  require_finite(what, "restitution", c.law.restitution);
  require_nonnegative(what, "onset velocity floor", c.law.onset_velocity_floor);
  if (c.law.type != ContactLawType::Hertz) {
    if (!(c.law.restitution > 0.0 && c.law.restitution <= 1.0))
      fail(what, "restitution must lie in (0, 1] (got " + std::to_string(c.law.restitution) + ")");
    if (!(c.law.onset_velocity_floor > 0.0)) fail(what, "onset velocity floor must be > 0 for a dissipative law");
  }
  require_nonnegative(what, "friction coefficient", c.friction.coefficient);
  require_finite(what, "friction transition velocity", c.friction.transition_velocity);
  if (c.friction.coefficient > 0.0) require_above_zero(what, "friction transition velocity", c.friction.transition_velocity);
}

// Contact pairs: a convex shape (circle or ellipse) of one body against a segment or a pad
// (a circle) of another, each pair once.
std::vector<ContactPair> build_contacts(const std::vector<ContactSpec>& specs, const std::vector<Body>& bodies,
                                        const std::vector<Shape>& shapes) {
  require_unique_names(specs, "contact pair");
  std::vector<ContactPair> contacts;
  for (const auto& c : specs) {
    const std::string what = "contact pair '" + c.name + "'";
    ContactPair r;
    r.name = c.name;
    r.circle = shape_of(shapes, what, c.circle);
    r.segment = shape_of(shapes, what, c.segment);
    if (shapes[r.circle].type == ShapeType::Segment)
      fail(what, "shape '" + c.circle + "' is a segment, not a circle, an ellipse or a polygon");
    if (shapes[r.segment].type == ShapeType::Ellipse || shapes[r.segment].type == ShapeType::Polygon)
      fail(what, "shape '" + c.segment + "' is " +
                     (shapes[r.segment].type == ShapeType::Ellipse ? "an ellipse" : "a polygon") +
                     ", not a segment or a circle (a pad)");
    r.body_circle = shapes[r.circle].body;
    r.body_segment = shapes[r.segment].body;
    if (r.body_circle == r.body_segment)
      fail(what, "both shapes are on body '" + bodies[r.body_circle].name + "'");
    // A second law on the same pair would count the same touch twice (F_hold doubled).
    for (const ContactPair& other : contacts)
      if (other.circle == r.circle && other.segment == r.segment)
        fail(what, "circle '" + c.circle + "' and segment '" + c.segment + "' are already paired by contact pair '" +
                       other.name + "'");
    require_contact_law(c, what);
    r.law = c.law;
    r.friction = c.friction;
    contacts.push_back(r);
  }
  return contacts;
}

// Inequalities: joint limits first, then the named ones.
std::vector<Inequality> build_inequalities(const std::vector<InequalitySpec>& specs, const std::vector<Joint>& joints,
                                           const std::vector<ContactPair>& contacts, const std::vector<Body>& bodies,
                                           const std::vector<Point>& points) {
  std::vector<Inequality> inequalities;
  for (int j = 0; j < static_cast<int>(joints.size()); ++j) {
    const Joint& jt = joints[j];
    if (!std::isfinite(jt.lower) && !std::isfinite(jt.upper)) continue;
    Inequality r;
    r.name = jt.name + ".limits";
    r.type = InequalityType::PointLineDistance;  // unused: joint != -1 marks a joint limit
    r.joint = j;
    r.body[0] = jt.body_a;
    r.body[1] = jt.body_b;
    r.lower = jt.lower;
    r.upper = jt.upper;
    inequalities.push_back(r);
  }
  require_unique_names(specs, "inequality");
  for (const auto& in : specs) {
    const std::string what = "inequality '" + in.name + "'";
    Inequality r;
    r.name = in.name;
    r.type = in.type;
    require_bounds(what, in.lower, in.upper);
    r.lower = in.lower;
    r.upper = in.upper;
    if (in.type == InequalityType::ContactGap) {
      r.contact = -1;
      for (int i = 0; i < static_cast<int>(contacts.size()); ++i)
        if (contacts[i].name == in.contact) r.contact = i;
      if (r.contact < 0) fail(what, "unknown contact pair '" + in.contact + "'");
      r.body[0] = contacts[r.contact].body_circle;
      r.body[1] = contacts[r.contact].body_segment;
    } else {
      point_of(bodies, points, what, in.p1, r.body[0], r.p[0]);
      point_of(bodies, points, what, in.p2, r.body[1], r.p[1]);
      point_of(bodies, points, what, in.p3, r.body[2], r.p[2]);
    }
    inequalities.push_back(r);
  }
  return inequalities;
}

}  // namespace

double TimeProfile::at(double t) const {
  if (kind == Kind::Constant || !(t < end_time)) return value;
  if (t <= start_time) return start_value;
  const double s = (t - start_time) / (end_time - start_time);
  const double shape = kind == Kind::Linear ? s : s * s * (3.0 - 2.0 * s);  // C1 smoothstep
  return start_value + (value - start_value) * shape;
}

double TimeProfile::rate(double t) const {
  if (kind == Kind::Constant || !(t < end_time) || t < start_time) return 0.0;
  const double span = end_time - start_time;
  const double s = (t - start_time) / span;
  const double shape = kind == Kind::Linear ? 1.0 : 6.0 * s * (1.0 - s);
  return (value - start_value) * shape / span;
}

double TimeProfile::acceleration(double t) const {
  if (kind != Kind::SmoothRamp || !(t < end_time) || t < start_time) return 0.0;
  const double span = end_time - start_time;
  const double s = (t - start_time) / span;
  return (value - start_value) * (6.0 - 12.0 * s) / (span * span);
}

double ContactLaw::hysteresis_factor() const {
  const double c = restitution;
  switch (type) {
    case ContactLawType::Hertz: return 0.0;
    case ContactLawType::HuntCrossley: return 1.5 * (1.0 - c);
    case ContactLawType::LankaraniNikravesh: return 0.75 * (1.0 - c * c);
    case ContactLawType::Flores: return 8.0 * (1.0 - c) / (5.0 * c);
    case ContactLawType::Gonthier: return (1.0 - c * c) / c;
    case ContactLawType::ZhiyingQishao: return 0.75 * (1.0 - c * c) * std::exp(2.0 * (1.0 - c));
  }
  return 0.0;
}

int Model::body_index(const std::string& name) const {
  for (int i = 0; i < num_bodies(); ++i)
    if (bodies_[i].name == name) return i;
  throw ModelError("unknown body '" + name + "'");
}
int Model::point_index(const std::string& body, const std::string& point) const {
  const std::string full = body + "/" + point;
  for (int i = 0; i < static_cast<int>(points_.size()); ++i)
    if (points_[i].name == full) return i;
  throw ModelError("unknown point '" + point + "' on body '" + body + "'");
}
template <class T>
static int find_named(const std::vector<T>& items, const std::string& name, const char* kind) {
  for (int i = 0; i < static_cast<int>(items.size()); ++i)
    if (items[i].name == name) return i;
  throw ModelError(std::string("unknown ") + kind + " '" + name + "'");
}
int Model::joint_index(const std::string& name) const { return find_named(joints_, name, "joint"); }
int Model::force_index(const std::string& name) const { return find_named(forces_, name, "force element"); }
int Model::shape_index(const std::string& name) const { return find_named(shapes_, name, "shape"); }
int Model::contact_index(const std::string& name) const { return find_named(contacts_, name, "contact pair"); }
int Model::drive_index(const std::string& name) const { return find_named(drives_, name, "drive"); }

std::vector<double> Model::switching_times() const {
  std::vector<double> times;
  for (const auto& f : forces_)
    if ((f.type == ForceType::BodyHold || f.type == ForceType::JointHold) && std::isfinite(f.spec.release_time))
      times.push_back(f.spec.release_time);
  for (const auto& d : drives_)
    if (d.position.kind != TimeProfile::Kind::Constant) {
      times.push_back(d.position.start_time);
      times.push_back(d.position.end_time);
    }
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  return times;
}

Model::Model(ModelSpec spec) : spec_(std::move(spec)) {
  require_finite("the model", "gravity", spec_.gravity);
  bodies_ = build_bodies(spec_.bodies);
  points_ = build_points(spec_.points, bodies_);
  joints_ = build_joints(spec_.joints, bodies_, points_, num_constraints_);
  forces_ = build_forces(spec_.forces, bodies_, points_, joints_);
  drives_ = build_drives(spec_.drives, joints_, forces_, num_constraints_);
  shapes_ = build_shapes(spec_.shapes, bodies_);
  contacts_ = build_contacts(spec_.contacts, bodies_, shapes_);
  inequalities_ = build_inequalities(spec_.inequalities, joints_, contacts_, bodies_, points_);
  grasp_indices_ = resolve_grasp_rule(*this);
}

}  // namespace orthograsp
