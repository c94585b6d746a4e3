#include "core/dynamics/joint_limit_penalty.hpp"

#include "core/dynamics/contact_force.hpp"

namespace trajopt {

JointLimitTerm joint_limit_penalty(const JointLimits& lim, const JointLimitParams& p, double q) {
  JointLimitTerm t;
  if (!p.enabled || !lim.limited) return t;
  const auto side = [&](double excess, double sign) {
    const double z = excess / p.smoothing;
    const double s = p.smoothing * softplus(z), ds = logistic(z), dds = ds * (1.0 - ds) / p.smoothing;
    t.value += 0.5 * p.stiffness * s * s;
    t.gradient += sign * p.stiffness * s * ds;
    t.hessian += p.stiffness * (ds * ds + s * dds);
  };
  side(q - lim.upper, 1.0);
  side(lim.lower - q, -1.0);
  return t;
}

}  // namespace trajopt
