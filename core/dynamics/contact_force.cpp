#include "core/dynamics/contact_force.hpp"

#include <cmath>

namespace trajopt {

double softplus(double z) { return z > 0.0 ? z + std::log1p(std::exp(-z)) : std::log1p(std::exp(z)); }
double logistic(double z) { return z >= 0.0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z)); }

ContactForce contact_force(const Terrain& terrain, const ContactParams& c, double radius, const Eigen::Vector3d& P,
                           const Eigen::Vector3d& Pp, double dt, bool derivatives) {
  ContactForce out;
  if (!terrain.enabled) return out;
  const DistanceSample ds = terrain_distance(terrain, P);
  const double d = radius - ds.phi;
  out.penetration = d;
  const double z = d / c.smoothing;
  const double lam0 = c.stiffness * c.smoothing * softplus(z);
  const Eigen::Vector3d& n = ds.n;
  const Eigen::Vector3d v = (P - Pp) / dt;
  const double vn = n.dot(v);
  // Normal damping factor D(vn) and its derivative.
  double D = 1.0, dD = 0.0;
  if (c.damping > 0.0) {
    const double w = c.damping_smoothing;
    D = 1.0 + c.damping * w * softplus(-vn / w);
    dD = -c.damping * logistic(-vn / w);
  }
  const double lam = lam0 * D;
  const Eigen::Vector3d vt = v - vn * n;
  const double s = std::sqrt(vt.squaredNorm() + c.friction_smoothing * c.friction_smoothing);
  const Eigen::Vector3d u = vt / s;
  out.normal = lam;
  out.f = lam * n - c.friction * lam * u;
  if (!derivatives) return out;

  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // Row vectors as Vector3d (gradients); Jacobians as 3x3.
  const Eigen::Vector3d dlam0_dP = -c.stiffness * logistic(z) * ds.dphi;
  const Eigen::Vector3d dvn_dP = ds.dn.transpose() * v + n / dt;
  const Eigen::Vector3d dvn_dPp = -n / dt;
  const Eigen::Vector3d dlam_dP = dlam0_dP * D + lam0 * dD * dvn_dP;
  const Eigen::Vector3d dlam_dPp = lam0 * dD * dvn_dPp;
  const Eigen::Matrix3d dvt_dP = I / dt - n * dvn_dP.transpose() - vn * ds.dn;
  const Eigen::Matrix3d dvt_dPp = -I / dt - n * dvn_dPp.transpose();
  const Eigen::Matrix3d du_dvt = I / s - vt * vt.transpose() / (s * s * s);
  out.dP = n * dlam_dP.transpose() + lam * ds.dn - c.friction * (u * dlam_dP.transpose() + lam * du_dvt * dvt_dP);
  out.dPp = n * dlam_dPp.transpose() - c.friction * (u * dlam_dPp.transpose() + lam * du_dvt * dvt_dPp);
  return out;
}

}  // namespace trajopt
