#pragma once
// The constant inputs of the dynamics stage for one task: the robot, its contact spheres, the
// terrain, the force-model parameters and the time step. Built once; read by every stage and
// every backend (a GPU backend copies it to the device once).
#include <vector>

#include "core/dynamics/contact_force.hpp"
#include "core/dynamics/contact_spheres.hpp"
#include "core/dynamics/joint_limit_penalty.hpp"
#include "core/dynamics/terrain.hpp"
#include "core/model/robot_model.hpp"

namespace trajopt {

struct DynamicsModel {
  const RobotModel* robot = nullptr;
  std::vector<ContactSphere> contacts;
  Terrain terrain;
  ContactParams contact;
  JointLimitParams limits;
  double dt = 0.01;              // [s]
  // ancestor[a * K + b]: link a is b or an ancestor of b (precomputed by finalize()).
  std::vector<char> ancestor;

  void finalize();
  [[nodiscard]] bool related_deeper(int a, int b, int& deeper) const {
    const auto K = static_cast<size_t>(robot->num_links());
    if (ancestor[static_cast<size_t>(a) * K + static_cast<size_t>(b)]) { deeper = b; return true; }
    if (ancestor[static_cast<size_t>(b) * K + static_cast<size_t>(a)]) { deeper = a; return true; }
    return false;
  }
};

}  // namespace trajopt
