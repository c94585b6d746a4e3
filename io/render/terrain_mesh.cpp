#include "io/render/terrain_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace trajopt::render {

namespace {

// The finest detail of the features [m]: edges are logistic steps of this length.
double feature_scale(const Terrain& t) {
  double s = 1e9;
  for (const TerrainStairs& st : t.stairs) s = std::min(s, st.smoothing);
  for (const TerrainBox& b : t.boxes) s = std::min(s, b.smoothing);
  for (const TerrainHeightMap& m : t.height_maps) s = std::min(s, 0.5 * m.cell);
  return s;
}

// Sample positions along `axis` (0 = x, 1 = y) over [lo, hi]: the spacing where the field bends
// by z'' along the axis is sqrt(8 tol / z'') (the error of linear interpolation), between
// h_fine and h_coarse; the bend is the largest over the other axis's [other_lo, other_hi] and
// over the next h_coarse, so that no edge is stepped over.
std::vector<double> detailed_samples(const Terrain& t, int axis, double lo, double hi, double other_lo, double other_hi,
                                     double h_fine, double h_coarse, double tol) {
  const int n = std::max(1, static_cast<int>(std::ceil((hi - lo) / h_fine)));
  const int m = std::clamp(static_cast<int>((other_hi - other_lo) / (4.0 * h_fine)), 8, 400);
  std::vector<double> bend(static_cast<size_t>(n) + 1, 0.0);
  for (int i = 0; i <= n; ++i) {
    const double a = lo + (hi - lo) * i / n;
    for (int j = 0; j <= m; ++j) {
      const double b = other_lo + (other_hi - other_lo) * j / m;
      const HeightSample h = terrain_height(t, axis == 0 ? Eigen::Vector2d(a, b) : Eigen::Vector2d(b, a));
      bend[static_cast<size_t>(i)] = std::max(bend[static_cast<size_t>(i)], std::abs(h.hess(axis, axis)) + std::abs(h.hess(0, 1)));
    }
  }
  const int window = std::max(1, static_cast<int>(std::ceil(h_coarse / h_fine)));
  std::vector<double> out = {lo};
  double x = lo;
  while (x < hi - 1e-9) {
    const int i = std::clamp(static_cast<int>((x - lo) / (hi - lo) * n), 0, n);
    double c = 0.0;
    for (int k = std::max(0, i - 1); k <= std::min(n, i + window); ++k) c = std::max(c, bend[static_cast<size_t>(k)]);
    const double step = c > 0.0 ? std::clamp(std::sqrt(8.0 * tol / c), h_fine, h_coarse) : h_coarse;
    x = std::min(hi, x + step);
    out.push_back(x);
  }
  return out;
}

// The detailed samples, then steps growing by a constant factor outwards until `far` beyond
// each end.
std::vector<double> with_outskirts(std::vector<double> inner, double far) {
  const double first = inner.size() > 1 ? inner[1] - inner[0] : 1.0;
  const double last = inner.size() > 1 ? inner[inner.size() - 1] - inner[inner.size() - 2] : 1.0;
  std::vector<double> left;
  double step = first;
  for (double x = inner.front(); x > inner.front() - far;) {
    step *= 1.5;
    x -= step;
    left.push_back(x);
  }
  std::vector<double> out(left.rbegin(), left.rend());
  out.insert(out.end(), inner.begin(), inner.end());
  step = last;
  for (double x = inner.back(); x < inner.back() + far;) {
    step *= 1.5;
    x += step;
    out.push_back(x);
  }
  return out;
}

}  // namespace

void include_features(const Terrain& terrain, double reach, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
  const Eigen::Vector2d mlo = lo.array() - reach, mhi = hi.array() + reach;
  const auto take = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d q = p.cwiseMax(mlo).cwiseMin(mhi);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  };
  for (const TerrainStairs& s : terrain.stairs) {
    // The flight from its first riser to a tread beyond its last one.
    take(s.start);
    take(s.start + (s.steps + 0.5) * s.depth * s.dir);
  }
  for (const TerrainBox& b : terrain.boxes) {
    const Eigen::Vector2d ex(b.cos_yaw, b.sin_yaw), ey(-b.sin_yaw, b.cos_yaw);
    for (const double sx : {-1.0, 1.0})
      for (const double sy : {-1.0, 1.0}) take(b.center + sx * (b.half.x() + 3 * b.smoothing) * ex + sy * (b.half.y() + 3 * b.smoothing) * ey);
  }
  for (const TerrainHeightMap& m : terrain.height_maps) {
    take(m.origin);
    take(m.origin + m.cell * Eigen::Vector2d(m.nx - 1, m.ny - 1));
  }
}

TriangleMesh terrain_mesh(const Terrain& terrain, const TerrainMeshOptions& o) {
  TriangleMesh mesh;
  if (!terrain.enabled) return mesh;
  const Eigen::Vector2d extent = o.hi - o.lo;
  const bool features = !terrain.stairs.empty() || !terrain.boxes.empty() || !terrain.height_maps.empty();
  // A plane needs few samples (the shading is per pixel); features need their edge length.
  const double h_coarse = std::max(0.05, extent.maxCoeff() / 8.0);
  const double h_fine = features ? std::max(std::clamp(feature_scale(terrain), 0.004, 0.05), extent.maxCoeff() / o.max_samples)
                                 : h_coarse;
  const std::vector<double> xs = with_outskirts(
      detailed_samples(terrain, 0, o.lo.x(), o.hi.x(), o.lo.y(), o.hi.y(), h_fine, h_coarse, o.tolerance), o.far);
  const std::vector<double> ys = with_outskirts(
      detailed_samples(terrain, 1, o.lo.y(), o.hi.y(), o.lo.x(), o.hi.x(), h_fine, h_coarse, o.tolerance), o.far);
  const size_t nx = xs.size(), ny = ys.size();
  mesh.vertices.reserve(nx * ny);
  const Eigen::Vector4f ground = ground_color(), feature = feature_color();
  for (size_t j = 0; j < ny; ++j)
    for (size_t i = 0; i < nx; ++i) {
      const Eigen::Vector2d xy(xs[i], ys[j]);
      const HeightSample s = terrain_height(terrain, xy);
      const double plane = terrain.ground_height + terrain.slope.dot(xy);
      // Raised (or sunk) by 2 cm or more: feature colour, blended in below that.
      const float w = static_cast<float>(std::clamp(std::abs(s.z - plane) / 0.02, 0.0, 1.0));
      mesh.add_vertex(Eigen::Vector3f(static_cast<float>(xy.x()), static_cast<float>(xy.y()), static_cast<float>(s.z)),
                      Eigen::Vector3f(static_cast<float>(-s.grad.x()), static_cast<float>(-s.grad.y()), 1.0f).normalized(),
                      (1.0f - w) * ground + w * feature);
    }
  // Two triangles per cell, counter-clockwise seen from above; vertices shared between cells.
  mesh.indices.reserve((nx - 1) * (ny - 1) * 6);
  for (size_t j = 0; j + 1 < ny; ++j)
    for (size_t i = 0; i + 1 < nx; ++i) {
      const auto a = static_cast<std::uint32_t>(j * nx + i), b = a + 1;
      const auto d = static_cast<std::uint32_t>((j + 1) * nx + i), c = d + 1;
      for (std::uint32_t v : {a, b, c, a, c, d}) mesh.indices.push_back(v);
    }
  return mesh;
}

}  // namespace trajopt::render
