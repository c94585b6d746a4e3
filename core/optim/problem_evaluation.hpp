#pragma once
// One evaluation of the problem at control points C (stages 1 to 3, then the residuals):
// frames, kinematics, dynamics with derivatives, every frame's residual r_i and its Jacobians,
// the per-frame root wrench Cx_i with its Jacobians, and their scalar summaries.
//
// Reads: TrajectoryProblem, C. Writes: ProblemEvaluation. Parallel over frames.
#include <Eigen/Core>
#include <vector>

#include "core/dynamics/dynamics_residual.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/optim/trajectory_problem.hpp"

namespace trajopt {

struct ProblemEvaluation {
  Eigen::MatrixXd X;                      // n x F
  KinematicsBatch kin;
  DynamicsBatch dyn;
  int m = 0;                              // residual rows per frame
  Eigen::MatrixXd r;                      // m x F (columns 0, 1 zero)
  std::vector<double> Jr;                 // per frame m x 3n, column-major
  Eigen::MatrixXd Cg;                     // nc x Z constraints, per control point (constraint_layout.hpp)
  double f = 0.0;                         // 1/2 sum |r_i|^2
  double c_inf = 0.0, c_l1 = 0.0;         // norms of Cg [N, N m]
  std::vector<double> term_values;        // 1/2 sum |r|^2 per term

  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> jac(int i, int n) const {
    return {Jr.data() + static_cast<size_t>(i) * static_cast<size_t>(m) * 3 * static_cast<size_t>(n), m, 3 * n};
  }
};

void evaluate_problem(const TrajectoryProblem& p, const Eigen::MatrixXd& C, ProblemEvaluation& out, bool derivatives);

}  // namespace trajopt
