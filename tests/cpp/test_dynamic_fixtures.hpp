// Small models for the dynamic-solver tests: a pendulum, a slider-crank, a disk on a
// segment. Built from specs (SI units), each with its initial state.
#pragma once

#include <cmath>

#include "models.hpp"
#include "orthograsp/assembly.hpp"
#include "orthograsp/dynamic_solver.hpp"

namespace dyn_fixtures {

using namespace orthograsp;
using fixtures::pt;
constexpr double kG = 9.81;

// Compound pendulum: body "bob" (com at its origin) hinged at its point (0, L) to the
// ground origin; gravity -g y at the centre of mass.
struct Pendulum {
  double mass = 0.5, length = 0.3, inertia = 2e-3, damping = 0.0;
  ModelSpec spec() const {
    ModelSpec s;
    s.name = "pendulum";
    s.bodies = {{"bob", mass, inertia, {0, 0}}};
    s.points = {pt("ground", "O", 0, 0), pt("bob", "pivot", 0, length), pt("bob", "c", 0, 0)};
    s.joints = {fixtures::revolute("hinge", "ground", "O", "bob", "pivot")};
    ForceSpec g;
    g.name = "gravity";
    g.type = ForceType::ConstantForce;
    g.a = {"bob", "c"};
    g.force = {0, -mass * kG};
    s.forces.push_back(g);
    if (damping > 0) {
      ForceSpec d;
      d.name = "hinge_damper";
      d.type = ForceType::JointSpringDamper;
      d.joint = "hinge";
      d.damping = damping;
      s.forces.push_back(d);
    }
    return s;
  }
  // The pose at angle theta (from hanging straight down), assembled.
  Eigen::VectorXd q_at(double theta) const {
    return Eigen::Vector3d(length * std::sin(theta), -length * std::cos(theta), theta);
  }
};

// Slider-crank: crank (length a) hinged at the ground origin, rod (length b) from the
// crank tip to a slider on the ground x axis. Gravity on all, damping at the crank hinge.
inline ModelSpec slider_crank(double a = 0.05, double b = 0.15, double damping = 2e-3) {
  ModelSpec s;
  s.name = "slider_crank";
  s.bodies = {{"crank", 0.1, 1e-4, {a / 2, 0}}, {"rod", 0.2, 5e-4, {b / 2, 0}}, {"slider", 0.3, 1e-4, {0, 0}}};
  s.points = {pt("ground", "O", 0, 0),     pt("ground", "S", 0, 0),     pt("crank", "base", 0, 0),
              pt("crank", "tip", a, 0),    pt("rod", "base", 0, 0),     pt("rod", "tip", b, 0),
              pt("slider", "pin", 0, 0)};
  JointSpec slide;
  slide.name = "slide";
  slide.type = JointType::Prismatic;
  slide.a = {"ground", "S"};
  slide.b = {"slider", "pin"};
  slide.axis = {1, 0};
  s.joints = {fixtures::revolute("O", "ground", "O", "crank", "base"),
              fixtures::revolute("A", "crank", "tip", "rod", "base"),
              fixtures::revolute("B", "rod", "tip", "slider", "pin"), slide};
  // A spring pulls the slider towards x = 0.12 so that a static state exists.
  s.points.push_back(pt("ground", "anchor", 0.12, 0));
  ForceSpec k;
  k.name = "slider_spring";
  k.type = ForceType::LinearSpringDamper;
  k.a = {"ground", "anchor"};
  k.b = {"slider", "pin"};
  k.stiffness = 50.0;
  k.rest = 0.0;
  k.damping = 0.5;
  s.forces.push_back(k);
  // Gravity acts at the centres of mass.
  s.points.push_back(pt("crank", "g", a / 2, 0));
  s.points.push_back(pt("rod", "g", b / 2, 0));
  s.points.push_back(pt("slider", "g", 0, 0));
  const double masses[3] = {0.1, 0.2, 0.3};
  const char* names[3] = {"crank", "rod", "slider"};
  for (int i = 0; i < 3; ++i) {
    ForceSpec g;
    g.name = std::string("gravity_") + names[i];
    g.type = ForceType::ConstantForce;
    g.a = {names[i], "g"};
    g.force = {0, -masses[i] * kG};
    s.forces.push_back(g);
  }
  ForceSpec d;
  d.name = "crank_damper";
  d.type = ForceType::JointSpringDamper;
  d.joint = "O";
  d.damping = damping;
  s.forces.push_back(d);
  return s;
}

// A disk (radius r, centre = centre of mass) above the ground segment y = 0, x in [-1, 1].
struct DiskOnSegment {
  double mass = 0.1, radius = 0.02;
  double stiffness = 1e5, exponent = 1.5, restitution = 0.5, floor = 0.01;
  double friction = 0.0, transition_velocity = 0.01;
  ContactLawType law = ContactLawType::ZhiyingQishao;
  bool gravity = true;
  double spring = 0.0;  // > 0: a zero-rest-length spring from (0, -0.1) pulls the centre down
  ModelSpec spec() const {
    ModelSpec s;
    s.name = "disk_on_segment";
    s.bodies = {{"disk", mass, 0.5 * mass * radius * radius, {0, 0}}};
    s.points = {pt("disk", "c", 0, 0), pt("ground", "anchor", 0, -0.1)};
    ShapeSpec circle{"rim", "disk", ShapeType::Circle, {0, 0}, {0, 0}, radius};
    ShapeSpec floor_shape{"floor", "ground", ShapeType::Segment, {-1, 0}, {1, 0}, 0};
    s.shapes = {circle, floor_shape};
    ContactSpec c;
    c.name = "disk_floor";
    c.circle = "rim";
    c.segment = "floor";
    c.law.type = law;
    c.law.stiffness = stiffness;
    c.law.exponent = exponent;
    c.law.restitution = restitution;
    c.law.onset_velocity_floor = floor;
    c.friction.coefficient = friction;
    c.friction.transition_velocity = transition_velocity;
    s.contacts = {c};
    if (gravity) {
      ForceSpec g;
      g.name = "gravity";
      g.type = ForceType::ConstantForce;
      g.a = {"disk", "c"};
      g.force = {0, -mass * kG};
      s.forces.push_back(g);
    }
    if (spring > 0) {
      ForceSpec k;
      k.name = "press";
      k.type = ForceType::LinearSpringDamper;
      k.a = {"ground", "anchor"};
      k.b = {"disk", "c"};
      k.stiffness = spring;
      k.rest = 0.0;
      s.forces.push_back(k);
    }
    return s;
  }
};

// Complete elliptic integral of the first kind K(k) by the arithmetic-geometric mean.
inline double elliptic_k(double k) {
  double a = 1.0, b = std::sqrt(1.0 - k * k);
  for (int i = 0; i < 40 && std::abs(a - b) > 1e-16 * a; ++i) {
    const double an = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = an;
  }
  return M_PI / (2.0 * a);
}

}  // namespace dyn_fixtures
