#pragma once
// Turns a task (core/task/task.hpp) and its robot into a TrajectoryProblem: the spline over the
// horizon, the objective terms the task names, the boundary control points and the initial
// guess (the start pose everywhere, the root carried along the target velocity; optional seeded
// noise on the free control points).
#include <optional>

#include "core/dynamics/dynamics_model.hpp"
#include "core/optim/trajectory_problem.hpp"
#include "core/task/task.hpp"

namespace trajopt {

struct ProblemInputs {
  const Task* task = nullptr;
  DynamicsModel dynamics;               // robot, contacts, terrain, dt (from the task)
  Eigen::VectorXd x_initial;
  std::optional<Eigen::VectorXd> x_final;
  std::optional<Eigen::MatrixXd> warm_start_frames;  // n x F' frames of an earlier result
  Eigen::MatrixXd residual_offset;      // m x F shifts of the residuals (multiplier_update.hpp); empty: none
  // The task's initial_noise on the free control points. The solve sequence turns it off after
  // its first solve: each later solve starts from the last one's result, not from a new guess.
  bool add_initial_noise = true;
};

TrajectoryProblem build_problem(const ProblemInputs& in);

}  // namespace trajopt
