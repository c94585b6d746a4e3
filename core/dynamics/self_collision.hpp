#pragma once
// Self-collision as a potential in E_i (method.md sections 2 and 3, P_self): spheres carried
// by the links; for every sphere pair (a, b) on two links that are neither adjacent nor
// excluded by the task, the smooth overlap energy
//   V_ab = k_s/2 sp(r_a + r_b - |c_a - c_b|)^2,   sp(z) = eps softplus(z / eps)   [J],
// with c the world centres at frame i. Its gradient enters FD_i like gravity does (a wrench on
// each of the two links, dynamics_residual.cpp); it depends on frame i only. Value and
// derivatives together, as joint_limit_penalty.hpp.
//
// Links a and b are adjacent when one is the other's nearest ancestor that carries spheres:
// parent and child, or joined through links without geometry (a humanoid's pelvis and thigh
// across the massless hip-yaw and hip-roll links of a 3-axis hip).
#include <Eigen/Core>
#include <utility>
#include <vector>

#include "core/model/robot_model.hpp"

namespace trajopt {

struct SelfCollisionParams {
  double stiffness = 1.0e3;  // k_s [N/m]: about k_s z [N] at overlap z >> eps
  double smoothing = 0.005;  // eps [m]
  // A pair with overlap z < -cutoff * eps (clearance above cutoff * eps) is exactly zero. At
  // the default 18, V, its gradient and Hessian there are below 5e-16 (double precision) times
  // k_s eps^2, k_s eps and k_s; a smaller cutoff checks fewer pairs (10: below 5e-9 of those).
  double cutoff = 18.0;      // [eps]
  bool enabled = false;
};

struct SelfCollisionSphere {
  int link = 0;                                // reduced link it moves with
  Eigen::Vector3d p = Eigen::Vector3d::Zero(); // centre in that link's frame [m]
  double r = 0.0;                              // radius [m]
};

// The sphere pairs of one link pair (a < b), contiguous in DynamicsModel::self_pairs (built by
// DynamicsModel::finalize()).
struct SelfCollisionLinkPair {
  int a = 0, b = 0;                            // reduced links, a < b
  int begin = 0, end = 0;                      // [begin, end) in self_pairs
};

struct SelfCollisionTerm {
  bool active = false;                               // false: beyond the cutoff, all zero
  double overlap = 0.0;                              // z = r_a + r_b - |d| [m]
  double value = 0.0;                                // V [J]
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();  // g = dV/dc_a = -dV/dc_b [N]
  // With derivatives: dg/dc_a = -dg/dc_b = across I + (along - across) n n^T [N/m], n = d/|d|.
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();    // n
  double along = 0.0, across = 0.0;                    // d2V/dz2, -(dV/dz)/|d| [N/m]
};

// The pair energy as a function of d = c_a - c_b and rsum = r_a + r_b. Coincident centres
// (|d| < 1e-12 m, no direction) give a zero term.
SelfCollisionTerm self_collision_pair(const SelfCollisionParams& p, const Eigen::Vector3d& d, double rsum,
                                      bool derivatives);

// Spheres inscribed in every link's collision geometry (merged links included), so that
// geometry that does not interpenetrate gives no overlap: a sphere as it is; a cylinder of
// radius R and length L >= 2R as a chain of spheres of radius R on its axis, at most 1.5 R
// apart (at most 8); a flatter cylinder as rings of spheres of radius L/2 at most 1.5 L/2
// apart, and one at the centre; a box (and a mesh, by the box of its bounds) as a grid of
// spheres of radius r = its smallest half-extent over the other two axes, at most 1.5 r apart
// (at most 4 per axis: long thin plates get wider gaps).
std::vector<SelfCollisionSphere> self_collision_spheres(const RobotModel& model);

// The sphere index pairs to check: spheres on different links that are not adjacent (see
// above) and whose link pair is not in `excluded` (reduced link indices, either order).
std::vector<std::pair<int, int>> self_collision_pairs(const RobotModel& model,
                                                      const std::vector<SelfCollisionSphere>& spheres,
                                                      const std::vector<std::pair<int, int>>& excluded = {});

}  // namespace trajopt
