#pragma once
// The smoothed excess of a value v beyond a symmetric limit s > 0, scaled by k:
//     k eps [ softplus((v - s) / eps) - softplus((-v - s) / eps) ]
// about v - s above the limit, v + s below it, next to nothing inside; with its slope d/dv. The
// penalty form torque_limit (v a torque, s the effort limit) and speed_limit (v a joint speed, s
// the velocity limit) share, each with eps = 5% of its limit.
#include "core/dynamics/contact_force.hpp"  // softplus, logistic

namespace trajopt {

struct SmoothExcess {
  double value = 0.0;
  double slope = 0.0;  // d value / d v
};

inline SmoothExcess smooth_excess(double v, double s, double eps, double k) {
  return {k * eps * (softplus((v - s) / eps) - softplus((-v - s) / eps)), k * (logistic((v - s) / eps) + logistic((-v - s) / eps))};
}

}  // namespace trajopt
