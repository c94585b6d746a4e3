#include "core/model/mass_moments.hpp"

namespace trajopt {

MassMoments MassMoments::from_inertia(double mass, const Eigen::Vector3d& c, const Eigen::Matrix3d& I_c) {
  MassMoments mm;
  mm.m = mass;
  mm.s = mass * c;
  // integral rho q q^T over the body about its COM is tr(I_c)/2 Id - I_c; shift to the origin.
  mm.M = 0.5 * I_c.trace() * Eigen::Matrix3d::Identity() - I_c + mass * c * c.transpose();
  return mm;
}

MassMoments MassMoments::transformed(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) const {
  MassMoments out;
  out.m = m;
  const Eigen::Vector3d Rs = R * s;
  out.s = Rs + m * t;
  out.M = R * M * R.transpose() + Rs * t.transpose() + t * Rs.transpose() + m * t * t.transpose();
  return out;
}

MassMoments& MassMoments::operator+=(const MassMoments& o) {
  m += o.m;
  s += o.s;
  M += o.M;
  return *this;
}

Eigen::Vector3d MassMoments::com() const {
  return m > 0.0 ? Eigen::Vector3d(s / m) : Eigen::Vector3d::Zero();
}

Eigen::Matrix3d MassMoments::inertia_about_com() const {
  const Eigen::Vector3d c = com();
  const Eigen::Matrix3d Mc = M - m * c * c.transpose();  // second moment about the COM
  return Mc.trace() * Eigen::Matrix3d::Identity() - Mc;
}

}  // namespace trajopt
