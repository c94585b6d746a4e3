#pragma once
// The self-collision pair energy on the device, mirroring core/dynamics/self_collision.cpp (self_collision_pair):
// V = k_s/2 sp(rsum - |d|)^2, sp(z) = eps softplus(z / eps) [J], d = c_a - c_b; zero beyond the cutoff. Value,
// gradient g = dV/dc_a [N] and Hessian dg/dc_a = across I + (along - across) n n^T [N/m] together.
//
// Reads: the self-collision parameters of DeviceModelView. Writes only its result.
#include <cmath>

#include "gpu/kinematics/mat3.cuh"
#include "gpu/model/device_model.hpp"

namespace trajopt::gpu {

struct SelfCollisionTerm {
  bool active;
  double overlap, value;   // z [m], V [J]
  V3 gradient;             // g [N]
  M3 hessian;              // [N/m]
  V3 normal;               // n = d / |d|
  double along, across;    // d2V/dz2, -(dV/dz)/|d| [N/m]
};

TRAJOPT_HD SelfCollisionTerm self_collision_pair(const DeviceModelView& m, const V3& d, double rsum,
                                                 bool derivatives) {
  SelfCollisionTerm t;
  t.active = false;
  t.value = t.along = t.across = 0.0;
  t.gradient = t.normal = zero3();
  t.hessian = zero33();
  const double rho = sqrt(squared_norm(d));
  t.overlap = rsum - rho;
  const double eps = m.self_smoothing, k = m.self_stiffness;
  if (t.overlap < -m.self_cutoff * eps || rho < 1e-12) return t;
  t.active = true;
  // softplus and logistic sharing one exponential.
  const double u = t.overlap / eps, e = ::exp(-::fabs(u));
  const double sp = eps * ((u > 0.0 ? u : 0.0) + ::log1p(e));
  const double ds = u >= 0.0 ? 1.0 / (1.0 + e) : e / (1.0 + e), dds = ds * (1.0 - ds) / eps;
  t.value = 0.5 * k * sp * sp;
  const double dV = k * sp * ds;  // dV/dz
  t.normal = d / rho;
  t.gradient = -dV * t.normal;     // dz/dd = -n
  if (!derivatives) return t;
  t.along = k * (ds * ds + sp * dds);
  t.across = -dV / rho;
  t.hessian = t.across * identity33() + outer((t.along - t.across) * t.normal, t.normal);
  return t;
}

}  // namespace trajopt::gpu
