// Assembly: find q with Phi(q) = 0 near a guess, with some coordinates prescribed
// (joint angles, an actuator length, an object's position). Gauss-Newton with
// least-norm steps, so unprescribed coordinates move as little as possible.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "orthograsp/kernel.hpp"

namespace orthograsp {

// Closure could not be reached (or the prescriptions contradict the joints).
class AssemblyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Prescription {
  enum class Kind { JointCoordinate, BodyCoordinate };
  Kind kind = Kind::JointCoordinate;
  int index = 0;      // joint index, or body index
  int component = 0;  // body coordinate: 0 x, 1 y, 2 phi
  double value = 0.0;
  static Prescription joint(int joint, double value) { return {Kind::JointCoordinate, joint, 0, value}; }
  static Prescription body(int body, int component, double value) {
    return {Kind::BodyCoordinate, body, component, value};
  }
};

struct AssemblyOptions {
  double tolerance = 1e-12;  // max |residual| (m or rad)
  int max_iterations = 100;
  double time = kStaticTime;  // s: where the drives' rows hold their joints (kernel.hpp)
};

struct AssemblyResult {
  VectorXd q;
  int iterations = 0;
  double residual = 0.0;  // max |Phi|, |prescription error|
};

AssemblyResult assemble(const Model& m, const VecRef& guess, const std::vector<Prescription>& prescribed,
                        const AssemblyOptions& options = {});

// The velocity closest to v (least squares) with Phi_q v + Phi_t(t) = 0 (the drives' rates
// at time t; none at kStaticTime) and the prescribed coordinates' rates zero.
VectorXd project_velocities(const Model& m, const VecRef& q, const VecRef& v,
                            const std::vector<Prescription>& prescribed = {}, double t = kStaticTime);

}  // namespace orthograsp
