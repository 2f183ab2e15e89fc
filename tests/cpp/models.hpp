// Small models shared by the C++ tests (fixtures, as in MuJoCo's tests).
#pragma once

#include <cmath>

#include "orthograsp/model.hpp"

namespace fixtures {

using namespace orthograsp;

inline PointSpec pt(const std::string& body, const std::string& name, double x, double y) {
  return PointSpec{body, name, Eigen::Vector2d(x, y)};
}
inline JointSpec revolute(const std::string& name, const std::string& ba, const std::string& pa,
                          const std::string& bb, const std::string& pb) {
  JointSpec j;
  j.name = name;
  j.type = JointType::Revolute;
  j.a = {ba, pa};
  j.b = {bb, pb};
  return j;
}

// Four-bar: ground pivots O(0,0), D(d,0); crank a, coupler b, rocker c.
// Each link's user frame starts at its first pivot with x along the link.
inline ModelSpec four_bar(double a = 0.02, double b = 0.07, double c = 0.05, double d = 0.06) {
  ModelSpec s;
  s.name = "four_bar";
  s.bodies = {{"crank", 0.01, 1e-6, {a / 2, 0}}, {"coupler", 0.02, 8e-6, {b / 2, 0}},
              {"rocker", 0.015, 3e-6, {c / 2, 0}}};
  s.points = {pt("ground", "O", 0, 0),   pt("ground", "D", d, 0),   pt("crank", "base", 0, 0),
              pt("crank", "tip", a, 0),  pt("coupler", "base", 0, 0), pt("coupler", "tip", b, 0),
              pt("rocker", "base", 0, 0), pt("rocker", "tip", c, 0)};
  s.joints = {revolute("O", "ground", "O", "crank", "base"), revolute("A", "crank", "tip", "coupler", "base"),
              revolute("B", "coupler", "tip", "rocker", "tip"), revolute("D", "ground", "D", "rocker", "base")};
  return s;
}

}  // namespace fixtures
