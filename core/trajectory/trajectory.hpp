#pragma once
// A motion as the tool reports it: configurations at every frame and everything derived from
// them by the dynamics (torques, the root wrench residual, contact forces, centre of mass).
// Produced by the optimizer and the simulator alike; written by io/result_writer.
#include <Eigen/Core>
#include <vector>

#include "core/dynamics/dynamics_model.hpp"

namespace trajopt {

struct Trajectory {
  double dt = 0.01;                          // [s]; frame i is at t = i dt
  Eigen::MatrixXd X;                         // n x F configurations
  Eigen::MatrixXd V;                         // n x F velocities (backward differences; column 0 zero)
  Eigen::MatrixXd U;                         // n_u x F joint torques, actuated rows of FD_i [N m]
  Eigen::MatrixXd root_residual;             // (n - n_u) x F unactuated rows of FD_i (0 when exact)
  Eigen::Matrix3Xd com;                      // 3 x F centre of mass [m]
  int contacts = 0;
  std::vector<Eigen::Vector3d> contact_position;  // [i * C + c] sphere centre [m]
  std::vector<Eigen::Vector3d> contact_force;     // [i * C + c] force on the robot [N]
  std::vector<double> penetration;                // [i * C + c] [m] (negative: clearance)

  [[nodiscard]] int num_frames() const { return static_cast<int>(X.cols()); }
};

// Evaluates kinematics and dynamics of X and fills every derived field. Frames 0 and 1 have no
// FD of their own (it needs two earlier frames): they repeat frame 2's torques and residual.
Trajectory make_trajectory(const DynamicsModel& model, const Eigen::MatrixXd& X, int threads = 0);

}  // namespace trajopt
