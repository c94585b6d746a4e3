#pragma once
// Joint limits as a smooth penalty on the device, mirroring core/dynamics/joint_limit_penalty.cpp:
// P = k/2 [sp(q - upper)^2 + sp(lower - q)^2], sp(z) = eps softplus(z / eps) [J]; value, gradient [N m] and
// second derivative together.
//
// Reads: the limit arrays and parameters of DeviceModelView. Writes only its result.
#include "gpu/dynamics/contact_force.cuh"

namespace trajopt::gpu {

struct JointLimitTerm {
  double value, gradient, hessian;
};

TRAJOPT_HD void joint_limit_side(double stiffness, double smoothing, double excess, double sign, JointLimitTerm& t) {
  const double z = excess / smoothing;
  const double s = smoothing * softplus(z), ds = logistic(z), dds = ds * (1.0 - ds) / smoothing;
  t.value += 0.5 * stiffness * s * s;
  t.gradient += sign * stiffness * s * ds;
  t.hessian += stiffness * (ds * ds + s * dds);
}

// Coordinate j (a joint coordinate, j >= nr) at value q.
TRAJOPT_HD JointLimitTerm joint_limit_penalty(const DeviceModelView& m, int j, double q) {
  JointLimitTerm t{0.0, 0.0, 0.0};
  if (!m.limits_enabled || !m.limited[j]) return t;
  joint_limit_side(m.limit_stiffness, m.limit_smoothing, q - m.upper[j], 1.0, t);
  joint_limit_side(m.limit_stiffness, m.limit_smoothing, m.lower[j] - q, -1.0, t);
  return t;
}

}  // namespace trajopt::gpu
