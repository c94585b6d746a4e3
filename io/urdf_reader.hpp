#pragma once
// URDF files into core's RobotDescription / RobotModel (through urdfdom for the content and
// tinyxml2 for well-formedness and line numbers). Every defect is an InputError naming the file,
// the line and the element; a mesh that does not resolve is a warning, not a failure.
#include <string>
#include <vector>

#include "core/model/robot_description.hpp"
#include "core/model/robot_model.hpp"

namespace trajopt {

// Mimic joints are not supported as coordinates: they are frozen at their offset (with a
// warning, so that models with mimicking gripper fingers still load) or rejected.
enum class MimicPolicy { Freeze, Reject };

struct UrdfOptions {
  MimicPolicy mimic = MimicPolicy::Freeze;
  std::vector<std::string> package_path;  // folders holding package folders; ROS_PACKAGE_PATH appended
  bool read_mesh_bounds = true;           // open meshes with assimp for their bounds
};

RobotDescription read_urdf(const std::string& path, const UrdfOptions& options = {});

// read_urdf followed by build_model; ModelError becomes InputError.
RobotModel load_robot(const std::string& path, BaseType base, const UrdfOptions& options = {});

}  // namespace trajopt
