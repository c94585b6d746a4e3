#pragma once
// Mass moments of a rigid body (method.md section 1): mass m, first moment s = m c and second
// moment M = integral rho p p^T dp, all about the origin of the frame they are expressed in.
// Every integral over a link in the dynamics reduces to these three quantities.
#include <Eigen/Core>

namespace trajopt {

struct MassMoments {
  double m = 0.0;                                    // [kg]
  Eigen::Vector3d s = Eigen::Vector3d::Zero();       // [kg m]
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();       // [kg m^2]

  // From a mass, a centre of mass c and the inertia tensor I_c about c, both in this frame.
  static MassMoments from_inertia(double mass, const Eigen::Vector3d& c, const Eigen::Matrix3d& I_c);
  // The same body expressed in a parent frame where p_parent = R p + t.
  [[nodiscard]] MassMoments transformed(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) const;
  MassMoments& operator+=(const MassMoments& o);
  // Centre of mass (zero for a massless body) and inertia tensor about the centre of mass.
  [[nodiscard]] Eigen::Vector3d com() const;
  [[nodiscard]] Eigen::Matrix3d inertia_about_com() const;
};

}  // namespace trajopt
