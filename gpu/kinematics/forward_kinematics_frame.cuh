#pragma once
// One frame of forward kinematics (core/kinematics/forward_kinematics.cpp, forward_kinematics_frame), cut into
// work items: the root, then each link once its parent is placed (a depth level of the tree at a time), expression
// for expression as the CPU. The kernel (forward_kinematics.cu) runs the links of a level over threads; a host
// test can run the same items in the same order.
//
// Reads: DeviceModelView, x (one configuration). Writes: R (9K), t (3K) of the frame and its twists a, v (3n each).
#include "gpu/kinematics/so3.cuh"
#include "gpu/model/device_model.hpp"

namespace trajopt::gpu {

// The root pose, and the root coordinates' twists for a floating base.
TRAJOPT_HD void fk_root(const DeviceModelView& m, const double* x, double* R, double* t, double* a, double* v) {
  if (m.nr) {
    const V3 p = load3(x), w = load3(x + 3);
    store33(R, so3::exp(w));
    store3(t, p);
    const M3 Jl = so3::left_jacobian(w);
    for (int c = 0; c < 3; ++c) {
      store3(a + 3 * c, zero3());
      store3(v + 3 * c, unit3(c));
      const V3 ac = col(Jl, c);
      store3(a + 3 * (3 + c), ac);
      store3(v + 3 * (3 + c), cross(p, ac));
    }
  } else {
    for (int e = 0; e < 9; ++e) R[e] = m.base_R[e];
    for (int r = 0; r < 3; ++r) t[r] = m.base_t[r];
  }
}

// Link k >= 1 from its parent's pose, and its joint coordinate's twist.
TRAJOPT_HD void fk_link(const DeviceModelView& m, const double* x, int k, double* R, double* t, double* a, double* v) {
  const int p = m.parent[k], j = m.coord[k];
  const M3 Rp = load33(R + 9 * p);
  const V3 tp = load3(t + 3 * p);
  const M3 Rj = Rp * load33(m.R_origin + 9 * k);  // joint frame in the world
  const V3 oj = Rp * load3(m.t_origin + 3 * k) + tp;
  const V3 local_axis = load3(m.axis + 3 * k);
  const V3 axis = Rj * local_axis;
  const double q = x[j];
  if (m.prismatic[k]) {
    store33(R + 9 * k, Rj);
    store3(t + 3 * k, oj + axis * q);
    store3(a + 3 * j, zero3());
    store3(v + 3 * j, axis);
  } else {
    store33(R + 9 * k, Rj * so3::angle_axis(q, local_axis));
    store3(t + 3 * k, oj);
    store3(a + 3 * j, axis);
    store3(v + 3 * j, cross(oj, axis));
  }
}

}  // namespace trajopt::gpu
