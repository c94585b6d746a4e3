#pragma once
// The smooth contact-force model (method.md section 3, the paper's Equation 6): the force on
// one contact sphere as a smooth function of its centre at frame i (P) and at frame i-1 (Pp);
// no contact variables, no complementarity, no schedule.
//   penetration  d = r - phi(P)
//   normal       lambda = k_n eps softplus(d / eps) * D(v_n)        [N]
//   friction     f_t = -mu lambda v_t / sqrt(|v_t|^2 + eta^2)        (inside the cone)
//   with v = (P - Pp) / dt, v_n = n.v, v_t = v - v_n n, and the optional normal damping
//   D(v_n) = 1 + c_d softplus_1(-v_n) (c_d in s/m: approaching feet are pushed harder).
// Value and exact Jacobians side by side.
#include <Eigen/Core>

#include "core/dynamics/terrain.hpp"

namespace trajopt {

// A contact counts as loaded while its normal force exceeds this fraction of the body weight:
// the validity report's stance test (slip, gait) and the contact_slip objective's load scale.
inline constexpr double kLoadedFraction = 0.05;

struct ContactParams {
  double stiffness = 2.0e4;         // k_n [N/m]
  double smoothing = 0.005;         // eps [m]
  double friction = 0.8;            // mu [-]
  double friction_smoothing = 0.02; // eta [m/s]
  double damping = 0.0;             // c_d [s/m]
  double damping_smoothing = 0.05;  // velocity scale of D's softplus [m/s]
};

struct ContactForce {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();     // force on the robot [N]
  double penetration = 0.0;                        // d [m] (negative: clearance)
  double normal = 0.0;                             // lambda [N]
  Eigen::Matrix3d dP = Eigen::Matrix3d::Zero();    // d f / d P
  Eigen::Matrix3d dPp = Eigen::Matrix3d::Zero();   // d f / d Pp
};

// Stable softplus and logistic.
double softplus(double z);
double logistic(double z);

ContactForce contact_force(const Terrain& terrain, const ContactParams& c, double radius, const Eigen::Vector3d& P,
                           const Eigen::Vector3d& Pp, double dt, bool derivatives);

}  // namespace trajopt
