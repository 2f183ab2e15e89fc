// The editable description of a planar multibody model: plain data, names instead of
// indices, SI units throughout (m, kg, s, N, rad). A ModelSpec is validated and frozen
// into a Model (model.hpp); solvers only ever see the frozen Model.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "orthograsp/grasp_rule.hpp"

namespace orthograsp {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A rigid body. Its "user frame" is the one its points are given in; the centre of mass
// `com` is given in that frame. Coordinates q = (x, y, phi) are those of the centre of
// mass and the frame angle, so that the mass matrix is constant and diagonal.
struct BodySpec {
  std::string name;
  double mass = 1.0;     // kg
  double inertia = 1.0;  // kg m^2, about the centre of mass
  Eigen::Vector2d com = Eigen::Vector2d::Zero();  // m, in the user frame
};

// A body-fixed point, named per body. Body "ground" always exists.
struct PointSpec {
  std::string body;
  std::string name;
  Eigen::Vector2d local = Eigen::Vector2d::Zero();  // m, in the body's user frame
};

struct PointRef {
  std::string body;
  std::string point;
};

enum class JointType { Revolute, Prismatic, PinInSlot, Weld };

// Joints between body A and body B.
//  Revolute : point a (on A) coincides with point b (on B). Coordinate: phi_B - phi_A.
//  Prismatic: point b stays on the line through a along `axis` (A's user frame) and the
//             relative angle phi_B - phi_A stays `angle`. Coordinate: (b - a) . axis_world.
//  PinInSlot: point b stays on the line through a along `axis`; rotation is free.
//             Coordinate: (b - a) . axis_world.
//  Weld     : a coincides with b and phi_B - phi_A = `angle`.
// Limits [lower, upper] on the coordinate are inequalities in the static model and
// stiff one-sided stops (stop_stiffness, stop_damping) in the dynamic model.
struct JointSpec {
  std::string name;
  JointType type = JointType::Revolute;
  PointRef a, b;
  Eigen::Vector2d axis = Eigen::Vector2d::UnitX();
  double angle = 0.0;  // rad: relative angle for Prismatic and Weld
  double lower = -kInf, upper = kInf;
  double stop_stiffness = 0.0;  // N/m or N m/rad, dynamic model only
  double stop_damping = 0.0;    // N s/m or N m s/rad
};

// A drive as a function of time: an actuator's pressure (Pa) or a cable's tension (N).
struct TimeProfile {
  enum class Kind { Constant, Linear, SmoothRamp };
  Kind kind = Kind::Constant;
  double start_value = 0.0;  // before start_time (ramps only)
  double value = 0.0;        // the final (or constant) value
  double start_time = 0.0, end_time = 0.0;  // s, the ramp interval
  double at(double t) const;
  // d/dt and d2/dt2 of at(t): zero outside the ramp (one-sided at its ends, where a
  // SmoothRamp's rate is continuous and its second derivative jumps; a Linear ramp's rate jumps).
  double rate(double t) const;
  double acceleration(double t) const;
};

enum class ForceType {
  JointSpringDamper,   // on a revolute or prismatic joint's coordinate
  LinearSpringDamper,  // between two points
  PointActuator,       // pressure x area, pushing point a and point b apart
  ConstantForce,       // world-fixed force at a body point
  ConstantTorque,      // on a body
  BodyHold,            // holds a body point at a position and the body at an angle until release
  JointHold,           // holds a joint coordinate at a value until release
  Cable,               // tension T(t) along a polyline of body points: V = T(t) L(q)
  Load,                // an external load: factor(t) x (force at point a, moment on its body)
  PointForce,          // force drive(t), pushing point a and point b apart: V = -F(t) |b - a|
  JointTorque,         // torque drive(t) on a revolute joint's coordinate: V = -T(t) q_joint
};

// The axes a Load's force is given in: the world's (conservative, V = -F.x - M phi), or its
// body's (a follower force, turning with the body: no potential, so dynamic model only).
enum class LoadAxes { World, Body };

// One force element; each type reads only the fields its comment names.
struct ForceSpec {
  std::string name;
  ForceType type = ForceType::LinearSpringDamper;
  std::string joint;  // JointSpringDamper, JointHold
  PointRef a, b;      // LinearSpringDamper, PointActuator (a, b); ConstantForce, BodyHold (a)
  std::string body;   // ConstantTorque
  double stiffness = 0.0;  // N/m or N m/rad (springs, holds: translation)
  double rest = 0.0;       // rest length (m) or rest coordinate (rad or m); hold target coordinate
  double damping = 0.0;    // N s/m or N m s/rad
  double area = 0.0;       // m^2, PointActuator
  TimeProfile pressure;                 // Pa, PointActuator
  std::vector<PointRef> path;           // Cable: >= 2 points; consecutive ones must not coincide
  TimeProfile tension;                  // N, Cable (>= 0: a cable only pulls)
  Eigen::Vector2d force = Eigen::Vector2d::Zero();   // N, ConstantForce
  double torque = 0.0;                               // N m, ConstantTorque
  Eigen::Vector2d target = Eigen::Vector2d::Zero();  // m, BodyHold target of point a
  double target_angle = 0.0;                         // rad, BodyHold target body angle
  double angular_stiffness = 0.0;                    // N m/rad, BodyHold
  double angular_damping = 0.0;                      // N m s/rad, BodyHold
  double release_time = kInf;                        // s, holds act for t < release_time
  // Load: `force` (N, in load_axes) at point a and `torque` (N m) on a's body, both scaled
  // by load_factor(t) (dimensionless; constant 1 unless a dynamic profile is given).
  LoadAxes load_axes = LoadAxes::World;
  TimeProfile load_factor{TimeProfile::Kind::Constant, 1.0, 1.0};
  // JointSpringDamper with a measured characteristic instead of stiffness and rest: the
  // resisting generalized force profile_force[i] (N m or N; positive resists an increase
  // of the coordinate) at the joint coordinate profile_coordinate[i] (rad or m, strictly
  // increasing, >= 2 points), interpolated as a SpringCurve (spring_curve.hpp). Empty: linear.
  std::vector<double> profile_coordinate;
  std::vector<double> profile_force;
  TimeProfile drive;  // N, PointForce (a, b); N m, JointTorque (joint)
};

enum class ShapeType { Circle, Segment, Ellipse, Polygon };

struct ShapeSpec {
  std::string name;
  std::string body;
  ShapeType type = ShapeType::Segment;
  Eigen::Vector2d a = Eigen::Vector2d::Zero();  // circle or ellipse centre, or segment end A (user frame)
  Eigen::Vector2d b = Eigen::Vector2d::Zero();  // segment end B
  double radius = 0.0;                          // m, circles
  Eigen::Vector2d semi_axes = Eigen::Vector2d::Zero();  // m, ellipses: (a, b)
  double angle = 0.0;  // rad, ellipses: the a axis in the body's user frame
  std::vector<Eigen::Vector2d> vertices;  // m, polygons: convex, counter-clockwise, >= 3 (user frame)
  double corner_radius = 0.0;             // m, polygons: the disc they are grown by (>= 0)
};

// Normal force F_N = K delta^n (1 + chi(c_r) * delta_dot / v_onset), F_N >= 0.
// chi by law (Machado et al. 2012): Hertz 0; HuntCrossley 3(1-c)/2;
// LankaraniNikravesh 3(1-c^2)/4; Flores 8(1-c)/(5c); Gonthier (1-c^2)/c;
// ZhiyingQishao 3(1-c^2) e^{2(1-c)}/4 (the paper's Eq 10).
// v_onset = max(|approach velocity at onset|, onset_velocity_floor): the floor keeps a
// gentle (quasi-static) onset from making the damping term blow up.
enum class ContactLawType { Hertz, HuntCrossley, LankaraniNikravesh, Flores, Gonthier, ZhiyingQishao };

struct ContactLaw {
  ContactLawType type = ContactLawType::Hertz;
  double stiffness = 1e5;  // K_c, N/m^n
  double exponent = 1.5;   // n
  double restitution = 1.0;
  double onset_velocity_floor = 0.01;  // m/s
  double hysteresis_factor() const;    // chi above
};

// Eq 13: F_T = -mu F_N min(1, |v_t|/v_T) sgn(v_t); mu = 0 means no friction.
struct Friction {
  double coefficient = 0.0;
  double transition_velocity = 0.01;  // v_T, m/s
};

struct ContactSpec {
  std::string name;
  std::string circle;   // shape name, the convex shape: a Circle, an Ellipse or a Polygon
  std::string segment;  // shape name on another body: a Segment, or a Circle (a pad)
  ContactLaw law;
  Friction friction;
};

enum class InequalityType {
  PointLineDistance,  // signed distance of p3 left of the directed line p1 -> p2
  TurnSine,           // cross(p2 - p1, p3 - p2) / (|p2 - p1| |p3 - p2|)
  ContactGap,         // the gap of a contact pair
};

// lower <= h(q) <= upper; used by the static model (joint limits are added automatically).
struct InequalitySpec {
  std::string name;
  InequalityType type = InequalityType::PointLineDistance;
  PointRef p1, p2, p3;
  std::string contact;
  double lower = -kInf, upper = kInf;
};

// A prescribed joint coordinate (a motion actuator): the rheonomic constraint
// q_joint - position(t) = 0 on a revolute or prismatic joint, one more row of Phi after the
// joints' rows. The static model holds it at position(kStaticTime), the final value.
struct DriveSpec {
  std::string name;
  std::string joint;
  TimeProfile position;  // rad or m, the joint's kernel coordinate
};

struct ModelSpec {
  std::string name = "model";
  std::vector<BodySpec> bodies;  // without ground
  std::vector<PointSpec> points;
  std::vector<JointSpec> joints;
  std::vector<ForceSpec> forces;
  std::vector<ShapeSpec> shapes;
  std::vector<ContactSpec> contacts;
  std::vector<InequalitySpec> inequalities;
  GraspRule grasp;  // what holding the object means (grasp_rule.hpp); default: no object declared
  // m/s^2, world axes: every body's weight m g at its centre of mass (V = -m g.x_com).
  Eigen::Vector2d gravity = Eigen::Vector2d::Zero();
  std::vector<DriveSpec> drives;  // prescribed joint coordinates (constraint rows after the joints')
};

}  // namespace orthograsp
