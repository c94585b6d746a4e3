#pragma once
// The smooth contact-force model on the device, mirroring core/dynamics/contact_force.cpp term for term:
// penetration d = r - phi(P), normal lambda = k_n eps softplus(d / eps) D(v_n), friction
// -mu lambda v_t / sqrt(|v_t|^2 + eta^2), v = (P - Pp) / dt; value and the Jacobians d f / d P, d f / d Pp.
//
// Reads: DeviceModelView (terrain, contact parameters). Writes only its result.
#include <cmath>

#include "gpu/dynamics/terrain.cuh"

namespace trajopt::gpu {

struct ContactForce {
  V3 f;                    // force on the robot [N]
  double penetration;      // d [m] (negative: clearance)
  double normal;           // lambda [N]
  M3 dP, dPp;              // d f / d P, d f / d Pp
};

// Stable softplus and logistic (core/dynamics/contact_force.cpp).
TRAJOPT_HD double softplus(double z) { return z > 0.0 ? z + ::log1p(::exp(-z)) : ::log1p(::exp(z)); }
TRAJOPT_HD double logistic(double z) { return z >= 0.0 ? 1.0 / (1.0 + ::exp(-z)) : ::exp(z) / (1.0 + ::exp(z)); }

TRAJOPT_HD ContactForce contact_force(const DeviceModelView& m, double radius, const V3& P, const V3& Pp,
                                      bool derivatives) {
  ContactForce out;
  out.f = zero3();
  out.penetration = 0.0;
  out.normal = 0.0;
  out.dP = zero33();
  out.dPp = zero33();
  if (!m.terrain_enabled) return out;
  const DeviceContactParams& c = m.contact;
  const double dt = m.dt;
  const DistanceSample ds = terrain_distance(m, P);
  const double d = radius - ds.phi;
  out.penetration = d;
  const double z = d / c.smoothing;
  const double lam0 = c.stiffness * c.smoothing * softplus(z);
  const V3& n = ds.n;
  const V3 v = (P - Pp) / dt;
  const double vn = dot(n, v);
  // Normal damping factor D(vn) and its derivative.
  double D = 1.0, dD = 0.0;
  if (c.damping > 0.0) {
    const double w = c.damping_smoothing;
    D = 1.0 + c.damping * w * softplus(-vn / w);
    dD = -c.damping * logistic(-vn / w);
  }
  const double lam = lam0 * D;
  const V3 vt = v - vn * n;
  const double s = sqrt(squared_norm(vt) + c.friction_smoothing * c.friction_smoothing);
  const V3 u = vt / s;
  out.normal = lam;
  out.f = lam * n - (c.friction * lam) * u;
  if (!derivatives) return out;

  const M3 I = identity33();
  const V3 dlam0_dP = (-c.stiffness * logistic(z)) * ds.dphi;
  const V3 dvn_dP = transpose_times(ds.dn, v) + n / dt;
  const V3 dvn_dPp = -n / dt;
  const V3 dlam_dP = dlam0_dP * D + (lam0 * dD) * dvn_dP;
  const V3 dlam_dPp = (lam0 * dD) * dvn_dPp;
  const M3 dvt_dP = I / dt - outer(n, dvn_dP) - vn * ds.dn;
  const M3 dvt_dPp = (-1.0 * I) / dt - outer(n, dvn_dPp);
  const M3 du_dvt = I / s - outer(vt, vt) / (s * s * s);
  const M3 lam_du = lam * du_dvt;
  out.dP = outer(n, dlam_dP) + lam * ds.dn - c.friction * (outer(u, dlam_dP) + lam_du * dvt_dP);
  out.dPp = outer(n, dlam_dPp) - c.friction * (outer(u, dlam_dPp) + lam_du * dvt_dPp);
  return out;
}

}  // namespace trajopt::gpu
