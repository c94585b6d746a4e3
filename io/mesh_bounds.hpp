#pragma once
// Axis-aligned bounds of a mesh file in its own coordinates, read with assimp.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>

namespace trajopt {

std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> mesh_bounds(const std::string& path);

}  // namespace trajopt
