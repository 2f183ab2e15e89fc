// Building and inspecting models from Python: ModelSpec (editable) and Model (frozen).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>

#include "argument_checks.hpp"
#include "bindings.hpp"
#include "orthograsp/model.hpp"

namespace py = pybind11;
using namespace orthograsp;

namespace orthograsp_bindings {

PointRef parse_point(const std::string& ref) {
  const auto slash = ref.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == ref.size() || ref.find('/', slash + 1) != std::string::npos)
    throw ModelError("point reference '" + ref + "' must be 'body/point'");
  return PointRef{ref.substr(0, slash), ref.substr(slash + 1)};
}

namespace {

Eigen::Vector2d vec2(const std::vector<double>& v, const std::string& what) {
  if (v.size() != 2) throw ModelError(what + ": expected 2 numbers, got " + std::to_string(v.size()));
  return {v[0], v[1]};
}

ContactLawType parse_law(const std::string& name) {
  if (name == "hertz") return ContactLawType::Hertz;
  if (name == "hunt_crossley") return ContactLawType::HuntCrossley;
  if (name == "lankarani_nikravesh") return ContactLawType::LankaraniNikravesh;
  if (name == "flores") return ContactLawType::Flores;
  if (name == "gonthier") return ContactLawType::Gonthier;
  if (name == "zhiying_qishao") return ContactLawType::ZhiyingQishao;
  throw ModelError("unknown contact law '" + name +
                   "' (hertz, hunt_crossley, lankarani_nikravesh, flores, gonthier, zhiying_qishao)");
}

const char* law_name(ContactLawType t) {
  switch (t) {
    case ContactLawType::Hertz: return "hertz";
    case ContactLawType::HuntCrossley: return "hunt_crossley";
    case ContactLawType::LankaraniNikravesh: return "lankarani_nikravesh";
    case ContactLawType::Flores: return "flores";
    case ContactLawType::Gonthier: return "gonthier";
    case ContactLawType::ZhiyingQishao: return "zhiying_qishao";
  }
  return "?";
}

template <class T>
std::vector<std::string> names_of(const std::vector<T>& items) {
  std::vector<std::string> r;
  for (const auto& item : items) r.push_back(item.name);
  return r;
}

const char* joint_type_name(JointType t) {
  switch (t) {
    case JointType::Revolute: return "revolute";
    case JointType::Prismatic: return "prismatic";
    case JointType::PinInSlot: return "pin_in_slot";
    case JointType::Weld: return "weld";
  }
  return "?";
}

const char* force_type_name(ForceType t) {
  switch (t) {
    case ForceType::JointSpringDamper: return "joint_spring_damper";
    case ForceType::LinearSpringDamper: return "linear_spring_damper";
    case ForceType::PointActuator: return "point_actuator";
    case ForceType::ConstantForce: return "constant_force";
    case ForceType::ConstantTorque: return "constant_torque";
    case ForceType::BodyHold: return "body_hold";
    case ForceType::JointHold: return "joint_hold";
    case ForceType::Cable: return "cable";
    case ForceType::Load: return "load";
    case ForceType::PointForce: return "point_force";
    case ForceType::JointTorque: return "joint_torque";
  }
  return "?";
}

// `quantity` names the profile in errors ("pressure", "tension").
TimeProfile make_profile(const std::string& quantity, const std::string& profile, double value, double start_value,
                         double start_time, double end_time) {
  TimeProfile p;
  if (profile == "constant") p.kind = TimeProfile::Kind::Constant;
  else if (profile == "linear") p.kind = TimeProfile::Kind::Linear;
  else if (profile == "smooth") p.kind = TimeProfile::Kind::SmoothRamp;
  else throw ModelError("unknown " + quantity + " profile '" + profile + "' (constant, linear, smooth)");
  p.value = value;
  p.start_value = start_value;
  p.start_time = start_time;
  p.end_time = end_time;
  return p;
}

JointSpec make_joint(const std::string& name, JointType type, const std::string& a, const std::string& b,
                     const std::vector<double>& axis, double angle, double lower, double upper, double stop_stiffness,
                     double stop_damping) {
  JointSpec j;
  j.name = name;
  j.type = type;
  j.a = parse_point(a);
  j.b = parse_point(b);
  j.axis = vec2(axis, "joint '" + name + "' axis");
  j.angle = angle;
  j.lower = lower;
  j.upper = upper;
  j.stop_stiffness = stop_stiffness;
  j.stop_damping = stop_damping;
  return j;
}

}  // namespace

