#include "core/optim/trajectory_problem.hpp"

#include <algorithm>

namespace trajopt {

int TrajectoryProblem::residual_rows() const {
  int m = 0;
  for (const auto& t : terms) m += t->rows();
  return m;
}

double body_weight(const RobotModel& robot) {
  return std::max(1e-9, robot.total_mass() * std::max(robot.gravity.norm(), 1.0));
}

double TrajectoryProblem::body_weight() const { return trajopt::body_weight(*dynamics.robot); }

}  // namespace trajopt
