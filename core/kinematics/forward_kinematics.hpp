#pragma once
// Stage 1 of the three-stage algorithm (method.md sections 1 and 2): world transforms of every
// link at every frame, and the exact first derivatives in twist form.
//
// Reads: RobotModel, configurations X (n x F, one column per frame).
// Writes: KinematicsBatch: R_k, t_k per (frame, link); per (frame, coordinate) the world twist
// (a_j, v_j) such that for every link k in the subtree of coordinate j's link
//     dR_k/dx_j = [a_j]x R_k,    dt_k/dx_j = a_j x t_k + v_j,
// and zero for links outside it. Revolute joint: a_j = world axis, v_j = o_j x a_j (o_j a point
// on the axis); prismatic: a_j = 0, v_j = world axis; root translation: (0, e_m); root rotation:
// a = J_l(w) e_m through the root origin p, v = p x a.
// Frames are independent: the loop over them is the data-parallel dimension a GPU mirrors.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "core/model/robot_model.hpp"

namespace trajopt {

struct KinematicsBatch {
  int frames = 0, links = 0, coords = 0;
  std::vector<Eigen::Matrix3d> R;  // [f * links + k]
  std::vector<Eigen::Vector3d> t;  // [f * links + k], [m]
  std::vector<Eigen::Vector3d> a;  // [f * coords + j], angular part of the twist
  std::vector<Eigen::Vector3d> v;  // [f * coords + j], linear part of the twist

  void resize(int num_frames, int num_links, int num_coords);
  [[nodiscard]] const Eigen::Matrix3d& rot(int f, int k) const { return R[idx(f, k)]; }
  [[nodiscard]] const Eigen::Vector3d& pos(int f, int k) const { return t[idx(f, k)]; }
  [[nodiscard]] const Eigen::Vector3d& ang(int f, int j) const { return a[jdx(f, j)]; }
  [[nodiscard]] const Eigen::Vector3d& lin(int f, int j) const { return v[jdx(f, j)]; }

 private:
  [[nodiscard]] size_t idx(int f, int k) const { return static_cast<size_t>(f) * static_cast<size_t>(links) + static_cast<size_t>(k); }
  [[nodiscard]] size_t jdx(int f, int j) const { return static_cast<size_t>(f) * static_cast<size_t>(coords) + static_cast<size_t>(j); }
};

// One frame: poses of all links (R, t sized K) and twists (a, v sized n).
void forward_kinematics_frame(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& x,
                              Eigen::Matrix3d* R, Eigen::Vector3d* t, Eigen::Vector3d* a, Eigen::Vector3d* v);

// All frames, in parallel over frames (threads: 0 = all available).
void forward_kinematics(const RobotModel& model, const Eigen::Ref<const Eigen::MatrixXd>& X,
                        KinematicsBatch& out, int threads = 0);

// Convenience for callers that need one frame's link poses.
struct LinkPoses {
  std::vector<Eigen::Matrix3d> R;
  std::vector<Eigen::Vector3d> t;
};
LinkPoses link_poses(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& x);

// World position of a point p given in a frame (link or merged URDF link) of the model.
Eigen::Vector3d frame_point(const RobotModel& model, const LinkPoses& poses, int frame, const Eigen::Vector3d& p);

// Centre of mass in the world and total mass.
Eigen::Vector3d center_of_mass(const RobotModel& model, const LinkPoses& poses);

// The configuration vector of a pose: root position, rotation vector of the roll-pitch-yaw
// rotation, and joint values (others zero). Only the root entries are used for a fixed base
// through model.base_R/base_t, which the caller sets.
Eigen::VectorXd configuration(const RobotModel& model, const Eigen::Vector3d& root_position,
                              const Eigen::Vector3d& root_rpy, const std::vector<std::pair<int, double>>& joints);

}  // namespace trajopt
