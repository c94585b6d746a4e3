#pragma once
// One-step check of a reference motion (the diagnosis behind `trajopt simulate --one-step`):
// for every frame i >= 2, one simulator step from the reference's own frames x_{i-1}, x_{i-2}
// with the simulator's torques, compared with the reference's x_i. It separates the two ways
// an open-loop replay leaves an optimized motion: where every step reproduces its frame, the
// replay's drift is the growth of rounding (the motion is open-loop unstable); where a step
// lands elsewhere from the exact history, the implicit step equations have another solution
// there and Newton found it (docs/results.md measured this at the spider's touch-downs).
//
// Reads: a Simulator (model and torques), the reference configurations (n x F).
// Writes: one OneStepError per frame 2 .. F-1. No I/O.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/sim/simulator.hpp"

namespace trajopt {

struct OneStepError {
  int frame = 0;
  double root_distance = 0.0;  // |p_sim - p_ref| of the root position [m] (0 for a fixed base)
  double joint_error = 0.0;    // largest |q_sim - q_ref| over the joint coordinates [rad or m]
  int joint = -1;              // the coordinate of joint_error (-1 without joints)
  int iterations = 0;          // Newton iterations of the step
  bool solved = true;          // false: the step did not converge (message says why)
  std::string message;
};

// num_root is the model's root coordinate count (6 floating, 0 fixed); the first three root
// coordinates are the position. Throws std::invalid_argument for fewer than 3 frames or a size
// that is not the simulator's.
std::vector<OneStepError> one_step_errors(Simulator& simulator, const Eigen::MatrixXd& X_ref, int num_root);

}  // namespace trajopt
