#pragma once
// Shared by the render tests: a still motion of a robot in one pose, three renders of it
// (sky only, robot without terrain, the whole scene) and pixel statistics on them.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <set>

#include "core/kinematics/forward_kinematics.hpp"
#include "io/render/frame_renderer.hpp"
#include "io/render/render_input.hpp"
#include "io/render/video_renderer.hpp"

namespace trajopt::render::testing {

// A two-frame motion standing still at configuration x (no contacts).
inline RenderInput still_input(const RobotModel& model, const Terrain& terrain, const Eigen::VectorXd& x) {
  RenderInput in;
  in.model = model;
  in.terrain = terrain;
  in.motion.name = model.name;
  in.motion.dt = 0.01;
  in.motion.weight = model.total_mass() * 9.81;
  const LinkPoses poses = link_poses(model, x);
  MotionFrame f;
  for (int k = 0; k < model.num_links(); ++k) {
    f.link_p.push_back(poses.t[static_cast<size_t>(k)]);
    f.link_q.emplace_back(poses.R[static_cast<size_t>(k)]);
  }
  f.com = center_of_mass(model, poses);
  in.motion.frames = {f, f};
  in.motion.frames[1].time = 0.01;
  return in;
}

struct Renders {
  Image sky, robot, terrain, full;  // the sky alone; the robot alone; the terrain alone; everything
  CameraPose camera;
  FrameState state;
};

inline Renders render_three(const RenderInput& in, const RenderOptions& o) {
  const VideoPlan plan(in, o);
  Renders r;
  r.state = plan.state(0.0);
  r.camera = r.state.camera;
  SceneAssets none = plan.assets();
  none.robot.parts.clear();
  none.terrain.vertices.clear();
  SceneAssets robot_only = plan.assets();
  robot_only.terrain.vertices.clear();
  SceneAssets terrain_only = plan.assets();
  terrain_only.robot.parts.clear();
  FrameRenderer a(none, o.width, o.height, o.msaa), b(robot_only, o.width, o.height, o.msaa),
      c(terrain_only, o.width, o.height, o.msaa), d(plan.assets(), o.width, o.height, o.msaa);
  r.sky = a.render(r.state);
  r.robot = b.render(r.state);
  r.terrain = c.render(r.state);
  r.full = d.render(r.state);
  return r;
}

inline bool differs(const Image& a, const Image& b, int x, int y, int threshold = 6) {
  const std::uint8_t* p = a.at(x, y);
  const std::uint8_t* q = b.at(x, y);
  return std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]) > threshold;
}

struct Silhouette {
  long pixels = 0;
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;  // bounding box, inclusive
  [[nodiscard]] double fraction(const Image& img) const {
    return static_cast<double>(pixels) / (static_cast<double>(img.width) * img.height);
  }
};

// The pixels where the robot-alone render differs from the sky-only one: the robot itself
// (it casts its shadow on nothing without terrain).
inline Silhouette silhouette(const Renders& r) {
  Silhouette s;
  for (int y = 0; y < r.sky.height; ++y)
    for (int x = 0; x < r.sky.width; ++x)
      if (differs(r.sky, r.robot, x, y)) {
        ++s.pixels;
        s.x0 = std::min(s.x0, x);
        s.y0 = std::min(s.y0, y);
        s.x1 = std::max(s.x1, x);
        s.y1 = std::max(s.y1, y);
      }
  return s;
}

// Projected bounding box of every part's mesh bounds (what the silhouette must lie inside) and
// of the link origins (which must lie inside the silhouette's box, for links with geometry).
struct Projected {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e30), hi = Eigen::Vector2d::Constant(-1e30);
};

inline Projected project_parts(const SceneAssets& assets, const FrameState& s, int w, int h) {
  Projected p;
  for (const RobotPart& part : assets.robot.parts) {
    Eigen::Vector3f lo, hi;
    assets.robot.meshes[static_cast<size_t>(part.mesh)]->bounds(lo, hi);
    const Eigen::Matrix4f M = s.links[static_cast<size_t>(part.link)] * part.local;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3f corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
      Eigen::Vector2d px;
      if (!s.camera.project((M * corner.homogeneous()).head<3>().cast<double>(), w, h, px)) continue;
      p.lo = p.lo.cwiseMin(px);
      p.hi = p.hi.cwiseMax(px);
    }
  }
  return p;
}

inline int distinct_colors(const Image& img) {
  std::set<int> c;
  for (size_t i = 0; i + 2 < img.rgb.size(); i += 3) c.insert((img.rgb[i] << 16) | (img.rgb[i + 1] << 8) | img.rgb[i + 2]);
  return static_cast<int>(c.size());
}

}  // namespace trajopt::render::testing
