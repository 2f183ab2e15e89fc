// The grasp rule's data: which body is the object and what holding it means. Plain data,
// part of ModelSpec; evaluate_grasp (grasp.hpp) applies it at a state.
#pragma once

#include <string>
#include <vector>

namespace orthograsp {

// A named set of contact pairs (e.g. "finger": PP, IP, DP).
struct GraspGroup {
  std::string name;
  std::vector<std::string> contacts;
};

struct GraspRule {
  std::string object_body;                  // empty: no object declared, no grasp evaluation
  std::vector<GraspGroup> required_groups;  // a grasp needs >= 1 touching contact in EVERY group
  double contact_force_threshold = 0.5;     // N: a contact "touches" above this normal force
  double net_force_ratio = 1e-2;            // |net contact force on object| <= ratio * F_hold
                                            // (and a non-circular object's |net moment| <= ratio * F_hold * extent)
};

}  // namespace orthograsp
