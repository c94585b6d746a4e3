#pragma once
// Joint limits as a smooth penalty in generalized coordinates (method.md section 3, P_joint):
// P = k/2 [ sp(q - upper)^2 + sp(lower - q)^2 ],  sp(z) = eps softplus(z / eps),
// an energy [J] whose gradient is a restoring torque [N m]. Value and derivatives together.
#include <Eigen/Core>

#include "core/model/robot_model.hpp"

namespace trajopt {

struct JointLimitParams {
  double stiffness = 50.0;   // k [N m / rad] (or N/m for prismatic joints)
  double smoothing = 0.02;   // eps [rad]
  bool enabled = true;
};

struct JointLimitTerm {
  double value = 0.0;        // [J]
  double gradient = 0.0;     // dP/dq [N m]
  double hessian = 0.0;      // d2P/dq2
};

JointLimitTerm joint_limit_penalty(const JointLimits& lim, const JointLimitParams& p, double q);

}  // namespace trajopt
