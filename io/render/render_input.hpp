#pragma once
// Everything a render draws from: the robot model (for its geometry), the terrain (the height
// field the dynamics used) and the motion. Built from a result.json file (`trajopt render`) or
// straight from a solved trajectory (`trajopt run` with output.render.enabled).
#include <string>
#include <vector>

#include "core/dynamics/terrain.hpp"
#include "core/model/robot_model.hpp"
#include "core/trajectory/trajectory.hpp"
#include "io/render/motion.hpp"
#include "io/task_setup.hpp"

namespace trajopt::render {

struct RenderInput {
  RobotModel model;
  Terrain terrain;
  Motion motion;
};

// Reads a result.json (schema version 1, docs/output-format.md): the robot from the URDF and
// package paths its task section names (then `package_path`), the terrain from its environment
// section, the link poses, centre of mass and contacts from its frames. Every defect is an
// InputError naming the file and the key path.
RenderInput render_input_from_result(const std::string& path, const std::vector<std::string>& package_path = {});

// The same from a task setup and a trajectory of it (forward kinematics for the link poses).
RenderInput render_input_from_trajectory(const TaskSetup& setup, const Trajectory& trajectory);

}  // namespace trajopt::render
