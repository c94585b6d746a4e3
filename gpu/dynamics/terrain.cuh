#pragma once
// The terrain height field and its signed distance on the device, mirroring core/dynamics/terrain.cpp term for
// term: ground plane with tilt, smoothed stairs, smoothed boxes and Catmull-Rom height maps, summed; then
// phi(P) = (P_z - z) / |g|, g = (-z_x, -z_y, 1), with n = g / |g| and the derivatives d phi / d P, d n / d P.
//
// Reads: the terrain part of DeviceModelView. Writes nothing: pure functions of a point.
#include <cmath>

#include "gpu/kinematics/mat3.cuh"
#include "gpu/model/device_model.hpp"

namespace trajopt::gpu {

struct HeightSample {
  double z = 0.0;
  double grad[2] = {0.0, 0.0};             // (z_x, z_y)
  double hess[4] = {0.0, 0.0, 0.0, 0.0};   // column-major 2x2
};

struct DistanceSample {
  double phi = 0.0;   // signed distance [m]
  V3 dphi;            // d phi / d P
  V3 n;               // unit normal
  M3 dn;              // d n / d P
};

namespace terrain_detail {

// Logistic step s(u) = 1 / (1 + e^-u) and its first two derivatives.
TRAJOPT_HD void logistic(double u, double& s, double& ds, double& dds) {
  s = u >= 0 ? 1.0 / (1.0 + ::exp(-u)) : ::exp(u) / (1.0 + ::exp(u));
  ds = s * (1.0 - s);
  dds = ds * (1.0 - 2.0 * s);
}

TRAJOPT_HD void add_stairs(const DeviceStairs& st, const double xy[2], HeightSample& h) {
  const double s = st.dir[0] * (xy[0] - st.start[0]) + st.dir[1] * (xy[1] - st.start[1]);
  for (int k = 0; k < st.steps; ++k) {
    double f, df, ddf;
    logistic((s - k * st.depth) / st.smoothing, f, df, ddf);
    h.z += st.height * f;
    const double g = st.height * df / st.smoothing;
    h.grad[0] += g * st.dir[0];
    h.grad[1] += g * st.dir[1];
    const double c = st.height * ddf / (st.smoothing * st.smoothing);
    const double cd0 = c * st.dir[0], cd1 = c * st.dir[1];
    h.hess[0] += cd0 * st.dir[0];
    h.hess[1] += cd1 * st.dir[0];
    h.hess[2] += cd0 * st.dir[1];
    h.hess[3] += cd1 * st.dir[1];
  }
}

// A smooth plateau edge along one local axis: product of a rising and a falling logistic.
TRAJOPT_HD void box_edge(double l, double half, double w, double& g, double& dg, double& ddg) {
  double a, da, dda, c, dc, ddc;
  logistic((l + half) / w, a, da, dda);
  logistic((half - l) / w, c, dc, ddc);
  g = a * c;
  dg = (da * c - a * dc) / w;
  ddg = (dda * c - 2.0 * da * dc + a * ddc) / (w * w);
}

TRAJOPT_HD void add_box(const DeviceBox& b, const double xy[2], HeightSample& h) {
  const double d0 = xy[0] - b.center[0], d1 = xy[1] - b.center[1];
  const double ex[2] = {b.cos_yaw, b.sin_yaw}, ey[2] = {-b.sin_yaw, b.cos_yaw};
  const double lx = ex[0] * d0 + ex[1] * d1, ly = ey[0] * d0 + ey[1] * d1;
  double gx, dgx, ddgx, gy, dgy, ddgy;
  box_edge(lx, b.half[0], b.smoothing, gx, dgx, ddgx);
  box_edge(ly, b.half[1], b.smoothing, gy, dgy, ddgy);
  h.z += b.top * gx * gy;
  const double grad_local[2] = {dgx * gy, gx * dgy};
  const double hl[4] = {ddgx * gy, dgx * dgy, dgx * dgy, gx * ddgy};  // column-major, symmetric
  // tQ = top * Q, Q = [ex ey] (column-major).
  const double tQ[4] = {b.top * ex[0], b.top * ex[1], b.top * ey[0], b.top * ey[1]};
  h.grad[0] += tQ[0] * grad_local[0] + tQ[2] * grad_local[1];
  h.grad[1] += tQ[1] * grad_local[0] + tQ[3] * grad_local[1];
  // (tQ * hl) * Q^T.
  double A[4];
  for (int c = 0; c < 2; ++c)
    for (int r = 0; r < 2; ++r) A[c * 2 + r] = tQ[r] * hl[c * 2] + tQ[2 + r] * hl[c * 2 + 1];
  const double Q[4] = {ex[0], ex[1], ey[0], ey[1]};
  for (int c = 0; c < 2; ++c)
    for (int r = 0; r < 2; ++r) h.hess[c * 2 + r] += A[r] * Q[c] + A[2 + r] * Q[2 + c];
}

// Catmull-Rom weights of a cubic through 4 samples at u in [0, 1], and their derivatives.
TRAJOPT_HD void catmull_rom(double u, double w[4], double dw[4], double ddw[4]) {
  const double u2 = u * u, u3 = u2 * u;
  w[0] = 0.5 * (-u3 + 2 * u2 - u);
  w[1] = 0.5 * (3 * u3 - 5 * u2 + 2);
  w[2] = 0.5 * (-3 * u3 + 4 * u2 + u);
  w[3] = 0.5 * (u3 - u2);
  dw[0] = 0.5 * (-3 * u2 + 4 * u - 1);
  dw[1] = 0.5 * (9 * u2 - 10 * u);
  dw[2] = 0.5 * (-9 * u2 + 8 * u + 1);
  dw[3] = 0.5 * (3 * u2 - 2 * u);
  ddw[0] = 0.5 * (-6 * u + 4);
  ddw[1] = 0.5 * (18 * u - 10);
  ddw[2] = 0.5 * (-18 * u + 8);
  ddw[3] = 0.5 * (6 * u - 2);
}

TRAJOPT_HD double clampd(double v, double lo, double hi) { return v < lo ? lo : (hi < v ? hi : v); }
TRAJOPT_HD int clampi(int v, int lo, int hi) { return v < lo ? lo : (hi < v ? hi : v); }

TRAJOPT_HD void add_height_map(const DeviceHeightMap& m, const double* __restrict__ zs, const double xy[2],
                               HeightSample& h) {
  const double g0 = (xy[0] - m.origin[0]) / m.cell, g1 = (xy[1] - m.origin[1]) / m.cell;
  // Outside the map the edge samples extend (clamped indices).
  const double gx = clampd(g0, 0.0, m.nx - 1.0), gy = clampd(g1, 0.0, m.ny - 1.0);
  const int mx = m.nx - 2 > 0 ? m.nx - 2 : 0, my = m.ny - 2 > 0 ? m.ny - 2 : 0;
  const int ix = static_cast<int>(gx) < mx ? static_cast<int>(gx) : mx;
  const int iy = static_cast<int>(gy) < my ? static_cast<int>(gy) : my;
  const double ux = gx - ix, uy = gy - iy;
  const bool inside_x = g0 > 0.0 && g0 < m.nx - 1.0, inside_y = g1 > 0.0 && g1 < m.ny - 1.0;
  double wx[4], dwx[4], ddwx[4], wy[4], dwy[4], ddwy[4];
  catmull_rom(ux, wx, dwx, ddwx);
  catmull_rom(uy, wy, dwy, ddwy);
  const double* z0 = zs + m.offset;
  double z = 0, zx = 0, zy = 0, zxx = 0, zxy = 0, zyy = 0;
  for (int b = 0; b < 4; ++b)
    for (int a = 0; a < 4; ++a) {
      const int x = clampi(ix - 1 + a, 0, m.nx - 1), y = clampi(iy - 1 + b, 0, m.ny - 1);
      const double s = z0[static_cast<long long>(y) * m.nx + x];
      z += wx[a] * wy[b] * s;
      zx += dwx[a] * wy[b] * s;
      zy += wx[a] * dwy[b] * s;
      zxx += ddwx[a] * wy[b] * s;
      zxy += dwx[a] * dwy[b] * s;
      zyy += wx[a] * ddwy[b] * s;
    }
  const double c = m.cell;
  h.z += z;
  // Beyond the map along an axis the height is constant along it.
  if (!inside_x) zx = zxx = zxy = 0.0;
  if (!inside_y) zy = zyy = zxy = 0.0;
  h.grad[0] += zx / c;
  h.grad[1] += zy / c;
  const double cc = c * c;
  h.hess[0] += zxx / cc;
  h.hess[1] += zxy / cc;
  h.hess[2] += zxy / cc;
  h.hess[3] += zyy / cc;
}

}  // namespace terrain_detail

TRAJOPT_HD HeightSample terrain_height(const DeviceModelView& m, const double xy[2]) {
  HeightSample h;
  h.z = m.ground_height + (m.slope[0] * xy[0] + m.slope[1] * xy[1]);
  h.grad[0] = m.slope[0];
  h.grad[1] = m.slope[1];
  for (int s = 0; s < m.num_stairs; ++s) terrain_detail::add_stairs(m.stairs[s], xy, h);
  for (int b = 0; b < m.num_boxes; ++b) terrain_detail::add_box(m.boxes[b], xy, h);
  for (int q = 0; q < m.num_maps; ++q) terrain_detail::add_height_map(m.maps[q], m.map_z, xy, h);
  return h;
}

TRAJOPT_HD DistanceSample terrain_distance(const DeviceModelView& m, const V3& P) {
  const double xy[2] = {P[0], P[1]};
  const HeightSample hs = terrain_height(m, xy);
  const double hgt = P[2] - hs.z;
  const V3 g = v3(-hs.grad[0], -hs.grad[1], 1.0);
  M3 Hg = zero33();  // d g / d P
  Hg(0, 0) = -hs.hess[0];
  Hg(1, 0) = -hs.hess[1];
  Hg(0, 1) = -hs.hess[2];
  Hg(1, 1) = -hs.hess[3];
  const double q = sqrt(squared_norm(g));
  const V3 dq = transpose_times(Hg, g) / q;
  DistanceSample d;
  d.phi = hgt / q;
  d.dphi = g / q - (hgt * dq) / (q * q);
  d.n = g / q;
  d.dn = ((identity33() - outer(d.n, d.n)) * Hg) / q;
  return d;
}

}  // namespace trajopt::gpu
