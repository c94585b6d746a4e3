#pragma once
// The optimization problem of method.md section 5 in the form every backend evaluates: the
// dynamics model, the objective terms, the spline, the fixed boundary control points, and the
// layout of the interleaved KKT system (seed Figure 3).
//
// Unknowns: control points c_j (n each, j = 0..Z-1); c_0, c_1 fixed by the start state and,
// with a final state, c_{Z-2}, c_{Z-1}. Constraints (floating base): the root rows of FD_i,
// per frame or Galerkin-projected (constraint_layout.hpp), n_c rows per control point. KKT
// unknowns are interleaved control point by control point, [dc_j; lambda_j], b = n + n_c, and grouped four
// control points to a block, so the KKT matrix is SBT(4 b) with ceil(Z/4) diagonal blocks
// (padding control points are pinned).
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/dynamics/dynamics_model.hpp"
#include "core/optim/constraint_layout.hpp"
#include "core/optim/residual_term.hpp"
#include "core/optim/spline.hpp"

namespace trajopt {

struct TrajectoryProblem {
  DynamicsModel dynamics;                 // robot, contacts, terrain, dt
  TermList terms;
  std::vector<int> term_objective;        // per term: the index of the task objective it comes from
  // m x F added to the residuals r_i before they are squared (the multipliers of augmented
  // objectives, core/optim/multiplier_update.hpp); empty: none. Jacobians are unchanged.
  Eigen::MatrixXd residual_offset;
  CubicBSpline spline{3, 1};
  Eigen::MatrixXd C0;                     // n x Z initial control points (boundary ones final)
  std::vector<char> fixed;                // per control point: pinned to its C0 value
  bool constrained = true;                // floating base: the root wrench constraints exist
  ConstraintLayout layout;                // how the per-frame root rows become constraints
  int threads = 0;

  [[nodiscard]] int n() const { return dynamics.robot->num_coords(); }
  [[nodiscard]] int wrench_rows() const { return constrained ? dynamics.robot->num_root() : 0; }  // n_r per frame
  [[nodiscard]] int nc() const { return wrench_rows() * layout.slots; }  // constraint rows per control point
  [[nodiscard]] int num_control_points() const { return spline.num_control_points(); }
  [[nodiscard]] int num_frames() const { return spline.num_frames(); }
  [[nodiscard]] int residual_rows() const;          // rows of r_i, all terms
  [[nodiscard]] int point_block() const { return n() + nc(); }   // b
  [[nodiscard]] int kkt_block() const { return 4 * point_block(); }
  [[nodiscard]] int kkt_blocks() const { return (num_control_points() + 3) / 4; }
  [[nodiscard]] double body_weight() const;          // m |g| [N], the scale of the constraints
};

// m |g| [N] of the robot (|g| at least 1 m/s^2, so a weightless model still has a scale).
[[nodiscard]] double body_weight(const RobotModel& robot);

}  // namespace trajopt
