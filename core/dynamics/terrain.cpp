#include "core/dynamics/terrain.hpp"

#include <algorithm>
#include <cmath>

namespace trajopt {

namespace {

// Logistic step s(u) = 1 / (1 + e^-u) and its first two derivatives.
void logistic(double u, double& s, double& ds, double& dds) {
  s = u >= 0 ? 1.0 / (1.0 + std::exp(-u)) : std::exp(u) / (1.0 + std::exp(u));
  ds = s * (1.0 - s);
  dds = ds * (1.0 - 2.0 * s);
}

void add_stairs(const TerrainStairs& st, const Eigen::Vector2d& xy, HeightSample& h) {
  const double s = st.dir.dot(xy - st.start);
  for (int k = 0; k < st.steps; ++k) {
    double f, df, ddf;
    logistic((s - k * st.depth) / st.smoothing, f, df, ddf);
    h.z += st.height * f;
    h.grad += st.height * df / st.smoothing * st.dir;
    h.hess += st.height * ddf / (st.smoothing * st.smoothing) * st.dir * st.dir.transpose();
  }
}

void add_box(const TerrainBox& b, const Eigen::Vector2d& xy, HeightSample& h) {
  const Eigen::Vector2d d = xy - b.center;
  const Eigen::Vector2d ex(b.cos_yaw, b.sin_yaw), ey(-b.sin_yaw, b.cos_yaw);
  const double lx = ex.dot(d), ly = ey.dot(d);
  // A smooth plateau: product of rising and falling logistic edges along each local axis.
  const auto edge = [&](double l, double half, double& g, double& dg, double& ddg) {
    double a, da, dda, c, dc, ddc;
    logistic((l + half) / b.smoothing, a, da, dda);
    logistic((half - l) / b.smoothing, c, dc, ddc);
    const double w = b.smoothing;
    g = a * c;
    dg = (da * c - a * dc) / w;
    ddg = (dda * c - 2.0 * da * dc + a * ddc) / (w * w);
  };
  double gx, dgx, ddgx, gy, dgy, ddgy;
  edge(lx, b.half.x(), gx, dgx, ddgx);
  edge(ly, b.half.y(), gy, dgy, ddgy);
  h.z += b.top * gx * gy;
  const Eigen::Vector2d grad_local(dgx * gy, gx * dgy);
  Eigen::Matrix2d hess_local;
  hess_local << ddgx * gy, dgx * dgy, dgx * dgy, gx * ddgy;
  Eigen::Matrix2d Q;
  Q.col(0) = ex;
  Q.col(1) = ey;
  h.grad += b.top * Q * grad_local;
  h.hess += b.top * Q * hess_local * Q.transpose();
}

// Catmull-Rom weights of a cubic through 4 samples at parameter u in [0, 1], and derivatives.
void catmull_rom(double u, double w[4], double dw[4], double ddw[4]) {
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

void add_height_map(const TerrainHeightMap& m, const Eigen::Vector2d& xy, HeightSample& h) {
  const Eigen::Vector2d g = (xy - m.origin) / m.cell;
  // Outside the map the edge samples extend (clamped indices).
  const double gx = std::clamp(g.x(), 0.0, m.nx - 1.0), gy = std::clamp(g.y(), 0.0, m.ny - 1.0);
  const int ix = std::min(static_cast<int>(gx), std::max(0, m.nx - 2));
  const int iy = std::min(static_cast<int>(gy), std::max(0, m.ny - 2));
  const double ux = gx - ix, uy = gy - iy;
  const bool inside_x = g.x() > 0.0 && g.x() < m.nx - 1.0, inside_y = g.y() > 0.0 && g.y() < m.ny - 1.0;
  double wx[4], dwx[4], ddwx[4], wy[4], dwy[4], ddwy[4];
  catmull_rom(ux, wx, dwx, ddwx);
  catmull_rom(uy, wy, dwy, ddwy);
  const auto at = [&](int x, int y) {
    x = std::clamp(x, 0, m.nx - 1);
    y = std::clamp(y, 0, m.ny - 1);
    return m.z[static_cast<size_t>(y) * static_cast<size_t>(m.nx) + static_cast<size_t>(x)];
  };
  double z = 0, zx = 0, zy = 0, zxx = 0, zxy = 0, zyy = 0;
  for (int b = 0; b < 4; ++b)
    for (int a = 0; a < 4; ++a) {
      const double s = at(ix - 1 + a, iy - 1 + b);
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
  h.grad += Eigen::Vector2d(zx / c, zy / c);
  Eigen::Matrix2d H;
  H << zxx, zxy, zxy, zyy;
  h.hess += H / (c * c);
}

}  // namespace

HeightSample terrain_height(const Terrain& terrain, const Eigen::Vector2d& xy) {
  HeightSample h;
  h.z = terrain.ground_height + terrain.slope.dot(xy);
  h.grad = terrain.slope;
  for (const auto& s : terrain.stairs) add_stairs(s, xy, h);
  for (const auto& b : terrain.boxes) add_box(b, xy, h);
  for (const auto& m : terrain.height_maps) add_height_map(m, xy, h);
  return h;
}

DistanceSample terrain_distance(const Terrain& terrain, const Eigen::Vector3d& P) {
  const HeightSample hs = terrain_height(terrain, P.head<2>());
  const double hgt = P.z() - hs.z;
  const Eigen::Vector3d g(-hs.grad.x(), -hs.grad.y(), 1.0);
  Eigen::Matrix3d Hg = Eigen::Matrix3d::Zero();  // d g / d P
  Hg.topLeftCorner<2, 2>() = -hs.hess;
  const double q = g.norm();
  const Eigen::Vector3d dq = Hg.transpose() * g / q;
  DistanceSample d;
  d.phi = hgt / q;
  d.dphi = g / q - hgt * dq / (q * q);
  d.n = g / q;
  d.dn = (Eigen::Matrix3d::Identity() - d.n * d.n.transpose()) * Hg / q;
  return d;
}

}  // namespace trajopt
