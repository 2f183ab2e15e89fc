// The grasp rule with one more force on the object than the model applies: the load of
// the escape-force continuation (static_escape.cpp), which is not a model element. Its
// net-force check counts that force beside the model's loads and weight.
#pragma once

#include <Eigen/Core>

#include "orthograsp/grasp.hpp"
#include "orthograsp/model.hpp"

namespace orthograsp {

// At rest, with `force` (N, world) on the object counted in the net force.
GraspEvaluation evaluate_grasp_with_object_force(const Model& model, double t, const Eigen::VectorXd& q,
                                                 const Eigen::Vector2d& force);
// The general form behind evaluate_grasp; object_force may be null (no extra force).
GraspEvaluation evaluate_grasp_with_object_force(const Model& model, double t, const Eigen::VectorXd& q,
                                                 const Eigen::VectorXd& v, const Eigen::VectorXd& onset,
                                                 const Eigen::Vector2d* object_force);

}  // namespace orthograsp
