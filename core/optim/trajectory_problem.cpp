#include "core/optim/trajectory_problem.hpp"

namespace trajopt {

int TrajectoryProblem::residual_rows() const {
  int m = 0;
  for (const auto& t : terms) m += t->rows();
  return m;
}

double TrajectoryProblem::body_weight() const {
  return std::max(1e-9, dynamics.robot->total_mass() * std::max(dynamics.robot->gravity.norm(), 1.0));
}

}  // namespace trajopt
