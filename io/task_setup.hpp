#pragma once
// A task file made ready to solve: the validated task, its robot model, its contact spheres and
// its initial (and final) configuration. The one place where io turns a task into core inputs.
#include <optional>
#include <string>
#include <vector>

#include "core/dynamics/contact_spheres.hpp"
#include "core/dynamics/dynamics_model.hpp"
#include "core/model/robot_model.hpp"
#include "core/optim/problem_builder.hpp"
#include "core/task/task.hpp"

namespace trajopt {

struct TaskSetup {
  Task task;
  RobotModel model;
  std::vector<ContactSphere> contacts;
  Eigen::VectorXd x_initial;
  std::optional<Eigen::VectorXd> x_final;
  Terrain terrain;                 // the environment, height maps loaded

  // The dynamics inputs of this task (points at `model`: keep the setup alive and unmoved).
  [[nodiscard]] DynamicsModel dynamics_model() const;
  // What build_problem needs for this task (points at `task` and `model` likewise); no warm
  // start: the caller reads one (io/result_reader.hpp) when the task names it.
  [[nodiscard]] ProblemInputs problem_inputs() const;
};

// Reads and validates the task (overrides as `key.path=value`), loads its robot with the task's
// package paths followed by `package_path`, and resolves names. Throws InputError.
TaskSetup load_task_setup(const std::string& task_path, const std::vector<std::string>& overrides = {},
                          const std::vector<std::string>& package_path = {});

// The configuration of a pose given by names (unknown names were rejected by validation).
Eigen::VectorXd pose_configuration(const RobotModel& model, const PoseSpec& pose);

}  // namespace trajopt
