#pragma once
// What of a robot is drawn, and where on its links: every visual geometry of the reduced model
// (fixed joints merged, so each part hangs off one moving link), as meshes shared between parts
// plus each part's placement and colour. URDF primitives are tessellated; mesh files come from
// the MeshCache. A mesh that is missing or unreadable is replaced by the collision geometry the
// same URDF link declares, else by its bounding box, else by a small cube, so the robot stays
// recognizable; unreadable files get one warning each (missing ones were already reported by
// the URDF reader).
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "core/model/robot_model.hpp"
#include "io/render/mesh_loader.hpp"

namespace trajopt::render {

struct RobotPart {
  int link = 0;                                         // reduced link index
  int mesh = 0;                                         // index into RobotScene::meshes
  Eigen::Matrix4f local = Eigen::Matrix4f::Identity();  // mesh coordinates -> link frame, scale included
  Eigen::Vector4f tint = Eigen::Vector4f::Ones();       // multiplies the mesh's vertex colours
  bool placeholder = false;                             // stands in for a mesh that could not be drawn
};

struct RobotScene {
  std::vector<std::shared_ptr<const TriangleMesh>> meshes;
  std::vector<RobotPart> parts;
  [[nodiscard]] int num_placeholders() const;
};

// The default colour of geometry whose URDF gives none and whose file has no materials.
inline Eigen::Vector4f default_robot_color() { return {0.72f, 0.72f, 0.74f, 1.0f}; }

RobotScene build_robot_scene(const RobotModel& model, MeshCache& cache);

}  // namespace trajopt::render
