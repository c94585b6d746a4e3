#pragma once
// The CPU-side scene every render thread shares, read-only: the robot's parts and meshes, the
// terrain mesh around the motion, and the scales the camera and overlays use.
#include "io/render/render_input.hpp"
#include "io/render/robot_scene.hpp"
#include "io/render/triangle_mesh.hpp"

namespace trajopt::render {

struct SceneAssets {
  RobotScene robot;
  TriangleMesh terrain;      // empty without an environment
  double robot_size = 1.0;   // largest extent of the robot at the first frame [m]
  double grid_cell = 0.1;    // minor ground grid spacing [m]
};

// Builds the assets of `input` (meshes through `cache`).
SceneAssets build_scene_assets(const RenderInput& input, MeshCache& cache);

// World transform of each link at `frame` (model link order).
std::vector<Eigen::Matrix4f> link_transforms(const MotionFrame& frame);

}  // namespace trajopt::render
