#pragma once
// Contact spheres (method.md section 3): the points of the robot that can touch the
// environment. Derived from the collision geometry of named links (spheres as they are; boxes,
// cylinders and meshes by spheres at their extreme points) or listed explicitly.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/model/robot_model.hpp"

namespace trajopt {

struct ContactSphere {
  std::string name;                            // "<urdf link>/<index>"
  int link = 0;                                // reduced link it moves with
  Eigen::Vector3d p = Eigen::Vector3d::Zero(); // centre in that link's frame [m]
  double radius = 0.0;                         // [m]
};

// Spheres for the collision geometry declared on URDF link `name` (a reduced link or one merged
// into it). Box: 8 spheres of radius min(half extent)/2 touching the faces at the corners;
// cylinder: 4 on each rim; mesh: the box of its bounds (none when the bounds are unknown).
// An empty result means the link has no collision geometry.
std::vector<ContactSphere> spheres_from_collision(const RobotModel& model, const std::string& name);

// Spheres of every link that ends a chain (feet, hands, tools): a task's usual contacts, used
// when none are named.
std::vector<ContactSphere> leaf_contact_spheres(const RobotModel& model);

}  // namespace trajopt
