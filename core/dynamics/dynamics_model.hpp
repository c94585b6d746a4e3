#pragma once
// The constant inputs of the dynamics stage for one task: the robot, its contact spheres, the
// terrain, the force-model parameters, the self-collision spheres and the time step. Built once; read by every stage and
// every backend (a GPU backend copies it to the device once).
#include <utility>
#include <vector>

#include "core/dynamics/contact_force.hpp"
#include "core/dynamics/contact_spheres.hpp"
#include "core/dynamics/joint_limit_penalty.hpp"
#include "core/dynamics/self_collision.hpp"
#include "core/dynamics/terrain.hpp"
#include "core/model/robot_model.hpp"

namespace trajopt {

struct DynamicsModel {
  const RobotModel* robot = nullptr;
  std::vector<ContactSphere> contacts;
  Terrain terrain;
  ContactParams contact;
  JointLimitParams limits;
  // Self-collision (P_self, used when self_collision.enabled): the spheres, the sphere index
  // pairs to check (self_collision_spheres / self_collision_pairs), and the parameters.
  std::vector<SelfCollisionSphere> self_spheres;
  std::vector<std::pair<int, int>> self_pairs;
  SelfCollisionParams self_collision;
  double dt = 0.01;              // [s]
  // For the broad phase (finalize() orders self_pairs by link pair, lower link first, drops
  // pairs on one link, and fills these): self_pairs grouped by link pair, and per link k the
  // bounding sphere of its self-collision spheres in its frame (radius 0: none).
  std::vector<SelfCollisionLinkPair> self_link_pairs;
  std::vector<Eigen::Vector3d> self_bound_center;  // [k] [m]
  std::vector<double> self_bound_radius;           // [k] [m]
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
