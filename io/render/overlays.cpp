#include "io/render/overlays.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>

#include "io/render/primitive_meshes.hpp"

namespace trajopt::render {

namespace {

constexpr double kTouchFraction = 0.02;     // of the weight: a contact carrying more is touching
constexpr double kArrowMinFraction = 0.01;  // smaller forces get no arrow

Eigen::Vector3f f3(const Eigen::Vector3d& v) { return v.cast<float>(); }

// The point on the terrain below a sphere centre (along the terrain normal), and the normal.
void surface_point(const Terrain& terrain, const Eigen::Vector3d& center, double radius, Eigen::Vector3d& point,
                   Eigen::Vector3d& normal) {
  if (!terrain.enabled) {
    normal = Eigen::Vector3d::UnitZ();
    point = center - radius * normal;
    return;
  }
  const DistanceSample d = terrain_distance(terrain, center);
  normal = d.n;
  point = center - std::max(0.0, d.phi) * normal;  // on the surface even when floating above it
}

void add_forces(const Motion& m, const MotionFrame& now, const Terrain& terrain, double size, TriangleMesh& out) {
  const Eigen::Vector4f color(0.92f, 0.25f, 0.12f, 1.0f);
  const auto radius = static_cast<float>(0.012 * size);
  for (size_t c = 0; c < now.contact_f.size(); ++c) {
    const Eigen::Vector3d& f = now.contact_f[c];
    if (f.norm() < kArrowMinFraction * m.weight) continue;
    Eigen::Vector3d p, n;
    surface_point(terrain, now.contact_p[c], m.contact_radius.at(c), p, n);
    out.append(arrow_mesh(f3(p), f3(p + size * f / m.weight), radius, color));
  }
}

void add_com_path(const Motion& m, const MotionFrame& now, double size, TriangleMesh& out) {
  const Eigen::Vector4f done(0.95f, 0.70f, 0.10f, 1.0f), ahead(0.85f, 0.85f, 0.85f, 1.0f);
  const auto radius = static_cast<float>(0.006 * size);
  // At most about 200 segments, so long motions stay cheap.
  const size_t stride = std::max<size_t>(1, m.frames.size() / 200);
  for (size_t i = 0; i + 1 < m.frames.size(); i += stride) {
    const size_t j = std::min(i + stride, m.frames.size() - 1);
    const bool past = m.frames[j].time <= now.time;
    out.append(segment_mesh(f3(m.frames[i].com), f3(m.frames[j].com), radius, past ? done : ahead));
  }
  Eigen::Affine3f T = Eigen::Affine3f::Identity();
  T.translation() = f3(now.com);
  out.append(transformed(sphere_mesh(static_cast<float>(0.03 * size), done, 16), T));
}

void add_footprints(const Motion& m, const MotionFrame& now, const Terrain& terrain, TriangleMesh& out) {
  const Eigen::Vector4f color(0.30f, 0.42f, 0.70f, 1.0f);
  const size_t C = m.contact_radius.size();
  std::vector<Eigen::Vector3d> last(C, Eigen::Vector3d::Constant(1e30));
  for (const MotionFrame& f : m.frames) {
    if (f.time > now.time) break;
    for (size_t c = 0; c < C; ++c) {
      if (f.contact_f[c].norm() < kTouchFraction * m.weight) continue;
      const double r = std::max(0.005, m.contact_radius[c]);
      Eigen::Vector3d p, n;
      surface_point(terrain, f.contact_p[c], m.contact_radius[c], p, n);
      // A stance foot stays put: one disc per quarter radius of travel.
      if ((p - last[c]).norm() < 0.25 * r) continue;
      last[c] = p;
      Eigen::Affine3f T = Eigen::Affine3f::Identity();
      T.linear() = rotation_from_z(f3(n));
      T.translation() = f3(p);
      out.append(transformed(disc_mesh(static_cast<float>(r), color, 16), T));
    }
  }
}

}  // namespace

OverlayMeshes build_overlays(const Motion& motion, const MotionFrame& now, const Terrain& terrain, const Overlays& which,
                             double robot_size) {
  OverlayMeshes o;
  if (which.forces && motion.weight > 0.0) add_forces(motion, now, terrain, robot_size, o.solid);
  if (which.com_path) add_com_path(motion, now, robot_size, o.solid);
  if (which.footprints && motion.weight > 0.0) add_footprints(motion, now, terrain, o.decals);
  return o;
}

std::string caption(const Motion& motion, double t) {
  return motion.name.empty() ? fmt::format("t = {:.2f} s", t) : fmt::format("{}  t = {:.2f} s", motion.name, t);
}

}  // namespace trajopt::render
