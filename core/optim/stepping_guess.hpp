#pragma once
// A stepping initial guess for locomotion: frames in which the stance feet stay where they
// touched down while the root moves, and a foot steps when the root has carried its hip too far
// past it. It gives the optimizer a start whose feet do not skate; which feet the optimizer keeps
// loaded, when and for how long, stays its own choice (no contact schedule enters the problem).
//
// Feet: every link that carries contact spheres, tracked at its first sphere's centre. Plan: a
// foot's home is where the initial pose puts it relative to the root, carried along the root's
// path (and its yaw); a planted foot lifts off when its home is more than half a step ahead of
// it and fewer than half the feet are in the air, in the order of how far each is behind; it
// swings for `swing_time`, lifted by `lift` on a sine, and lands half a step ahead of its home.
// Joints: per frame, damped Gauss-Newton inverse kinematics of the joint coordinates onto the
// planned foot positions (the root as planned), from the previous frame's solution.
//
// Reads: the robot, its contact spheres, the terrain, the planned root coordinates per frame.
// Writes: frames X (n x F).
#include <Eigen/Core>
#include <vector>

#include "core/dynamics/contact_spheres.hpp"
#include "core/dynamics/terrain.hpp"
#include "core/model/robot_model.hpp"

namespace trajopt {

struct SteppingParams {
  double step_length = 0.0;  // [m]; 0: the root's initial height above the feet
  double swing_time = 0.0;   // [s]; 0: 40% of the time the root needs for one step length (0.1 .. 0.4 s)
  double lift = 0.0;         // [m]; 0: 30% of the step length
};

// root: 6 x F planned root coordinates (position, rotation vector); x0 the initial pose.
Eigen::MatrixXd stepping_guess(const RobotModel& robot, const std::vector<ContactSphere>& contacts,
                               const Terrain& terrain, const Eigen::VectorXd& x0, const Eigen::MatrixXd& root, double dt,
                               SteppingParams params = {});

}  // namespace trajopt