void bind_model(py::module_& m) {
  CheckedScope(py::class_<ModelSpec>(m, "ModelSpec",
                        "Editable description of a planar multibody model (SI units). Freeze it with Model(spec)."))
      .def_init([](const std::string& name) {
             ModelSpec s;
             s.name = name;
             return s;
           },
           py::arg("name") = "model")
      .def_field("ModelSpec", "name", &ModelSpec::name)
      .def(
          "add_body",
          [](ModelSpec& s, const std::string& name, double mass, double inertia, const std::vector<double>& com) {
            s.bodies.push_back(BodySpec{name, mass, inertia, vec2(com, "body '" + name + "' com")});
          },
          py::arg("name"), py::arg("mass"), py::arg("inertia"), py::arg("com") = std::vector<double>{0.0, 0.0},
          "A rigid body: mass (kg), inertia about its centre of mass (kg m^2), centre of mass in its frame (m).")
      .def(
          "add_point",
          [](ModelSpec& s, const std::string& body, const std::string& name, const std::vector<double>& xy) {
            s.points.push_back(PointSpec{body, name, vec2(xy, "point '" + body + "/" + name + "'")});
          },
          py::arg("body"), py::arg("name"), py::arg("local"), "A body-fixed point (m, in the body's frame).")
      .def(
          "add_revolute",
          [](ModelSpec& s, const std::string& name, const std::string& a, const std::string& b, double lower,
             double upper, double ks, double cs) {
            s.joints.push_back(make_joint(name, JointType::Revolute, a, b, {1, 0}, 0, lower, upper, ks, cs));
          },
          py::arg("name"), py::arg("a"), py::arg("b"), py::arg("lower") = -kInf, py::arg("upper") = kInf,
          py::arg("stop_stiffness") = 0.0, py::arg("stop_damping") = 0.0,
          "Revolute joint: point a ('body/point') coincides with point b. Coordinate phi_B - phi_A (rad).")
      .def(
          "add_prismatic",
          [](ModelSpec& s, const std::string& name, const std::string& a, const std::string& b,
             const std::vector<double>& axis, double angle, double lower, double upper, double ks, double cs) {
            s.joints.push_back(make_joint(name, JointType::Prismatic, a, b, axis, angle, lower, upper, ks, cs));
          },
          py::arg("name"), py::arg("a"), py::arg("b"), py::arg("axis") = std::vector<double>{1.0, 0.0},
          py::arg("angle") = 0.0, py::arg("lower") = -kInf, py::arg("upper") = kInf, py::arg("stop_stiffness") = 0.0,
          py::arg("stop_damping") = 0.0,
          "Prismatic joint: b slides on the line through a along axis (A's frame), relative angle fixed. "
          "Coordinate: (b - a) . axis (m).")
      .def(
          "add_pin_in_slot",
          [](ModelSpec& s, const std::string& name, const std::string& a, const std::string& b,
             const std::vector<double>& axis, double lower, double upper) {
            s.joints.push_back(make_joint(name, JointType::PinInSlot, a, b, axis, 0, lower, upper, 0, 0));
          },
          py::arg("name"), py::arg("a"), py::arg("b"), py::arg("axis") = std::vector<double>{1.0, 0.0},
          py::arg("lower") = -kInf, py::arg("upper") = kInf, "Point b slides on the line through a along axis.")
      .def(
          "add_weld",
          [](ModelSpec& s, const std::string& name, const std::string& a, const std::string& b, double angle) {
            s.joints.push_back(make_joint(name, JointType::Weld, a, b, {1, 0}, angle, -kInf, kInf, 0, 0));
          },
          py::arg("name"), py::arg("a"), py::arg("b"), py::arg("angle") = 0.0)
      .def(
          "add_joint_spring",
          [](ModelSpec& s, const std::string& name, const std::string& joint, double k, double rest, double c) {
            ForceSpec f;
            f.name = name;
            f.type = ForceType::JointSpringDamper;
            f.joint = joint;
            f.stiffness = k;
            f.rest = rest;
            f.damping = c;
            s.forces.push_back(f);
          },
          py::arg("name"), py::arg("joint"), py::arg("stiffness"), py::arg("rest") = 0.0, py::arg("damping") = 0.0,
          "Spring-damper on a joint coordinate: torsional on a revolute (N m/rad), linear on a prismatic (N/m).")
      .def(
          "add_profile_spring",
          [](ModelSpec& s, const std::string& name, const std::string& joint, const std::vector<double>& coordinate,
             const std::vector<double>& force, double c) {
            ForceSpec f;
            f.name = name;
            f.type = ForceType::JointSpringDamper;
            f.joint = joint;
            f.profile_coordinate = coordinate;
            f.profile_force = force;
            f.damping = c;
            s.forces.push_back(f);
          },
          py::arg("name"), py::arg("joint"), py::arg("coordinate"), py::arg("force"), py::arg("damping") = 0.0,
          "Spring-damper on a joint coordinate with a measured characteristic: the resisting force (N m or N) "
          "at the coordinates (rad or m, increasing), interpolated by PCHIP (SpringCurve).")
      .def(
          "add_linear_spring",
          [](ModelSpec& s, const std::string& name, const std::string& a, const std::string& b, double k, double rest,
             double c) {
            ForceSpec f;
            f.name = name;
            f.type = ForceType::LinearSpringDamper;
            f.a = parse_point(a);
            f.b = parse_point(b);
            f.stiffness = k;
            f.rest = rest;
            f.damping = c;
            s.forces.push_back(f);
          },
          py::arg("name"), py::arg("a"), py::arg("b"), py::arg("stiffness"), py::arg("rest") = 0.0,
          py::arg("damping") = 0.0)
      .def(
          "add_actuator",
          [](ModelSpec& s, const std::string& name, const std::string& a, const std::string& b, double area,
             double pressure, const std::string& profile, double start_value, double start_time, double end_time) {
            ForceSpec f;
            f.name = name;
            f.type = ForceType::PointActuator;
            f.a = parse_point(a);
            f.b = parse_point(b);
            f.area = area;
            f.pressure = make_profile("pressure", profile, pressure, start_value, start_time, end_time);
            s.forces.push_back(f);
          },
          py::arg("name"), py::arg("a"), py::arg("b"), py::arg("area"), py::arg("pressure"),
          py::arg("profile") = "constant", py::arg("start_value") = 0.0, py::arg("start_time") = 0.0,
          py::arg("end_time") = 0.0,
          "Pressure (Pa) x area (m^2) pushing a and b apart; profile constant, linear or smooth (C1) ramp "
          "from start_value at start_time to pressure at end_time.")
      .def(
          "add_point_force",
          [](ModelSpec& s, const std::string& name, const std::string& a, const std::string& b, double force,
             const std::string& profile, double start_value, double start_time, double end_time) {
            ForceSpec f;
            f.name = name;
            f.type = ForceType::PointForce;
            f.a = parse_point(a);
            f.b = parse_point(b);
            f.drive = make_profile("force", profile, force, start_value, start_time, end_time);
            s.forces.push_back(f);
          },
          py::arg("name"), py::arg("a"), py::arg("b"), py::arg("force"), py::arg("profile") = "constant",
          py::arg("start_value") = 0.0, py::arg("start_time") = 0.0, py::arg("end_time") = 0.0,
          "A force (N) pushing a and b apart (negative: pulling): V = -F(t) |b - a|. Profile as add_actuator's.")
      .def(
          "add_joint_torque",
          [](ModelSpec& s, const std::string& name, const std::string& joint, double torque,
             const std::string& profile, double start_value, double start_time, double end_time) {
            ForceSpec f;
            f.name = name;
            f.type = ForceType::JointTorque;
            f.joint = joint;
            f.drive = make_profile("torque", profile, torque, start_value, start_time, end_time);
            s.forces.push_back(f);
          },
          py::arg("name"), py::arg("joint"), py::arg("torque"), py::arg("profile") = "constant",
          py::arg("start_value") = 0.0, py::arg("start_time") = 0.0, py::arg("end_time") = 0.0,
          "A torque (N m) on a revolute joint's kernel coordinate, equal and opposite on its two bodies: "
          "V = -T(t) q_joint. Profile as add_actuator's.")
      .def(
          "add_drive",
          [](ModelSpec& s, const std::string& name, const std::string& joint, double position,
             const std::string& profile, double start_value, double start_time, double end_time) {
            DriveSpec d;
            d.name = name;
            d.joint = joint;
            d.position = make_profile("position", profile, position, start_value, start_time, end_time);
            s.drives.push_back(d);
          },
          py::arg("name"), py::arg("joint"), py::arg("position"), py::arg("profile") = "constant",
          py::arg("start_value") = 0.0, py::arg("start_time") = 0.0, py::arg("end_time") = 0.0,
          "A prescribed joint coordinate (rad or m, the kernel's): the constraint q_joint = position(t), one "
          "more row of Phi after the joints'. Profile as add_actuator's; the static model holds the final value.")
      .def(
          "add_cable",
          [](ModelSpec& s, const std::string& name, const std::vector<std::string>& path, double tension,
             const std::string& profile, double start_value, double start_time, double end_time) {
            ForceSpec f;
            f.name = name;
            f.type = ForceType::Cable;
            for (const auto& ref : path) f.path.push_back(parse_point(ref));
            f.tension = make_profile("tension", profile, tension, start_value, start_time, end_time);
            s.forces.push_back(f);
          },
          py::arg("name"), py::arg("path"), py::arg("tension"), py::arg("profile") = "constant",
          py::arg("start_value") = 0.0, py::arg("start_time") = 0.0, py::arg("end_time") = 0.0,
          "Cable pulled with tension (N) along the polyline of points path = ['body/point', ...] (>= 2): "
          "V = T(t) L(q). Profile as add_actuator's.")
      .def(
          "add_constant_force",
          [](ModelSpec& s, const std::string& name, const std::string& point, const std::vector<double>& force) {
            ForceSpec f;
            f.name = name;
            f.type = ForceType::ConstantForce;
            f.a = parse_point(point);
            f.force = vec2(force, "force '" + name + "'");
            s.forces.push_back(f);
          },
          py::arg("name"), py::arg("point"), py::arg("force"))
      .def(
          "add_load",
          [](ModelSpec& s, const std::string& name, const std::string& point, const std::vector<double>& force,
             double moment, const std::string& axes, const std::string& profile, double factor, double start_factor,
             double start_time, double end_time) {
            ForceSpec f;
            f.name = name;
            f.type = ForceType::Load;
            f.a = parse_point(point);
            f.force = vec2(force, "load '" + name + "' force");
            f.torque = moment;
            if (axes == "world") f.load_axes = LoadAxes::World;
            else if (axes == "body") f.load_axes = LoadAxes::Body;
            else throw ModelError("load '" + name + "': unknown axes '" + axes + "' (world, body)");
            f.load_factor = make_profile("load factor", profile, factor, start_factor, start_time, end_time);
            s.forces.push_back(f);
          },
          py::arg("name"), py::arg("point"), py::arg("force"), py::arg("moment") = 0.0, py::arg("axes") = "world",
          py::arg("profile") = "constant", py::arg("factor") = 1.0, py::arg("start_factor") = 0.0,
          py::arg("start_time") = 0.0, py::arg("end_time") = 0.0,
          "An external load: force (N, in world or body axes) at point and moment (N m) on its body, both "
          "scaled by a factor profile (constant 1 by default; else as add_actuator's). World axes: conservative "
          "(V = -F.x - M phi); body axes: a follower force, dynamic model only.")
      .def(
          "set_gravity",
          [](ModelSpec& s, const std::vector<double>& g) { s.gravity = vec2(g, "gravity"); }, py::arg("vector"),
          "Gravity (m/s^2, world axes): every body's weight m g at its centre of mass.")
      .def(
          "add_constant_torque",
          [](ModelSpec& s, const std::string& name, const std::string& body, double torque) {
            ForceSpec f;
            f.name = name;
            f.type = ForceType::ConstantTorque;
            f.body = body;
            f.torque = torque;
            s.forces.push_back(f);
          },
          py::arg("name"), py::arg("body"), py::arg("torque"))
      .def(
          "add_body_hold",
          [](ModelSpec& s, const std::string& name, const std::string& point, const std::vector<double>& target,
             double target_angle, double k, double c, double kr, double cr, double release) {
            ForceSpec f;
            f.name = name;
            f.type = ForceType::BodyHold;
            f.a = parse_point(point);
            f.target = vec2(target, "hold '" + name + "' target");
            f.target_angle = target_angle;
            f.stiffness = k;
            f.damping = c;
            f.angular_stiffness = kr;
            f.angular_damping = cr;
            f.release_time = release;
            s.forces.push_back(f);
          },
          py::arg("name"), py::arg("point"), py::arg("target"), py::arg("target_angle"), py::arg("stiffness"),
          py::arg("damping"), py::arg("angular_stiffness"), py::arg("angular_damping"), py::arg("release_time"),
          "A stiff fixture holding a body point at target and the body at target_angle for t < release_time.")
      .def(
          "add_joint_hold",
          [](ModelSpec& s, const std::string& name, const std::string& joint, double target, double k, double c,
             double release) {
            ForceSpec f;
            f.name = name;
            f.type = ForceType::JointHold;
            f.joint = joint;
            f.rest = target;
            f.stiffness = k;
            f.damping = c;
            f.release_time = release;
            s.forces.push_back(f);
          },
          py::arg("name"), py::arg("joint"), py::arg("target"), py::arg("stiffness"), py::arg("damping"),
          py::arg("release_time"))
      .def(
          "add_circle",
          [](ModelSpec& s, const std::string& name, const std::string& body, const std::vector<double>& centre,
             double radius) {
            ShapeSpec sh;
            sh.name = name;
            sh.body = body;
            sh.type = ShapeType::Circle;
            sh.a = vec2(centre, "circle '" + name + "'");
            sh.radius = radius;
            s.shapes.push_back(sh);
          },
          py::arg("name"), py::arg("body"), py::arg("centre"), py::arg("radius"))
      .def(
          "add_ellipse",
          [](ModelSpec& s, const std::string& name, const std::string& body, const std::vector<double>& centre,
             const std::vector<double>& semi_axes, double angle) {
            ShapeSpec sh;
            sh.name = name;
            sh.body = body;
            sh.type = ShapeType::Ellipse;
            sh.a = vec2(centre, "ellipse '" + name + "'");
            sh.semi_axes = vec2(semi_axes, "ellipse '" + name + "' semi-axes");
            sh.angle = angle;
            s.shapes.push_back(sh);
          },
          py::arg("name"), py::arg("body"), py::arg("centre"), py::arg("semi_axes"), py::arg("angle") = 0.0,
          "An ellipse: centre (m), semi-axes (a, b) (m), angle of its a axis in the body frame (rad).")
      .def(
          "add_polygon",
          [](ModelSpec& s, const std::string& name, const std::string& body,
             const Eigen::MatrixXd& vertices, double corner_radius) {
            if (vertices.cols() != 2 && vertices.size() != 0)
              throw py::value_error("polygon '" + name + "': vertices must be rows [x, y] (got " +
                                    std::to_string(vertices.cols()) + " columns)");
            ShapeSpec sh;
            sh.name = name;
            sh.body = body;
            sh.type = ShapeType::Polygon;
            for (Eigen::Index i = 0; i < vertices.rows(); ++i) sh.vertices.emplace_back(vertices(i, 0), vertices(i, 1));
            sh.corner_radius = corner_radius;
            s.shapes.push_back(sh);
          },
          py::arg("name"), py::arg("body"), py::arg("vertices"), py::arg("corner_radius") = 0.0,
          "A rounded convex polygon: vertices (m, counter-clockwise) grown by a disc of corner_radius (m).")
      .def(
          "add_segment",
          [](ModelSpec& s, const std::string& name, const std::string& body, const std::vector<double>& a,
             const std::vector<double>& b) {
            ShapeSpec sh;
            sh.name = name;
            sh.body = body;
            sh.type = ShapeType::Segment;
            sh.a = vec2(a, "segment '" + name + "' end a");
            sh.b = vec2(b, "segment '" + name + "' end b");
            s.shapes.push_back(sh);
          },
          py::arg("name"), py::arg("body"), py::arg("a"), py::arg("b"))
      .def(
          "add_contact",
          [](ModelSpec& s, const std::string& name, const std::string& circle, const std::string& segment,
             const std::string& law, double K, double n, double cr, double floor, double mu, double vt) {
            ContactSpec c;
            c.name = name;
            c.circle = circle;
            c.segment = segment;
            c.law.type = parse_law(law);
            c.law.stiffness = K;
            c.law.exponent = n;
            c.law.restitution = cr;
            c.law.onset_velocity_floor = floor;
            c.friction.coefficient = mu;
            c.friction.transition_velocity = vt;
            s.contacts.push_back(c);
          },
          py::arg("name"), py::arg("circle"), py::arg("segment"), py::arg("law") = "hertz",
          py::arg("stiffness") = 1e5, py::arg("exponent") = 1.5, py::arg("restitution") = 1.0,
          py::arg("onset_velocity_floor") = 0.01, py::arg("friction") = 0.0, py::arg("transition_velocity") = 0.01,
          "Compliant contact of a convex shape (`circle`: a circle or an ellipse) against a segment or a pad "
          "(`segment`: a segment or a circle on another body): F_N = K delta^n (1 + chi delta_dot / v_onset).")
      .def(
          "add_point_line_distance",
          [](ModelSpec& s, const std::string& name, const std::string& p1, const std::string& p2,
             const std::string& p3, double lower, double upper) {
            InequalitySpec in;
            in.name = name;
            in.type = InequalityType::PointLineDistance;
            in.p1 = parse_point(p1);
            in.p2 = parse_point(p2);
            in.p3 = parse_point(p3);
            in.lower = lower;
            in.upper = upper;
            s.inequalities.push_back(in);
          },
          py::arg("name"), py::arg("p1"), py::arg("p2"), py::arg("p3"), py::arg("lower") = -kInf,
          py::arg("upper") = kInf, "Static inequality: signed distance of p3 left of the line p1 -> p2 (m).")
      .def(
          "add_turn_sine",
          [](ModelSpec& s, const std::string& name, const std::string& p1, const std::string& p2,
             const std::string& p3, double lower, double upper) {
            InequalitySpec in;
            in.name = name;
            in.type = InequalityType::TurnSine;
            in.p1 = parse_point(p1);
            in.p2 = parse_point(p2);
            in.p3 = parse_point(p3);
            in.lower = lower;
            in.upper = upper;
            s.inequalities.push_back(in);
          },
          py::arg("name"), py::arg("p1"), py::arg("p2"), py::arg("p3"), py::arg("lower") = -kInf,
          py::arg("upper") = kInf, "Static inequality: sine of the turn p1 -> p2 -> p3 (branch keeping).")
      .def(
          "add_contact_gap",
          [](ModelSpec& s, const std::string& name, const std::string& contact, double lower, double upper) {
            InequalitySpec in;
            in.name = name;
            in.type = InequalityType::ContactGap;
            in.contact = contact;
            in.lower = lower;
            in.upper = upper;
            s.inequalities.push_back(in);
          },
          py::arg("name"), py::arg("contact"), py::arg("lower") = 0.0, py::arg("upper") = kInf,
          "Static inequality on a contact pair's gap (non-penetration when lower = 0).")
      .def("__repr__", [](const ModelSpec& s) {
        return "<ModelSpec '" + s.name + "': " + std::to_string(s.bodies.size()) + " bodies, " +
               std::to_string(s.joints.size()) + " joints, " + std::to_string(s.forces.size()) + " forces, " +
               std::to_string(s.contacts.size()) + " contacts>";
      });

  CheckedScope(py::class_<Model>(m, "Model", "A validated, immutable model. Build it from a ModelSpec."))
      .def_init([](const ModelSpec& spec) { return Model(spec); }, py::arg("spec"))
      .def_property_readonly("name", &Model::name)
      .def_property_readonly(
          "spec", [](const Model& md) { return ModelSpec(md.spec()); },
          "A copy of the editable description (editing it leaves the frozen model as it is).")
      .def_property_readonly("num_bodies", &Model::num_bodies, "Including ground.")
      .def_property_readonly("num_coordinates", &Model::num_coordinates)
      .def_property_readonly("num_constraints", &Model::num_constraints)
      .def_property_readonly("body_names", [](const Model& md) { return names_of(md.bodies()); })
      .def_property_readonly("point_names", [](const Model& md) { return names_of(md.points()); })
      .def_property_readonly("joint_names", [](const Model& md) { return names_of(md.joints()); })
      .def_property_readonly("force_names", [](const Model& md) { return names_of(md.forces()); })
      .def_property_readonly("contact_names", [](const Model& md) { return names_of(md.contacts()); })
      .def_property_readonly("inequality_names", [](const Model& md) { return names_of(md.inequalities()); })
      .def_property_readonly("inequality_bounds",
                             [](const Model& md) {
                               Eigen::MatrixXd b(md.inequalities().size(), 2);
                               for (size_t k = 0; k < md.inequalities().size(); ++k)
                                 b.row(k) << md.inequalities()[k].lower, md.inequalities()[k].upper;
                               return b;
                             })
      .def("body_index", [](const Model& md, const std::string& name) { return md.body_index(name); }, py::arg("name"))
      .def("point_index",
           [](const Model& md, const std::string& ref) {
             const PointRef p = parse_point(ref);
             return md.point_index(p.body, p.point);
           },
           py::arg("ref"), "Index of point 'body/point'.")
      .def("joint_index", [](const Model& md, const std::string& name) { return md.joint_index(name); }, py::arg("name"))
      .def("force_index", [](const Model& md, const std::string& name) { return md.force_index(name); }, py::arg("name"))
      .def("contact_index", [](const Model& md, const std::string& name) { return md.contact_index(name); }, py::arg("name"))
      .def("coordinate_index",
           [](const Model& md, const std::string& body) {
             const int c = md.bodies()[md.body_index(body)].coordinate;
             if (c < 0) throw ModelError("body 'ground' has no coordinates");
             return c;
           },
           py::arg("body"), "Index of the body's x coordinate in q (y, phi follow).")
      .def("body_info",
           [](const Model& md, const std::string& name) {
             const Body& b = md.bodies()[md.body_index(name)];
             py::dict d;
             d["name"] = b.name;
             d["mass"] = b.mass;
             d["inertia"] = b.inertia;
             d["com"] = b.com;
             d["coordinate"] = b.coordinate;
             return d;
           },
           py::arg("name"))
      .def("joint_info",
           [](const Model& md, const std::string& name) {
             const Joint& j = md.joints()[md.joint_index(name)];
             py::dict d;
             d["name"] = j.name;
             d["type"] = joint_type_name(j.type);
             d["body_a"] = md.bodies()[j.body_a].name;
             d["body_b"] = md.bodies()[j.body_b].name;
             d["lower"] = j.lower;
             d["upper"] = j.upper;
             d["rows"] = j.rows;
             d["first_row"] = j.first_row;
             return d;
           },
           py::arg("name"))
      .def("force_info",
           [](const Model& md, const std::string& name) {
             const Force& f = md.forces()[md.force_index(name)];
             py::dict d;
             d["name"] = f.name;
             d["type"] = force_type_name(f.type);
             d["body_a"] = md.bodies()[f.body_a].name;
             d["body_b"] = md.bodies()[f.body_b].name;
             d["stiffness"] = f.spec.stiffness;
             d["rest"] = f.spec.rest;
             d["damping"] = f.spec.damping;
             d["release_time"] = f.spec.release_time;
             if (!f.curve.empty()) d["curve"] = f.curve;  // a profile spring's fitted characteristic
             if (f.type == ForceType::Cable) {
               std::vector<std::string> path;
               for (const auto& p : f.spec.path) path.push_back(p.body + "/" + p.point);
               d["path"] = path;
               d["tension"] = f.spec.tension.value;
             }
             return d;
           },
           py::arg("name"))
      .def("contact_info",
           [](const Model& md, const std::string& name) {
             const ContactPair& c = md.contacts()[md.contact_index(name)];
             py::dict d;
             d["name"] = c.name;
             d["circle"] = md.shapes()[c.circle].name;
             d["segment"] = md.shapes()[c.segment].name;
             d["circle_body"] = md.bodies()[c.body_circle].name;
             d["segment_body"] = md.bodies()[c.body_segment].name;
             d["law"] = law_name(c.law.type);
             d["stiffness"] = c.law.stiffness;
             d["exponent"] = c.law.exponent;
             d["restitution"] = c.law.restitution;
             d["hysteresis_factor"] = c.law.hysteresis_factor();
             d["onset_velocity_floor"] = c.law.onset_velocity_floor;
             d["friction"] = c.friction.coefficient;
             d["transition_velocity"] = c.friction.transition_velocity;
             return d;
           },
           py::arg("name"))
      .def("shape_info",
           [](const Model& md, const std::string& name) {
             const Shape& s = md.shapes()[md.shape_index(name)];
             const Eigen::Vector2d com = md.bodies()[s.body].com;
             py::dict d;
             d["name"] = s.name;
             d["type"] = s.type == ShapeType::Circle    ? "circle"
                         : s.type == ShapeType::Ellipse ? "ellipse"
                         : s.type == ShapeType::Polygon ? "polygon"
                                                        : "segment";
             d["body"] = md.bodies()[s.body].name;
             d["a"] = Eigen::Vector2d(s.a + com);
             d["b"] = Eigen::Vector2d(s.b + com);
             d["radius"] = s.radius;
             d["semi_axes"] = s.semi_axes;
             d["angle"] = s.angle;
             std::vector<Eigen::Vector2d> vertices;
             for (const Eigen::Vector2d& v : s.vertices) vertices.push_back(v + com);
             d["vertices"] = vertices;
             d["corner_radius"] = s.corner_radius;
             return d;
           },
           py::arg("name"), "Shape geometry in its body's frame.")
      .def_property_readonly("shape_names", [](const Model& md) { return names_of(md.shapes()); })
      .def_property_readonly("switching_times", &Model::switching_times)
      .def_property_readonly("drive_names", [](const Model& md) { return names_of(md.drives()); })
      .def(
          "drive_row",
          [](const Model& md, const std::string& name) { return md.drives()[md.drive_index(name)].row; },
          py::arg("name"), "The row of Phi (and of the multipliers) of drive `name`.")
      .def("__repr__", [](const Model& md) {
        return "<Model '" + md.name() + "': " + std::to_string(md.num_bodies() - 1) + " bodies, " +
               std::to_string(md.num_coordinates()) + " coordinates, " + std::to_string(md.num_constraints()) +
               " constraints, " + std::to_string(md.contacts().size()) + " contacts>";
      });
}

}  // namespace orthograsp_bindings
