#include "io/render/scene_assets.hpp"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "io/render/terrain_mesh.hpp"

namespace trajopt::render {

std::vector<Eigen::Matrix4f> link_transforms(const MotionFrame& frame) {
  std::vector<Eigen::Matrix4f> T(frame.link_p.size(), Eigen::Matrix4f::Identity());
  for (size_t k = 0; k < T.size(); ++k) {
    T[k].topLeftCorner<3, 3>() = frame.link_q[k].toRotationMatrix().cast<float>();
    T[k].topRightCorner<3, 1>() = frame.link_p[k].cast<float>();
  }
  return T;
}

SceneAssets build_scene_assets(const RenderInput& input, MeshCache& cache) {
  SceneAssets a;
  a.robot = build_robot_scene(input.model, cache);
  const Motion& m = input.motion;

  // Robot size: the bounds of every part at the first frame (link origins alone miss the
  // extent of a single-link robot or of long end links).
  const std::vector<Eigen::Matrix4f> T0 = link_transforms(m.frames.front());
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = Eigen::Vector3f::Constant(-1e30f);
  for (const RobotPart& p : a.robot.parts) {
    Eigen::Vector3f mlo, mhi;
    a.robot.meshes[static_cast<size_t>(p.mesh)]->bounds(mlo, mhi);
    if ((mlo.array() > mhi.array()).any()) continue;
    const Eigen::Matrix4f W = T0[static_cast<size_t>(p.link)] * p.local;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3f corner((c & 1) ? mhi.x() : mlo.x(), (c & 2) ? mhi.y() : mlo.y(), (c & 4) ? mhi.z() : mlo.z());
      const Eigen::Vector3f w = (W * corner.homogeneous()).head<3>();
      lo = lo.cwiseMin(w);
      hi = hi.cwiseMax(w);
    }
  }
  for (const Eigen::Vector3d& p : m.frames.front().link_p) {
    lo = lo.cwiseMin(p.cast<float>());
    hi = hi.cwiseMax(p.cast<float>());
  }
  a.robot_size = std::max(0.1, static_cast<double>((hi - lo).maxCoeff()));
  // Grid spacing: a quarter of the robot's size rounded up to 1, 2.5 or 5 times a power of ten
  // (0.1 m for a 0.35 m spider, 0.5 m for a 1.7 m humanoid).
  const double target = a.robot_size / 4.0;
  const double decade = std::pow(10.0, std::floor(std::log10(target)));
  for (double f : {1.0, 2.5, 5.0, 10.0})
    if (f * decade >= target || f == 10.0) {
      a.grid_cell = f * decade;
      break;
    }

  // The terrain: detailed over the path of the robot (its links) plus a margin and the features
  // near it, coarse beyond.
  Eigen::Vector2d plo = Eigen::Vector2d::Constant(1e30), phi = Eigen::Vector2d::Constant(-1e30);
  for (const MotionFrame& f : m.frames)
    for (const Eigen::Vector3d& p : f.link_p) {
      plo = plo.cwiseMin(p.head<2>());
      phi = phi.cwiseMax(p.head<2>());
    }
  TerrainMeshOptions to;
  const double margin = std::max(0.5, 1.5 * a.robot_size);
  to.lo = plo.array() - margin;
  to.hi = phi.array() + margin;
  include_features(input.terrain, 10.0 * a.robot_size, to.lo, to.hi);
  // Height errors below half a percent of the robot's size do not show in a frame that holds it.
  to.tolerance = 0.005 * a.robot_size;
  // Beyond where the fog hides it for every camera (fog ends at 12 camera distances).
  to.far = std::max({40.0, 30.0 * a.robot_size, 15.0 * (to.hi - to.lo).norm()});
  a.terrain = terrain_mesh(input.terrain, to);
  spdlog::debug("render: robot {} parts, {} meshes; terrain {} triangles over [{:.2f}, {:.2f}] x [{:.2f}, {:.2f}] m; robot size {:.3f} m, grid {:.3g} m",
                a.robot.parts.size(), a.robot.meshes.size(), a.terrain.num_triangles(), to.lo.x(), to.hi.x(), to.lo.y(), to.hi.y(),
                a.robot_size, a.grid_cell);
  return a;
}

}  // namespace trajopt::render
