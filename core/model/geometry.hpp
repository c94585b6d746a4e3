#pragma once
// Collision and visual geometry attached to a link, expressed in the link frame.
#include <Eigen/Core>
#include <string>

namespace trajopt {

struct Geometry {
  enum class Kind { Sphere, Box, Cylinder, Mesh };
  Kind kind = Kind::Sphere;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // origin rotation in the link frame
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      // origin translation in the link frame [m]
  // Sphere: (radius, -, -); Box: full edge lengths (x, y, z); Cylinder: (radius, length, -),
  // axis along local z as in URDF. All in metres.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  // Mesh: the URI as written, the resolved absolute path (empty when it could not be
  // resolved), the scale, and its axis-aligned bounds in mesh coordinates when io could read
  // them (bounds_valid), so that contact spheres can be placed on a mesh without I/O in core.
  std::string mesh_uri;
  std::string mesh_path;
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  bool bounds_valid = false;
  Eigen::Vector3d bounds_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d bounds_max = Eigen::Vector3d::Zero();
  // Visual colour (RGBA in [0,1]) from the URDF material, when given.
  bool has_rgba = false;
  Eigen::Vector4d rgba = Eigen::Vector4d(0.7, 0.7, 0.7, 1.0);
  std::string material_name;
  // The URDF link this geometry was declared on (it may have been merged into another link).
  std::string owner;
};

}  // namespace trajopt
