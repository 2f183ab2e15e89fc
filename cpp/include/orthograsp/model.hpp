// The frozen model: a validated ModelSpec with names resolved to indices. Immutable
// after construction, so one Model can be shared by threads and solved many times;
// everything that changes during a solve lives in the caller's buffers (kernel.hpp).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "orthograsp/model_spec.hpp"
#include "orthograsp/spring_curve.hpp"

namespace orthograsp {

// Bad model input (unknown names, non-physical values, NaN). Reaches Python as ValueError.
class ModelError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A state at which the model's laws are undefined (e.g. an actuator whose two points
// coincide: the direction of its force is undefined). Raised by kernel evaluations instead
// of returning NaN; reaches Python as orthograsp.EvaluationError, a ValueError.
class EvaluationError : public std::domain_error {
 public:
  using std::domain_error::domain_error;
};

// Resolved entities. Body 0 is ground; body i > 0 owns coordinates 3(i-1) .. 3(i-1)+2.
struct Body {
  std::string name;
  double mass = 0.0, inertia = 0.0;
  Eigen::Vector2d com = Eigen::Vector2d::Zero();  // user frame
  int coordinate = -1;                            // first coordinate index, -1 for ground
};

struct Point {
  std::string name;  // "body/point"
  int body = 0;
  Eigen::Vector2d local = Eigen::Vector2d::Zero();  // relative to the centre of mass
};

struct Joint {
  std::string name;
  JointType type;
  int body_a, body_b;
  Eigen::Vector2d a, b;     // point coordinates relative to each body's centre of mass
  Eigen::Vector2d axis;     // unit, body A frame
  double angle;
  double lower, upper, stop_stiffness, stop_damping;
  int rows;       // number of constraint equations
  int first_row;  // into Phi
};

struct Force {
  std::string name;
  ForceType type;
  int body_a = 0, body_b = 0;  // slots the element acts on (ground where unused)
  Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
  int joint = -1;
  // Cable: the path's bodies and points (relative to each body's centre of mass).
  std::vector<int> path_bodies;
  std::vector<Eigen::Vector2d> path_points;
  // Body pairs whose coordinates the element couples (sparsity patterns): (body_a, body_b),
  // or every segment of a cable.
  std::vector<std::pair<int, int>> body_pairs;
  ForceSpec spec;  // physical constants (stiffness, damping, pressure, ...)
  SpringCurve curve;  // JointSpringDamper with a profile: its fitted characteristic (else empty)
};

struct Shape {
  std::string name;
  ShapeType type;
  int body;
  Eigen::Vector2d a, b;  // relative to the centre of mass
  double radius;
  Eigen::Vector2d semi_axes = Eigen::Vector2d::Zero();  // ellipses
  double angle = 0.0;                                   // ellipses, rad in the body frame
  std::vector<Eigen::Vector2d> vertices;                // polygons, relative to the centre of mass
  double corner_radius = 0.0;                           // polygons, m
};

struct ContactPair {
  std::string name;
  int circle, segment;  // shape indices: the convex shape, and the segment or pad it meets
  int body_circle, body_segment;
  ContactLaw law;
  Friction friction;
};

struct Inequality {
  std::string name;
  InequalityType type;
  int joint = -1;     // joint coordinate limit
  int contact = -1;   // ContactGap
  int body[3] = {0, 0, 0};
  Eigen::Vector2d p[3];  // relative to centres of mass
  double lower, upper;
};

// A drive with names resolved: its joint and its row of Phi.
struct Drive {
  std::string name;
  int joint = -1;
  int row = -1;
  TimeProfile position;
};

// The grasp rule with names resolved: the object body (-1: none) and, per required
// group, its contact pair indices.
struct GraspIndices {
  int object = -1;
  std::vector<std::vector<int>> groups;
};

class Model {
 public:
  explicit Model(ModelSpec spec);  // validates; throws ModelError naming the culprit

  const ModelSpec& spec() const { return spec_; }
  const std::string& name() const { return spec_.name; }

  int num_bodies() const { return static_cast<int>(bodies_.size()); }  // with ground
  int num_coordinates() const { return 3 * (num_bodies() - 1); }
  int num_constraints() const { return num_constraints_; }

  const std::vector<Body>& bodies() const { return bodies_; }
  const std::vector<Point>& points() const { return points_; }
  const std::vector<Joint>& joints() const { return joints_; }
  const std::vector<Force>& forces() const { return forces_; }
  const std::vector<Shape>& shapes() const { return shapes_; }
  const std::vector<ContactPair>& contacts() const { return contacts_; }
  const std::vector<Inequality>& inequalities() const { return inequalities_; }
  const std::vector<Drive>& drives() const { return drives_; }
  const GraspRule& grasp() const { return spec_.grasp; }
  const GraspIndices& grasp_indices() const { return grasp_indices_; }

  int body_index(const std::string& name) const;   // throws ModelError if unknown
  int point_index(const std::string& body, const std::string& point) const;
  int joint_index(const std::string& name) const;
  int force_index(const std::string& name) const;
  int shape_index(const std::string& name) const;
  int contact_index(const std::string& name) const;
  int drive_index(const std::string& name) const;

  // Times at which a force element switches (hold releases) or a drive's ramp starts or
  // ends (its acceleration jumps): a dynamic solver stops there.
  std::vector<double> switching_times() const;

 private:
  ModelSpec spec_;
  std::vector<Body> bodies_;
  std::vector<Point> points_;
  std::vector<Joint> joints_;
  std::vector<Force> forces_;
  std::vector<Shape> shapes_;
  std::vector<ContactPair> contacts_;
  std::vector<Inequality> inequalities_;
  int num_constraints_ = 0;
  GraspIndices grasp_indices_;
  std::vector<Drive> drives_;
};

// Validates a model's grasp rule against its bodies and contacts (grasp.cpp); throws
// ModelError naming the group or contact.
GraspIndices resolve_grasp_rule(const Model& model);

}  // namespace orthograsp
